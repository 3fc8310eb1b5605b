"""Two space dimensions: the 2D grid and walls, the 2D cases and references, the 2D solvers."""

import dataclasses

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from test_reference import _swashes

from swbench import cases, metrics, registry, runner
from swbench.boundary import fill_wall_ghosts_2d
from swbench.errors import InputError
from swbench.grid import lattice_points, with_ghosts_2d
from swbench.reference import thacker2d


def _grid(n=6, ng=2, domain=((0.0, 3.0), (0.0, 2.0))):
    x, y, w = lattice_points(domain, n)
    return with_ghosts_2d(x, y, w, ng, domain, n)


def test_ghosts_are_mirror_images_across_the_walls():
    grid = _grid()
    (x0, x1), (y0, y1) = grid.domain
    xs, ys = grid.x[grid.source], grid.y[grid.source]
    gx, gy = grid.x[grid.ghost], grid.y[grid.ghost]
    # a ghost is its source reflected across x = x0 or x1 where flip_x, else at the same x
    reflected_x = np.where(gx < x0, 2 * x0 - xs, np.where(gx > x1, 2 * x1 - xs, xs))
    reflected_y = np.where(gy < y0, 2 * y0 - ys, np.where(gy > y1, 2 * y1 - ys, ys))
    assert np.array_equal(gx, reflected_x) and np.array_equal(gy, reflected_y)
    assert np.array_equal(grid.flip_x, (gx < x0) | (gx > x1))
    assert np.array_equal(grid.flip_y, (gy < y0) | (gy > y1))
    assert np.all(np.isin(grid.source, grid.interior))
    assert grid.interior.size == 36 and grid.ghost.size == 10 * 10 - 36


def test_wall_ghosts_reverse_the_normal_discharge_only():
    grid = _grid()
    rng = np.random.default_rng(0)
    h, z, q = rng.random(grid.x.size), rng.random(grid.x.size), rng.standard_normal((2, grid.x.size))
    fill_wall_ghosts_2d(h, q, z, grid)
    g, s = grid.ghost, grid.source
    assert np.array_equal(h[g], h[s]) and np.array_equal(z[g], z[s])
    assert np.array_equal(q[0, g], np.where(grid.flip_x, -1, 1) * q[0, s])
    assert np.array_equal(q[1, g], np.where(grid.flip_y, -1, 1) * q[1, s])


# --- references -------------------------------------------------------------------------------
def test_radial_thacker_solves_the_equations():
    """Residuals of the 2D shallow-water equations by centred differences in space and time at
    wet points: second order in the step, so ~1e-6 of the terms at step 1e-4."""
    rng = np.random.default_rng(1)
    # points well inside the wet disc at t (its radius is >= a sqrt(r0 / a) ~ 0.89)
    r, theta = 0.7 * np.sqrt(rng.random(50)), 2 * np.pi * rng.random(50)
    x, y, t, e = 2.0 + r * np.cos(theta), 2.0 + r * np.sin(theta), 0.37, 1e-4
    g = 9.81

    def state(x, y, t):
        h, qx, qy = thacker2d.radial(x, y, t)
        return h, qx, qy, thacker2d.topography(x, y)

    h, qx, qy, z = state(x, y, t)
    dt = [(a - b) / (2 * e) for a, b in zip(state(x, y, t + e), state(x, y, t - e))]
    px, mx = state(x + e, y, t), state(x - e, y, t)
    py, my = state(x, y + e, t), state(x, y - e, t)

    def d(plus, minus, f):
        return (f(*plus) - f(*minus)) / (2 * e)

    mass = dt[0] + d(px, mx, lambda h, qx, qy, z: qx) + d(py, my, lambda h, qx, qy, z: qy)
    mom_x = (dt[1] + d(px, mx, lambda h, qx, qy, z: qx * qx / h + 0.5 * g * h * h)
             + d(py, my, lambda h, qx, qy, z: qx * qy / h) + g * h * d(px, mx, lambda h, qx, qy, z: z))
    mom_y = (dt[2] + d(px, mx, lambda h, qx, qy, z: qx * qy / h)
             + d(py, my, lambda h, qx, qy, z: qy * qy / h + 0.5 * g * h * h) + g * h * d(py, my, lambda h, qx, qy, z: z))
    scale = g * np.max(h) * thacker2d.DEPTH  # the size of g h dZ/dx
    assert np.max(np.abs(mass)) < 1e-6 * scale
    assert np.max(np.abs(mom_x)) < 1e-6 * scale and np.max(np.abs(mom_y)) < 1e-6 * scale


def test_radial_thacker_shoreline_is_where_the_depth_vanishes():
    t = np.linspace(0, 2 * thacker2d.period(), 9)
    for time, radius in zip(t, thacker2d.shoreline_radius(t)):
        h, _, _ = thacker2d.radial(np.array([2.0 + radius * (1 - 1e-9), 2.0 + radius * (1 + 1e-9)]), np.array([2.0, 2.0]), time)
        assert h[0] > 0 and h[1] == 0


@pytest.mark.parametrize("n", [20, 64])
def test_radial_thacker_agrees_with_swashes(n):
    """SWASHES prints the solution at t = 3 periods with about 7 significant digits."""
    data = _swashes(2, 1, 1, 1, n, n)
    x, y, h_swashes, u_swashes = data[:, 0], data[:, 1], data[:, 2], data[:, 3]
    h, qx, _ = thacker2d.radial(x, y, 3 * thacker2d.period())
    assert np.allclose(h, h_swashes, rtol=1e-6, atol=1e-7)
    assert np.max(np.abs(u_swashes)) < 1e-7 and np.max(np.abs(qx)) < 1e-12  # at rest at whole periods


