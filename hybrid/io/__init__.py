"""Input and output: HDF5 result files (schema v1), checkpoints, exports."""

from .results import ResultWriter, read_summary

__all__ = ["ResultWriter", "read_summary"]
