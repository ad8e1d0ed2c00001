"""Type stubs of the native module (re-exported as ``amb``)."""

from typing import Any, Callable, Optional, Sequence, Tuple, Union

import numpy as np
import numpy.typing as npt

__version__: str

def default_config() -> str:
    """The default configuration as TOML, each key with unit and range."""

def design(config: Optional[str] = None, ts: Optional[float] = None) -> dict[str, Any]:
    """The design (keys of ``amb-rig design --json``; matrices as 2-D arrays).

    ``config``: TOML text, missing keys take the defaults; ``ts``: sample
    time [s] overriding ``controller.ts``. ``lq_gain`` is ``k`` (eq 18).
    """

def analyse(config: Optional[str] = None) -> dict[str, Any]:
    """The loop analysis of the design (``amb-rig analyse --json``): peak
    |S| and its ISO 14839-3 zone, margins, spectral radius, the curves and
    the sine injection on the simulated rig."""

def identify(t: npt.ArrayLike, y: npt.ArrayLike, u: Optional[npt.ArrayLike] = None,
             excitation: Optional[npt.ArrayLike] = None, i1: Optional[npt.ArrayLike] = None,
             i2: Optional[npt.ArrayLike] = None, force: Optional[npt.ArrayLike] = None,
             config: Optional[str] = None, ts: Optional[float] = None) -> dict[str, Any]:
    """k_i [N/A], k_q [N/m] and the mass [kg] with 95 % intervals from a
    closed-loop trace (``amb-rig identify --json``'s keys)."""

def study(parameters: Sequence[dict[str, Any]], runs: int,
          experiment: Callable[[list[float], int, int], dict[str, Optional[float]]],
          seed: int = 0) -> dict[str, Any]:
    """A Monte Carlo study of ``experiment(values, index, noise_seed)`` on
    the library's engine: parameters, percentiles (``metrics``), every run
    (``records``)."""

def run(scenario: str, config: Optional[str] = None) -> dict[str, Any]:
    """Runs a scenario: the object of ``amb-rig run NAME --json`` plus
    ``traces`` (per run, the trace columns as arrays, SI units)."""

def sil(scenario: str = "fig7", run: Optional[str] = None,
        duration: Optional[float] = None, loss: float = 0.0,
        config: Optional[str] = None, realtime: bool = True) -> dict[str, Any]:
    """Software in the loop on UDP loopback (``amb-rig sil --json``) plus
    ``periods``: the loop's per-period columns as arrays."""

def export(config: Optional[str] = None) -> dict[str, Any]:
    """The design artefact (``amb-rig export``, docs/design.schema.json)."""

def scenarios() -> list[str]:
    """The scenario names (``amb-rig list``)."""

def rust_allocations() -> int:
    """Heap allocations of the Rust side so far (a counting allocator)."""

class Controller:
    """The 1-DOF controller of a configuration.

    ``backend``: ``"fast"`` (exact active set) or ``"clarabel"``.
    ``kind``: ``"of-mpc"``, ``"mpc"`` or ``"nonlinear"`` (eq 2 in the
    prediction, an extended Kalman filter, one real-time iteration a
    period; fast backend only); default the config's ``[controller] kind``.
    """

    def __init__(self, config: Optional[str] = None, backend: str = "fast",
                 kind: Optional[str] = None) -> None: ...
    def step(self, r: Union[float, npt.ArrayLike],
             y: Union[float, npt.ArrayLike]) -> Tuple[float, dict[str, Any]]:
        """One period: reference and measurement [m] in (floats or arrays
        of one entry), current [A] and
        the status (``measurement``, ``target``, ``solve``, ``iterations``,
        ``fallback_used``, ``held_previous_input``) out."""
    def reset(self, x_hat: npt.ArrayLike, d_hat: npt.ArrayLike) -> None:
        """Sets the estimate: ``x_hat`` = [q [m], v [m/s]], ``d_hat`` = [N]."""
    @property
    def x_hat(self) -> npt.NDArray[np.float64]:
        """[q [m], v [m/s]] after the last period."""
    @property
    def d_hat(self) -> npt.NDArray[np.float64]:
        """[force [N]] after the last period."""
    @property
    def ts(self) -> float:
        """Design sample time [s]."""
    @property
    def u_max(self) -> float:
        """Current bound |u| <= u_max [A]."""
    @property
    def kind(self) -> str:
        """``"of-mpc"``, ``"mpc"`` or ``"nonlinear"``."""

def sweep(scenario: str, runs: int, seed: int = 0, config: Optional[str] = None,
          threads: int = 0) -> dict[str, Any]:
    """A Monte Carlo sweep here (``amb-rig sweep --json``'s object)."""

def sweep_chunk(scenario: str, seed: int, indices: list[int],
                config: Optional[str] = None) -> str:
    """Runs of a sweep by index, as JSON text (a distributed task)."""

def sweep_report(scenario: str, runs: int, seed: int, chunks: list[str],
                 config: Optional[str] = None) -> dict[str, Any]:
    """The report of a sweep from its chunks' JSON texts."""

def with_keys(overrides: dict[str, Any], config: Optional[str] = None) -> str:
    """``config`` with dotted keys set, as checked TOML text."""
