"""Offset-free MPC of active magnetic bearings, from Python.

The designs, controllers and simulated rig of the ``amb`` Rust crates, with
numpy arrays in SI units::

    import amb
    d = amb.design()                 # the keys of `amb-rig design --json`
    print(d["lq_gain"])              # K of eq (18) at Ts = 200 us
    c = amb.Controller()             # Kalman predictor + targets + MPC
    u, status = c.step(0.0, 12e-6)   # reference, measurement [m] -> current [A]
    a = amb.analyse()                # peak |S|, ISO 14839-3 zone, margins
    k = amb.identify(t, y, u=u, excitation=e)   # k_i, k_q, mass with 95 % intervals
    r = amb.study(params, 100, experiment)      # Monte Carlo of any Python function

The design, the controller, the analysis, identification and the study
engine are the library crates'; ``amb.run`` and the scenario sweeps go
through the ``amb-rig`` shell.

Monte Carlo sweeps and design-space scans run here or on a Dask cluster
(``amb.sweep``, ``amb.scan``, see ``amb.distributed``).

Errors from the Rust side are raised with its text: bad input (configuration
values, unknown scenarios, wrong lengths) as ``ValueError``, anything else as
``RuntimeError``.
"""

from ._native import (
    Controller,
    __version__,
    analyse,
    default_config,
    design,
    export,
    identify,
    run,
    rust_allocations,
    scenarios,
    sil,
    study,
)
from .distributed import scan, sweep, to_parquet

__all__ = [
    "Controller",
    "__version__",
    "analyse",
    "default_config",
    "design",
    "export",
    "identify",
    "run",
    "rust_allocations",
    "scan",
    "scenarios",
    "sil",
    "study",
    "sweep",
    "to_parquet",
]
