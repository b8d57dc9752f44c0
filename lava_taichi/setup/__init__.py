"""What is built once before a run, in plain Python: scenes, solids, fluid sampling, vents,
terrain and DEMs. Nothing here imports Taichi (tests/test_layout.py holds that rule)."""
