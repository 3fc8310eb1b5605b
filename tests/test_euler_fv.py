"""The Euler finite volumes with gravity: the well-balanced scheme keeps both equilibrium
families to round-off over 10^4 steps, the unbalanced one does not; Sod's tube converges."""

import numpy as np
import pytest

from swbench.jit import DEFAULT_BACKEND
from swbench.reference import euler
from swbench.solvers.euler_fv.operators import EulerGravityFV, hllc, step_ssp_rk2

GAMMA = 1.4
POTENTIALS = {"linear": lambda x: x, "cosine": lambda x: -np.cos(2 * np.pi * x) / (2 * np.pi)}


def _equilibrium(family, phi, x):
    if family == "isothermal":
        return euler.isothermal(phi(x))
    return euler.polytropic(phi(x), gamma_poly=1.2, kappa=1.0, rho0=1.0)


def _run(op, U, steps, cfl=0.5):
    for _ in range(steps):
        U = step_ssp_rk2(op, U, cfl * op.max_dt(U))
    return U


@pytest.mark.parametrize("family", ["isothermal", "polytropic"])
@pytest.mark.parametrize("potential", ["linear", "cosine"])
@pytest.mark.parametrize("n", [32, pytest.param(100, marks=pytest.mark.slow)])
def test_the_well_balanced_scheme_keeps_the_atmosphere_at_rest_to_round_off(family, potential, n):
    phi = POTENTIALS[potential]
    # the compiled backend: the numpy form's numbers (tests/test_euler_backends.py), faster
    op = EulerGravityFV(0.0, 1.0, n, phi, GAMMA, True, family, 1.2, DEFAULT_BACKEND)
    rho, p = _equilibrium(family, phi, op.centres)
    U0 = np.array([rho, np.zeros(n), p / (GAMMA - 1)])
    U = _run(op, U0, 10_000)
    # round-off: each step's update of a state of size 1 is a few ulps; 10^4 steps of them,
    # not growing (the equilibrium is stable), stay far below 1e-12
    assert np.max(np.abs(U[1])) < 1e-12 and np.max(np.abs(U[0] - U0[0])) < 1e-12


@pytest.mark.parametrize("family", ["isothermal", "polytropic"])
def test_the_unbalanced_scheme_sets_the_atmosphere_moving(family):
    phi = POTENTIALS["linear"]
    op = EulerGravityFV(0.0, 1.0, 100, phi, GAMMA, False, family, 1.2)
    rho, p = _equilibrium(family, phi, op.centres)
    U = _run(op, np.array([rho, np.zeros(100), p / (GAMMA - 1)]), 2_000)
    assert np.max(np.abs(U[1])) > 1e-6


def test_the_wrong_family_is_not_balanced():
    """The isothermal reconstruction is exact for isothermal atmospheres only: a polytrope moves."""
    phi = POTENTIALS["linear"]
    op = EulerGravityFV(0.0, 1.0, 100, phi, GAMMA, True, "isothermal")
    rho, p = _equilibrium("polytropic", phi, op.centres)
    U = _run(op, np.array([rho, np.zeros(100), p / (GAMMA - 1)]), 2_000)
    assert np.max(np.abs(U[1])) > 1e-8


def test_hllc_of_equal_states_is_the_physical_flux():
    rho, u, p = np.array([1.0, 0.3]), np.array([0.2, -1.5]), np.array([1.0, 2.0])
    f = hllc((rho, u, p), (rho, u, p), GAMMA)
    E = p / (GAMMA - 1) + 0.5 * rho * u * u
    assert np.allclose(f, [rho * u, rho * u * u + p, (E + p) * u], rtol=1e-15, atol=1e-15)


def test_sod_converges_to_the_exact_solution():
    """First order through a shock and a contact: the L1 density error falls at an order between
    1/2 (the contact's smearing over sqrt(n) cells) and 1."""
    left, right = (1.0, 0.0, 1.0), (0.125, 0.0, 0.1)
    errors = []
    for n in (100, 200, 400):
        op = EulerGravityFV(0.0, 1.0, n, lambda x: 0.0 * x, GAMMA, True)
        x = op.centres
        U = euler.conserved(*euler.riemann(x, 0.0, left, right), GAMMA)
        U, t = np.array(U), 0.0
        while t < 0.2 - 1e-14:
            dt = min(0.5 * op.max_dt(U), 0.2 - t)
            U, t = step_ssp_rk2(op, U, dt), t + dt
        exact = euler.riemann(x, 0.2, left, right)[0]
        errors.append(np.sum(np.abs(U[0] - exact)) * op.dx)
    orders = np.log2(np.array(errors[:-1]) / np.array(errors[1:]))
    assert np.all((orders > 0.5) & (orders < 1.05)), (errors, orders)
