"""Type stubs of the extension module ``mms._mms`` (re-exported by ``mms``)."""

from os import PathLike
from typing import (
    Any,
    Callable,
    ClassVar,
    Final,
    Literal,
    Mapping,
    Sequence,
    TypedDict,
    final,
)

from typing_extensions import NotRequired, Self

import numpy as np
import numpy.typing as npt

__all__ = [
    "ScenarioError",
    "SimulationError",
    "Scenario",
    "Arm",
    "Simulation",
    "Batch",
    "Trajectory",
    "SweepResult",
    "LawState",
    "sweep",
    "GridResult",
    "grid",
    "_grid_cells",
    "_merge_grid",
    "sweep_chunk",
    "merge_chunks",
    "__version__",
    "METRICS",
]

__version__: Final[str]
METRICS: Final[list[str]]
"""The five metrics, in order: formation, centroid, velocity, estimator, tracking."""

_F64Array = npt.NDArray[np.float64]
_ArrayLike2 = npt.ArrayLike
"""An (n, m) float64 NumPy array (any strides), or a nested sequence of floats."""
_ArrayLike3 = npt.ArrayLike
"""An (R, n, m) float64 NumPy array (any strides), or a nested sequence of floats."""
_ArrayLike1 = npt.ArrayLike
"""A 1-D array of floats: a float64 NumPy array, or anything ``numpy.asarray(x,
dtype=float64)`` makes one of."""

class _PlanarLink(TypedDict):
    length: float
    """m, > 0."""
    mass: float
    """kg, > 0."""
    com: float
    """The centre of mass's distance from the joint along the link, m."""
    inertia: float
    """About the centre of mass, kg m², > 0."""

class _Errors(TypedDict):
    formation: float
    centroid: float
    velocity: float
    estimator: float
    tracking: float

class _LeaderState(TypedDict):
    position: _F64Array
    velocity: _F64Array
    acceleration: _F64Array
    jerk: _F64Array
    torque: NotRequired[_F64Array]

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
    run: int
    """The run that diverged (set by ``Batch.step`` only)."""

@final
class Scenario:
    """A validated scenario (docs/scenario.md). Immutable."""

    @staticmethod
    def from_file(path: str | PathLike[str], overrides: str | Sequence[str] = ...) -> Scenario: ...
    @staticmethod
    def from_json(text: str, overrides: str | Sequence[str] = ...) -> Scenario: ...
    @staticmethod
    def from_dict(d: Mapping[str, Any], overrides: str | Sequence[str] = ...) -> Scenario: ...
    @staticmethod
    def paper() -> Scenario: ...
    def __copy__(self) -> Scenario: ...
    def __deepcopy__(self, memo: Any) -> Scenario: ...
    def with_overrides(self, overrides: str | Sequence[str]) -> Scenario:
        """This scenario with ``key=VALUE`` overrides applied (one string or a sequence), as the
        CLI's ``--set``."""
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
    def initial_state(self, seed: int | None = None, run: int = 0) -> dict[str, _F64Array]: ...
    def estimator_bound(self, a: _ArrayLike2) -> float | None: ...
    def arm(self, i: int) -> Arm:
        """Agent ``i``'s arm (IndexError out of range)."""
    def __reduce__(self) -> tuple[Any, ...]:
        """The canonical JSON and the text of every URDF file, so the pickle loads where
        the files are not."""

