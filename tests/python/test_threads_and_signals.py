"""The GIL is released during run(), sweep() and grid(); Ctrl-C interrupts them."""

from __future__ import annotations

import os
import signal
import sys
import threading
import time

import pytest

import mms

pytestmark = pytest.mark.skipif(sys.platform == "win32", reason="POSIX signals")


def long_scenario(paper: mms.Scenario) -> mms.Scenario:
    """Hours of simulated time: far longer than any test waits."""
    return paper.with_overrides(["simulation.duration=100000"])


def interrupt_after(seconds: float) -> threading.Timer:
    timer = threading.Timer(seconds, os.kill, (os.getpid(), signal.SIGINT))
    timer.start()
    return timer


@pytest.mark.parametrize("how", ["run", "step"])
def test_ctrl_c_interrupts_a_long_run(paper, how):
    sim = mms.Simulation(long_scenario(paper))
    timer = interrupt_after(0.3)
    start = time.monotonic()
    with pytest.raises(KeyboardInterrupt):
        if how == "run":
            sim.run(every=1000)
        else:
            sim.step(10_000_000)
    elapsed = time.monotonic() - start
    timer.join()
    assert elapsed < 5.0
    # The simulation stopped at a consistent instant and can go on.
    assert 0 < sim.k < sim.periods
    k = sim.k
    sim.step()
    assert sim.k == k + 1


@pytest.mark.parametrize("how", ["sweep", "grid"])
def test_ctrl_c_interrupts_a_sweep(paper, how):
    # Many runs of ~0.1 s each: mms-sweep cancels between runs, so the runs in flight end
    # first.
    sc = paper.with_overrides(["simulation.duration=2000"])
    timer = interrupt_after(0.3)
    start = time.monotonic()
    with pytest.raises(KeyboardInterrupt):
        if how == "sweep":
            mms.sweep(sc, runs=100_000, threads=2)
        else:
            mms.grid(sc, {"controller.beta": [2, 4]}, runs=100_000, threads=2)
    timer.join()
    assert time.monotonic() - start < 5.0


def test_gil_is_released_during_run_sweep_and_grid(paper):
    sc = paper.with_overrides(["simulation.duration=2000"])
    ticks = 0
    done = threading.Event()

    def work():
        mms.Simulation(sc).run(every=1000)
        mms.sweep(paper.with_overrides(["simulation.duration=20"]), runs=8, threads=1)
        mms.grid(paper.with_overrides(["simulation.duration=20"]), {"controller.beta": [2, 4]}, runs=4, threads=1)
        done.set()

    worker = threading.Thread(target=work)
    start = time.monotonic()
    worker.start()
    while not done.is_set():
        ticks += 1  # Python code keeps running while the library works
        time.sleep(0.001)
    worker.join()
    assert time.monotonic() - start > 0.05
    assert ticks > 20


def test_a_simulation_busy_in_another_thread_is_an_error_not_a_crash(paper):
    sim = mms.Simulation(paper.with_overrides(["simulation.duration=5000"]))
    started = threading.Event()

    def work():
        started.set()
        sim.run(every=100_000)

    worker = threading.Thread(target=work)
    worker.start()
    started.wait()
    time.sleep(0.05)
    busy = worker.is_alive()
    try:
        sim.q  # the run holds the simulation mutably
    except RuntimeError as e:
        assert "borrow" in str(e)
    else:
        assert not busy, "reading a simulation that is running should raise"
    worker.join()
    assert sim.k == sim.periods


@pytest.mark.skipif(not hasattr(os, "fork"), reason="needs fork")
def test_sweep_after_fork(paper):
    sc = paper.with_overrides(["simulation.duration=1"])
    parent = mms.sweep(sc, runs=4, threads=2).summary["per_run"]
    pid = os.fork()
    if pid == 0:  # the child: a fresh pool per sweep, so no rayon state from the parent
        try:
            child = mms.sweep(sc, runs=4, threads=2).summary["per_run"]
            os._exit(0 if child == parent else 1)
        except BaseException:
            os._exit(2)
    _, status = os.waitpid(pid, 0)
    assert os.waitstatus_to_exitcode(status) == 0