def test_2d_cases_refuse_water_at_the_walls():
    with pytest.raises(InputError, match="r0=0.1"):
        cases.with_overrides(cases.get_case("thacker-2d"), {"r0": "0.1"})


# --- the 2D finite-volume scheme ------------------------------------------------------------
def _bound(name, case, n, **params):
    solver = registry.make_solver(name, {"backend": "numpy", **params} if name != "pyclaw-fwave" else params)
    grid = runner._discretise(case, solver, n)
    return solver.bind(grid, case.g), grid


def test_fv_2d_lake_at_rest_on_a_rough_random_bed():
    """Berthon & Foucher's balance face by face: a bed random at every cell, water everywhere."""
    case = cases.get_case("lake-at-rest-2d")
    op, grid = _bound("hydrostatic-upwind", case, 24)
    rng = np.random.default_rng(3)
    z = 0.5 * rng.random(grid.x.size)
    h, q = 1.0 - z, np.zeros((2, grid.x.size))
    for _ in range(50):
        fill_wall_ghosts_2d(h, q, z, grid)
        dt = 0.5 * op.max_dt(h, q, z)
        dh, dq = op.rhs(h, q, z)
        h[grid.interior] += dt * dh
        q[:, grid.interior] += dt * dq
    assert np.max(np.abs(q)) < 1e-12
    assert np.max(np.abs(h + z - 1.0)) < 1e-12


def test_fv_2d_lake_at_rest_over_the_bump_to_round_off():
    result = runner.run(cases.get_case("lake-at-rest-2d"), registry.make_solver("hydrostatic-upwind"), 32)
    assert result.status == "ok"
    assert np.max(np.hypot(*result.q)) < 1e-12


def test_fv_2d_wet_side_keeps_the_emerged_lake_at_rest():
    case = cases.get_case("lake-at-rest-2d-emerged")
    as_written = runner.run(case, registry.make_solver("hydrostatic-upwind"), 32)
    wet_side = runner.run(case, registry.make_solver("hydrostatic-upwind", {"shoreline": "wet-side"}), 32)
    assert np.max(np.hypot(*as_written.q)) > 1e-4 and as_written.status == "unconverged"
    assert np.max(np.hypot(*wet_side.q)) < 1e-12 and wet_side.status == "ok"


def test_fv_2d_conserves_mass_on_the_closed_basin():
    result = runner.run(cases.get_case("thacker-2d"), registry.make_solver("hydrostatic-upwind"), 32)
    assert result.status == "ok"
    assert abs(result.mass_final - result.mass_initial) < 1e-13 * result.mass_initial


def test_fv_2d_y_invariant_dam_break_is_the_1d_scheme():
    """The same steps of the 1D and 2D schemes from Stoker's initial state: every row of the 2D
    state is the 1D state to round-off (the y faces carry no mass and no tangential flux)."""
    n = 40
    case_2d, case_1d = cases.get_case("dam-break-wet-2d"), cases.get_case("dam-break-wet")
    op2, grid2 = _bound("hydrostatic-upwind", case_2d, n)
    op1, grid1 = _bound("hydrostatic-upwind", case_1d, n)
    h2, q2 = runner._state(case_2d.initial(grid2.x, grid2.y))
    z2 = np.zeros_like(h2)
    h1, q1 = runner._state(case_1d.initial(grid1.x))
    z1 = np.zeros_like(h1)
    from swbench.boundary import fill_ghosts

    for _ in range(60):
        fill_wall_ghosts_2d(h2, q2, z2, grid2)
        fill_ghosts(h1, q1, z1, grid1.ng, case_1d.left, case_1d.right, case_1d.g)
        dt = 0.5 * op1.max_dt(h1, q1, z1)
        dh2, dq2 = op2.rhs(h2, q2, z2)
        dh1, dq1 = op1.rhs(h1, q1, z1)
        h2[grid2.interior] += dt * dh2
        q2[:, grid2.interior] += dt * dq2
        h1[grid1.interior] += dt * dh1
        q1[grid1.interior] += dt * dq1
    rows_h = h2[grid2.interior].reshape(n, n)
    rows_q = q2[0, grid2.interior].reshape(n, n)
    assert np.max(np.abs(rows_h - h1[grid1.interior])) < 1e-14 * case_1d.h_left
    assert np.max(np.abs(rows_q - q1[grid1.interior])) < 1e-14 * case_1d.h_left * np.sqrt(9.81 * case_1d.h_left)
    assert np.max(np.abs(q2[1])) < 1e-14 * case_1d.h_left * np.sqrt(9.81 * case_1d.h_left)
    assert np.max(np.abs(h1[grid1.interior] - 0.003)) > 1e-4  # the waves have moved


def test_fv_2d_converges_on_radial_thacker():
    case = cases.get_case("thacker-2d")
    errors = [runner.run(case, registry.make_solver("hydrostatic-upwind"), n).errors()["h"]["L1"] for n in (16, 32, 64)]
    assert errors[0] > errors[1] > errors[2]
    assert np.log2(errors[1] / errors[2]) > 0.5  # first order at best on a moving shoreline


