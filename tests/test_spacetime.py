"""Errors over the whole run: the case's sample times, the runner's samples (at the first step at
or past each, without changing a step), and the space-time norms a run and a matrix record."""

import dataclasses

import numpy as np
import pytest

from swbench import cases, matrix, registry, results, runner


@pytest.mark.parametrize("name, samples", [("thacker", 40), ("thacker-2d", 8), ("thacker-planar-2d", 8),
                                           ("dam-break-wet", 8), ("dam-break-dry", 8), ("dam-break-wet-2d", 8),
                                           ("dam-break-wet-2d-rotated", 8)])
def test_time_dependent_cases_sample_their_errors_evenly_to_their_end(name, samples):
    """8 samples a period of Thacker's lakes (five periods in 1D), 8 over a dam break's run, the
    last at the end time, none at t = 0 (where the error is only the sampling of the data)."""
    case = cases.get_case(name)
    times = np.asarray(case.error_times)
    assert times.size == samples and times[0] > 0 and times[-1] == pytest.approx(case.duration, rel=1e-12)
    assert np.allclose(np.diff(times), case.duration / samples, rtol=1e-12)


@pytest.mark.parametrize("name", ["lake-at-rest", "lake-at-rest-emerged", "bump-sf", "lake-at-rest-2d"])
def test_steady_cases_are_judged_at_their_end_only(name):
    assert cases.get_case(name).error_times is None


def _run(case, solver_name, n, **settings):
    solver = registry.make_solver(solver_name, {})
    return runner.run(case, solver, n, runner.RunSettings(**settings))


@pytest.mark.parametrize("solver_name, case_name", [("hydrostatic-upwind", "dam-break-wet"), ("sph-wb", "thacker"),
                                                    ("hydrostatic-upwind", "thacker-2d")])
def test_samples_are_taken_at_the_first_step_past_each_time_without_changing_a_step(solver_name, case_name):
    """The sampled run and the same run without samples end in the same state bit for bit (the
    loop pauses at a sample time, it does not step to it), every sample is at or past its time,
    and the last one is the end state."""
    case = cases.get_case(case_name)
    n = 40 if case.dim == 2 else 100
    sampled = _run(case, solver_name, n)
    unsampled_case = _NoSamples(case)
    unsampled = _run(unsampled_case, solver_name, n)
    assert np.array_equal(sampled.h, unsampled.h) and np.array_equal(sampled.q, unsampled.q)
    assert sampled.steps == unsampled.steps and len(unsampled.error_history) == 0
    times, recorded = np.asarray(case.error_times), sampled.error_history[:, 0]
    assert recorded.size == times.size and np.all(recorded >= times)
    # the last sample is the end state, judged at the end time
    end = sampled.errors()
    assert sampled.error_history[-1, 1:].tolist() == [end[v][m] for v in ("h", "q") for m in ("L1", "L2", "Linf")]


def test_each_sample_is_of_the_first_step_at_or_past_its_time():
    """The times a run reaches step by step (runs stopped after 1, 2, ... steps: the same steps,
    the loop being deterministic): a sample's time is the first of them at or past its time."""
    case = cases.get_case("dam-break-wet")
    sampled = _run(case, "hydrostatic-upwind", 50)
    reached = np.array([_run(case, "hydrostatic-upwind", 50, max_steps=m).t for m in range(1, sampled.steps + 1)])
    first_past = [reached[np.argmax(reached >= t)] for t in case.error_times]
    assert sampled.error_history[:, 0].tolist() == first_past


class _NoSamples:
    """A case that is ``case`` in every respect but its error times (none)."""

    def __init__(self, case):
        self._case = case

    def __getattr__(self, name):
        return getattr(self._case, name)

    error_times = None


def test_the_space_time_errors_are_the_samples_max_and_mean():
    result = _run(cases.get_case("dam-break-wet"), "hydrostatic-upwind", 100)
    spacetime = result.spacetime_errors()
    samples = result.error_history
    assert spacetime["h"]["L1"]["max"] == np.max(samples[:, 1]) and spacetime["q"]["Linf"]["mean"] == np.mean(samples[:, 6])
    # a dam break's error grows as the waves spread: the end is the worst, the mean below it
    assert spacetime["h"]["L1"]["max"] == samples[-1, 1] > spacetime["h"]["L1"]["mean"]


