"""The SPH family: well-balance of sph-wb to round-off, the failure of the others, the discrete
conservation identity, the inconsistency of naive SPH and the seed's bump-flow errors."""


import numpy as np
import pytest
from conftest import run_case
from hypothesis import given, settings
from hypothesis import strategies as st

from swbench.solvers.sph import operators as sph
from swbench import cases, registry
from swbench.boundary import Wall, fill_ghosts
from swbench.grid import with_ghosts

G = 9.81
VARIANTS = ("sph-naive", "sph-renormalised", "sph-wb")


def test_declared_well_balance():
    assert registry.get_solver_class("sph-wb").well_balanced
    assert not registry.get_solver_class("sph-naive").well_balanced
    assert not registry.get_solver_class("sph-renormalised").well_balanced


def test_sph_wb_keeps_the_lake_at_rest_for_2000_steps():
    result = run_case("sph-wb", "lake-at-rest", 200, max_steps=2000)
    assert result.steps == 2000 and result.status == "ok"
    assert np.max(np.abs(result.q)) <= 1e-12
    assert np.max(np.abs(result.h + result.z - 0.5)) <= 1e-12


@pytest.mark.parametrize("name", ["sph-naive", "sph-renormalised"])
def test_sph_without_well_balance_moves_the_lake(name):
    result = run_case(name, "lake-at-rest", 200, max_steps=2000)
    assert np.max(np.abs(result.q)) >= 1e-6


def _bound(solver, n, rng_z, jitter_seed):
    x, w = solver.layout(0.0, 25.0, n)
    grid = with_ghosts(x, w, solver.ghost_layers, 0.0, 25.0)
    return grid, solver.bind(grid, G)


def _lake(seed, depth, relief, jitter, h_over_dx, kernel, flux, renormalise):
    params = sph.SPHWellBalancedParams(kernel=kernel, h_over_dx=h_over_dx, flux=flux, jitter=jitter,
                                       seed=seed % 1000, renormalise=renormalise)
    solver = sph.SPHWellBalanced(params)
    grid, op = _bound(solver, 60, None, seed)
    z = relief * np.random.default_rng(seed).random(grid.x.size)  # rough: independent per particle
    free_surface = relief + depth
    h = free_surface - z
    q = np.zeros_like(h)
    fill_ghosts(h, q, z, grid.ng, Wall(), Wall(), G)
    _, dq = op.rhs(h, q, z)
    return dq, op.x_bar(h, q, z), G * free_surface**2, op


LAKE = dict(
    seed=st.integers(0, 2**31 - 1),
    depth=st.floats(0.01, 3.0),
    h_over_dx=st.floats(0.8, 2.0),
    kernel=st.sampled_from(["wendland", "cubic-spline"]),
    flux=st.sampled_from(["hll", "rusanov"]),
    renormalise=st.booleans(),
)


@settings(max_examples=40, deadline=None)
@given(relief=st.floats(0.0, 2.0), **LAKE)
def test_sph_wb_lake_at_rest_on_uniform_particles_for_any_bed(seed, depth, relief, h_over_dx, kernel, flux, renormalise):
    """Random rough Z >= 0 (flat included) under a random free surface: at rest to round-off."""
    dq, _, scale, _ = _lake(seed, depth, relief, 0.0, h_over_dx, kernel, flux, renormalise)
    assert np.max(np.abs(dq)) <= 1e-11 * scale


@settings(max_examples=60, deadline=None)
@given(relief=st.floats(1e-6, 2.0), jitter=st.floats(0.05, 0.6), **LAKE)
def test_sph_wb_lake_at_rest_on_jittered_particles(seed, depth, relief, jitter, h_over_dx, kernel, flux, renormalise):
    """Jittered particles (Voronoi volumes, C_i != 0) over a rough bed.

    The balance -A + 2 Xbar_i (B + (1 - X_i) C) = 0 is exact in exact arithmetic; in floating
    point its terms are of size g H^2 |Xbar_i| times sums of |W'|, so the residual is round-off
    times (1 + |Xbar_i|). Xbar_i is large where the bed is nearly flat inside the support
    (B + (1 - X_i) C -> 0 while A -> X_i^2 C): measured up to 3e-11 g H^2 there, under 1e-11 g H^2
    elsewhere.
    """
    dq, x_bar, scale, _ = _lake(seed, depth, relief, jitter, h_over_dx, kernel, flux, renormalise)
    assert np.all(np.abs(dq) <= 1e-13 * scale * (1.0 + np.abs(x_bar)))