@final
class Arm:
    """One arm's dynamics (docs/model.md#agents, docs/model.md#other-arms): 1-D arrays of
    length ``joints`` in, new float64 arrays out. Immutable."""

    @staticmethod
    def from_urdf(
        path: str | PathLike[str],
        gravity: Sequence[float] | _ArrayLike1 | None = ...,
        *,
        tip: str | None = ...,
        root: str | None = ...,
        lock: Mapping[str, float] | None = ...,
        payload: Mapping[str, Any] | None = ...,
    ) -> Arm:
        """A serial chain of revolute and prismatic joints read from URDF; gravity in the base frame,
        default (0, 0, -9.81). ``tip`` and ``root`` (link names) choose the chain of a tree,
        ``lock`` ({joint: value}) holds joints still (every joint off the chain is locked),
        ``payload`` ({"mass": kg, "com": [x, y, z]}) is a point mass on the last link."""
    @staticmethod
    def planar2(
        m1: float = ...,
        m2: float = ...,
        l1: float = ...,
        l2: float = ...,
        lc1: float = ...,
        lc2: float = ...,
        i1: float = ...,
        i2: float = ...,
        g: float = ...,
    ) -> Arm:
        """The paper's 2-link arm; the defaults are the uniform arm of paper.json."""
    @staticmethod
    def planar(links: Sequence[_PlanarLink], g: float = ...) -> Arm:
        """An n-link planar arm (1 <= n <= 7) in a vertical plane, gravity along -y."""
    @property
    def joints(self) -> int: ...
    @property
    def joint_names(self) -> list[str]: ...
    @property
    def locked(self) -> dict[str, float]:
        """The file's joints that are not the arm's, with the positions they are held at."""
    @property
    def frame_names(self) -> list[str]:
        """A URDF arm's link frames, from the root out (empty for a planar arm)."""
    def frame_placement(self, q: _ArrayLike1, frame: str) -> _F64Array:
        """The 4 × 4 pose of link ``frame`` in the base frame at q."""
    def jacobian(self, q: _ArrayLike1, frame: str) -> _F64Array:
        """The 6 × m Jacobian of link ``frame``'s origin at q: linear rows, then angular, in
        the base frame's axes (Pinocchio's LOCAL_WORLD_ALIGNED)."""
    @property
    def limits(self) -> dict[str, _F64Array]: ...
    @property
    def kind(self) -> Literal["planar2", "planar", "urdf"]: ...
    def mass_matrix(self, q: _ArrayLike1) -> _F64Array:
        """H(q), shape (m, m)."""
    def bias(self, q: _ArrayLike1, qd: _ArrayLike1) -> _F64Array:
        """C(q, qd) qd + g(q)."""
    def gravity(self, q: _ArrayLike1) -> _F64Array:
        """g(q) = bias(q, 0)."""
    def forward_kinematics(self, q: _ArrayLike1) -> _F64Array:
        """The m joints, then the tip, at q: (m + 1, 3) positions [x, y, z] in the base frame
        (planar arms in z = 0; a URDF arm's tip is the end of a uniform last link)."""
    def inverse_dynamics(self, q: _ArrayLike1, qd: _ArrayLike1, qdd: _ArrayLike1) -> _F64Array:
        """tau = H(q) qdd + C(q, qd) qd + g(q)."""
    def forward_dynamics(self, q: _ArrayLike1, qd: _ArrayLike1, tau: _ArrayLike1) -> _F64Array:
        """qdd = H(q)^-1 (tau - C(q, qd) qd - g(q))."""
    def __copy__(self) -> Arm: ...
    def __deepcopy__(self, memo: Any) -> Arm: ...

@final
class Trajectory:
    """A recorded run. ``tau[j]`` is the torque held over the period that ended at ``t[j]``."""

    @property
    def k(self) -> npt.NDArray[np.uint64]: ...
    @property
    def t(self) -> _F64Array: ...
    @property
    def q(self) -> _F64Array: ...
    @property
    def qd(self) -> _F64Array: ...
    @property
    def a(self) -> _F64Array: ...
    @property
    def tau(self) -> _F64Array: ...
    @property
    def errors(self) -> dict[str, _F64Array]: ...
    @property
    def ultimate(self) -> dict[str, dict[str, _F64Array]]:
        """``{"max": {metric: (intervals,)}, "rms": {...}}``: the max and RMS of each error over
        the last ``settle.window`` seconds of each dwell interval, over the recorded samples
        (every period: the sweep's values for the run); NaN where none."""
    @property
    def leader(self) -> dict[str, _F64Array] | None:
        """A master arm's path at the samples, ``{"q", "qd", "a", "tau"}`` each (K, m);
        ``None`` for an analytic leader."""
    def animate(
        self,
        path: str | PathLike[str],
        *,
        fps: int = 20,
        duration: float | None = None,
        size: tuple[int, int] = ...,
        plane: tuple[int, int] | None = None,
    ) -> dict[str, float]:
        """Animates the run into ``path`` (``.gif``, or ``.mp4`` through ffmpeg on PATH), as
        ``mms-cli simulate --animate``: every agent's arm at its base, the joint-space view of
        ``plane``, the time, switches flashed. ``size`` defaults to (960, 480), ``duration``
        (s) to the run's length clamped to [3, 10]. Written whole or not at all;
        ``ValueError`` for a bad file name, option, missing ffmpeg or unwritable directory.
        Returns frames, width, height, fps, bytes and speed (run seconds per animation
        second)."""
    def __len__(self) -> int: ...
    def __reduce__(self) -> tuple[Any, ...]: ...

