"""Pictures of runs, read from snapshot datasets (never from solver objects): offscreen pyvista
renders, slices, movies, and matplotlib figures."""