@pytest.mark.parametrize("jitter", [0.3, 0.6])
def test_sph_wb_on_jittered_particles_over_a_flat_bed_is_not_at_rest(jitter):
    """A limitation, shown: with X = 1 everywhere the source vanishes and the pair sum of the
    constant pressure g H^2 / 2 leaves -g H^2 C_i, the zeroth-order SPH error, which no Xbar can
    balance (the denominator is zero). Uniform particles have C_i = 0 and stay at rest."""
    dq, _, scale, op = _lake(3, 1.0, 0.0, jitter, 1.3, "wendland", "hll", False)
    expected = -scale * op.geometry.C
    assert np.max(np.abs(expected)) > 1e-3 * scale
    assert np.allclose(dq, expected, rtol=1e-12, atol=1e-13 * scale)


@pytest.mark.parametrize("name", VARIANTS)
def test_mass_is_constant_on_a_closed_domain(name):
    case = cases.with_overrides(cases.get_case("dam-break-wet"), {"t_end": 60.0})
    result = run_case(name, case, 200)
    assert result.status == "ok"
    assert abs(result.mass_final - result.mass_initial) <= 1e-13 * result.mass_initial


def _interior_pairs_only(op):
    """The operator with every pair that touches a ghost particle removed."""
    geo = op.geometry
    ng = geo.inner.start
    keep = (geo.a >= ng) & (geo.b < geo.n_all - ng)
    for attr in ("a", "b", "dw", "w_a", "w_b", "to_a", "to_b"):
        setattr(geo, attr, getattr(geo, attr)[keep])
    return op


def _random_state(grid, rng, flat):
    h = rng.uniform(0.2, 1.5, grid.x.size)
    q = rng.uniform(-1.0, 1.0, grid.x.size)
    z = np.zeros_like(h) if flat else 0.3 * rng.random(grid.x.size)
    return h, q, z


@pytest.mark.parametrize("name", ["sph-naive", "sph-wb"])
@pytest.mark.parametrize("jitter", [0.0, 0.5])
@pytest.mark.parametrize("seed", [1, 2, 3])
def test_interior_pair_contributions_sum_to_zero(name, jitter, seed):
    """sum_i w_i dPhi_i/dt over interior pairs vanishes: mass always, momentum on a flat bed."""
    solver = registry.make_solver(name, {"jitter": jitter, "seed": seed, "h_over_dx": 1.3})
    grid, op = _bound(solver, 80, None, seed)
    op = _interior_pairs_only(op)
    w = grid.w[grid.interior]
    rng = np.random.default_rng(seed)
    h, q, z = _random_state(grid, rng, flat=False)
    dh, _ = op.rhs(h, q, z)
    scale = np.sum(w * np.abs(dh))
    assert abs(np.sum(w * dh)) <= 1e-14 * scale
    h, q, z = _random_state(grid, rng, flat=True)
    dh, dq = op.rhs(h, q, z)
    assert abs(np.sum(w * dh)) <= 1e-14 * np.sum(w * np.abs(dh))
    assert abs(np.sum(w * dq)) <= 1e-14 * np.sum(w * np.abs(dq))


def test_renormalisation_on_jittered_particles_gives_up_exact_conservation():
    solver = registry.make_solver("sph-renormalised", {"jitter": 0.5, "seed": 1, "h_over_dx": 1.3})
    grid, op = _bound(solver, 80, None, 1)
    assert np.ptp(op.geometry.B) > 1e-2  # B_i varies from particle to particle
    op = _interior_pairs_only(op)
    w = grid.w[grid.interior]
    h, q, z = _random_state(grid, np.random.default_rng(1), flat=True)
    dh, _ = op.rhs(h, q, z)
    assert abs(np.sum(w * dh)) > 1e-6 * np.sum(w * np.abs(dh))


def test_naive_sph_is_inconsistent_on_the_dam_break_and_renormalisation_fixes_it():
    """Wendland at h = dx: B = 0.9375, so naive SPH converges to the wrong solution."""
    resolutions = (200, 400, 800, 1600)
    naive = [run_case("sph-naive", "dam-break-wet", n).errors()["h"]["L1"] for n in resolutions]
    renorm = [run_case("sph-renormalised", "dam-break-wet", n).errors()["h"]["L1"] for n in resolutions]
    # measured: naive 3.68e-4, 2.89e-4, 2.75e-4, 2.60e-4; renormalised 3.11e-4 ... 5.88e-5
    assert naive[-2] / naive[-1] < 1.1  # observed order below 0.14: the error has stalled
    assert all(a / b > 1.5 for a, b in zip(renorm, renorm[1:]))  # order above 0.58 throughout
    assert renorm[-1] < 0.3 * naive[-1]


