"""Users' studies: verification drivers, error against run time, sweeps, comparisons."""
