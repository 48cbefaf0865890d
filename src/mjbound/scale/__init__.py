"""Many runs: parameter sweeps (grid or random, resumable) and their scale-out on Dask."""
