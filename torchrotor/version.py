"""The package's version, the one source (pyproject.toml reads it here, torchrotor.__version__
re-exports it); a module of its own so that whatever records it imports nothing else."""

__version__ = "0.1.0"
