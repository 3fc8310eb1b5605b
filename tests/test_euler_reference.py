"""The Euler references: Toro's exact Riemann solutions against his tables and the jump and fan
relations, the hydrostatic equilibria against the balance they solve."""

import math

import numpy as np
import pytest

from swbench.errors import InputError
from swbench.reference import euler

#: Toro (2009) Table 4.1 (initial data: rho, u, p left and right) and Table 4.3 (p*, u*, rho*_L,
#: rho*_R, printed to 5-6 significant digits)
TORO = [
    ((1.0, 0.0, 1.0), (0.125, 0.0, 0.1), (0.30313, 0.92745, 0.42632, 0.26557)),
    ((1.0, -2.0, 0.4), (1.0, 2.0, 0.4), (0.00189, 0.0, 0.02185, 0.02185)),
    ((1.0, 0.0, 1000.0), (1.0, 0.0, 0.01), (460.894, 19.5975, 0.57506, 5.99924)),
    ((1.0, 0.0, 0.01), (1.0, 0.0, 100.0), (46.0950, -6.19633, 5.99242, 0.57511)),
    ((5.99924, 19.5975, 460.894), (5.99242, -6.19633, 46.0950), (1691.64, 8.68975, 14.2823, 31.0426)),
]


def _printed(value, digits):
    """A unit in the last printed digit of ``value`` (its ``digits`` significant ones): the table
    rounds or truncates (test 5's p* = 1691.6470 is printed 1691.64)."""
    return 10.0 ** (math.floor(math.log10(abs(value))) - digits + 1)


@pytest.mark.parametrize("left, right, table", TORO, ids=[f"toro-{k + 1}" for k in range(len(TORO))])
def test_star_states_are_toros_to_the_printed_digits(left, right, table):
    p_star, u_star = euler.star_state(left, right)
    t = 0.01
    x = np.array([0.5 + (u_star - 1e-9) * t, 0.5 + (u_star + 1e-9) * t])
    rho, u, p = euler.riemann(x, t, left, right)
    for got, want in zip((p_star, u_star, rho[0], rho[1]), table):
        digits = len(f"{abs(want):.6g}".replace(".", "").lstrip("0")) or 1
        # Toro's program stops its Newton iteration at a relative change of 1e-6 in p (TOLPRE,
        # his section 4.9): his printed digits are within ten times that of the exact root
        # (test 5's u* = 8.689774 is printed 8.68975)
        assert abs(got - want) <= (max(_printed(want, digits), 1e-5 * abs(want)) if want else 1e-12), (got, want)
    # the root itself: the star velocity from the left and from the right agree to round-off
    gamma = euler.GAMMA
    u_left = left[1] - euler._pressure_function(p_star, left[0], left[2], math.sqrt(gamma * left[2] / left[0]), gamma)
    u_right = right[1] + euler._pressure_function(p_star, right[0], right[2], math.sqrt(gamma * right[2] / right[0]),
                                                  gamma)
    assert abs(u_left - u_right) <= 1e-12 * max(abs(left[1]) + abs(right[1]), math.sqrt(gamma * left[2] / left[0]))


def test_the_shock_of_sod_satisfies_rankine_hugoniot():
    """In the shock's frame the fluxes of mass, momentum and energy are equal on both sides (to
    round-off): the shock speed of eq. 4.59 and the star density of 4.57 agree."""
    gamma, left, right = euler.GAMMA, (1.0, 0.0, 1.0), (0.125, 0.0, 0.1)
    p_star, u_star = euler.star_state(left, right)
    rho_r, u_r, p_r = right
    a_r = math.sqrt(gamma * p_r / rho_r)
    speed = u_r + a_r * math.sqrt((gamma + 1) / (2 * gamma) * p_star / p_r + (gamma - 1) / (2 * gamma))
    t = 0.2
    rho, u, p = euler.riemann(np.array([0.5 + (speed - 1e-9) * t, 0.5 + (speed + 1e-9) * t]), t, left, right)
    w = u - speed
    energy = p / (gamma - 1) + 0.5 * rho * w * w
    for flux in (rho * w, rho * w * w + p, (energy + p) * w):
        assert abs(flux[0] - flux[1]) <= 1e-13 * max(abs(flux[0]), 1.0)


def test_the_rarefaction_fan_keeps_its_riemann_invariant_and_entropy():
    """Across Sod's left fan ``u + 2 a / (gamma - 1)`` and ``p / rho^gamma`` are the left state's."""
    gamma, left, right = euler.GAMMA, (1.0, 0.0, 1.0), (0.125, 0.0, 0.1)
    t = 0.2
    x = 0.5 + np.linspace(-1.18, -0.08, 200) * t  # inside the fan: head -1.183, tail -0.0703
    rho, u, p = euler.riemann(x, t, left, right)
    a = np.sqrt(gamma * p / rho)
    assert np.max(np.abs(u + 2 * a / (gamma - 1) - 2 * math.sqrt(gamma) / (gamma - 1))) < 1e-13
    assert np.max(np.abs(p / rho ** gamma - 1.0)) < 1e-13


def test_vacuum_generating_data_are_refused():
    with pytest.raises(InputError, match="vacuum"):
        euler.star_state((1.0, -10.0, 0.4), (1.0, 10.0, 0.4))


@pytest.mark.parametrize("family", ["isothermal", "polytropic"])
@pytest.mark.parametrize("potential", ["linear", "cosine"])
def test_the_equilibria_balance_pressure_and_gravity(family, potential):
    """``d_x p + rho d_x phi = 0``: the central difference of the exact profiles leaves O(dx^2),
    falling at order 2 under refinement (their closed forms are exact)."""
    phi = {"linear": lambda x: x, "cosine": lambda x: -np.cos(x)}[potential]
    dphi = {"linear": lambda x: np.ones_like(x), "cosine": lambda x: np.sin(x)}[potential]
    # Gamma = 1.2: a profile no central difference takes exactly (Gamma = 2 in a linear
    # potential gives rho linear and p quadratic, which it does)
    state = {"isothermal": euler.isothermal, "polytropic": lambda phi: euler.polytropic(phi, gamma_poly=1.2)}[family]
    residuals = []
    for n in (50, 100, 200, 400):
        x = np.linspace(0.0, 1.0, n + 1)
        rho, p = state(phi(x))
        dx = x[1] - x[0]
        residuals.append(np.max(np.abs((p[2:] - p[:-2]) / (2 * dx) + rho[1:-1] * dphi(x[1:-1]))))
    orders = np.log2(np.array(residuals[:-1]) / np.array(residuals[1:]))
    assert np.all(np.abs(orders - 2.0) < 0.05), orders


def test_the_isothermal_atmosphere_in_a_linear_potential_is_exp_minus_x():
    x = np.linspace(0.0, 1.0, 11)
    rho, p = euler.isothermal(x)
    assert np.array_equal(rho, np.exp(-x)) and np.array_equal(p, np.exp(-x))


def test_a_polytrope_that_would_end_inside_the_domain_is_refused():
    with pytest.raises(InputError, match="the gas would end"):
        euler.polytropic(np.linspace(0.0, 10.0, 5), gamma_poly=2.0, kappa=1.0, rho0=1.0)
