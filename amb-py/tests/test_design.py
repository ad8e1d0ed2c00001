"""The design against SciPy's and python-control's solvers on the same
matrices, and against the paper's numbers."""

import numpy as np
import pytest
import scipy.linalg
import scipy.signal

import amb
from conftest import TABLE_1, TS


def rel(a, b):
    a, b = np.asarray(a, float), np.asarray(b, float)
    return np.max(np.abs(a - b)) / np.max(np.abs(b))


def test_lq_gain_and_riccati_match_scipy():
    d = amb.design()
    a, b, q, r = d["a"], d["b"], d["q"], d["r"]
    p = scipy.linalg.solve_discrete_are(a, b, q, r)
    k = np.linalg.solve(r + b.T @ p @ b, b.T @ p @ a)
    assert rel(d["p"], p) < 1e-9
    assert rel(d["k"], k) < 1e-9
    np.testing.assert_array_equal(d["lq_gain"], d["k"])
    assert d["lq_gain"].shape == (1, 2)


def test_lq_gain_matches_python_control_dlqr():
    control = pytest.importorskip("control")
    d = amb.design()
    k, s, _ = control.dlqr(d["a"], d["b"], d["q"], d["r"])
    assert rel(d["k"], k) < 1e-9
    assert rel(d["p"], s) < 1e-9


def test_model_is_table_1_discretised_with_zoh():
    # the design's (A, B) equal an independent ZOH of m q'' = k_q q + k_i u
    m, ki, kq = TABLE_1["m"], TABLE_1["k_i"], TABLE_1["k_q"]
    ac = np.array([[0.0, 1.0], [kq / m, 0.0]])
    bc = np.array([[0.0], [ki / m]])
    ad, bd, *_ = scipy.signal.cont2discrete((ac, bc, np.eye(2), np.zeros((2, 1))), TS)
    d = amb.design()
    assert rel(d["a"], ad) < 1e-12
    assert rel(d["b"], bd) < 1e-10


def test_paper_tables_at_1_ms():
    # Table 3 of the paper: P11 = 98255756, P22 = 10020 at Ts = 1 ms
    d = amb.design(ts=1e-3)
    assert abs(d["p"][0, 0] / 98255756 - 1) < 2e-3
    assert abs(d["p"][1, 1] / 10020 - 1) < 2e-3
    assert "paper_tables" in d


def test_default_config_round_trips():
    text = amb.default_config()
    assert "[controller]" in text and "horizon = 12" in text
    np.testing.assert_array_equal(amb.design(text)["k"], amb.design()["k"])
    shorter = amb.design("[controller]\nhorizon = 8\n")
    assert shorter["horizon"] == 8


def test_export_has_the_documented_keys():
    e = amb.export()
    assert e["schema_version"] >= 1
    assert e["ts_s"] == TS and e["horizon"] == 12 and e["u_max"] == 5.0
    # matrices are stored flat, row-major, as docs/design.schema.json says
    gain = e["estimator"]["gain"]
    assert gain.shape == (3,)  # L of eq 13: nx_aug x ny = 3 x 1
    np.testing.assert_allclose(gain, amb.design()["l"].ravel(), rtol=1e-12)
    np.testing.assert_allclose(e["lq_gain"], amb.design()["k"].ravel(), rtol=1e-12)
