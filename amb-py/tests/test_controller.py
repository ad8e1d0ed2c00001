"""amb.Controller in a closed loop written in Python around a numpy model
of the paper's plant (with plant-model mismatch), its statuses, and its
allocation-free step."""

import math

import numpy as np
import pytest
import scipy.signal

import amb
from conftest import TABLE_1, TS, U_MAX


def plant(k_i_scale=1.0, k_q_scale=1.0):
    """ZOH model of m q'' = k_q q + k_i u + F, state [q, v], inputs [u, F]."""
    m = TABLE_1["m"]
    ki, kq = TABLE_1["k_i"] * k_i_scale, TABLE_1["k_q"] * k_q_scale
    ac = np.array([[0.0, 1.0], [kq / m, 0.0]])
    bc = np.array([[0.0, 0.0], [ki / m, 1.0 / m]])
    ad, bd, *_ = scipy.signal.cont2discrete((ac, bc, np.eye(2), np.zeros((2, 2))), TS)
    return ad, bd, ki, kq


def test_offset_free_after_a_force_step_despite_mismatch():
    # the plant's k_i 8 % weaker and k_q 5 % stiffer than the model; a 3 N
    # load from 0.05 s; the MPC must bring q back to 0 with no offset and
    # d_hat must equal the lumped disturbance of the model at rest
    ad, bd, ki_p, _ = plant(0.92, 1.05)
    c = amb.Controller()
    x = np.array([20e-6, 0.0])
    force = 3.0
    us = []
    for k in range(int(0.6 / TS)):
        f = force if k * TS >= 0.05 else 0.0
        u, status = c.step(0.0, x[0])
        assert status["measurement"] == "used"
        assert abs(u) <= U_MAX + 1e-12
        us.append(u)
        x = ad @ x + bd @ np.array([u, f])
    assert abs(x[0]) < 0.05e-6, x
    u_ss = np.mean(us[-250:])
    # at rest the model sees d = F + (k_i,plant - k_i,model) u
    d_true = force + (ki_p - TABLE_1["k_i"]) * u_ss
    assert abs(c.d_hat[0] - d_true) < 1e-3 * abs(d_true), (c.d_hat, d_true)
    assert abs(c.x_hat[0]) < 0.05e-6


def test_a_nan_measurement_is_a_status_not_an_error():
    c = amb.Controller()
    for _ in range(10):
        c.step(0.0, 1e-6)
    u, status = c.step(0.0, math.nan)
    assert math.isfinite(u)
    assert status["measurement"] == "rejected_non_finite"
    u, status = c.step(0.0, 1e-6)
    assert status["measurement"] == "used"


def test_the_bound_binds_and_the_solve_reports_it():
    # moving at 0.15 m/s towards the +q magnet, the unconstrained law
    # would ask for -(3184 * 1e-4 + 39.8 * 0.15) = -6.3 A
    c = amb.Controller()
    c.reset([100e-6, 0.15], [0.0])
    u, status = c.step(0.0, 100e-6)
    assert u == pytest.approx(-U_MAX)
    assert status["solve"] in ("optimal", "saturated")
    assert status["iterations"] >= 1


@pytest.mark.parametrize("kind", ["of-mpc", "mpc", "nonlinear"])
def test_step_allocates_nothing_on_the_rust_side(kind):
    c = amb.Controller(kind=kind)
    for k in range(100):
        c.step(0.0, 1e-6 * math.sin(k))
    before = amb.rust_allocations()
    for k in range(2000):
        c.step(0.0, 1e-6 * math.sin(k) + (300e-6 if k % 100 == 0 else 0.0))
    assert amb.rust_allocations() == before


def test_reset_and_estimates():
    c = amb.Controller()
    c.reset([1e-5, 0.0], [2.0])
    np.testing.assert_array_equal(c.x_hat, [1e-5, 0.0])
    np.testing.assert_array_equal(c.d_hat, [2.0])
    with pytest.raises(ValueError, match="x_hat has 3 entries"):
        c.reset([0.0, 0.0, 0.0], [0.0])
    with pytest.raises(ValueError):
        c.reset([math.nan, 0.0], [0.0])
    assert c.ts == TS and c.u_max == U_MAX


