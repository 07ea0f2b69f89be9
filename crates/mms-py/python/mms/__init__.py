"""mms: exact, fast simulation of networked robot manipulators under distributed
finite-time formation-tracking control (Ge et al., Neurocomputing 202, 2016).

>>> import mms
>>> sc = mms.Scenario.paper()
>>> sim = mms.Simulation(sc, seed=1, run=0)
>>> sim.q.shape
(6, 2)
>>> traj = sim.run(until=1.0, every=10)
>>> traj.q.shape, float(traj.t[-1])
((11, 6, 2), 1.0)

- :class:`Scenario` loads and validates scenario files (``from_file``, ``from_json``,
  ``from_dict``, ``paper``) and shows what they imply (``facts``, ``warnings``).
- :class:`Simulation` steps one run: the state as NumPy arrays, ``step()`` under the
  built-in law or ``step(torque=..., estimate=...)`` with your own, ``run()`` to a
  :class:`Trajectory`. Everything is computed by the same library as ``mms-cli``, so the
  numbers are the CLI's bit for bit.
- :class:`Batch` steps R runs together (``Batch(sc, seed=1, runs=range(64))``): states as
  (R, n, m) arrays, ``step(n)`` or ``step(torque=...)`` for a controller written in Python,
  ``errors()`` as (R, 5); run r is ``Simulation(sc, seed=1, run=r)`` bit for bit.
- :func:`sweep` runs the CLI's Monte-Carlo sweep and returns its summary and settle times.
- :func:`grid` runs a grid study (``mms-cli sweep --grid``): one full sweep per combination
  of parameter values, every cell over the same seeds, as a :class:`GridResult` with one
  statistic per cell as an array shaped like the grid (``settle("formation")``).
- :func:`sweep` runs the CLI's Monte-Carlo sweep and returns its summary and settle times;
  :func:`sweep_chunk` runs a range of its runs and :func:`merge_chunks` merges such chunks
  into the same result, and ``mms.dask`` (``pip install mms[dask]``) spreads a sweep or a
  grid of sweeps over a Dask cluster that way.
- :class:`Arm` evaluates one arm's dynamics (``mass_matrix``, ``bias``, ``gravity``,
  ``inverse_dynamics``, ``forward_dynamics``) with the simulator's own code: a scenario's
  (``Scenario.arm(i)``), the paper's 2-link arm (``Arm.planar2``), an n-link planar arm
  (``Arm.planar``) or a serial chain read from URDF (``Arm.from_urdf``).

Errors: :class:`ScenarioError` (a ``ValueError``; ``.path`` names the field) for a bad
scenario or initial state, :class:`SimulationError` (a ``RuntimeError``; ``.time``,
``.agent``) for a diverged run, ``ValueError`` for arrays of the wrong shape or dtype and
for bad arm parameters or URDF files, ``FileNotFoundError`` for a missing file.
"""

from mms._mms import (
    METRICS,
    Arm,
    Batch,
    GridResult,
    LawState,
    Scenario,
    ScenarioError,
    Simulation,
    SimulationError,
    SweepResult,
    Trajectory,
    __version__,
    grid,
    merge_chunks,
    sweep,
    sweep_chunk,
)

__all__ = [
    "METRICS",
    "Arm",
    "Batch",
    "GridResult",
    "LawState",
    "Scenario",
    "ScenarioError",
    "Simulation",
    "SimulationError",
    "SweepResult",
    "Trajectory",
    "__version__",
    "grid",
    "merge_chunks",
    "sweep",
    "sweep_chunk",
]
