"""The Taichi fields and kernels that advance a scene: neighbour search, DFSPH, implicit
viscosity, solid terms, rheology, the step. The only sub-package that imports Taichi."""
