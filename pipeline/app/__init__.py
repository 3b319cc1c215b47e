"""The edges that run the method on files and cores: analyse and evaluate files, batches,
the benchmark, the executor (worker processes, Dask), the coarse-to-fine reading of a long
video and the overlap of an analysis's stages in threads."""