# --- dimensions as a property of cases and solvers -------------------------------------------
def test_a_1d_solver_on_a_2d_case_is_refused_in_one_line():
    solver = registry.make_solver("muscl-hydrostatic")
    with pytest.raises(InputError) as info:
        runner.run(cases.get_case("thacker-2d"), solver, 16)
    assert "muscl-hydrostatic" in str(info.value) and "2D" in str(info.value) and "\n" not in str(info.value)


# --- the 2D SPH family ------------------------------------------------------------------------
@pytest.mark.parametrize("name", ["wendland", "cubic-spline"])
def test_2d_kernels_integrate_to_one(name):
    from scipy.integrate import quad

    from swbench.solvers.sph.kernels import kernel

    value, derivative = kernel(name, dim=2)
    for h in (0.1, 1.7):
        total = quad(lambda r: 2 * np.pi * r * value(r, h), 0, 2 * h, points=[h], epsabs=1e-14, epsrel=1e-13)[0]
        assert abs(total - 1.0) < 1e-12
        # dW/dr is the radial derivative of W
        r = np.linspace(0.05, 1.95, 7) * h
        step = 1e-6 * h
        assert np.allclose(derivative(r, h), (value(r + step, h) - value(r - step, h)) / (2 * step), rtol=1e-7, atol=1e-9 / h**3)


def _geometry(n=16, jitter=0.0, name="sph-wb"):
    case = cases.get_case("lake-at-rest-2d")
    op, grid = _bound(name, case, n, jitter=jitter, seed=2)
    return op, grid, case


def test_lattice_sums_are_symmetric():
    """On lattice particles ``C_i = sum_j w_j grad W_ij = 0`` to round-off and ``B_i`` is a
    multiple of the identity (the lattice's symmetries), the conditions of the balance."""
    op, grid, _ = _geometry()
    geo = op.geometry
    scale = np.max(geo.abs_sum)
    assert np.max(np.abs(geo.C)) < 1e-13 * scale
    assert np.max(np.abs(geo.B[0, 1])) < 1e-13 and np.max(np.abs(geo.B[1, 0])) < 1e-13
    assert np.max(np.abs(geo.B[0, 0] - geo.B[1, 1])) < 1e-13
    assert abs(geo.B[0, 0, 0] - 1.0) > 1e-3  # Wendland at h = dx: B != 1, the naive sums' error


def test_pair_fluxes_are_antisymmetric():
    """``G(Phi_b, Phi_a; -n) = -G(Phi_a, Phi_b; n)``: what makes the pair sums conservative."""
    op, grid, _ = _geometry()
    geo = op.geometry
    rng = np.random.default_rng(5)
    h, u, v = 0.1 + rng.random(grid.x.size), rng.standard_normal(grid.x.size), rng.standard_normal(grid.x.size)
    forward = geo.pair_fluxes(op.flux, h, u, v, 9.81)
    backward = geo.pair_fluxes(op.flux, h, u, v, 9.81, geo.b, geo.a, -geo.normal)
    assert np.allclose(forward[0], -backward[0], rtol=1e-14, atol=1e-14)
    assert np.allclose(forward[1], -backward[1], rtol=1e-14, atol=1e-14)


def _lake_steps(op, grid, z, free_surface=1.0, steps=30):
    h, q = free_surface - z, np.zeros((2, grid.x.size))
    for _ in range(steps):
        fill_wall_ghosts_2d(h, q, z, grid)
        dt = 0.5 * op.max_dt(h, q, z)
        dh, dq = op.rhs(h, q, z)
        h[grid.interior] += dt * dh
        q[:, grid.interior] += dt * dq
    return h, q


def test_sph_wb_2d_lake_at_rest_on_a_rough_random_bed():
    op, grid, _ = _geometry(20)
    z = 0.5 * np.random.default_rng(7).random(grid.x.size)
    _, q = _lake_steps(op, grid, z)
    assert np.max(np.abs(q)) < 1e-12


def test_one_scalar_average_cannot_balance_two_components():
    """The derivation's point: on a bed without symmetry the two components' balancing averages
    differ; taking the x one for both leaves the y momentum far from rest."""
    op, grid, case = _geometry(20)
    z = 0.5 * np.random.default_rng(7).random(grid.x.size)
    h, q = 1.0 - z, np.zeros((2, grid.x.size))
    fill_wall_ghosts_2d(h, q, z, grid)
    balanced = op.x_bar(np.ones(op.pairs), np.ones(grid.interior.size))  # shape check on a flat lake
    assert balanced.shape == (2, grid.interior.size)
    _, dq = op.rhs(h, q, z)
    original = op.x_bar
    op.x_bar = lambda x_pair, x_i: np.broadcast_to(original(x_pair, x_i)[0], (2, x_i.size))
    try:
        _, dq_scalar = op.rhs(h, q, z)
    finally:
        op.x_bar = original
    assert np.max(np.abs(dq)) < 1e-12
    assert np.max(np.abs(dq_scalar[1])) > 1e-3


def test_naive_sph_2d_is_visibly_not_at_rest():
    result = runner.run(cases.get_case("lake-at-rest-2d"), registry.make_solver("sph-naive"), 16)
    assert np.max(np.hypot(*result.q)) > 1e-6 and result.status == "unconverged"


def test_sph_wb_2d_keeps_the_bump_lake_at_rest():
    result = runner.run(cases.get_case("lake-at-rest-2d"), registry.make_solver("sph-wb"), 16)
    assert result.status == "ok" and np.max(np.hypot(*result.q)) < 1e-12


