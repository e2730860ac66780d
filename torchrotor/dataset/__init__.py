"""Datasets of coupled natural frequencies over a design space of rotors and spin speeds.

A design space (TOML) names a base rotor file and the numbers that vary; `generate` samples it
(scrambled Sobol or Latin hypercube, seeded), solves every geometry at every speed of the speed
grid in batches and writes Parquet shards plus a manifest.  The format, the design-space keys
and how to read, resume and distribute are in docs/datasets.md.

Guarantees:
  * the same design space, seed, sample count and shard size give the same files, byte for byte
    (no timestamps or paths inside; fixed Parquet writer options), locally or on Dask;
  * every file is written atomically (temporary file, fsync, rename), so a run killed at any
    point loses nothing written before, and the same command started again finishes the rest;
  * a geometry whose solve fails is kept, with its reason in `status` and null results.

Layout: schema.py (the design-space tables), space.py (DesignSpace), shard.py (solving one
shard into rows), files.py (shard files, atomic writes), manifest.py (the manifest, resume),
run.py (generate, locally or on Dask), info.py (inspection).
"""

from .files import MANIFEST, read_manifest
from .info import info, read_dataset
from .run import DEFAULT_SHARD_SIZE, generate
from .schema import MODE_TYPES, Outputs, Parameter, Sampling, SpeedGrid
from .shard import shard_table, write_shard
from .space import DesignSpace

__all__ = [
    "DEFAULT_SHARD_SIZE",
    "MANIFEST",
    "MODE_TYPES",
    "DesignSpace",
    "Outputs",
    "Parameter",
    "Sampling",
    "SpeedGrid",
    "generate",
    "info",
    "read_dataset",
    "read_manifest",
    "shard_table",
    "write_shard",
]
