"""The optional ANUGA plugin: its mesh, bed and boundaries, ANUGA's lakes and flows through it,
and its absence reported."""

import importlib.util
import subprocess
import sys

import numpy as np
import pytest
from conftest import assert_listed_unavailable_and_skipped, run_case

from swbench import boundary, cases, registry, runner

HAVE_ANUGA = importlib.util.find_spec("anuga") is not None
needs_anuga = pytest.mark.skipif(not HAVE_ANUGA, reason="anuga is not installed (pip install 'swbench[anuga]')")


def _bound(case_name, n, **params):
    """(case, grid, z, h, q, operator) set up as the runner does, ANUGA's initial state taken."""
    case = cases.get_case(case_name)
    solver = registry.make_solver("anuga", params)
    grid = runner._discretise(case, solver, n)
    z = np.asarray(case.topography(*grid.coordinates), dtype=float)
    h, q = runner._state(case.initial(*grid.coordinates))
    op = solver.bind(grid, case.g)
    op.initial_state(h, q, z, case.left, case.right)
    return case, grid, z, h, q, op


@needs_anuga
@pytest.mark.parametrize("case_name, n", [("thacker", 40), ("lake-at-rest", 25), ("thacker-2d", 12)])
def test_the_vertex_bed_averages_to_the_cell_centre_bed(case_name, n):
    """The construction of the module docstring: the mean of ANUGA's piecewise-linear bed over
    each cell's four triangles is the case's bed at the cell centre, to round-off."""
    _, grid, z, _, _, op = _bound(case_name, n)
    means = op._cell_mean(op.domain.quantities["elevation"].centroid_values)
    assert np.max(np.abs(means - z[grid.interior])) <= 1e-13 * max(1.0, np.max(np.abs(z)))


@needs_anuga
def test_a_linear_bed_is_given_to_anuga_exactly():
    """On a linear bed the construction reproduces the bed itself at every vertex (corners by
    interpolation and extrapolation, the centre from the mean), so nothing is smoothed."""
    from swbench.solvers.peers import anuga_de

    cols = np.arange(7.0)
    z = 0.3 + 0.25 * cols[None, :] - 0.1 * np.arange(5.0)[:, None]
    corners, centres = anuga_de.vertex_bed(z)
    corner_x, corner_y = np.arange(8.0) - 0.5, np.arange(6.0) - 0.5
    assert np.allclose(corners, 0.3 + 0.25 * corner_x[None, :] - 0.1 * corner_y[:, None], rtol=0, atol=1e-14)
    assert np.allclose(centres, z, rtol=0, atol=1e-14)


@needs_anuga
@pytest.mark.parametrize("flow_algorithm", ["DE0", "DE1", "DE2"])
def test_anuga_keeps_the_immersed_lake_at_rest(flow_algorithm):
    """ANUGA's discontinuous-elevation algorithms balance a lake over the bump (reports/peers:
    max|q| 5.2e-16 after 100 s at n = 100 with DE0); here 2000 steps of each algorithm."""
    solver = registry.make_solver("anuga", {"flow_algorithm": flow_algorithm})
    result = run_case(solver, "lake-at-rest", 100, max_steps=2000)
    assert result.status in ("ok", "unconverged") and result.steps == 2000
    assert np.max(np.abs(result.q)) <= 1e-12
    assert np.max(np.abs(result.h + result.z - 0.5)) <= 1e-12


@needs_anuga
def test_anuga_keeps_the_2d_lake_at_rest():
    result = run_case("anuga", "lake-at-rest-2d", 20, max_steps=300)
    assert result.steps == 300 and np.max(np.abs(result.q)) <= 1e-12


@needs_anuga
def test_anugas_steps_in_chunks_are_those_of_one_evolve():
    """``StepBudget`` ends each ``evolve`` after the steps asked for without shortening one: the
    state after chunks of 7 steps is the state of one uninterrupted evolve, bit for bit."""
    case, _, z, h, q, op = _bound("thacker", 60)
    t_end = 0.4
    for _ in op.domain.evolve(yieldstep=t_end, finaltime=t_end):
        pass
    one = op.domain.quantities["stage"].centroid_values.copy()
    _, _, z, h, q, chunked = _bound("thacker", 60)
    t, steps = 0.0, 0
    while t < t_end:
        t, done = chunked.advance(h, q, z, case.left, case.right, t, t_end, 7, 0.9)
        assert done <= 7
        steps += done
    assert t == t_end and steps > 7
    assert np.array_equal(chunked.domain.quantities["stage"].centroid_values, one)


@needs_anuga
def test_anuga_runs_with_swbenchs_gravity():
    _, _, _, _, _, op = _bound("dam-break-wet", 20)
    assert op.domain.g == cases.get_case("dam-break-wet").g == 9.81


@needs_anuga
def test_the_case_boundary_gives_a_free_outflow_to_supercritical_flow():
    """bump-tf leaves supercritically: with the case's own outlet (free outflow once the flow is
    supercritical) ANUGA reaches the transcritical steady state (ANUGA's set-stage outlet ends
    "ok" with L1(h) 1.77 there, issue #31). The outside state the boundary gives for a
    supercritical inner state is that state itself."""
    from swbench.solvers.peers import anuga_de

    _, _, _, _, _, op = _bound("bump-tf", 20)
    outlet = anuga_de.CaseBoundary(op.domain, boundary.OutletHeight(0.66), boundary.RIGHT, 9.81)
    stage, xmom = op.domain.quantities["stage"], op.domain.quantities["xmomentum"]
    vol, edge = op.domain.boundary_cells[0], op.domain.boundary_edges[0]
    bed = op.domain.quantities["elevation"].edge_values[vol, edge]
    stage.edge_values[vol, edge], xmom.edge_values[vol, edge] = bed + 0.2, 1.53  # u = 7.65 > sqrt(g 0.2)
    assert np.allclose(outlet.evaluate(vol, edge), [bed + 0.2, 1.53, 0.0], rtol=0, atol=1e-15)
    # its limiter's limit cycle keeps the residual near 1e-4 (unconverged, stalled); measured
    # L1(h) 0.0705 at n = 50 (DE0), against 1.77 with ANUGA's own set-stage outlet
    result = run_case("anuga", "bump-tf", 50, stall_window=100.0)
    assert np.all(np.isfinite(result.h)) and result.t > 100.0
    assert result.errors()["h"]["L1"] < 0.2


@needs_anuga
def test_anuga_converges_on_the_dam_breaks():
    for case_name in ("dam-break-wet", "dam-break-dry"):
        errors = [run_case("anuga", case_name, n).errors()["h"]["L1"] for n in (100, 200, 400)]
        orders = np.log2(np.array(errors[:-1]) / np.array(errors[1:]))
        assert np.all(orders > 0.3), (case_name, errors)


@needs_anuga
def test_the_plugin_writes_nothing_and_prints_nothing(tmp_path):
    """ANUGA prints a warning at import without mpi4py and can write .sww files: neither reaches
    swbench's output or the working folder."""
    probe = ("import swbench; r = swbench.run('dam-break-wet', 'anuga', 20); print(r.attrs['status'])")
    done = subprocess.run([sys.executable, "-c", probe], cwd=tmp_path, capture_output=True, text=True, timeout=300)
    assert done.returncode == 0, done.stderr
    assert done.stdout.split() == ["ok"] and not list(tmp_path.iterdir())


@pytest.mark.skipif(HAVE_ANUGA, reason="anuga is installed: the plugin is available")
def test_without_anuga_the_plugin_is_listed_unavailable_and_skipped():
    assert_listed_unavailable_and_skipped("anuga", "anuga")