def test_renormalised_gradient_is_exact_for_linear_fields_on_jittered_particles():
    op, grid, case = _geometry(12, jitter=0.3, name="sph-renormalised")
    geo = op.geometry
    f = 0.3 * grid.x - 0.7 * grid.y + 2.0
    gradient = np.einsum("pkl,lp->kp", op.inverse_t, geo.vector_sum(f[geo.b] - f[geo.a], symmetric=False))
    assert np.max(np.abs(gradient[0] - 0.3)) < 1e-12 and np.max(np.abs(gradient[1] + 0.7)) < 1e-12
    # and a constant state does not move
    h, q = np.full(grid.x.size, 0.4), np.zeros((2, grid.x.size))
    dh, dq = op.rhs(h, q, np.zeros_like(h))
    assert np.max(np.abs(dh)) < 1e-13 and np.max(np.abs(dq)) < 1e-13


@pytest.mark.parametrize("name", ["sph-naive", "sph-wb"])
def test_conservative_sph_2d_conserves_mass(name):
    result = runner.run(cases.get_case("thacker-2d"), registry.make_solver(name), 16)
    assert result.status == "ok"
    assert abs(result.mass_final - result.mass_initial) < 1e-13 * result.mass_initial


@pytest.mark.parametrize("name", ["sph-naive", "sph-renormalised", "sph-wb"])
def test_sph_2d_depth_error_falls_on_radial_thacker(name):
    case = dataclasses.replace(cases.get_case("thacker-2d"), periods=0.5)
    errors = [runner.run(case, registry.make_solver(name), n).errors()["h"]["L1"] for n in (12, 24)]
    assert errors[1] < 0.8 * errors[0]


# --- backends ---------------------------------------------------------------------------------
SOLVERS_2D = [("hydrostatic-upwind", {}), ("hydrostatic-upwind", {"shoreline": "wet-side"}), ("sph-naive", {}),
              ("sph-renormalised", {}), ("sph-renormalised", {"jitter": 0.2, "seed": 1}), ("sph-wb", {}),
              ("sph-wb", {"shoreline": "wet-side"}), ("sph-naive", {"jitter": 0.2, "seed": 1}),
              # the other flux of every kernel (the flux code is each kernel's literal)
              ("hydrostatic-upwind", {"flux": "rusanov"}), ("sph-naive", {"flux": "rusanov"}),
              ("sph-renormalised", {"flux": "rusanov"}), ("sph-wb", {"flux": "rusanov"})]
CASES_2D = ["lake-at-rest-2d", "lake-at-rest-2d-emerged", "dam-break-wet-2d", "thacker-2d"]


@pytest.mark.parametrize("name, params", SOLVERS_2D, ids=lambda v: v if isinstance(v, str) else ",".join(map(str, v.values())))
def test_2d_backends_are_bit_identical(name, params):
    """The compiled kernels repeat the numpy operators operation for operation (compiled2d)."""
    for case_name in CASES_2D:
        case = dataclasses.replace(cases.get_case(case_name), t_end=0.25) if case_name != "thacker-2d" \
            else dataclasses.replace(cases.get_case(case_name), periods=0.25)
        reference = runner.run(case, registry.make_solver(name, {**params, "backend": "numpy"}), 14)
        compiled = runner.run(case, registry.make_solver(name, {**params, "backend": "numba"}), 14)
        assert compiled.steps == reference.steps and compiled.status == reference.status
        assert np.array_equal(compiled.h, reference.h) and np.array_equal(compiled.q, reference.q), case_name


@pytest.mark.parametrize("shoreline", ["as-written", "wet-side"])
def test_sph_wb_2d_keeps_the_drying_shoreline_non_negative(shoreline):
    """Thacker's drying front: without the emptying time and with water carried by ties, depths
    went to -1e-85 .. -1e-54 (sph2d's docstring); now the run ends ok and conserves mass."""
    result = runner.run(cases.get_case("thacker-2d"), registry.make_solver("sph-wb", {"shoreline": shoreline}), 50)
    assert result.status == "ok", result.message
    assert np.min(result.h) >= 0
    assert abs(result.mass_final - result.mass_initial) < 1e-13 * result.mass_initial


@pytest.mark.parametrize("n", [20, 64])
def test_planar_thacker_agrees_with_swashes(n):
    """SWASHES prints the planar surface at t = 3 periods, ~7 significant digits (its time is a
    few 1e-9 s off whole periods, so its velocities are to ~1e-7)."""
    data = _swashes(2, 1, 1, 2, n, n)
    x, y, h_swashes, qx_swashes, qy_swashes = data[:, 0], data[:, 1], data[:, 2], data[:, 9], data[:, 10]
    case = cases.get_case("thacker-planar-2d")
    h, qx, qy = case.exact(x, y, 3 * case.period)
    assert np.allclose(h, h_swashes, rtol=1e-6, atol=1e-7)
    assert np.allclose(qx, qx_swashes, rtol=1e-5, atol=1e-7) and np.allclose(qy, qy_swashes, rtol=1e-5, atol=1e-7)


