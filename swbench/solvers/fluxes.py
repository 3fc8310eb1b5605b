"""Numerical fluxes of the flat-bottom shallow-water system, vectorised over interfaces.

Each takes left and right depths and velocities (of ``h`` or, for the hydrostatic schemes,
of the free surface ``H``) and returns the flux of mass and momentum
``f(h, u) = (h u, h u^2 + g h^2 / 2)``.

- HLL (Harten, Lax & van Leer 1983) with the wave-speed estimates of Davis (1988),
  ``S_L = min(u_L - c_L, u_R - c_R)``, ``S_R = max(u_L + c_L, u_R + c_R)``, and the dry-bed speeds
  ``u + 2c`` of the wet side (Toro 2001, *Shock-capturing methods for free-surface shallow
  flows*, eq. 10.23); both sides dry give a zero flux.
- Rusanov (local Lax–Friedrichs): ``(f_L + f_R)/2 - a/2 (U_R - U_L)``, ``a = max(|u| + c)``.

In 2D a face (or a particle pair) with unit normal ``n`` sees the 1D system in ``u_n = u . n``
plus the tangential velocity ``u_t`` carried by the water, a passive quantity whose flux is the
mass flux times the upwind ``u_t`` (Toro 2001, § 10.4.4; ``normal_fluxes``).
"""

from __future__ import annotations

import math

import numpy as np

from swbench.jit import jit, literal_switch


def physical_flux(h, u, g):
    hu = h * u
    return hu, hu * u + 0.5 * g * h * h


def hll(h_l, u_l, h_r, u_r, g):
    c_l, c_r = np.sqrt(g * h_l), np.sqrt(g * h_r)
    s_l = np.minimum(u_l - c_l, u_r - c_r)
    s_r = np.maximum(u_l + c_l, u_r + c_r)
    dry_l, dry_r = h_l <= 0, h_r <= 0
    s_l = np.where(dry_l, u_r - 2.0 * c_r, s_l)
    s_r = np.where(dry_r, u_l + 2.0 * c_l, s_r)
    f1_l, f2_l = physical_flux(h_l, u_l, g)
    f1_r, f2_r = physical_flux(h_r, u_r, g)
    width = s_r - s_l
    safe = np.where(width > 0, width, 1.0)
    star1 = (s_r * f1_l - s_l * f1_r + s_l * s_r * (h_r - h_l)) / safe
    star2 = (s_r * f2_l - s_l * f2_r + s_l * s_r * (h_r * u_r - h_l * u_l)) / safe
    f1 = np.where(s_l >= 0, f1_l, np.where(s_r <= 0, f1_r, star1))
    f2 = np.where(s_l >= 0, f2_l, np.where(s_r <= 0, f2_r, star2))
    both_dry = dry_l & dry_r
    return np.where(both_dry, 0.0, f1), np.where(both_dry, 0.0, f2)


def rusanov(h_l, u_l, h_r, u_r, g):
    speed = np.maximum(np.abs(u_l) + np.sqrt(g * h_l), np.abs(u_r) + np.sqrt(g * h_r))
    f1_l, f2_l = physical_flux(h_l, u_l, g)
    f1_r, f2_r = physical_flux(h_r, u_r, g)
    f1 = 0.5 * (f1_l + f1_r) - 0.5 * speed * (h_r - h_l)
    f2 = 0.5 * (f2_l + f2_r) - 0.5 * speed * (h_r * u_r - h_l * u_l)
    return f1, f2


FLUXES = {"hll": hll, "rusanov": rusanov}


def normal_fluxes(flux, h_l, un_l, ut_l, h_r, un_r, ut_r, g):
    """Mass, normal-momentum and tangential-momentum fluxes through a face of normal ``n`` from
    the left (``-n``) side to the right: the 1D ``flux`` in the normal velocity, and the
    tangential velocity upwinded by the sign of the mass flux."""
    f_mass, f_normal = flux(h_l, un_l, h_r, un_r, g)
    return f_mass, f_normal, f_mass * np.where(f_mass > 0, ut_l, ut_r)


def velocity(h, q, dry=1e-12):
    """``q / h`` where the depth exceeds ``dry``, 0 elsewhere (dry points carry no velocity)."""
    return np.divide(q, h, out=np.zeros_like(q), where=h > dry)


#: depth (m) below which ``desingularised_velocity`` damps ``q / h`` to 0
DESINGULARISATION_DEPTH = 1e-6


def desingularised_velocity(h, q, depth=DESINGULARISATION_DEPTH):
    """``u = sqrt(2) h q / sqrt(h^4 + max(h^4, depth^4))`` (Kurganov & Petrova 2007, Commun. Math.
    Sci. 5, 133-160, §2: their desingularisation with ``epsilon = depth^4``).

    Where ``h >= depth`` the formula is ``q / h``, and that is what is computed there (so wet
    flows see the very same velocity as with ``velocity``, bit for bit); below,
    ``sqrt(2) h q / sqrt(h^4 + depth^4)``, continuous at ``h = depth`` and
    ``|u| <= sqrt(2) h |q| / depth^2 -> 0`` as ``h -> 0``. ``q / h`` with a dry threshold instead turns the round-off momentum that a
    nearly dry cell collects from the wet side's pressure (``q ~ 1e-11`` at ``h ~ 1e-12``) into
    tens of m/s the moment ``h`` crosses the threshold: measured on Thacker's lake, where MUSCL
    then drained a drying cell below zero inside a time step computed from the speeds before.
    """
    wet = h >= depth
    damped = np.sqrt(2.0) * h * q / np.sqrt((h * h) * (h * h) + depth ** 4)
    return np.where(wet, q / np.where(wet, h, 1.0), damped)