@final
class Simulation:
    """One run of a scenario: the state (q, qd, a) of every agent at t_k = k*h."""

    def __new__(
        cls,
        scenario: Scenario,
        seed: int | None = None,
        run: int = 0,
        initial: Mapping[Literal["q", "qd", "a"], _ArrayLike2] | None = None,
    ) -> Self: ...
    def __copy__(self) -> Simulation: ...
    def __deepcopy__(self, memo: Any) -> Simulation: ...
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
    def q(self) -> _F64Array: ...
    @property
    def qd(self) -> _F64Array: ...
    @property
    def a(self) -> _F64Array: ...
    @property
    def tau(self) -> _F64Array: ...
    @property
    def formation(self) -> _F64Array: ...
    @property
    def dwell_interval(self) -> int: ...
    @property
    def weights(self) -> _F64Array: ...
    @property
    def pinning(self) -> _F64Array: ...
    @property
    def leader(self) -> _LeaderState: ...
    def leader_at(self, t: float) -> _LeaderState: ...
    @property
    def law(self) -> dict[str, Any]: ...
    @property
    def stepping(self) -> dict[str, Any]: ...
    def errors(self) -> _Errors: ...
    def step(
        self,
        n: int = 1,
        *,
        torque: _ArrayLike2 | None = None,
        estimate: _ArrayLike2 | None = None,
        leader_torque: _ArrayLike1 | None = None,
    ) -> _Errors: ...
    def run(self, until: float | None = None, every: int = 1) -> Trajectory: ...
    def set_state(
        self,
        *,
        q: _ArrayLike2 | None = None,
        qd: _ArrayLike2 | None = None,
        a: _ArrayLike2 | None = None,
        k: int | None = None,
    ) -> None: ...
    def copy(self) -> Simulation: ...

@final
class Batch:
    """R runs of a scenario stepped together: run r is, bit for bit,
    ``Simulation(scenario, seed, run=r)`` stepped alone. States are (R, n, m) arrays,
    errors (R, 5) with columns ``error_names``. An ideal scenario's runs are stepped in
    SIMD lanes, in packs of at most ``lanes`` runs (1, 4 or 8; default 8), with the same
    results for every width."""

    error_names: ClassVar[tuple[str, str, str, str, str]]
    """The columns of ``errors()`` and ``step()``: the order of ``METRICS``."""

    def __new__(
        cls,
        scenario: Scenario,
        seed: int | None = None,
        runs: range | int | None = None,
        lanes: int | None = None,
    ) -> Self: ...
    def __len__(self) -> int: ...
    @property
    def scenario(self) -> Scenario: ...
    @property
    def seed(self) -> int: ...
    @property
    def runs(self) -> range: ...
    @property
    def R(self) -> int: ...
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
    def q(self) -> _F64Array: ...
    @property
    def qd(self) -> _F64Array: ...
    @property
    def a(self) -> _F64Array: ...
    @property
    def tau(self) -> _F64Array: ...
    @property
    def diverged(self) -> npt.NDArray[np.bool_]: ...
    def errors(self) -> _F64Array: ...
    def step(
        self,
        n: int = 1,
        *,
        torque: _ArrayLike3 | None = None,
        leader_torque: _ArrayLike2 | None = None,
    ) -> _F64Array: ...
    def set_state(
        self,
        *,
        q: _ArrayLike3 | None = None,
        qd: _ArrayLike3 | None = None,
        a: _ArrayLike3 | None = None,
        k: int | None = None,
    ) -> None: ...

