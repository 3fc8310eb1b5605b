"""The optional PySPH plugin: its particles read onto swbench's points, PySPH's SWE-SPH on the
closed cases through it (gravity, mass, a lake that moves, a dam break that converges, a
blow-up recorded), the cases it cannot run, and its absence reported."""

import importlib.util

import numpy as np
import pytest

from conftest import assert_listed_unavailable_and_skipped

import swbench
from swbench import matrix
from swbench.errors import InputError

HAVE_PYSPH = importlib.util.find_spec("pysph") is not None
needs_pysph = pytest.mark.skipif(not HAVE_PYSPH, reason="pysph is not installed (pip install 'swbench[pysph]')")


@needs_pysph
def test_particles_on_the_points_are_read_back_exactly_and_nothing_beyond_their_water():
    """Particles sitting on swbench's points give their own depth and discharge there; points
    beyond the water the outermost particles cover (half a particle's length) are dry."""
    from swbench.solvers.peers.pysph_swe import points_state

    points = (np.arange(10) + 0.5) * 0.1
    rng = np.random.default_rng(1)
    wet = slice(2, 7)
    dw, u = rng.uniform(0.1, 1.0, 5), rng.uniform(-1.0, 1.0, 5)
    shuffled = rng.permutation(5)  # PySPH keeps its particles in no particular order
    h, q = points_state(points, points[wet][shuffled], dw[shuffled], u[shuffled], np.full(5, 0.1)[shuffled])
    assert np.array_equal(h[wet], dw) and np.allclose(q[wet], dw * u, rtol=1e-15, atol=0)
    assert not np.any(h[:2]) and not np.any(h[7:]) and not np.any(q[:2]) and not np.any(q[7:])


@needs_pysph
def test_every_group_has_a_fixed_name_so_a_second_run_reuses_the_compiled_equations():
    """PySPH numbers unnamed groups by a process-wide counter that enters the generated source:
    the plugin's groups must be named the same in every run, or each run recompiles (~1 min)."""
    from swbench.solvers.peers.pysph_swe import step_equations

    def names(groups):
        return [(g.name, names(g.equations)) for g in groups if hasattr(g, "equations")]

    assert names(step_equations(9.81, walls=True)) == names(step_equations(9.81, walls=True))
    assert names(step_equations(9.81, walls=False)) == names(step_equations(9.81, walls=False))


@needs_pysph
def test_gravity_is_the_case_s_one_scaling_exactly():
    """With g / 4 and twice the time the discrete SWE-SPH solution is the same: wave speeds and
    velocities halve, steps double, every factor is a power of two, so the depths agree bit for
    bit and the discharges halve. A ``g`` not reaching PySPH's equations (which fix 9.81) fails."""
    reference = swbench.run("dam-break-wet", "pysph-swe", 60)
    slow = swbench.run("dam-break-wet", "pysph-swe", 60, case_params={"g": 9.81 / 4, "t_end": 12.0})
    assert reference.attrs["status"] == slow.attrs["status"] == "ok"
    assert int(reference.attrs["steps"]) == int(slow.attrs["steps"])
    assert np.max(np.abs(slow.h.values - reference.h.values)) <= 1e-15 * np.max(reference.h.values)
    assert np.max(np.abs(2.0 * slow.q.values - reference.q.values)) <= 1e-15 * np.max(np.abs(reference.q.values))


@needs_pysph
def test_particles_keep_their_mass_and_the_dam_break_converges():
    """The run's mass is the particles' (constant: no drift at all); Stoker's L1(h) falls at
    least at order 1/2 (a discontinuous solution; measured 0.68 from n = 100 to 200)."""
    spec = matrix.parse_spec("""[matrix]
cases = ["dam-break-wet"]
resolutions = [100, 200]
[[matrix.solver]]
name = "pysph-swe"
""", "<test>")
    records, _, _ = matrix.execute(spec, None, 1)
    ds = matrix.dataset(records, spec)
    assert list(ds.status.values.ravel()) == ["ok", "ok"]
    assert np.all(ds.mass_drift.values == 0.0)
    errors = ds.error.sel(variable="h", norm="L1").values.ravel()
    assert errors[0] / errors[1] > 2 ** 0.5
    assert np.all(np.isfinite(ds.setup_time.values)) and np.all(np.isfinite(ds.wall_time.values))  # both recorded


@needs_pysph
def test_pysph_s_lake_moves_far_above_round_off():
    """The community's SWE-SPH is not well balanced (the seed's point): on Goutal's bump its
    lake gains velocity; measured max|q| 8.6e-4 at n = 100 after 100 s, asserted > 1e-5."""
    ds = swbench.run("lake-at-rest", "pysph-swe", 100, t_end=20.0)
    assert ds.attrs["status"] == "unconverged"
    assert np.max(np.abs(ds.q.values)) > 1e-5


@needs_pysph
def test_a_blow_up_is_the_run_s_divergence_not_a_crash():
    """PySPH's dry front on Thacker sends a particle to NaN (t ~ 2.2 s at n = 100); its
    neighbour search would crash the process in the next step. The run stops there and is
    recorded as diverged, with no mass drift to show (the particles' mass is no longer water)."""
    spec = matrix.parse_spec("""[matrix]
cases = ["thacker"]
resolutions = [100]
[[matrix.solver]]
name = "pysph-swe"
""", "<test>")
    records, _, _ = matrix.execute(spec, None, 1)
    assert [(r["status"], r["stop_reason"]) for r in records] == [("diverged", "non-finite")]
    assert np.isnan(records[0]["mass_drift"])


@needs_pysph
def test_open_boundaries_are_refused_with_the_reason_and_skipped_in_a_matrix():
    with pytest.raises(InputError, match="open boundaries"):
        swbench.run("bump-sf", "pysph-swe", 50)
    spec = matrix.parse_spec("""[matrix]
cases = ["bump-tf", "dam-break-dry"]
resolutions = [50]
[[matrix.solver]]
name = "pysph-swe"
""", "<test>")
    assert [(label, case) for label, case, _ in matrix.pair_skips(spec)] == [("pysph-swe", "bump-tf")]
    assert [run.case for run in matrix.expand(spec)] == ["dam-break-dry"]
    records, _, _ = matrix.execute(spec, None, 1)
    ds = matrix.dataset(records, spec)
    assert str(ds.status.sel(solver="pysph-swe", case="bump-tf", n=50).values) == "skipped"
    assert "open boundaries" in str(ds.message.sel(solver="pysph-swe", case="bump-tf", n=50).values)


@pytest.mark.skipif(HAVE_PYSPH, reason="pysph is installed: the plugin is available")
def test_without_pysph_the_plugin_is_listed_unavailable_and_skipped():
    assert_listed_unavailable_and_skipped("pysph-swe", "pysph")