@pytest.mark.parametrize("name", VARIANTS)
@pytest.mark.parametrize("case", ["bump-sf", "bump-tf", "bump-tfs"])
def test_every_variant_reaches_the_steady_bump_flows(name, case, published):
    result = run_case(name, case, 200)
    assert result.status == "ok" and result.stop_reason in ("steady", "t_end")
    if name == "sph-wb":
        error = result.q - result.q_exact
        seed = published[("sph-wb", case)]
        # measured ratios to the seed's SPH column: 0.98-0.99 (L2), 0.98-1.01 (Linf)
        assert np.sqrt(np.sum(error**2)) == pytest.approx(seed["L2"], rel=0.1)
        assert np.max(np.abs(error)) == pytest.approx(seed["Linf"], rel=0.1)


def test_ghost_layers_cover_the_kernel_support():
    for params in (sph.SPHParams(h_over_dx=2.0), sph.SPHParams(h_over_dx=1.3, jitter=0.6)):
        solver = sph.SPHNaive(params)
        x, w = solver.layout(0.0, 1.0, 50)
        grid = with_ghosts(x, w, solver.ghost_layers, 0.0, 1.0)
        radius = 2 * params.h_over_dx * grid.dx
        inner = grid.x[grid.interior]
        assert grid.x[0] < inner[0] - radius and grid.x[-1] > inner[-1] + radius


# --- the seed's renormalisation: the difference form ------------------------------------------
def _uniform_flow_rates(name, params, seed):
    solver = registry.make_solver(name, {"jitter": 0.3, "seed": seed, "backend": "numpy", **params})
    grid, op = _bound(solver, 120, None, seed)
    h = np.full(grid.x.size, 0.7)
    q = np.full(grid.x.size, 0.9)  # a uniform flow over a flat bed: an exact steady solution
    z = np.zeros_like(h)
    dh, dq = op.rhs(h, q, z)
    flux_scale = (0.9 + 0.9**2 / 0.7 + 0.5 * G * 0.7**2) / grid.dx  # |F| / dx, the size of one pair's term
    return dh / flux_scale, dq / flux_scale, op.geometry


@pytest.mark.parametrize("kernel", ["wendland", "cubic-spline"])
@pytest.mark.parametrize("seed", [0, 1, 2, 3])
def test_the_seeds_renormalisation_keeps_a_uniform_flow_on_jittered_particles(kernel, seed):
    # F_ij = F_i = F_j for a constant state (a consistent flux), so every term of
    # sum_j w_j (F_ij - F_i) W'_ij vanishes on any particle set: exact, not only to first order
    dh, dq, geometry = _uniform_flow_rates("sph-renormalised", {"kernel": kernel}, seed)
    assert np.max(np.abs(geometry.C)) * geometry.B.size > 0  # C_i != 0 here: the test is not empty
    assert np.max(np.abs(dh)) <= 1e-12 and np.max(np.abs(dq)) <= 1e-12


@pytest.mark.parametrize("name, params", [("sph-naive", {}), ("sph-renormalised", {"form": "conservative"})])
@pytest.mark.parametrize("kernel", ["wendland", "cubic-spline"])
def test_the_conservative_sums_move_a_uniform_flow_on_jittered_particles(name, params, kernel):
    # sum_j 2 w_j F_ij W'_ij = 2 F C_i for a constant state: the zeroth-order error C_i != 0
    dh, dq, geometry = _uniform_flow_rates(name, {"kernel": kernel, **params}, 1)
    scale = 1.0 / geometry.B if name == "sph-renormalised" else 1.0
    expected = -2.0 * 0.9 * geometry.C * scale / ((0.9 + 0.9**2 / 0.7 + 0.5 * G * 0.7**2) / (25.0 / 120))
    assert np.allclose(dh, expected, rtol=1e-10, atol=1e-14)
    assert np.max(np.abs(dh)) > 1e-2  # a 30 % jitter makes C_i dx of order 0.1


def test_the_difference_form_is_the_conservative_one_on_uniform_particles():
    case = cases.get_case("dam-break-wet")
    seed = run_case(registry.make_solver("sph-renormalised"), case, 200)
    old = run_case(registry.make_solver("sph-renormalised", {"form": "conservative"}), case, 200)
    # C_i = 0 up to round-off on uniform particles: the forms agree to round-off
    assert seed.steps == old.steps and np.max(np.abs(seed.h - old.h)) <= 1e-14


