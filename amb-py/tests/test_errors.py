"""Bad input raises ValueError with the Rust side's text."""

import pytest

import amb


def test_bad_toml_and_bad_values_name_the_key():
    with pytest.raises(ValueError, match="horizn"):
        amb.design("[controller]\nhorizn = 8\n")
    # the section and the quantity with its value and rule
    with pytest.raises(ValueError, match=r"\[controller\].*horizon"):
        amb.design("[controller]\nhorizon = 0\n")
    with pytest.raises(ValueError, match=r"\[controller\].*Ts \[s\] = -1"):
        amb.Controller("[controller]\nts = -1.0\n")
    with pytest.raises(ValueError, match=r"\[controler\]"):
        amb.design("[controler]\nts = 1e-3\n")
    with pytest.raises(ValueError):
        amb.design("this is not toml [")


def test_unknown_scenario_and_backend():
    with pytest.raises(ValueError, match="fig9"):
        amb.run("fig9")
    with pytest.raises(ValueError, match="backend"):
        amb.Controller(backend="osqp")


def test_a_non_number_measurement_is_a_type_error():
    c = amb.Controller()
    with pytest.raises(TypeError):
        c.step(0.0, "12 um")
