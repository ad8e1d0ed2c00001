"""amb.run returns the JSON of `amb-rig run NAME --json` plus the traces."""

import json
import pathlib
import subprocess

import numpy as np

import amb


def cli():
    exe = pathlib.Path(__file__).resolve().parents[2] / "target" / "release" / "amb-rig"
    return exe if exe.exists() else None


def strip(v):
    """JSON-comparable: numpy arrays to lists."""
    if isinstance(v, dict):
        return {k: strip(x) for k, x in v.items()}
    if isinstance(v, (list, tuple)):
        return [strip(x) for x in v]
    if isinstance(v, np.ndarray):
        return v.tolist()
    return v


def test_fig3_result_and_traces():
    res = amb.run("fig3")
    assert res["scenario"] == "fig3"
    traces = res.pop("traces")
    noisy = traces["noisy"]
    assert set(noisy) >= {"t_s", "q_m", "y_m", "d_hat_n", "u_a"}
    assert noisy["t_s"].shape == (8000,)
    # offset-free at the end of the noisy run, d_hat = k_i i_d = 3.41 N
    assert abs(np.mean(noisy["q_m"][-1000:])) < 0.5e-6
    assert abs(np.mean(noisy["d_hat_n"][-1000:]) - 13.65 * 0.25) < 0.02
    exe = cli()
    if exe is not None:
        out = subprocess.run([str(exe), "run", "fig3", "--json"], capture_output=True, check=True)
        assert strip(res) == json.loads(out.stdout)


def test_scenarios_list():
    assert {"fig3", "fig5", "fig7", "rotor-runup"} <= set(amb.scenarios())


def test_sil_over_loopback():
    """amb.sil: the SIL run's statistics, every period accounted for, and
    the load staircase's first levels against the in-process simulation."""
    res = amb.sil("fig7", duration=1.0)
    timing = res["timing"]
    assert timing["periods"] == 5000
    assert timing["fresh"] + timing["stale"] == 5000
    server = res["server"]
    assert server["on_time"] + server["held"] == server["periods"]
    assert res["safety"]["fault"] is None
    assert res["levels"], "the levels within the first second"
    for level in res["levels"]:
        assert level["max_relative_difference"] <= 0.05
    p = res["periods"]
    assert p["u_a"].shape == (5000,)
    assert np.all(np.isfinite(p["u_a"]))