def test_the_difference_form_converges_on_jittered_particles_where_naive_sph_stalls():
    resolutions = (100, 200, 400, 800)
    errors = {}
    for name in ("sph-naive", "sph-renormalised"):
        errors[name] = [run_case(registry.make_solver(name, {"jitter": 0.3, "seed": 1}), "dam-break-wet", n).errors()["h"]["L1"]
                        for n in resolutions]
    renorm, naive = np.array(errors["sph-renormalised"]), np.array(errors["sph-naive"])
    # measured (seed 1): renormalised 5.72e-4, 3.23e-4, 1.92e-4, 1.34e-4 (orders 0.82, 0.75, 0.52);
    # naive 1.72e-3, 1.53e-3, 1.55e-3, 1.51e-3 (stalled at the C_i error)
    assert np.all(renorm[1:] < renorm[:-1]), renorm
    assert np.log(renorm[0] / renorm[-1]) / np.log(8) > 0.6  # ~first order over the whole range (0.70)
    assert np.log(naive[0] / naive[-1]) / np.log(8) < 0.1  # naive SPH does not converge (0.03)
    assert renorm[-1] < 0.2 * naive[-1], (renorm, naive)



# --- sph-wb in difference form: well balanced on any particle set -----------------------------
@pytest.mark.parametrize("jitter", [0.1, 0.3, 0.6])
@pytest.mark.parametrize("relief", [0.0, 0.4])
@pytest.mark.parametrize("kernel", ["wendland", "cubic-spline"])
def test_sph_wb_in_difference_form_keeps_the_lake_at_rest_on_jittered_particles(jitter, relief, kernel):
    # where the seed's form leaves -g H^2 C_i (a flat bed in a support), every difference-form sum
    # of the lake vanishes term by term or balances through Xbar_i = A' / (2 B'): round-off only
    for renormalise in (False, True):
        params = sph.SPHWellBalancedParams(kernel=kernel, h_over_dx=1.3, jitter=jitter, seed=5,
                                           renormalise=renormalise, form="difference")
        solver = sph.SPHWellBalanced(params)
        grid, op = _bound(solver, 60, None, 5)
        x = grid.x
        z = relief * np.exp(-((x - 12.5) / 3.0) ** 2)  # flat far from the bump, smooth on it
        h = np.maximum(1.0 - z, 0.0)
        q = np.zeros_like(h)
        dh, dq = op.rhs(h, q, z)
        scale = G * 1.0**2 / grid.dx  # g H^2 / dx, the size of one pair's pressure term
        assert np.max(np.abs(dh)) <= 1e-13 * scale and np.max(np.abs(dq)) <= 1e-12 * scale
        assert solver.well_balanced


def test_sph_wb_in_difference_form_keeps_a_uniform_flow_on_jittered_particles():
    dh, dq, _ = _uniform_flow_rates("sph-wb", {"form": "difference", "renormalise": True}, 2)
    assert np.max(np.abs(dh)) <= 1e-12 and np.max(np.abs(dq)) <= 1e-12


# --- shorelines: the wet-side pair value --------------------------------------------------------
@pytest.mark.parametrize("params", [{}, {"renormalise": True}, {"kernel": "cubic-spline", "h_over_dx": 1.5},
                                    {"form": "difference", "renormalise": True, "jitter": 0.3}])
@pytest.mark.parametrize("n", [100, 200])
def test_sph_wb_wet_side_keeps_the_emerged_lake_at_rest_to_round_off(params, n):
    solver = registry.make_solver("sph-wb", {"shoreline": "wet-side", **params})
    result = run_case(solver, "lake-at-rest-emerged", n)
    assert result.status == "ok"
    assert np.max(np.abs(result.q)) <= 1e-12  # measured ~1e-17 uniform, ~1e-16 jittered
    assert np.max(np.abs(result.h - result.h_exact)) <= 1e-12
    assert abs(result.mass_final - result.mass_initial) <= 1e-13 * result.mass_initial


@pytest.mark.parametrize("n", [100, 200, 400])
def test_sph_wb_as_written_moves_the_emerged_lake(n):
    # the pair term -2 g Xbar_i H_i H_ij (1 - X_ij) holds the dry bank's Z_j (measured max|q|
    # 1.4e-3, 7.4e-4, 1.0e-4 after 100 s): the defect the wet side removes
    result = run_case("sph-wb", "lake-at-rest-emerged", n)
    assert np.max(np.abs(result.q)) > 1e-5


def test_sph_wb_wet_side_is_conservative_with_moving_shorelines():
    # Thacker's lake floods and dries particles at both ends for five periods
    solver = registry.make_solver("sph-wb", {"shoreline": "wet-side", "renormalise": True})
    result = run_case(solver, "thacker", 200)
    assert result.status == "ok" and np.min(result.h) >= 0
    assert abs(result.mass_final - result.mass_initial) <= 1e-13 * result.mass_initial
