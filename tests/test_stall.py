"""The runner's stall stop: a steady run whose residual stops falling ends, deterministically."""

import numpy as np
import pytest
from conftest import run_case

from swbench import cases, runner
from swbench.runner import RunSettings, _Loop

WINDOW = 10.0


def _stall_time(halving_time, t_end=100.0, every=0.25):
    """Feed a residual 2^(-t / halving_time), sampled every ``every`` s, to the stall test;
    the time it stops at, or None."""
    loop = _Loop(cases.get_case("bump-sf"), RunSettings(stall_window=WINDOW), 0.0, "euler")
    for k, t in enumerate(np.arange(every, t_end, every), start=1):
        loop.t, loop.steps = float(t), k
        loop.history.append((k, t, 2.0 ** (-t / halving_time)))
        if loop.stalled():
            return t
    return None


def test_a_residual_halving_faster_than_the_window_never_stalls():
    # over any window the smallest recent residual is 2^(-W/T) < 1/2 of the earlier smallest
    assert _stall_time(0.9 * WINDOW) is None


def test_a_residual_halving_slower_than_the_window_stalls_at_the_first_check():
    assert _stall_time(1.1 * WINDOW) == pytest.approx(2 * WINDOW)


def test_a_flat_residual_stalls_and_says_so():
    loop = _Loop(cases.get_case("bump-sf"), RunSettings(stall_window=WINDOW), 0.0, "euler")
    for k, t in enumerate(np.arange(1.0, 30.0), start=1):
        loop.t, loop.steps = float(t), k
        loop.history.append((k, t, 1e-3))
        if loop.stalled():
            break
    assert loop.reason == "stalled" and loop.status == runner.OK
    assert loop.t == 2 * WINDOW and "smallest 0.001 over the last 10 s" in loop.message and "steady_tol" in loop.message


def test_transient_cases_and_the_default_never_check():
    assert _Loop(cases.get_case("dam-break-wet"), RunSettings(stall_window=WINDOW), 0.0, "euler").next_stall_check == np.inf
    assert _Loop(cases.get_case("bump-sf"), RunSettings(), 0.0, "euler").next_stall_check == np.inf


@pytest.fixture(scope="module")
def muscl_limit_cycle():
    # MUSCL-minmod on bump-sf at n = 300 settles into a limit cycle with residual ~2e-3
    return run_case("muscl-hydrostatic", "bump-sf", 300, stall_window=100.0)


def test_a_limited_scheme_in_a_limit_cycle_stops_stalled(muscl_limit_cycle):
    result = muscl_limit_cycle
    # stalled above steady_tol: not the steady state, so not "ok"
    assert (result.status, result.stop_reason) == (runner.UNCONVERGED, "stalled")
    # the first check sits at t = 2W and the run returns at the first step past it
    last_dt = result.t - result.residual_history[-2, 1]
    assert 200.0 <= result.t <= 200.0 + last_dt
    assert result.steady_residual > 1e3 * RunSettings().steady_tol


def test_the_stall_checks_do_not_change_the_steps(muscl_limit_cycle):
    plain = run_case("muscl-hydrostatic", "bump-sf", 300, max_steps=muscl_limit_cycle.steps)
    assert plain.t == muscl_limit_cycle.t
    assert np.array_equal(plain.h, muscl_limit_cycle.h) and np.array_equal(plain.q, muscl_limit_cycle.q)


def test_where_a_run_stalls_does_not_depend_on_the_machine(muscl_limit_cycle, monkeypatch):
    # the compiled loop's chunks follow the wall clock; with the smallest chunks the run is the same
    monkeypatch.setattr(runner, "_CHUNK_SECONDS", 0.0)
    again = run_case("muscl-hydrostatic", "bump-sf", 300, stall_window=100.0)
    assert (again.steps, again.t) == (muscl_limit_cycle.steps, muscl_limit_cycle.t)
    assert np.array_equal(again.residual_history, muscl_limit_cycle.residual_history)


def test_a_converging_first_order_run_is_not_stopped_as_stalled():
    # bump-tfs converges slowest (the jump drifts into place): it still reaches steady_tol
    result = run_case("hydrostatic-upwind", "bump-tfs", 100, stall_window=100.0)
    assert result.stop_reason == "steady"
