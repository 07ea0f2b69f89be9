"""Type stubs of the extension module ``mms._mms`` (re-exported by ``mms``)."""

from os import PathLike
from typing import Any, Final, Literal, Mapping, Sequence, TypedDict

import numpy as np
import numpy.typing as npt

__version__: Final[str]
METRICS: Final[list[str]]
"""The five metrics, in order: formation, centroid, velocity, estimator, tracking."""

F64Array = npt.NDArray[np.float64]
ArrayLike2 = npt.ArrayLike
"""An (n, m) float64 NumPy array (any strides), or a nested sequence of floats."""

class Errors(TypedDict):
    formation: float
    centroid: float
    velocity: float
    estimator: float
    tracking: float

class LeaderState(TypedDict):
    position: F64Array
    velocity: F64Array
    acceleration: F64Array
    jerk: F64Array

class ScenarioError(ValueError):
    """A malformed or inconsistent scenario or initial state."""

    path: str | None
    """The field path (``formations[1].offsets[3]``; ``""`` for the top level), None
    for JSON syntax errors."""

class SimulationError(RuntimeError):
    """A run left the finite numbers."""

    time: float
    """The first recorded instant with a non-finite state."""
    agent: int
    """The first agent (0-based) with a non-finite state."""

class Scenario:
    """A validated scenario (SPEC §10). Immutable."""

    @staticmethod
    def from_file(path: str | PathLike[str], overrides: Sequence[str] = ()) -> Scenario: ...
    @staticmethod
    def from_json(text: str, overrides: Sequence[str] = ()) -> Scenario: ...
    @staticmethod
    def from_dict(d: Mapping[str, Any], overrides: Sequence[str] = ()) -> Scenario: ...
    @staticmethod
    def paper() -> Scenario: ...
    def with_overrides(self, overrides: Sequence[str]) -> Scenario:
        """This scenario with ``key=VALUE`` overrides applied, as the CLI's ``--set``."""
    def to_dict(self) -> dict[str, Any]: ...
    def to_json(self, indent: bool = True) -> str: ...
    @property
    def warnings(self) -> list[str]:
        """Broken assumptions of the paper (A1, A2, alpha1, alpha2), one line each."""
    @property
    def facts(self) -> dict[str, Any]: ...
    @property
    def name(self) -> str: ...
    @property
    def description(self) -> str: ...
    @property
    def n(self) -> int: ...
    @property
    def m(self) -> int: ...
    @property
    def alpha1(self) -> float: ...
    @property
    def alpha2(self) -> float: ...
    @property
    def beta(self) -> float: ...
    @property
    def dt(self) -> float: ...
    @property
    def duration(self) -> float: ...
    @property
    def periods(self) -> int: ...
    @property
    def jerk_sup(self) -> float: ...
    @property
    def tolerances(self) -> dict[str, float]: ...
    @property
    def dwell_intervals(self) -> list[tuple[float, float]]: ...
    @property
    def runs(self) -> int: ...
    @property
    def seed(self) -> int: ...
    def initial_state(self, seed: int | None = None, run: int = 0) -> dict[str, F64Array]: ...
    def estimator_bound(self, a: ArrayLike2) -> float | None: ...

class Trajectory:
    """A recorded run. ``tau[j]`` is the torque held over the period that ended at ``t[j]``."""

    @property
    def k(self) -> npt.NDArray[np.uint64]: ...
    @property
    def t(self) -> F64Array: ...
    @property
    def q(self) -> F64Array: ...
    @property
    def qd(self) -> F64Array: ...
    @property
    def a(self) -> F64Array: ...
    @property
    def tau(self) -> F64Array: ...
    @property
    def errors(self) -> dict[str, F64Array]: ...
    def __len__(self) -> int: ...

class Simulation:
    """One run of a scenario: the state (q, qd, a) of every agent at t_k = k*h."""

    def __init__(
        self,
        scenario: Scenario,
        seed: int | None = None,
        run: int = 0,
        initial: Mapping[Literal["q", "qd", "a"], ArrayLike2] | None = None,
    ) -> None: ...
    @property
    def scenario(self) -> Scenario: ...
    @property
    def t(self) -> float: ...
    @property
    def k(self) -> int: ...
    @property
    def periods(self) -> int: ...
    @property
    def n(self) -> int: ...
    @property
    def m(self) -> int: ...
    @property
    def dt(self) -> float: ...
    @property
    def q(self) -> F64Array: ...
    @property
    def qd(self) -> F64Array: ...
    @property
    def a(self) -> F64Array: ...
    @property
    def tau(self) -> F64Array: ...
    @property
    def formation(self) -> F64Array: ...
    @property
    def dwell_interval(self) -> int: ...
    @property
    def weights(self) -> F64Array: ...
    @property
    def pinning(self) -> F64Array: ...
    @property
    def leader(self) -> LeaderState: ...
    def leader_at(self, t: float) -> LeaderState: ...
    @property
    def law(self) -> dict[str, Any]: ...
    @property
    def stepping(self) -> dict[str, Any]: ...
    def errors(self) -> Errors: ...
    def step(
        self,
        n: int = 1,
        *,
        torque: ArrayLike2 | None = None,
        estimate: ArrayLike2 | None = None,
    ) -> Errors: ...
    def run(self, until: float | None = None, every: int = 1) -> Trajectory: ...
    def set_state(
        self,
        *,
        q: ArrayLike2 | None = None,
        qd: ArrayLike2 | None = None,
        a: ArrayLike2 | None = None,
        k: int | None = None,
    ) -> None: ...
    def copy(self) -> Simulation: ...

class SweepResult:
    @property
    def summary(self) -> dict[str, Any]:
        """The CLI's ``--out`` JSON as a dict (``timing`` included)."""
    @property
    def settle(self) -> dict[str, F64Array]:
        """metric -> (runs, intervals) settle times, NaN where not settled."""

def sweep(
    scenario: Scenario,
    runs: int | None = None,
    seed: int | None = None,
    threads: int | None = None,
) -> SweepResult: ...
