"""The compiled (numba) MUSCL kernel with hydrostatic reconstruction: ``operators`` operation for
operation, so both backends give bit-identical results (``tests/test_backends.py``).

``muscl_kernel(flux_code, limiter, uniform)`` is ``kernel(h, q, z, dh, dq, args) -> max_dt``, as
the first-order kernel's. The rules of ``swbench.jit`` apply.
"""
from __future__ import annotations

import math

import numpy as np

from swbench.jit import compiled_variant, jit, jit_body, largest, literal_switch
from swbench.solvers.fluxes import desingularised_velocities_into, scalar_flux


MINMOD, VAN_LEER = 0, 1
LIMITER_CODES = {"minmod": MINMOD, "van-leer": VAN_LEER}


@jit
def _minmod(a, b):
    """``operators.minmod`` as selects."""
    product = a * b
    positive = product > 0
    smaller = a if abs(a) < abs(b) else b
    return smaller if positive else 0.0


@jit
def _van_leer(a, b):
    """``operators.van_leer`` as selects (the division guarded)."""
    product = a * b
    positive = product > 0
    mean = 2.0 * product / ((a + b) if positive else 1.0)
    return mean if positive else 0.0


#: ``_limit(code, a, b)``: the limited slope of the limiter ``code`` (MINMOD, VAN_LEER)
_limit = literal_switch("_limit", {MINMOD: _minmod, VAN_LEER: _van_leer})


@jit
def _cell_sides_non_uniform(limiter, v_left, v, v_right, gap_left, gap_right):
    slope = _limit(limiter, (v - v_left) / gap_left, (v_right - v) / gap_right)
    return v + 0.5 * slope * gap_right, v - 0.5 * slope * gap_left


@jit
def _cell_sides_uniform(limiter, v_left, v, v_right, gap_left, gap_right):
    slope = _limit(limiter, v - v_left, v_right - v)
    return v + 0.5 * slope, v - 0.5 * slope


#: ``_cell_sides(uniform, limiter, v_left, v, v_right, gap_left, gap_right)``: a cell's (right, left)
#: face values from its limited slope, as ``operators.reconstruct``: per
#: unit length on a non-uniform mesh (``gap_*``: the distances to the neighbours), the uniform
#: mesh keeping its own arithmetic
_cell_sides = literal_switch("_cell_sides", {False: _cell_sides_non_uniform, True: _cell_sides_uniform})


def muscl_workspace(n_points):
    """Scratch of ``muscl_kernel``, allocated once per bound operator: per point u; per face
    the mass flux, the two momentum fluxes and the largest wave speed it sees."""
    return np.empty(n_points), np.empty((4, n_points - 3))


# The MUSCL kernel is three passes (measured against the version with a pass per reconstructed
# quantity, the SSP-RK2 step at n = 10^4 and 10^5: 3.7x and 4.6x the vector yardstick -> 2.8x
# and 3.2x, interleaved runs): reconstructing inside the face pass, each cell's slopes computed by both of its
# faces, costs a few more flops and saves six interface arrays written and read again (the
# kernel is memory-bound from n ~ 10^4); eta = h + z is formed where it is read, and the points'
# own wave speeds are taken in the face pass (``max`` is exact, so the bound is unchanged).
@jit
def _muscl_faces(code, limiter, uniform, g, h, z, u, spacing, f_mass, minus, plus, speed):
    """Hydrostatic reconstruction at every face (Audusse et al. 2004): ``Z* = max(Z_-, Z_+)``,
    ``h*_± = max(0, eta_± - Z*)``, the flux of the h* states and the pressure corrections.
    Face ``f`` joins point ``f + 1`` (its right side) and point ``f + 2`` (its left side)."""
    for f in range(f_mass.size):
        p = f + 1
        gap0, gap1, gap2 = (1.0, 1.0, 1.0) if uniform else (spacing[p - 1], spacing[p], spacing[p + 1])
        e0, e1, e2, e3 = h[p - 1] + z[p - 1], h[p] + z[p], h[p + 1] + z[p + 1], h[p + 2] + z[p + 2]
        hm = _cell_sides(uniform, limiter, h[p - 1], h[p], h[p + 1], gap0, gap1)[0]
        hp = _cell_sides(uniform, limiter, h[p], h[p + 1], h[p + 2], gap1, gap2)[1]
        eta_m = _cell_sides(uniform, limiter, e0, e1, e2, gap0, gap1)[0]
        eta_p = _cell_sides(uniform, limiter, e1, e2, e3, gap1, gap2)[1]
        um = _cell_sides(uniform, limiter, u[p - 1], u[p], u[p + 1], gap0, gap1)[0]
        up = _cell_sides(uniform, limiter, u[p], u[p + 1], u[p + 2], gap1, gap2)[1]
        z_star = max(eta_m - hm, eta_p - hp)
        hm_star = max(0.0, eta_m - z_star)
        hp_star = max(0.0, eta_p - z_star)
        cm, cp = math.sqrt(g * hm_star), math.sqrt(g * hp_star)
        f1, f2 = scalar_flux(code, hm_star, um, cm, hp_star, up, cp, g)
        f_mass[f] = f1
        minus[f] = f2 + 0.5 * g * (hm * hm - hm_star * hm_star)
        plus[f] = f2 + 0.5 * g * (hp * hp - hp_star * hp_star)
        speed[f] = max(max(abs(um) + cm, abs(up) + cp), abs(u[p]) + math.sqrt(g * h[p]))