def test_planar_thacker_solves_the_equations():
    """Centred differences of the exact solution in space and time at wet points: second order."""
    case = cases.get_case("thacker-planar-2d")
    rng = np.random.default_rng(4)
    t, e, g = 1.3, 1e-4, case.g
    omega_t = 2 * np.pi * t / case.period
    centre = np.array([2.0 + 0.5 * np.cos(omega_t), 2.0 + 0.5 * np.sin(omega_t)])
    r, theta = 0.8 * np.sqrt(rng.random(40)), 2 * np.pi * rng.random(40)
    x, y = centre[0] + r * np.cos(theta), centre[1] + r * np.sin(theta)

    def f(x, y, t):
        h, qx, qy = case.exact(x, y, t)
        return h, qx, qy, case.topography(x, y)

    h, qx, qy, z = f(x, y, t)
    d = lambda k, plus, minus: (plus[k] - minus[k]) / (2 * e)  # noqa: E731
    px, mx, py, my = f(x + e, y, t), f(x - e, y, t), f(x, y + e, t), f(x, y - e, t)
    pt, mt = f(x, y, t + e), f(x, y, t - e)
    flux = lambda s, a, b: s[a] * s[b] / s[0]  # noqa: E731
    mass = d(0, pt, mt) + d(1, px, mx) + d(2, py, my)
    mom_x = (d(1, pt, mt) + (flux(px, 1, 1) + 0.5 * g * px[0] ** 2 - flux(mx, 1, 1) - 0.5 * g * mx[0] ** 2) / (2 * e)
             + (flux(py, 1, 2) - flux(my, 1, 2)) / (2 * e) + g * h * d(3, px, mx))
    mom_y = (d(2, pt, mt) + (flux(px, 1, 2) - flux(mx, 1, 2)) / (2 * e)
             + (flux(py, 2, 2) + 0.5 * g * py[0] ** 2 - flux(my, 2, 2) - 0.5 * g * my[0] ** 2) / (2 * e) + g * h * d(3, py, my))
    scale = g * np.max(h) * 0.1
    assert max(np.max(np.abs(mass)), np.max(np.abs(mom_x)), np.max(np.abs(mom_y))) < 1e-6 * scale


# --- 2D shorelines --------------------------------------------------------------------------
def test_the_shoreline_circle_of_a_sampled_disc():
    """A disc of water of radius 1 about (2.3, 1.8) on a 200^2 lattice of [0, 4]^2: its circle
    (centroid, radius of the disc of the wet area) is the disc's to well within a spacing. The
    lattice points inside a circle of N^{1/2} spacings' radius number pi R^2 / dx^2 + O((R /
    dx)^{2/3}) (the Gauss circle problem), an area error of ~14 dx^2 here, so the radius is off by
    ~14 dx^2 / (2 pi R) ~ 0.04 dx; the centroid by a few dx^2 / R."""
    n, centre = 200, np.array([2.3, 1.8])
    x, y, w = lattice_points(((0.0, 4.0), (0.0, 4.0)), n)
    h = np.maximum(1.0 - (x - centre[0]) ** 2 - (y - centre[1]) ** 2, 0.0)
    x_c, y_c, r = metrics.shoreline_circle(x, y, w, h, 0.0)
    dx = 4.0 / n
    assert abs(r - 1.0) < 0.25 * dx and np.hypot(x_c - centre[0], y_c - centre[1]) < 0.25 * dx
    assert np.isnan(metrics.shoreline_circle(x, y, w, np.zeros_like(h), 0.0)[2])  # nothing wet


@settings(max_examples=30)
@given(st.floats(-0.3, 0.3), st.floats(-0.3, 0.3), st.floats(0.5, 1.5), st.floats(0.5, 1.5))
def test_the_shoreline_distance_of_circles_is_their_hausdorff_distance(dx, dy, r_a, r_b):
    """Brute force: the largest distance from a point of one circle to the other circle (|p - c| -
    r), both ways, on 20 000 points each: equal to |c_a - c_b| + |r_a - r_b| when each centre
    lies inside the other circle (sampling: the farthest point is missed by at most r (pi /
    20000)^2 / 2 ~ 1e-8)."""
    a, b = (0.0, 0.0, r_a), (dx, dy, r_b)
    theta = np.linspace(0.0, 2 * np.pi, 20000, endpoint=False)

    def farthest(c, d):
        px, py = c[0] + c[2] * np.cos(theta), c[1] + c[2] * np.sin(theta)
        return np.max(np.abs(np.hypot(px - d[0], py - d[1]) - d[2]))

    assert abs(metrics.shoreline_distance(a, b) - max(farthest(a, b), farthest(b, a))) < 1e-7


@pytest.mark.parametrize("name", ["thacker-2d", "thacker-planar-2d"])
def test_the_exact_2d_shorelines_are_where_the_depth_vanishes(name):
    case = cases.get_case(name)
    angles = np.linspace(0.0, 2 * np.pi, 7, endpoint=False)
    for t in np.linspace(0.0, 1.5 * case.period, 7):
        x_c, y_c, r = case.shorelines(t)
        for scale, wet in ((1 - 1e-9, True), (1 + 1e-9, False)):
            h = case.exact(x_c + scale * r * np.cos(angles), y_c + scale * r * np.sin(angles), t)[0]
            assert np.all(h > 0) if wet else np.all(h == 0)


@pytest.mark.parametrize("name", ["hydrostatic-upwind", "sph-wb"])
def test_2d_runs_follow_the_moving_shoreline(name):
    """The runner records the wet region's circle 24 times a period; its distance to the exact
    circle over the run (shoreline_trajectory_error) falls with n, as the depth error does."""
    case = dataclasses.replace(cases.get_case("thacker-planar-2d"), periods=0.5)
    errors = []
    for n in (16, 32):
        result = runner.run(case, registry.make_solver(name), n)
        history = result.shoreline_history
        assert history.shape == (13, 4) and result.status == "ok"
        errors.append(metrics.shoreline_trajectory_error(history, case.shorelines))
    assert errors[1] < 0.8 * errors[0]