@final
class SweepResult:
    @property
    def summary(self) -> dict[str, Any]:
        """The CLI's ``--out`` JSON as a dict (``timing`` included)."""
    @property
    def settle(self) -> dict[str, _F64Array]:
        """metric -> (runs, intervals) settle times, NaN where not settled."""
    @property
    def ultimate(self) -> dict[str, dict[str, _F64Array]]:
        """``{"max": {metric: a}, "rms": {metric: a}}``: each run's ultimate bound (max and
        RMS of the error over the last ``settle.window`` seconds of each dwell interval) as
        (runs, intervals) arrays, NaN where none (a diverged run)."""
    @property
    def effort(self) -> dict[str, _F64Array]:
        """``{"peak": a, "rms": a}``: each run's effort per dwell interval as (runs, intervals)
        arrays, the largest agent's peak |tau| and RMS ||tau|| over the interval's periods
        (the applied torque), NaN for a diverged run."""
    @property
    def outside_limits(self) -> _F64Array | None:
        """(runs, intervals): each run's fraction of recorded instants with any joint
        outside its position limits, NaN for a diverged run; ``None`` where no arm has
        position limits (the limits are not enforced)."""
    def __reduce__(self) -> tuple[Any, ...]: ...

@final
class LawState:
    """What a ``controller`` of :func:`sweep` or :func:`grid` sees at one sampling instant
    t_k, for the R runs of a pack; arrays are (R, n, m) unless said. The states are the
    true ones (under noise, delay or loss only ``tau`` comes from what agents measured)."""
    @property
    def k(self) -> int: ...
    @property
    def t(self) -> float: ...
    @property
    def dt(self) -> float: ...
    @property
    def runs(self) -> range:
        """The runs of the pack (their indices in the sweep), in the order of every array."""
    @property
    def q(self) -> npt.NDArray[np.float64]: ...
    @property
    def qd(self) -> npt.NDArray[np.float64]: ...
    @property
    def a(self) -> npt.NDArray[np.float64]:
        """The estimates of the leader's acceleration."""
    @property
    def tau(self) -> npt.NDArray[np.float64]:
        """The built-in law's torques at this instant."""
    @property
    def diverged(self) -> npt.NDArray[np.bool_]:
        """(R,): runs that diverged before t_k (their answers are not looked at)."""
    @property
    def formation(self) -> npt.NDArray[np.float64]:
        """(n, m): the formation offsets in force."""
    @property
    def weights(self) -> npt.NDArray[np.float64]:
        """(n, n), read-only: the graph's weights w_ij in force."""
    @property
    def pinning(self) -> npt.NDArray[np.float64]:
        """(n,), read-only: the pinning gains in force."""
    @property
    def leader(self) -> dict[str, npt.NDArray[np.float64]]:
        """The leader at t_k: position, velocity, acceleration, jerk (m,), and a master
        arm's torque."""
    def gravity(self) -> npt.NDArray[np.float64]:
        """g_i(q_i) of every agent of every run (the nominal arms)."""
    def bias(self) -> npt.NDArray[np.float64]:
        """C_i(q_i, q̇_i) q̇_i + g_i(q_i) of every agent of every run."""
    def mass(self) -> npt.NDArray[np.float64]:
        """(R, n, m, m): H_i(q_i) of every agent of every run."""

_Answer = (
    npt.ArrayLike
    | tuple[npt.ArrayLike, npt.ArrayLike | None]
    | Mapping[str, npt.ArrayLike | None]
)

def sweep(
    scenario: Scenario,
    runs: int | None = None,
    seed: int | None = None,
    threads: int | None = None,
    lanes: int | None = None,
    controller: Callable[[LawState], _Answer] | None = None,
) -> SweepResult:
    """The Monte-Carlo sweep of ``mms-cli sweep``. With ``controller``, every period's
    torques come from ``controller(state)`` (once per sampling instant per pack of runs):
    an (R, n, m) array of torques, or ``(torques, estimates)`` with the estimates at the
    next instant (None: the built-in estimator's), or a dict with ``"torque"`` and
    ``"estimate"``."""

