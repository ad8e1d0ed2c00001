"""Offset-free MPC of active magnetic bearings, from Python.

The designs, controllers and simulated rig of the ``amb`` Rust crates, with
numpy arrays in SI units::

    import amb
    d = amb.design()                 # the keys of `amb-rig design --json`
    print(d["lq_gain"])              # K of eq (18) at Ts = 200 us
    c = amb.Controller()             # Kalman predictor + targets + MPC
    u, status = c.step(0.0, 12e-6)   # reference, measurement [m] -> current [A]

Monte Carlo sweeps and design-space scans run here or on a Dask cluster
(``amb.sweep``, ``amb.scan``, see ``amb.distributed``).

Errors from the Rust side are raised with its text: bad input (configuration
values, unknown scenarios, wrong lengths) as ``ValueError``, anything else as
``RuntimeError``.
"""

from ._native import (
    Controller,
    __version__,
    default_config,
    design,
    export,
    run,
    rust_allocations,
    scenarios,
)
from .distributed import scan, sweep, to_parquet

__all__ = [
    "Controller",
    "__version__",
    "default_config",
    "design",
    "export",
    "run",
    "rust_allocations",
    "scan",
    "scenarios",
    "sweep",
    "to_parquet",
]