# --- the rotated dam break --------------------------------------------------------------------
def test_rotated_dam_break_is_stokers_across_the_diagonal_outside_the_window():
    """Along the diagonal from (0, 0) to (L, L), which crosses the dam at right angles, the
    exact solution is the 1D one at the distance s from the dam (to round-off: s is computed back
    from x + y); qx = qy = q_s / sqrt(2); NaN within 2 s_max t of the corners (0, L) and (L, 0),
    nowhere else."""
    from swbench.reference import dambreak

    case = cases.get_case("dam-break-wet-2d-rotated")
    t, s = 6.0, np.linspace(-6.0, 6.0, 241)
    x = y = 5.0 + s / np.sqrt(2.0)  # the diagonal from (0, 0) to (L, L), s its arc length from the dam
    h, qx, qy = case.exact(x, y, t)
    h_1d, q_1d = dambreak.stoker(s, t, case.h_left, case.h_right, 0.0)
    assert np.allclose(h, h_1d, rtol=1e-13, atol=0) and np.allclose(qx, q_1d / np.sqrt(2), rtol=1e-13, atol=0)
    assert np.array_equal(qx, qy)
    radius = case.window_radius(t)
    assert np.isclose(radius, 2 * dambreak.largest_speed(case.h_left, case.h_right) * t)
    corner = case.exact(np.array([0.5 * radius, 10.0]), np.array([10.0, 0.5 * radius]), t)[0]
    assert np.all(np.isnan(corner))
    rng = np.random.default_rng(3)
    px, py = 10 * rng.random(2000), 10 * rng.random(2000)
    near = (np.hypot(px, py - 10) < radius) | (np.hypot(px - 10, py) < radius)
    assert np.array_equal(np.isnan(case.exact(px, py, t)[0]), near)


def test_largest_speed_bounds_every_characteristic_of_stoker():
    """|u| + c sampled finely over Stoker's self-similar solution never exceeds largest_speed and
    reaches it (the fan's end) to the sampling's resolution."""
    from swbench.reference import dambreak

    for h_left, h_right in ((0.005, 0.001), (1.0, 0.1), (2.0, 1.9)):
        xi = np.linspace(-3.0, 3.0, 200001) * np.sqrt(9.81 * h_left)
        h, q = dambreak.stoker(xi, 1.0, h_left, h_right, 0.0)
        speeds = np.abs(q / h) + np.sqrt(9.81 * h)
        bound = dambreak.largest_speed(h_left, h_right)
        assert np.max(speeds) <= bound * (1 + 1e-12) and np.max(speeds) > bound * (1 - 1e-3)


def test_fv_converges_on_the_rotated_dam_break_in_its_window():
    """A wrong window (walls' disturbances inside it) would stall the error; the first-order
    scheme's L1(h) over the window falls with n as on the aligned dam break."""
    case = cases.get_case("dam-break-wet-2d-rotated")
    errors = []
    for n in (32, 64):
        result = runner.run(case, registry.make_solver("hydrostatic-upwind"), n)
        assert result.status == "ok" and 0.6 < result.known.mean() < 0.95
        errors.append(result.errors()["h"]["L1"])
    assert np.log2(errors[0] / errors[1]) > 0.5


def test_a_run_with_no_point_where_the_exact_solution_is_known_has_no_error(monkeypatch):
    """The errors are taken where the exact solution is known; where it is known nowhere (here
    the rotated dam break's window planted over the whole basin) they are NaN, which no rule
    passes, never a flattering 0."""
    from swbench import matrix
    from swbench.matrix import RunSpec

    monkeypatch.setattr(cases.DamBreakRotated2D, "window_radius", lambda self, t: 100.0)
    case = dataclasses.replace(cases.get_case("dam-break-wet-2d-rotated"), t_end=0.5)
    result = runner.run(case, registry.make_solver("hydrostatic-upwind"), 8)
    assert not result.known.any()
    assert all(np.isnan(v) for norms in result.errors().values() for v in norms.values())
    record, _ = matrix.execute_run(RunSpec("fv", "hydrostatic-upwind", {}, "dam-break-wet-2d-rotated", 8, {"max_steps": 5}))
    assert np.isnan(record["error_h_L1"]) and np.isnan(record["error_unweighted_h"])


def _numpy_largest_speed(inner, u, v, c):
    """``_stable_dt``'s speed as the numpy operators take it: ``np.max(np.hypot(u, v) + c)``."""
    return float(np.max(np.hypot(u, v)[inner] + c[inner]))


_SPEEDS = st.one_of(st.floats(-1e3, 1e3), st.floats(-1e-150, 1e-150), st.floats(-1e300, 1e300),
                    st.sampled_from([0.0, -0.0, 1.0, -1.0, 1.34e154, -2e154, np.inf, -np.inf, np.nan, 5e-324]))


@settings(max_examples=300, deadline=None)
@given(st.lists(st.tuples(_SPEEDS, _SPEEDS, st.one_of(st.floats(0, 1e3), st.sampled_from([0.0, 1e300, np.inf, np.nan]))),
                min_size=1, max_size=40), st.data())