@final
class GridResult:
    """A grid study's result: one sweep per cell, every cell over the same seeds."""
    @property
    def summary(self) -> dict[str, Any]:
        """The CLI's ``sweep --grid --out`` JSON as a dict: ``axes``, ``shape``, and per
        cell (row-major) its ``index``, ``values``, ``set`` and ``summary`` (the plain
        sweep's)."""
    @property
    def cells(self) -> list[SweepResult]:
        """One result per cell, row-major (the last axis varies fastest)."""
    @property
    def axes(self) -> list[tuple[str, list[Any]]]:
        """``(path, values)`` per axis."""
    @property
    def shape(self) -> list[int]:
        """The number of values on each axis."""
    def statistic(self, stat: str, interval: int = 0) -> _F64Array:
        """``"<metric>.<statistic>"`` (``formation.median``, ``tracking.p95``,
        ``estimator.settled``, ``formation.ub_median``; statistics tol, settled, min,
        median, p95, max, median_settled, p95_settled, ub_median, ub_p95, rms_median,
        rms_p95) or ``"effort.<statistic>"``
        (runs, peak_median, peak_p95, peak_max, rms_median, rms_p95, rms_max: the team's
        torque) in dwell interval ``interval`` per cell, shaped like the grid; NaN where there
        is none."""
    def settle(self, metric: str, stat: str = "median", interval: int = 0) -> _F64Array:
        """``statistic(f"{metric}.{stat}", interval)``."""
    def to_pandas(self) -> Any:
        """One row per cell, dwell interval and metric as a ``pandas.DataFrame`` (the CLI's
        ``--csv``); ImportError if pandas is not installed."""
    def __len__(self) -> int: ...

def grid(
    scenario: Scenario,
    axes: Mapping[str, Sequence[Any] | str],
    runs: int | None = None,
    seed: int | None = None,
    threads: int | None = None,
    controller: Callable[[LawState], _Answer] | None = None,
) -> GridResult:
    """One full sweep per combination of the axes' values (dotted paths as in
    ``Scenario.with_overrides``; values a sequence, or a ``"start:stop:count"`` /
    ``"v1,v2"`` string as ``mms-cli sweep --grid`` reads it), every cell over the same
    seeds; GIL released, Ctrl-C raises ``KeyboardInterrupt``. At most 1000000 cells (the
    product of the axes' value counts): more raises ``ValueError``, before anything
    runs."""
def sweep_chunk(
    scenario: Scenario,
    start: int,
    stop: int,
    seed: int | None = None,
    threads: int | None = 1,
) -> bytes:
    """Runs ``start <= k < stop`` of the sweep (GIL released; ``threads=None``: every
    core); their outcomes as bytes for :func:`merge_chunks`."""
def merge_chunks(
    scenario: Scenario,
    chunks: Sequence[bytes],
    wall_seconds: float,
    threads: int = 1,
) -> SweepResult:
    """The result of the sweep whose runs 0..N (one seed, each once) the chunks hold, in any
    sizes and order: :func:`sweep`'s, all but ``summary["timing"]``. A chunk of another
    scenario (its fingerprint differs), another seed or another chunk format version raises
    ``ValueError`` naming which."""
def _grid_cells(scenario: Scenario, axes: Mapping[str, Sequence[Any] | str]) -> list[tuple[list[str], Scenario]]:
    """``mms.dask.grid``'s first half: per cell of ``grid(scenario, axes)`` (row-major), its
    overrides and its scenario, every cell validated, nothing run."""
def _merge_grid(
    scenario: Scenario,
    axes: Mapping[str, Sequence[Any] | str],
    chunks: Sequence[Sequence[bytes]],
    wall_seconds: float,
    threads: int = 1,
) -> GridResult:
    """``mms.dask.grid``'s second half: the ``GridResult`` of ``grid(scenario, axes)`` from
    each cell's ``sweep_chunk`` bytes."""
