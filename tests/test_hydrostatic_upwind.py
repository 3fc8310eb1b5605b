"""The hydrostatic upwind FV scheme (Berthon & Foucher 2012): well-balance to round-off,
mass conservation to round-off, first-order convergence, and the seed's discharge errors."""

import numpy as np
import pytest
from conftest import run_case

from swbench import cases, metrics, registry

SOLVER = "hydrostatic-upwind"


def test_lake_at_rest_immersed_bump_stays_at_rest_to_round_off():
    result = run_case(SOLVER, "lake-at-rest", 200, max_steps=2000)
    assert result.steps == 2000 and result.status == "ok"
    assert np.max(np.abs(result.q)) <= 1e-12
    assert np.max(np.abs(result.h + result.z - 0.5)) <= 1e-12


@pytest.mark.parametrize("shoreline", ["as-written", "wet-side"])
def test_lake_at_rest_emerged_bump(shoreline):
    solver = registry.make_solver(SOLVER, {"shoreline": shoreline})
    result = run_case(solver, "lake-at-rest-emerged", 200, max_steps=2000)
    dry = result.z >= 0.1
    assert dry.any()
    if shoreline == "wet-side":
        # the dry bank acts as a wall: the lake is kept to round-off and dry cells stay dry
        assert np.all(result.h[dry] == 0.0)
        assert np.max(np.abs(result.q)) <= 1e-12
        assert np.max(np.abs(result.h[~dry] + result.z[~dry] - 0.1)) <= 1e-12
    else:
        # (F1)-(F2) as written: the upwinded H of the dry neighbour enters the source term,
        # so the shoreline cells start to move (measured: max|q| ~ 5e-4 after 2000 steps)
        assert np.max(np.abs(result.q)) > 1e-5


def test_mass_is_conserved_on_a_closed_domain():
    # walls at both ends; long enough for the waves to reflect off both walls
    case = cases.with_overrides(cases.get_case("dam-break-wet"), {"t_end": 60.0})
    result = run_case(SOLVER, case, 200)
    assert result.status == "ok"
    assert abs(result.mass_final - result.mass_initial) <= 1e-13 * result.mass_initial


@pytest.mark.parametrize("case", ["bump-tf", "bump-tfs", "bump-sf"])
def test_discharge_errors_match_the_seeds_table_at_n200(case, published):
    result = run_case(SOLVER, case, 200)
    assert result.status == "ok" and result.stop_reason == "steady"
    error = result.q - result.q_exact
    seed = published[(SOLVER, case)]
    # first-order errors of one scheme on the same grid: within 25 % of the published ones
    # (measured: 0.94-1.14 in L2, 0.98-1.25 in Linf; TFS's Linf sits at the jump cell)
    assert np.sqrt(np.sum(error**2)) == pytest.approx(seed["L2"], rel=0.25)
    assert np.max(np.abs(error)) == pytest.approx(seed["Linf"], rel=0.3)


def test_dam_break_wet_error_decreases_with_n():
    errors = [run_case(SOLVER, "dam-break-wet", n).errors()["h"]["L1"] for n in (100, 200, 400, 800)]
    assert all(a > b for a, b in zip(errors, errors[1:]))


@pytest.mark.parametrize("case", ["bump-sf", "bump-tf"])
def test_first_order_convergence_on_smooth_steady_flows(case):
    resolutions = [100, 200, 400, 800]
    runs = [run_case(SOLVER, case, n) for n in resolutions]
    assert all(r.status == "ok" for r in runs)
    for var in ("h", "q"):
        errors = [r.errors()[var]["L1"] for r in runs]
        orders = metrics.observed_orders(resolutions, errors)[1:]
        assert np.all(orders >= 0.8), (var, orders)


def test_rusanov_flux_keeps_the_lake_at_rest_too():
    solver = registry.make_solver(SOLVER, {"flux": "rusanov"})
    result = run_case(solver, "lake-at-rest", 100, max_steps=500)
    assert np.max(np.abs(result.q)) <= 1e-12


@pytest.mark.parametrize("offset", [0.0, 0.01])
def test_dry_bed_dam_break_runs_and_keeps_depth_non_negative(offset):
    solver = registry.make_solver(SOLVER, {"datum_offset": offset})
    result = run_case(solver, "dam-break-dry", 200)
    assert result.status == "ok"
    assert np.min(result.h) >= 0.0
    assert result.errors()["h"]["L1"] < 0.05 * 0.005 * 10  # a few % of the initial volume