def test_clarabel_backend_agrees_with_the_active_set():
    fast, ipm = amb.Controller(), amb.Controller(backend="clarabel")
    for k in range(50):
        y = 50e-6 * math.cos(0.1 * k)
        u_f, _ = fast.step(0.0, y)
        u_c, _ = ipm.step(0.0, y)
        assert abs(u_f - u_c) < 1e-5 * max(1.0, abs(u_f))


def eq2_step(x, u, f, ts, substeps=8):
    """One period of the rig with eq (2)'s force from Table 1 (both
    magnets, a coil off when |u| exceeds the bias), by RK4 substeps, the
    current and the load held: x = [q [m], v [m/s]]."""
    mu0, n, s, q0, i0 = 4e-7 * math.pi, 142.0, 420e-6, 0.6e-3, 0.5
    gain = mu0 * n**2 * s / 4.0 * math.cos(math.radians(22.5))
    m = TABLE_1["m"]
    i1, i2 = max(i0 + u, 0.0), max(i0 - u, 0.0)

    def rhs(q, v):
        fm = gain * (i1**2 / (q0 - q) ** 2 - i2**2 / (q0 + q) ** 2)
        return v, (fm + f) / m

    h = ts / substeps
    q, v = x
    for _ in range(substeps):
        k1 = rhs(q, v)
        k2 = rhs(q + h / 2 * k1[0], v + h / 2 * k1[1])
        k3 = rhs(q + h / 2 * k2[0], v + h / 2 * k2[1])
        k4 = rhs(q + h * k3[0], v + h * k3[1])
        q += h / 6 * (k1[0] + 2 * k2[0] + 2 * k3[0] + k4[0])
        v += h / 6 * (k1[1] + 2 * k2[1] + 2 * k3[1] + k4[1])
    return np.array([q, v])


def hold_load(c, force, seconds=0.6):
    """The closed loop on eq (2) with `force` ramped in over 0.05-0.15 s."""
    x = np.zeros(2)
    for k in range(int(seconds / TS)):
        t = k * TS
        f = force * min(max((t - 0.05) / 0.1, 0.0), 1.0)
        u, status = c.step(0.0, x[0])
        assert abs(u) <= U_MAX + 1e-12
        x = eq2_step(x, u, f, TS)
    return x, status


def test_nonlinear_kind_holds_20_n_with_a_coil_off():
    # 20 N needs about 1.5 A, three times the 0.5 A bias: one coil is off.
    # The nonlinear OF-MPC's load estimate is the load (the issue: >= 99 %)
    # and the position has no offset; the linear OF-MPC's estimate is the
    # lumped disturbance of its linear model (the paper's Fig 7 at 20 N:
    # 82.5 %), far from the load
    nl = amb.Controller(kind="nonlinear")
    assert nl.kind == "nonlinear" and "nonlinear" in repr(nl)
    x, status = hold_load(nl, 20.0)
    assert not status["fallback_used"]
    assert abs(x[0]) < 0.1e-6, x
    assert abs(nl.d_hat[0] / 20.0 - 1.0) < 0.01, nl.d_hat
    lin = amb.Controller()
    assert lin.kind == "of-mpc"
    x, _ = hold_load(lin, 20.0, seconds=1.5)
    assert abs(x[0]) < 0.1e-6, x
    assert lin.d_hat[0] / 20.0 < 0.9, lin.d_hat


def test_kind_comes_from_the_config_and_is_checked():
    c = amb.Controller(config='[controller]\nkind = "nonlinear"\n')
    assert c.kind == "nonlinear"
    assert amb.Controller(config='[controller]\nkind = "nonlinear"\n', kind="mpc").kind == "mpc"
    with pytest.raises(ValueError, match="kind"):
        amb.Controller(kind="linear")
    with pytest.raises(ValueError, match="backend"):
        amb.Controller(kind="nonlinear", backend="clarabel")
    with pytest.raises(ValueError, match="kind"):
        amb.Controller(config='[controller]\nkind = "quadratic"\n')