def test_the_compiled_largest_speed_is_numpy_s_hypot_maximum_bit_for_bit(points, data):
    # it takes hypot only where a vectorised estimate says the maximum can be (its docstring's
    # bound): ties, near ties, under- and overflowing squares, infinities and NaN give numpy's bits
    from swbench.solvers.sph import compiled2d

    u, v, c = (np.array(column, dtype=float) for column in zip(*points))
    if data.draw(st.booleans()):  # near ties: copies of one point's speed a few ulps apart
        k = data.draw(st.integers(0, u.size - 1))
        u = np.where(np.arange(u.size) % 2 == 0, np.nextafter(u[k], np.inf), u)
        v[:] = v[k]
    inner = np.array(sorted(set(data.draw(st.lists(st.integers(0, u.size - 1), min_size=1)))), dtype=np.int64)
    with np.errstate(all="ignore"):
        expected = _numpy_largest_speed(inner, u, v, c)
    got = compiled2d._largest_speed(inner, u, v, c, np.empty(u.size))
    assert (np.isnan(got) and np.isnan(expected)) or (got == expected and np.signbit(got) == np.signbit(expected)), \
        (got, expected)


def test_the_largest_speed_survives_an_estimate_that_orders_two_points_the_other_way():
    # sqrt(u^2 + v^2) puts a above b and hypot b above a (found by search): the largest is b's,
    # which only the slack of the estimate's threshold keeps among the points taken exactly
    from swbench.solvers.sph import compiled2d

    u = np.array([float.fromhex("0x1.ac51433ebe8f8p+0"), float.fromhex("0x1.ac51433ebe8f9p+0")])
    v = np.array([float.fromhex("-0x1.4a6ee15c84375p+0"), float.fromhex("-0x1.4a6ee15c84374p+0")])
    c = np.zeros(2)
    assert np.sqrt(u[0] ** 2 + v[0] ** 2) > np.sqrt(u[1] ** 2 + v[1] ** 2) and np.hypot(u[1], v[1]) > np.hypot(u[0], v[0])
    inner = np.arange(2, dtype=np.int64)
    assert compiled2d._largest_speed(inner, u, v, c, np.empty(2)) == _numpy_largest_speed(inner, u, v, c)


@settings(max_examples=25, deadline=None)
@given(st.integers(0, 2**32 - 1), st.floats(1e-6, 1.0), st.sampled_from(["plain", "dry", "nan"]))
def test_the_compiled_2d_step_operations_are_the_numpy_forms_bit_for_bit(seed, dt, kind):
    # the runner's 2D loop updates, averages and checks through swbench.stepping2d; the numpy
    # forms (runner._PointOps) are the reference, and every verdict hangs on these numbers
    grid = _grid(n=7)
    rng = np.random.default_rng(seed)
    size, inner = grid.x.size, grid.interior.size
    h, h2 = rng.uniform(0.0, 2.0, size), rng.uniform(0.0, 2.0, size)
    q, q2 = rng.normal(size=(2, size)), rng.normal(size=(2, size))
    dh, dq = rng.normal(size=inner), rng.normal(size=(2, inner))
    if kind == "dry":
        h[rng.integers(0, size, 5)] = 0.0
        dh[rng.integers(0, inner, 5)] = -1e3
    elif kind == "nan":
        q[1, grid.interior[rng.integers(0, inner)]] = np.nan
    compiled, reference = runner._CompiledPointOps(grid), runner._PointOps(grid)

    def same(a, b):
        assert np.array_equal(np.asarray(a), np.asarray(b), equal_nan=True)

    for got, want in zip(compiled.updated(h, q, dh, dq, dt), reference.updated(h, q, dh, dq, dt)):
        same(got, want)
    for got, want in zip(compiled.average(h, q, h2, q2), reference.average(h, q, h2, q2)):
        same(got, want)
    same(compiled.smallest_depth(h), reference.smallest_depth(h))
    for got, want in zip(compiled.summary(h, q), reference.summary(h, q)):
        same(got, want)
    same(compiled.largest_rate(dq), reference.largest_rate(dq))


@pytest.mark.parametrize("integrator", ["euler", "ssp-rk2"])
@pytest.mark.parametrize("name", ["hydrostatic-upwind", "sph-wb"])
def test_the_2d_loop_s_buffers_give_the_numpy_loop_s_run_bit_for_bit(name, integrator, monkeypatch):
    # the compiled ops hand out a ring of four states and a rates pair per stage; an SSP-RK2 step
    # holds three states and the first stage's rates (its residual) while it makes the rest, so a
    # buffer handed out too soon would change the run: the numpy ops allocate every array anew
    from swbench import stepping

    case, solver = cases.get_case("thacker-2d"), registry.make_solver(name)
    settings = runner.RunSettings(max_steps=40, integrator=integrator)
    compiled = runner.run(case, solver, 16, settings)
    monkeypatch.setattr(stepping, "AVAILABLE", False)
    reference = runner.run(case, solver, 16, settings)
    assert compiled.steps == reference.steps == 40 and compiled.status == reference.status
    assert np.array_equal(compiled.h, reference.h) and np.array_equal(compiled.q, reference.q)
    assert compiled.steady_residual == reference.steady_residual


