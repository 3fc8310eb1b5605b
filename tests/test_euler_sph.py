"""SPH for Euler with gravity: the pair-wise hydrostatic reconstruction keeps both equilibrium
families at rest to round-off on uniform and irregular particles, conserves mass and total
energy, and is Käppeli & Mishra's FV scheme in the FV limit; naive and renormalised SPH do not
balance."""

import numpy as np
import pytest

from swbench.jit import DEFAULT_BACKEND
from swbench.reference import euler
from swbench.solvers.euler_fv.operators import EulerGravityFV, step_ssp_rk2
from swbench.solvers.euler_sph.operators import EulerSPH

GAMMA = 1.4
LINEAR = (lambda x: x, lambda x: np.ones_like(x))
COSINE = (lambda x: -np.cos(2 * np.pi * x) / (2 * np.pi), lambda x: np.sin(2 * np.pi * x))


def _at_rest(op, family):
    x = op.x[:op.n]
    rho, p = euler.isothermal(op.phi(x)) if family == "isothermal" else euler.polytropic(op.phi(x), gamma_poly=1.2)
    return np.array([rho, np.zeros(op.n), p / (GAMMA - 1)])


def _run(op, U, steps):
    for _ in range(steps):
        U = step_ssp_rk2(op, U, 0.5 * op.max_dt(U))
    return U


@pytest.mark.parametrize("family", ["isothermal", "polytropic"])
@pytest.mark.parametrize("potential", [LINEAR, COSINE], ids=["linear", "cosine"])
@pytest.mark.parametrize("jitter, kernel", [(0.0, "cubic-spline"), (0.0, "wendland"), (0.3, "wendland")])
# n = 100 with the slow tests: the README's command keeps n = 32 of each family, potential and set
@pytest.mark.parametrize("n", [32, pytest.param(100, marks=pytest.mark.slow)])
def test_the_well_balanced_sph_keeps_the_atmosphere_at_rest_to_round_off(family, potential, jitter, kernel, n):
    """10^4 steps; on uniform and on jittered particles (C_i != 0), which the seed's
    shallow-water scheme cannot balance: here each pair balances on its own. (The compiled
    backend: the numpy form's numbers, tests/test_euler_backends.py, in a second where the
    numpy form through the C library's exp takes twenty.)"""
    op = EulerSPH(0.0, 1.0, n, *potential, GAMMA, "well-balanced", family, 1.2, kernel, 1.0 if not jitter else 1.3,
                  jitter, 7, backend=DEFAULT_BACKEND)
    U0 = _at_rest(op, family)
    assert jitter == 0 or np.max(np.abs(op.C)) > 1e-2  # the irregular set really is irregular
    U = _run(op, U0, 10_000)
    assert np.max(np.abs(U[1])) < 1e-12 and np.max(np.abs(U[0] - U0[0])) < 1e-12


@pytest.mark.parametrize("variant", ["naive", "renormalised"])
@pytest.mark.parametrize("jitter", [0.0, 0.3])
def test_naive_and_renormalised_sph_set_the_atmosphere_moving(variant, jitter):
    op = EulerSPH(0.0, 1.0, 100, *LINEAR, GAMMA, variant, "isothermal", 1.4, "wendland", 1.3, jitter, 7)
    U = _run(op, _at_rest(op, "isothermal"), 1_000)
    assert np.max(np.abs(U[1])) > 1e-4


def test_in_the_fv_limit_it_is_the_well_balanced_fv_scheme():
    """Uniform particles, cubic spline, h = dx: every interior rate equals Käppeli & Mishra's
    first-order FV to round-off, on an arbitrary moving state and a non-linear potential."""
    phi, dphi = (lambda x: np.sin(3 * x)), (lambda x: 3 * np.cos(3 * x))
    rng = np.random.default_rng(1)
    rho, u, p = 1 + 0.1 * rng.random(50), 0.1 * rng.random(50), 1 + 0.1 * rng.random(50)
    U = np.array([rho, rho * u, p / (GAMMA - 1) + 0.5 * rho * u * u])
    for family in ("isothermal", "polytropic"):
        sph = EulerSPH(0.0, 1.0, 50, phi, dphi, GAMMA, "well-balanced", family, 1.2).rhs(U)
        fv = EulerGravityFV(0.0, 1.0, 50, phi, GAMMA, True, family, 1.2).rhs(U)
        assert np.max(np.abs(sph[:, 1:-1] - fv[:, 1:-1])) < 1e-12 * np.max(np.abs(fv))


def test_mass_and_total_energy_are_conserved_on_irregular_particles():
    """A perturbed atmosphere in motion between walls: sum w rho and sum w (E + rho phi) stay
    what they were to round-off (module docstring), while the state changes."""
    op = EulerSPH(0.0, 1.0, 80, *COSINE, GAMMA, "well-balanced", "isothermal", 1.4, "wendland", 1.3, 0.3, 3)
    U = _at_rest(op, "isothermal")
    x = op.x[:op.n]
    U[2] += 0.01 * np.exp(-100 * (x - 0.5) ** 2) / (GAMMA - 1)
    w, phi = op.w[:op.n], op.phi(x)
    mass, energy = np.sum(w * U[0]), np.sum(w * (U[2] + U[0] * phi))
    V = _run(op, U, 500)
    assert np.max(np.abs(V[1])) > 1e-6  # it moved: far above round-off
    assert abs(np.sum(w * V[0]) - mass) < 1e-13 * mass
    assert abs(np.sum(w * (V[2] + V[0] * phi)) - energy) < 1e-13 * energy


def test_sod_converges_with_the_well_balanced_sph():
    """First order: the L1 density error falls at an order between 1 (shock, fan) and the
    contact's 1/2, which it approaches from above (measured 0.58, 0.495: 0.45 leaves that room)."""
    left, right = (1.0, 0.0, 1.0), (0.125, 0.0, 0.1)
    errors = []
    for n in (100, 200, 400):
        op = EulerSPH(0.0, 1.0, n, lambda x: 0.0 * x, lambda x: 0.0 * x, GAMMA, "well-balanced", "isothermal",
                      1.4, "wendland", 1.3)
        x = op.x[:op.n]
        U, t = np.array(euler.conserved(*euler.riemann(x, 0.0, left, right), GAMMA)), 0.0
        while t < 0.2 - 1e-14:
            dt = min(0.5 * op.max_dt(U), 0.2 - t)
            U, t = step_ssp_rk2(op, U, dt), t + dt
        errors.append(np.sum(op.w[:op.n] * np.abs(U[0] - euler.riemann(x, 0.2, left, right)[0])))
    orders = np.log2(np.array(errors[:-1]) / np.array(errors[1:]))
    assert np.all((orders > 0.45) & (orders < 1.05)), (errors, orders)
