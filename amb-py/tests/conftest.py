"""Shared fixtures: the paper's Table 1 (SI units), independent of amb."""

import pytest

# Table 1 of the paper: moving mass [kg], force-current factor k_i [N/A],
# negative stiffness k_q [N/m]; the controller period [s] and bound [A].
TABLE_1 = {"m": 3.41, "k_i": 13.65, "k_q": 11400.0}
TS = 200e-6
U_MAX = 5.0


@pytest.fixture
def table1():
    return dict(TABLE_1)