@jit
def _muscl_rates(limiter, uniform, g, h, z, w, spacing, f_mass, minus, plus, dh, dq):
    """Interior cell ``i`` (point ``i + 2``, faces ``i`` and ``i + 1``): the flux differences and
    the centred bed source ``-g (h_{i-1/2+} + h_{i+1/2-}) / 2 (Z_{i+1/2-} - Z_{i-1/2+})``."""
    for i in range(dh.size):
        p = i + 2
        gap0, gap1 = (1.0, 1.0) if uniform else (spacing[p - 1], spacing[p])
        h_right, h_left = _cell_sides(uniform, limiter, h[p - 1], h[p], h[p + 1], gap0, gap1)
        eta_right, eta_left = _cell_sides(uniform, limiter, h[p - 1] + z[p - 1], h[p] + z[p], h[p + 1] + z[p + 1],
                                          gap0, gap1)
        source = -g * 0.5 * (h_left + h_right) * ((eta_right - h_right) - (eta_left - h_left))
        dh[i] = -(f_mass[i + 1] - f_mass[i]) / w[i]
        dq[i] = (source - (minus[i + 1] - plus[i])) / w[i]


@jit_body
def _muscl_kernel(flux_code, limiter, uniform, h, q, z, dh, dq, args):
    """``operators`` in three passes over arrays allocated once,
    branch-free, the reduction apart; ``w_min`` is the static ``min(w)``."""
    w, w_min, g, spacing, workspace = args
    u, faces = workspace
    f_mass, minus, plus, face_speed = faces[0], faces[1], faces[2], faces[3]
    desingularised_velocities_into(h, q, u)
    _muscl_faces(flux_code, limiter, uniform, g, h, z, u, spacing, f_mass, minus, plus, face_speed)
    _muscl_rates(limiter, uniform, g, h, z, w, spacing, f_mass, minus, plus, dh, dq)
    # the points the face pass does not see: the outer ghost and the last two
    n_all = h.size
    outer = max(abs(u[0]) + math.sqrt(g * h[0]), abs(u[n_all - 2]) + math.sqrt(g * h[n_all - 2]))
    speed = max(max(outer, abs(u[n_all - 1]) + math.sqrt(g * h[n_all - 1])), largest(face_speed, 0.0))
    return w_min / speed if speed > 0 else np.inf


def muscl_kernel(flux_code, limiter, uniform):
    """The MUSCL kernel of one flux, limiter and kind of mesh (``compiled_variant``)."""
    flux_code, limiter, uniform = int(flux_code), int(limiter), bool(uniform)

    def kernel(h, q, z, dh, dq, args):
        return _muscl_kernel(flux_code, limiter, uniform, h, q, z, dh, dq, args)

    return compiled_variant("muscl_kernel", (flux_code, limiter, uniform), kernel)
