"""Exact solutions of the 1D dam break on a flat bed: Stoker (wet bed) and Ritter (dry bed).

Water at rest, ``h_left`` for ``x < x_dam`` and ``h_right`` beyond, released at ``t = 0``.
With ``c = sqrt(g h)`` and ``xi = (x - x_dam) / t`` the solution is self-similar
(Stoker 1957, ch. 10; SWASHES, Delestre et al. 2013, §4.1.1):

- ``xi < -c_L``: the left state;
- ``-c_L <= xi <= 2 c_L - 3 c_m``: the rarefaction, ``h = (4/(9g)) (c_L - xi/2)^2``,
  ``u = (2/3) (xi + c_L)``;
- ``2 c_L - 3 c_m < xi < s``: the middle state ``h_m = c_m^2 / g``, ``u_m = 2 (c_L - c_m)``;
- ``xi >= s``: the right state, with shock speed ``s = h_m u_m / (h_m - h_R)`` (mass jump).

The middle celerity is the root on ``(c_R, c_L)`` of

    c_m^6 - 9 c_R^2 c_m^4 + 16 c_L c_R^2 c_m^3 - c_R^2 (c_R^2 + 8 c_L^2) c_m^2 + c_R^6 = 0,

which joins the left Riemann invariant ``u + 2c`` to the Rankine–Hugoniot conditions at the
shock. At ``c_R`` the polynomial equals ``-8 c_R^4 (c_L - c_R)^2 < 0`` and at ``c_L`` it equals
``(c_L^2 - c_R^2)(c_L^4 - c_R^4) > 0``: one root in between. ``stoker_middle_state`` solves the
unsquared form of the same condition (better conditioned as ``h_R -> h_L``) with ``brentq``.
Ritter's dry-bed solution is the limit ``c_R = c_m = 0``: the rarefaction reaches the front
``x_dam + 2 c_L t`` and the bed is dry beyond.
"""

from __future__ import annotations

import numpy as np

from swbench.errors import InputError

GRAVITY = 9.81


def _check(name, value, allow_zero=False):
    ok = np.isfinite(value) and (value >= 0 if allow_zero else value > 0)
    if not ok:
        kind = "non-negative" if allow_zero else "positive"
        raise InputError(f"{name} must be a {kind} finite number, got {value!r}")


def _check_x(x):
    x = np.asarray(x, dtype=float)
    if not np.all(np.isfinite(x)):
        raise InputError(f"x must be finite, got {x[~np.isfinite(x)].flat[0]!r}")
    return x


def stoker_polynomial(c_m, c_left, c_right):
    """The left side of Stoker's equation for the middle celerity."""
    cr2 = c_right * c_right
    return (
        c_m**6
        - 9.0 * cr2 * c_m**4
        + 16.0 * c_left * cr2 * c_m**3
        - cr2 * (cr2 + 8.0 * c_left * c_left) * c_m**2
        + cr2**3
    )


def stoker_middle_state(h_left, h_right, g=GRAVITY):
    """Middle depth ``h_m``, velocity ``u_m`` and shock speed ``s`` of the wet-bed dam break.

    ``h_m`` is the root on ``(h_right, h_left)`` of the left Riemann invariant meeting the shock
    curve (Toro 2001, *Shock-capturing methods for free-surface shallow flows*, eq. 10.19),

        2 (c_L - c_m) = (h_m - h_R) sqrt(g (h_m + h_R) / (2 h_m h_R)),

    of which Stoker's sextic (module docstring) is the squared form; this one stays well
    conditioned when ``h_R -> h_L``. ``s`` and ``u_m`` then come from the two Rankine–Hugoniot
    conditions, ``s^2 = g h_m (h_m + h_R) / (2 h_R)`` and ``u_m = s (1 - h_R / h_m)``, so both
    hold to round-off.
    """
    from scipy.optimize import brentq  # here: importing scipy.optimize takes ~0.4 s, which a gate need not pay

    _check("h_left", h_left)
    _check("h_right", h_right)
    _check("g", g)
    if h_right > h_left:
        raise InputError(f"h_right={h_right!r} must not exceed h_left={h_left!r}")
    if h_right == h_left:
        return float(h_left), 0.0, 0.0
    c_left = np.sqrt(g * h_left)

    def velocity_gap(h_m):
        shock_velocity = (h_m - h_right) * np.sqrt(0.5 * g * (h_m + h_right) / (h_m * h_right))
        return 2.0 * (c_left - np.sqrt(g * h_m)) - shock_velocity

    h_m = brentq(velocity_gap, h_right, h_left, xtol=1e-300, rtol=4 * np.finfo(float).eps)
    s = np.sqrt(0.5 * g * h_m * (h_m + h_right) / h_right)
    return float(h_m), float(s * (1.0 - h_right / h_m)), float(s)


def _rarefaction(xi, c_left, g):
    h = 4.0 / (9.0 * g) * (c_left - 0.5 * xi) ** 2
    return h, 2.0 / 3.0 * (xi + c_left)


def stoker(x, t, h_left, h_right, x_dam, g=GRAVITY):
    """Exact wet-bed dam break ``(h, q)`` at points ``x`` and time ``t > 0``."""
    x = _check_x(x)
    _check("t", t)
    if h_right == 0:
        _check("h_left", h_left)
        return ritter(x, t, h_left, x_dam, g)
    h_m, u_m, s = stoker_middle_state(h_left, h_right, g)
    c_left, c_m = np.sqrt(g * h_left), np.sqrt(g * h_m)
    xi = (x - x_dam) / t
    h = np.full_like(x, float(h_left))
    u = np.zeros_like(x)
    fan = (xi >= -c_left) & (xi <= u_m - c_m)
    h[fan], u[fan] = _rarefaction(xi[fan], c_left, g)
    middle = (xi > u_m - c_m) & (xi < s)
    h[middle], u[middle] = h_m, u_m
    right = xi >= s
    h[right], u[right] = h_right, 0.0
    return h, h * u


def largest_speed(h_left, h_right, g=GRAVITY):
    """The largest characteristic speed ``|u| + c`` of the dam break's solution (ours): in the
    fan ``u - c = xi`` (at most ``c_L`` in size) and ``u + c = (xi + 4 c_L) / 3`` grows along it to
    ``u_m + c_m`` at its end (``u_m + 2 c_m = 2 c_L``), the states at rest have ``c_L``, ``c_R``,
    and the shock is slower than ``u_m + c_m`` (Lax), so ``max(c_L, u_m + c_m)``; Ritter's dry
    bed: ``2 c_L``, at its front."""
    _check("h_left", h_left)
    c_left = np.sqrt(g * h_left)
    if h_right == 0:
        return float(2.0 * c_left)
    h_m, u_m, _ = stoker_middle_state(h_left, h_right, g)
    return float(max(c_left, u_m + np.sqrt(g * h_m)))


def ritter(x, t, h_left, x_dam, g=GRAVITY):
    """Exact dry-bed dam break ``(h, q)`` at points ``x`` and time ``t > 0`` (Ritter 1892)."""
    x = _check_x(x)
    _check("t", t)
    _check("h_left", h_left)
    _check("g", g)
    c_left = np.sqrt(g * h_left)
    xi = (x - x_dam) / t
    h = np.full_like(x, float(h_left))
    u = np.zeros_like(x)
    fan = (xi >= -c_left) & (xi <= 2.0 * c_left)
    h[fan], u[fan] = _rarefaction(xi[fan], c_left, g)
    dry = xi > 2.0 * c_left
    h[dry], u[dry] = 0.0, 0.0
    return h, h * u