def test_a_run_that_stops_short_has_no_space_time_error():
    """Stopped by max_steps (incomplete), the run sampled only the start of the dam break:
    judging it on those samples would flatter it, so its space-time errors are NaN."""
    result = _run(cases.get_case("dam-break-wet"), "hydrostatic-upwind", 100, max_steps=20)
    assert result.status == "incomplete" and 0 < len(result.error_history) < 8
    assert all(np.isnan(v) for norms in result.spacetime_errors().values() for stats in norms.values()
               for v in stats.values())


def test_a_matrix_records_space_time_errors_and_their_orders():
    """On Thacker's lake the end state (a whole number of periods, water back at rest) hides what
    the run did: first-order FV's L1(q) at the end converges at ~0.4-0.6 over n = 50..200, its
    mean over the run at ~0.9 (measured 0.91, 0.94); the space-time orders are of order one."""
    spec = matrix.parse_spec("""[matrix]
cases = ["thacker", "lake-at-rest"]
resolutions = [50, 100, 200]
[[matrix.solver]]
name = "hydrostatic-upwind"
""", "<test>")
    records, _, _ = matrix.execute(spec, None, 1)
    ds = matrix.dataset(records, spec)
    mean_order = ds.order_spacetime.sel(solver="hydrostatic-upwind", case="thacker", variable="q", norm="L1",
                                        statistic="mean").values[1:]
    end_order = ds.order.sel(solver="hydrostatic-upwind", case="thacker", variable="q", norm="L1").values[1:]
    assert np.all(mean_order > 0.8) and np.all(end_order < 0.7)
    assert np.all(np.isnan(ds.error_spacetime.sel(case="lake-at-rest").values))


def test_dataclass_cases_keep_their_sample_times_under_new_parameters():
    """A case built with other parameters samples its own run (t_end, period from its data)."""
    case = dataclasses.replace(cases.get_case("dam-break-wet"), t_end=3.0)
    assert np.asarray(case.error_times)[-1] == pytest.approx(3.0) and len(case.error_times) == 8


@pytest.mark.parametrize("dt", [0.013, 0.2, 1.0])
def test_a_code_stepping_on_its_own_is_sampled_at_its_first_step_past_each_time(dt):
    """An ``advance`` operator (here one that steps with a fixed dt, so its steps are known) is
    asked for single steps near a sample: each sample is the first step at or past its time.
    The dam break samples every 0.75 s: with dt = 0.2 a first chunk of ten steps would pass two
    sample times (the chunk's length is not known before its first step, so that is one step);
    with dt = 1.0 the step to t = 3 passes two, and is the sample of both. Every sample is
    reached, so the run has its space-time errors."""
    case = cases.get_case("dam-break-wet")

    class FixedStep:
        name, family, well_balanced, ghost_layers = "test-fixed-step", "fv", False, 1

        @dataclasses.dataclass(frozen=True)
        class Params:
            pass

        def __init__(self, params=None):
            self.params = params

        def bind(self, grid, g):
            class Operator:
                def advance(self, h, q, z, left, right, t, t_end, max_steps, cfl):
                    steps = 0
                    while steps < max_steps and t < t_end:
                        t, steps = min(t + dt, t_end), steps + 1
                    return t, steps

            return Operator()

    result = runner.run(case, FixedStep(), 50)
    times = np.asarray(case.error_times)
    recorded = result.error_history[:, 0]
    steps_to = np.ceil(times / dt - 1e-9)
    assert np.allclose(recorded[:-1], np.minimum(steps_to * dt, case.duration)[:-1], rtol=0, atol=1e-9)
    assert recorded[-1] == case.duration
    assert all(np.isfinite(v) for norms in result.spacetime_errors().values() for stats in norms.values()
               for v in stats.values())


def test_a_single_run_s_file_holds_its_space_time_errors(tmp_path):
    """``swbench.run`` (and ``swbench run --out``) carry the space-time errors in the attributes
    of a sampled case's run, equal to the runner's, through netCDF."""
    import swbench

    path = tmp_path / "run.nc"
    ds = swbench.run("dam-break-wet", "hydrostatic-upwind", 60, out=path)
    direct = _run(cases.get_case("dam-break-wet"), "hydrostatic-upwind", 60).spacetime_errors()
    with results.read_dataset(path) as back:
        assert back.attrs["error_spacetime_h_L1_mean"] == ds.attrs["error_spacetime_h_L1_mean"] == direct["h"]["L1"]["mean"]
    lake = swbench.run("lake-at-rest", "hydrostatic-upwind", 25, t_end=1.0)
    assert not any(key.startswith("error_spacetime") for key in lake.attrs)
