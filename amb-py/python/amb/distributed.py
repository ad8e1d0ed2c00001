"""Monte Carlo sweeps and design-space scans, on this machine or on a Dask
cluster.

Without a client, ``sweep`` runs on this machine's cores (rayon, as
``amb-rig sweep`` does). With a ``dask.distributed.Client`` it splits the
runs into chunks, one task each; run ``i`` draws from a generator seeded by
``(seed, i)`` alone, so the split never changes the draws, and the client
assembles the report with the same code as the local sweep: the result is
the same, exactly, for a seed. A task whose worker dies is run again on
another worker by the scheduler; ``retries`` retries a task that raised.
"""

import itertools
import json

from . import _native


def _frame(report):
    """The per-run table: run, drawn values, outcome, figures of merit;
    a pandas DataFrame, or a dict of numpy arrays without pandas."""
    import numpy as np

    keys = [p["key"] for p in report["parameters"]]
    names = [m["name"] for m in report["metrics"]]
    records = report["records"]
    cols = {"run": np.array([r["index"] for r in records])}
    for j, k in enumerate(keys):
        cols[k] = np.array([float(r["values"][j]) for r in records])
    cols["outcome"] = np.array([r["outcome"] for r in records])
    for n in names:
        cols[n] = np.array(
            [np.nan if r["metrics"].get(n) is None else r["metrics"][n] for r in records]
        )
    try:
        import pandas as pd
    except ImportError:
        return cols
    return pd.DataFrame(cols)


def _result(report):
    return {"summary": report["metrics"], "runs": _frame(report), "report": report}


def sweep(scenario, runs, seed=0, config=None, client=None, chunk=None, retries=2,
          chunk_runner=None):
    """A Monte Carlo sweep of ``scenario``: ``runs`` runs on ``config``
    (TOML text with a ``[sweep]`` section) with the draws of ``seed``.

    Returns ``{"summary": [...], "runs": table, "report": {...}}``:
    ``summary`` the percentiles of every figure of merit (the ``metrics``
    of ``amb-rig sweep --json``), ``runs`` one row per run (a pandas
    DataFrame, or a dict of numpy arrays without pandas), ``report`` the
    whole object of ``amb-rig sweep --json``.

    ``client``: a ``dask.distributed.Client``; ``None`` runs here.
    ``chunk``: runs per task (default: four tasks per worker).
    ``chunk_runner``: the function a task calls,
    ``f(scenario, seed, indices, config) -> str`` (default
    ``amb._native.sweep_chunk``; wrap it to log or to inject faults).
    """
    if client is None:
        return _result(_native.sweep(scenario, runs, seed, config))
    if runs < 1:
        raise ValueError("runs must be at least 1")
    runner = chunk_runner or _native.sweep_chunk
    workers = max(1, len(client.scheduler_info().get("workers", {})))
    size = chunk or max(1, -(-runs // (4 * workers)))
    bounds = [(a, min(a + size, runs)) for a in range(0, runs, size)]
    futures = [
        client.submit(runner, scenario, seed, list(range(a, b)), config,
                      retries=retries, pure=False)
        for a, b in bounds
    ]
    chunks = client.gather(futures)
    return _result(_native.sweep_report(scenario, runs, seed, list(chunks), config))


def _point(scenario, overrides, config):
    """One point of a scan: its result JSON, or the error."""
    try:
        text = _native.with_keys(overrides, config)
        res = _native.run(scenario, text)
    except (ValueError, RuntimeError) as e:
        return {"point": overrides, "ok": False, "error": str(e)}
    res.pop("traces", None)
    touchdowns = len(res.get("touchdowns") or []) + sum(
        1 for r in res.get("runs", []) if isinstance(r, dict) and r.get("touchdown_s") is not None
    )
    return {"point": overrides, "ok": touchdowns == 0,
            "error": None if touchdowns == 0 else f"{touchdowns} touchdown(s)",
            "result": res}


def scan(scenario, grid, config=None, client=None):
    """A design-space scan: ``scenario`` run at every point of the product
    of ``grid`` (configuration key -> list of values, e.g.
    ``{"controller.horizon": [8, 12, 16]}``), each point a design plus the
    run, on ``client`` (a ``dask.distributed.Client``) or here.

    Returns one dict per point, in the grid's order: ``point`` (key ->
    value), ``ok``, ``error`` (a design error, a value out of range, a
    touchdown; ``None`` if none) and ``result`` (the run's JSON without the
    traces, when it ran). A failing point is reported, not raised.
    """
    keys = list(grid)
    points = [dict(zip(keys, values)) for values in itertools.product(*(grid[k] for k in keys))]
    if client is None:
        return [_point(scenario, p, config) for p in points]
    futures = [client.submit(_point, scenario, p, config, pure=False) for p in points]
    return client.gather(futures)


def to_parquet(result, path):
    """Writes a sweep's per-run table to ``path`` (Parquet, needs pandas and
    pyarrow) and its report beside it as ``path`` + ``.json``."""
    result["runs"].to_parquet(path)
    with open(str(path) + ".json", "w") as f:
        json.dump({k: v for k, v in result["report"].items() if k != "records"}, f,
                  default=lambda x: x.tolist())