def test_the_2d_lake_figure_gives_each_run_its_own_time_and_status():
    """A run stopped early (here by max_steps: unconverged at t < 1 s) is drawn with the time it
    reached and its status, not under a title claiming the lakes' end time for every panel."""
    from swbench import matrix, plots, results

    spec = matrix.parse_spec("""[matrix]
cases = ["lake-at-rest-2d", "lake-at-rest-2d-emerged"]
resolutions = [18]
[[matrix.solver]]
name = "hydrostatic-upwind"
[[matrix.solver]]
name = "sph-wb"
run = { max_steps = 20 }
""", "<test>")
    records, profiles, _ = matrix.execute(spec, None, 1)
    ds, profile_set = matrix.dataset(records, spec), results.profiles_dataset(records, profiles)
    with plots.style():
        fig = plots.lake_at_rest_2d(ds, profile_set)
    try:
        shown = sorted(text.get_text() for ax in fig.axes for text in ax.texts)
        expected = sorted(
            f"t = {float(ds.t_final.sel(solver=s, case=c, n=18)):.3g} s"
            + ("" if str(ds.status.sel(solver=s, case=c, n=18).values) == "ok"
               else f", {ds.status.sel(solver=s, case=c, n=18).values}")
            for s in ("hydrostatic-upwind", "sph-wb") for c in spec.cases)
        assert shown == expected
        assert any(", unconverged" in text for text in shown) and "after t =" not in fig.get_suptitle()
    finally:
        import matplotlib.pyplot as plt

        plt.close(fig)


def test_jittered_2d_sph_wb_is_balanced_at_rest_through_ill_conditioned_averages():
    """On jittered particles (C_i != 0) the per-component Xbar_i still solves the immersed lake's
    balance wherever its denominator does not vanish (the bump's bed is nowhere flat): the rates
    at rest are round-off, amplified by averages far from any fraction X in [0, 1] where the bed
    is nearly flat. The 2D matrix's divergence of this scheme is that ill-conditioning growing,
    not a balance the scheme lacks."""
    case = cases.get_case("lake-at-rest-2d")
    solver = registry.make_solver("sph-wb", {"jitter": 0.2, "backend": "numpy"})
    grid = runner._discretise(case, solver, 50)
    z = np.asarray(case.topography(*grid.coordinates), float)
    h, q = runner._state(case.initial(*grid.coordinates))
    runner._ghost_filler(case, grid)(h, q, z)
    op = solver.bind(grid, case.g)
    dh, dq = op.rhs(h, q, z)
    _, fraction, _, _, x_pair, _ = op._pairs(h, q, z)
    x_bar = op.x_bar(x_pair, fraction[op.geometry.inner])
    assert np.max(np.abs(dh)) == 0.0 and np.max(np.abs(dq)) < 1e-9  # measured 2.4e-12
    assert np.max(np.abs(x_bar)) > 1e8  # measured 1.4e10
    naive = registry.make_solver("sph-naive", {"jitter": 0.2, "backend": "numpy"}).bind(grid, case.g)
    assert np.max(np.abs(naive.rhs(h, q, z)[1])) > 1e-3  # an unbalanced scheme on the same particles


# --- films on dry banks ----------------------------------------------------------------------
@pytest.mark.slow
def test_fv_2d_thacker_steps_grow_like_n_not_with_its_films():
    """With ``q / h`` above 1e-12 m the films on Thacker's dry bank moved at up to 11 m/s and set
    the step: 867, 4190, 7417 steps at n = 50, 100, 200 (a factor 4.8 from 50 to 100). Each
    velocity desingularised, the step is the water's: a doubling of n at most doubles the steps
    (the wave bound of the same water on half the cells), with a tenth for the shoreline's cells."""
    case = cases.get_case("thacker-2d")
    steps = [runner.run(case, registry.make_solver("hydrostatic-upwind"), n).steps for n in (50, 100, 200)]
    assert all(fine <= 2.2 * coarse for coarse, fine in zip(steps, steps[1:])), steps


def test_films_are_the_points_no_deeper_than_the_wet_threshold():
    h = np.array([0.5, 1e-3, 1e-9, 0.0, 0.2])
    q = np.array([0.1, 0.0, 0.3, 0.05, -0.2])
    w = np.array([1.0, 1.0, 2.0, 1.0, 1.0])
    fraction, largest = metrics.dry_films(h, q, w, 1e-3)
    assert fraction == (1e-3 + 2e-9) / (0.5 + 1e-3 + 2e-9 + 0.2) and largest == 0.3
    fraction, largest = metrics.dry_films(h[[0, 4]], np.stack([q[[0, 4]], q[[0, 4]]]), w[[0, 4]], 1e-3)
    assert (fraction, largest) == (0.0, 0.0)  # no film: none of the water, no discharge


def test_the_sph_wb_film_on_the_emerged_lake_s_dry_crest_is_measured():
    """2D sph-wb as written on the emerged lake (n = 50): a particle a few ulps deep on the dry
    crest carries |q| ~ 1e-2 m2/s, half the water's largest (its speed ~1e14 m/s, which the speed
    bound, applying to wet water, does not see); the record's film diagnostic names it, while the
    films hold a negligible part of the water."""
    case = cases.get_case("lake-at-rest-2d-emerged")
    result = runner.run(case, registry.make_solver("sph-wb"), 50, runner.RunSettings(max_steps=2000))
    assert result.status != "diverged"
    fraction, largest = metrics.dry_films(result.h, result.q, result.w, case.wet_threshold)
    film = result.h <= case.wet_threshold
    at = np.flatnonzero(film)[np.argmax(metrics.magnitude(result.q[:, film]))]
    assert largest > 1e-3 and result.h[at] < 1e-12 and fraction < 1e-6
    assert largest > 0.2 * metrics.well_balance_residual(result.q)  # the lake's residual is not only water's