# --- the same fluxes and velocities on scalars, compiled: the kernels' forms --------------------
#: the flux codes of the compiled kernels (a kernel's literal: ``scalar_flux``)
HLL, RUSANOV = 0, 1
FLUX_CODES = {"hll": HLL, "rusanov": RUSANOV}
DRY = 1e-12  # as swbench.solvers.fluxes.velocity
_DESINGULARISATION_DEPTH4 = DESINGULARISATION_DEPTH ** 4



@jit
def scalar_velocity(h, q):
    """``swbench.solvers.fluxes.velocity``: both sides of the select computed (the division
    guarded), so that a loop of it vectorises."""
    wet = h > DRY
    ratio = q / (h if wet else 1.0)
    return ratio if wet else 0.0


@jit
def scalar_desingularised_velocity(h, q):
    """``swbench.solvers.fluxes.desingularised_velocity``, the same operations in the same order."""
    wet = h >= DESINGULARISATION_DEPTH
    damped = math.sqrt(2.0) * h * q / math.sqrt((h * h) * (h * h) + _DESINGULARISATION_DEPTH4)
    ratio = q / (h if wet else 1.0)
    return ratio if wet else damped


@jit
def desingularised_velocities_into(h, q, u):
    """``u = scalar_desingularised_velocity(h, q)`` at every point: ``q / h`` in one loop, then the
    damped value at the points below the desingularisation depth, if there are any. Computed
    for every point, as a select, the damped branch's square root and division cost 3x the
    whole of the usual case. The points below are counted in the loop (an integer sum
    vectorises; a float minimum in a pass of its own was a tenth of the MUSCL kernel), and a NaN
    depth cannot hide one as it could hide behind a minimum."""
    shallow = 0
    for k in range(h.size):
        h_k = h[k]
        wet = h_k >= DESINGULARISATION_DEPTH
        u[k] = q[k] / (h_k if wet else 1.0)
        shallow += 0 if wet | (h_k != h_k) else 1
    if shallow:
        for k in range(h.size):
            u[k] = scalar_desingularised_velocity(h[k], q[k])


@jit
def scalar_hll(h_l, u_l, c_l, h_r, u_r, c_r, g):
    """``swbench.solvers.fluxes.hll`` operation for operation, its ``np.where`` as selects
    (every branch computed, the division guarded): no branch, so that a loop of it vectorises."""
    s_l = min(u_l - c_l, u_r - c_r)
    s_r = max(u_l + c_l, u_r + c_r)
    dry_l, dry_r = h_l <= 0, h_r <= 0
    s_l = u_r - 2.0 * c_r if dry_l else s_l
    s_r = u_l + 2.0 * c_l if dry_r else s_r
    hu_l = h_l * u_l
    hu_r = h_r * u_r
    f1_l, f2_l = hu_l, hu_l * u_l + 0.5 * g * h_l * h_l
    f1_r, f2_r = hu_r, hu_r * u_r + 0.5 * g * h_r * h_r
    width = s_r - s_l
    safe = width if width > 0 else 1.0
    star1 = (s_r * f1_l - s_l * f1_r + s_l * s_r * (h_r - h_l)) / safe
    star2 = (s_r * f2_l - s_l * f2_r + s_l * s_r * (h_r * u_r - h_l * u_l)) / safe
    # flat selects, the left state's taking precedence as in the numpy reference's nesting
    from_right, from_left = s_r <= 0, s_l >= 0
    f1 = f1_r if from_right else star1
    f2 = f2_r if from_right else star2
    f1 = f1_l if from_left else f1
    f2 = f2_l if from_left else f2
    both_dry = dry_l & dry_r
    return (0.0 if both_dry else f1), (0.0 if both_dry else f2)


@jit
def scalar_rusanov(h_l, u_l, c_l, h_r, u_r, c_r, g):
    speed = max(abs(u_l) + c_l, abs(u_r) + c_r)
    hu_l = h_l * u_l
    hu_r = h_r * u_r
    f2_l = hu_l * u_l + 0.5 * g * h_l * h_l
    f2_r = hu_r * u_r + 0.5 * g * h_r * h_r
    f1 = 0.5 * (hu_l + hu_r) - 0.5 * speed * (h_r - h_l)
    f2 = 0.5 * (f2_l + f2_r) - 0.5 * speed * (h_r * u_r - h_l * u_l)
    return f1, f2


#: ``scalar_flux(code, h_l, u_l, c_l, h_r, u_r, c_r, g)``: the flux ``code`` (HLL, RUSANOV) between two
#: states with their celerities ``c = sqrt(g h)`` computed once per point
scalar_flux = literal_switch("scalar_flux", {HLL: scalar_hll, RUSANOV: scalar_rusanov})


@jit
def upwind_face_values(f1, wet_side, h_l, x_l, h_r, x_r):
    """``(X_f, H_f)`` at a face of the hydrostatic upwind schemes (Berthon & Foucher 2012), 1D and
    2D: ``X`` and ``H`` of the side the mass flux ``f1`` comes from; with ``wet_side``, a dry
    upwind side takes the wet side's ``H``."""
    from_left = f1 > 0
    xf = x_l if from_left else x_r
    hf = h_l if from_left else h_r
    upwind_dry = wet_side & (xf == 0)
    hf = h_l if upwind_dry & (x_l > 0) else hf
    hf = h_r if upwind_dry & (x_r > 0) else hf
    return xf, hf
