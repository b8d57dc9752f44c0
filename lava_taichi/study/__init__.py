"""Parameter studies: a sweep of one scene over parameter values on Dask, its runs' summary and
montage. Runs are subprocesses, so this folder never loads Taichi itself."""
