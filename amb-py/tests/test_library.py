"""The library bindings: the loop analysis, identification against a plant
simulated here in numpy, the study engine, and array-likes in
Controller.step."""

import math

import numpy as np
import pytest
import scipy.signal

import amb
from conftest import TABLE_1, TS


def test_analyse_gives_a_stable_loop_and_its_zone():
    a = amb.analyse()
    assert a["closed_loop_radius"] < 1.0
    assert a["peak_sensitivity"] > 1.0
    assert a["zone"] in "ABCD"
    assert abs(a["peak_sensitivity_db"] - 20 * math.log10(a["peak_sensitivity"])) < 1e-12


def simulated_trace(ki=12.0, kq=10000.0, n=40000):
    """m q'' = k_q q + k_i i behind the current loop's lag, discretised
    exactly for the held reference (scipy's ZOH), a PD law, two tones on
    the current: the
    identification must give back the simulated k_i, k_q (the mass is the
    configuration's, Table 1's)."""
    m = TABLE_1["m"]
    tau = 5.8e-3 / 55.0  # L0 / K_p: Table 1 coil, the default PI loop
    ac = np.array([[0.0, 1.0, 0.0], [kq / m, 0.0, ki / m], [0.0, 0.0, -1.0 / tau]])
    bc = np.array([[0.0], [0.0], [1.0 / tau]])
    ad, bd, *_ = scipy.signal.cont2discrete((ac, bc, np.eye(3), np.zeros((3, 1))), TS)
    x = np.zeros(3)
    t = np.arange(n) * TS
    e = 0.05 * np.sin(2 * np.pi * 7 * t) + 0.05 * np.sin(2 * np.pi * 31 * t)
    y, u = np.zeros(n), np.zeros(n)
    for k in range(n):
        y[k] = x[0]
        u[k] = -(2 * kq / ki) * x[0] - 30.0 * x[1]
        x = ad @ x + bd[:, 0] * (u[k] + e[k])
    return t, y, u, e


def test_identify_recovers_a_simulated_plant():
    ki, kq = 12.0, 10000.0
    t, y, u, e = simulated_trace(ki, kq)
    r = amb.identify(t, y, u=u, excitation=e)
    assert r["mass_source"] == "configuration"
    assert abs(r["force_current_factor"] / ki - 1) < 5e-3, r
    assert abs(r["negative_stiffness"] / kq - 1) < 1e-2, r


def test_identify_refuses_a_trace_at_another_sample_time():
    t, y, u, e = simulated_trace(n=2000)
    with pytest.raises(ValueError, match="sample time"):
        amb.identify(t * 2, y, u=u, excitation=e)


def test_study_runs_a_python_experiment_on_the_engine():
    params = [
        {"key": "k", "nominal": 10.0, "distribution": "normal", "percent": 5.0},
        {"key": "m", "nominal": 2.0, "distribution": "uniform", "absolute": 0.2},
    ]

    def experiment(values, index, noise_seed):
        if index == 3:
            raise RuntimeError("refused")
        return {"ratio": values[0] / values[1], "none": None}

    r = amb.study(params, 200, experiment, seed=5)
    assert r["runs"] == 200 and r["invalid"] == 1
    assert "refused" in r["records"][3]["error"]
    ratios = [x["metrics"]["ratio"] for x in r["records"] if x["outcome"] == "ok"]
    summary = {s["name"]: s for s in r["metrics"]}["ratio"]
    assert summary["n"] == 199
    assert summary["p50"] == pytest.approx(np.percentile(ratios, 50), rel=1e-12)
    # the uniform draws stay within their half-width
    assert all(abs(x["values"][1] - 2.0) <= 0.2 + 1e-12 for x in r["records"])
    # the same seed gives the same draws
    again = amb.study(params, 200, experiment, seed=5)
    np.testing.assert_array_equal(
        np.array([x["values"] for x in again["records"]]),
        np.array([x["values"] for x in r["records"]]),
    )


def test_controller_step_takes_array_likes():
    c, d = amb.Controller(), amb.Controller()
    for y in (np.zeros(1), [0.0], (0.0,), np.float64(0.0), 0):
        u1, _ = c.step(np.zeros(1), y)
        u2, _ = d.step(0.0, 0.0)
        assert u1 == u2
    with pytest.raises(ValueError, match="2 entries"):
        c.step(0.0, np.zeros(2))
    with pytest.raises(TypeError):
        c.step(0.0, np.zeros((1, 1)))
