"""amb.sweep and amb.scan on a local Dask cluster of two worker processes:
the distributed sweep equals the local one exactly, a worker that dies
mid-sweep costs a retried chunk and not the result, and a scan reports an
invalid point and completes the others."""

import functools
import os
import sys

import numpy as np
import pytest

import amb

distributed = pytest.importorskip("distributed")

SWEEP = """
[sweep]
"plant.params.force_current_factor" = { distribution = "normal", percent = 5.0 }
"plant.params.mass" = { distribution = "uniform", percent = 10.0 }
"""


@pytest.fixture(scope="module")
def client():
    cluster = distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                                       dashboard_address=None)
    c = distributed.Client(cluster)
    yield c
    c.close()
    cluster.close()


def _deep_equal(x, y):
    if isinstance(x, dict):
        return x.keys() == y.keys() and all(_deep_equal(x[k], y[k]) for k in x)
    if isinstance(x, (list, tuple)):
        return len(x) == len(y) and all(_deep_equal(p, q) for p, q in zip(x, y))
    if isinstance(x, np.ndarray):
        return np.array_equal(x, y, equal_nan=True)
    if isinstance(x, float) and isinstance(y, float):
        return x == y or (x != x and y != y)
    return x == y


def test_the_distributed_sweep_equals_the_local_one(client):
    local = amb.sweep("fig3", 12, seed=5, config=SWEEP)
    spread = amb.sweep("fig3", 12, seed=5, config=SWEEP, client=client, chunk=5)
    assert _deep_equal(local["report"], spread["report"])
    runs = spread["runs"]
    assert len(runs["run"]) == 12
    assert list(runs["run"]) == list(range(12))
    names = [m["name"] for m in spread["summary"]]
    assert "i_d = 0.25 A (noisy): settling_time_s" in names


def _crash_once(scenario, seed, indices, config, marker):
    """Kills its worker process the first time any task runs it."""
    if not os.path.exists(marker):
        open(marker, "w").close()
        os._exit(1)
    return amb._native.sweep_chunk(scenario, seed, indices, config)


def test_a_worker_dying_mid_sweep_costs_a_retry_not_the_result(client, tmp_path):
    import cloudpickle

    cloudpickle.register_pickle_by_value(sys.modules[__name__])
    marker = tmp_path / "crashed"
    local = amb.sweep("fig3", 8, seed=3, config=SWEEP)
    spread = amb.sweep("fig3", 8, seed=3, config=SWEEP, client=client, chunk=2,
                       chunk_runner=functools.partial(_crash_once, marker=str(marker)))
    assert marker.exists(), "no worker crashed"
    assert _deep_equal(local["report"], spread["report"])


def test_a_scan_reports_an_invalid_point_and_runs_the_others(client):
    out = amb.scan("fig3", {"controller.horizon": [8, 0, 12]}, client=client)
    assert [p["point"]["controller.horizon"] for p in out] == [8, 0, 12]
    assert [p["ok"] for p in out] == [True, False, True]
    assert "controller.horizon" in out[1]["error"]
    assert out[0]["result"]["scenario"] == "fig3"
    # the same scan here gives the same results
    here = amb.scan("fig3", {"controller.horizon": [8, 0, 12]})
    assert _deep_equal([p["ok"] for p in here], [p["ok"] for p in out])
    assert _deep_equal(here[2]["result"]["levels"], out[2]["result"]["levels"])
