"""Compiled (numba) 2D operators: the ``numba`` backend of the 2D schemes.

Each kernel repeats the arithmetic of its numpy reference (``HydrostaticUpwind2DOperator`` in
``swbench.solvers.hydrostatic_upwind``, the operators of ``swbench.solvers.sph2d``) operation
for operation, and the pair sums accumulate the ``a`` and ``b`` sides separately in pair order,
as ``numpy.bincount`` does, so both backends give bit-identical results
(``tests/test_2d.py`` checks every 2D solver on every 2D case). The rules of
``swbench.solvers.compiled`` apply: passes over work arrays allocated once per bound operator,
selects instead of branches, loop counters as indices.

The FV kernel computes the rates and the stability bound from one evaluation of the faces
(``rates_and_max_dt``, which the runner's loop uses where an operator has it).
"""

from __future__ import annotations

import math

import numpy as np

from swbench.solvers.compiled import HLL, RUSANOV, _desingularised_velocity, _flux, _upwind, _velocity, jit


# --- hydrostatic upwind FV in 2D -------------------------------------------------------------
def fv2d_workspace(n):
    """Per lattice slot H, X, u, v, c; per x face and per y face the mass flux, X F^H, X F_n,
    X F_t, X, H (``n (n + 1)`` faces each)."""
    side = n + 2
    return np.empty((5, side * side)), np.empty((6, n * (n + 1))), np.empty((6, n * (n + 1)))


@jit
def _fv2d_points(h, qx, qy, z, datum_offset, g, big_h, fraction, u, v, c):
    for k in range(h.size):
        big_h[k] = h[k] + z[k] + datum_offset
        positive = big_h[k] > 0
        fraction[k] = h[k] / (big_h[k] if positive else 1.0) if positive else 0.0
        u[k] = _velocity(h[k], qx[k])
        v[k] = _velocity(h[k], qy[k])
        c[k] = math.sqrt(g * big_h[k])


@jit
def _fv2d_face(code, g, wet_side, left, right, big_h, fraction, un, ut, c, f, faces):
    f1, f2 = _flux(code, big_h[left], un[left], c[left], big_h[right], un[right], c[right], g)
    ft = f1 * (ut[left] if f1 > 0 else ut[right])
    from_left = f1 > 0
    xf = fraction[left] if from_left else fraction[right]
    hf = big_h[left] if from_left else big_h[right]
    upwind_dry = wet_side & (xf == 0)
    hf = big_h[left] if upwind_dry & (fraction[left] > 0) else hf
    hf = big_h[right] if upwind_dry & (fraction[right] > 0) else hf
    faces[0, f] = f1
    faces[1, f] = xf * f1
    faces[2, f] = xf * f2
    faces[3, f] = xf * ft
    faces[4, f] = xf
    faces[5, f] = hf


@jit
def _fv2d_faces(code, g, wet_side, n, big_h, fraction, u, v, c, x_faces, y_faces):
    side = n + 2
    for r in range(1, n + 1):  # x faces of the interior rows: between columns k and k + 1
        for k in range(n + 1):
            left = r * side + k
            _fv2d_face(code, g, wet_side, left, left + 1, big_h, fraction, u, v, c, (r - 1) * (n + 1) + k, x_faces)
    for r in range(n + 1):  # y faces of the interior columns: between rows r and r + 1
        for k in range(1, n + 1):
            lower = r * side + k
            _fv2d_face(code, g, wet_side, lower, lower + side, big_h, fraction, v, u, c, r * n + k - 1, y_faces)


@jit
def fv2d_kernel(h, qx, qy, z, dh, dqx, dqy, args):
    """Rates of the interior cells (row by row) and the stability bound, as the numpy operator's
    ``rhs`` and ``max_dt``."""
    n, dx, dy, datum_offset, g, code, wet_side, workspace = args
    points, x_faces, y_faces = workspace
    big_h, fraction, u, v, c = points[0], points[1], points[2], points[3], points[4]
    _fv2d_points(h, qx, qy, z, datum_offset, g, big_h, fraction, u, v, c)
    if code == HLL:
        _fv2d_faces(HLL, g, wet_side, n, big_h, fraction, u, v, c, x_faces, y_faces)
    else:
        _fv2d_faces(RUSANOV, g, wet_side, n, big_h, fraction, u, v, c, x_faces, y_faces)
    side = n + 2
    half_g = 0.5 * g
    rate, emptying = 0.0, np.inf
    for i in range(n):
        for j in range(n):
            p = (i + 1) * side + j + 1
            o = i * n + j
            west = i * (n + 1) + j
            east = west + 1
            south = i * n + j
            north = south + n
            inner_h, inner_x = big_h[p], fraction[p]
            source_x = half_g * inner_h * (x_faces[5, east] * (x_faces[4, east] - inner_x)
                                           - x_faces[5, west] * (x_faces[4, west] - inner_x))
            source_y = half_g * inner_h * (y_faces[5, north] * (y_faces[4, north] - inner_x)
                                           - y_faces[5, south] * (y_faces[4, south] - inner_x))
            dh[o] = -(x_faces[1, east] - x_faces[1, west]) / dx - (y_faces[1, north] - y_faces[1, south]) / dy
            dqx[o] = (source_x - (x_faces[2, east] - x_faces[2, west])) / dx - (y_faces[3, north] - y_faces[3, south]) / dy
            dqy[o] = -(x_faces[3, east] - x_faces[3, west]) / dx + (source_y - (y_faces[2, north] - y_faces[2, south])) / dy
            rate = max(rate, (abs(u[p]) + c[p]) / dx + (abs(v[p]) + c[p]) / dy)
            outflow = ((max(0.0, x_faces[0, east]) - min(0.0, x_faces[0, west])) / dx
                       + (max(0.0, y_faces[0, north]) - min(0.0, y_faces[0, south])) / dy)
            if outflow > 0:
                emptying = min(emptying, inner_h / outflow)
    dt = 1.0 / rate if rate > 0 else np.inf
    return min(dt, emptying)


# --- SPH in 2D -----------------------------------------------------------------------------
@jit
def _accumulate(a, b, to_a, to_b, inner, total_a, total_b, out):
    """``(bincount(a, to_a) + bincount(b, to_b))[inner]``, in the same order."""
    total_a[:] = 0.0
    total_b[:] = 0.0
    for p in range(a.size):
        total_a[a[p]] += to_a[p]
    for p in range(b.size):
        total_b[b[p]] += to_b[p]
    for k in range(inner.size):
        out[k] = total_a[inner[k]] + total_b[inner[k]]


@jit
def _scalar_sum(geo, value, out, scratch):
    """``PairGeometry2D.scalar_sum(value)`` (symmetric): weights ``w_b |grad W|``, ``-w_a |grad W|``."""
    a, b, inner, weight_a, weight_b, normal = geo
    to_a, to_b, total_a, total_b = scratch
    for p in range(a.size):
        to_a[p] = weight_a[p] * value[p]
        to_b[p] = weight_b[p] * value[p]
    _accumulate(a, b, to_a, to_b, inner, total_a, total_b, out)


@jit
def _vector_sum(geo, value, symmetric, out_x, out_y, scratch):
    """``PairGeometry2D.vector_sum(value, symmetric)``: rows ``((w v) n_k)`` of ``a`` and
    ``((+-w_a |grad W|) v) n_k`` of ``b``."""
    a, b, inner, weight_a, weight_b, normal = geo
    to_a, to_b, total_a, total_b = scratch
    for k, out in ((0, out_x), (1, out_y)):
        for p in range(a.size):
            to_a[p] = weight_a[p] * value[p] * normal[k, p]
            wb = weight_b[p] if symmetric else -weight_b[p]
            to_b[p] = wb * value[p] * normal[k, p]
        _accumulate(a, b, to_a, to_b, inner, total_a, total_b, out)


@jit
def _pair_fluxes(code, g, a, b, normal, wave, c, u, v, f_mass, mom_x, mom_y):
    """``PairGeometry2D.pair_fluxes``: the 1D flux along ``n_ab``, the tangential velocity upwind."""
    for p in range(a.size):
        i, j = a[p], b[p]
        n0, n1 = normal[0, p], normal[1, p]
        un_a, un_b = u[i] * n0 + v[i] * n1, u[j] * n0 + v[j] * n1
        ut_a, ut_b = -u[i] * n1 + v[i] * n0, -u[j] * n1 + v[j] * n0
        f1, fn = _flux(code, wave[i], un_a, c[i], wave[j], un_b, c[j], g)
        ft = f1 * (ut_a if f1 > 0 else ut_b)
        f_mass[p] = f1
        mom_x[p] = fn * n0 - ft * n1
        mom_y[p] = fn * n1 + ft * n0


def sph2d_workspace(n_points, n_pairs, n_inner):
    """Per point u, v, c, H, X; per pair 8 values; 8 sums per interior point; the scratch of the sums."""
    return (np.empty((5, n_points)), np.empty((8, n_pairs)), np.empty((8, n_inner)),
            (np.empty(n_pairs), np.empty(n_pairs), np.empty(n_points), np.empty(n_points)))


@jit
def sph2d_naive_kernel(h, qx, qy, z, dh, dqx, dqy, args):
    """``sph2d.Naive2D.rhs``."""
    geo, g, code, workspace = args
    a, b, inner = geo[0], geo[1], geo[2]
    points, pairs, sums, scratch = workspace
    u, v, c = points[0], points[1], points[2]
    for k in range(h.size):
        u[k] = _velocity(h[k], qx[k])
        v[k] = _velocity(h[k], qy[k])
        c[k] = math.sqrt(g * h[k])
    f_mass, mom_x, mom_y, dz = pairs[0], pairs[1], pairs[2], pairs[3]
    if code == HLL:
        _pair_fluxes(HLL, g, a, b, geo[5], h, c, u, v, f_mass, mom_x, mom_y)
    else:
        _pair_fluxes(RUSANOV, g, a, b, geo[5], h, c, u, v, f_mass, mom_x, mom_y)
    for p in range(a.size):
        dz[p] = z[b[p]] - z[a[p]]
    _scalar_sum(geo, f_mass, sums[0], scratch)
    _scalar_sum(geo, mom_x, sums[1], scratch)
    _scalar_sum(geo, mom_y, sums[2], scratch)
    _vector_sum(geo, dz, False, sums[3], sums[4], scratch)
    for k in range(inner.size):
        h_i = h[inner[k]]
        dh[k] = -2.0 * sums[0, k]
        dqx[k] = -2.0 * sums[1, k] - g * h_i * sums[3, k]
        dqy[k] = -2.0 * sums[2, k] - g * h_i * sums[4, k]


@jit
def sph2d_well_balanced_kernel(h, qx, qy, z, dh, dqx, dqy, args):
    """``sph2d.WellBalanced2D.rhs``."""
    geo, g, code, tie_factor, wet_side, C, workspace = args
    a, b, inner = geo[0], geo[1], geo[2]
    points, pairs, sums, scratch = workspace
    u, v, c, big_h, fraction = points[0], points[1], points[2], points[3], points[4]
    largest = -np.inf
    for k in range(h.size):
        big_h[k] = h[k] + z[k]
        positive = big_h[k] > 0
        fraction[k] = h[k] / (big_h[k] if positive else 1.0) if positive else 0.0
        u[k] = _desingularised_velocity(h[k], qx[k])
        v[k] = _desingularised_velocity(h[k], qy[k])
        c[k] = math.sqrt(g * big_h[k])
        largest = max(largest, big_h[k] * c[k])
    tie = tie_factor * largest
    f_mass, mom_x, mom_y = pairs[0], pairs[1], pairs[2]
    if code == HLL:
        _pair_fluxes(HLL, g, a, b, geo[5], big_h, c, u, v, f_mass, mom_x, mom_y)
    else:
        _pair_fluxes(RUSANOV, g, a, b, geo[5], big_h, c, u, v, f_mass, mom_x, mom_y)
    x_pair, h_pair, square, less, pressure, dry = pairs[3], pairs[4], pairs[5], pairs[6], pairs[7], pairs[2]
    # mass and momentum flux sums first (mom_y's row is reused below)
    for p in range(a.size):
        i, j = a[p], b[p]
        xp = _upwind(f_mass[p], tie, fraction[i], fraction[j])
        hp = _upwind(f_mass[p], tie, big_h[i], big_h[j])
        upwind_dry = wet_side & (xp == 0)
        hp = big_h[i] if upwind_dry & (fraction[i] > 0) else hp
        hp = big_h[j] if upwind_dry & (fraction[j] > 0) else hp
        x_pair[p], h_pair[p] = xp, hp
        f_mass[p] = xp * f_mass[p]
        mom_x[p] = xp * mom_x[p]
        mom_y[p] = xp * mom_y[p]
    _scalar_sum(geo, f_mass, sums[0], scratch)
    _scalar_sum(geo, mom_x, sums[1], scratch)
    _scalar_sum(geo, mom_y, sums[2], scratch)
    for p in range(a.size):
        xp, hp = x_pair[p], h_pair[p]
        square[p] = xp * xp
        less[p] = xp - 1.0
        d = 1.0 - xp
        pressure[p] = xp * hp * hp * d
        dry[p] = hp * d
    _vector_sum(geo, square, True, sums[3], sums[4], scratch)  # A
    _vector_sum(geo, less, True, sums[5], sums[6], scratch)  # B
    for k in range(inner.size):
        x_i, h_i = fraction[inner[k]], big_h[inner[k]]
        for row, comp in ((3, 0), (4, 1)):
            denominator = 2.0 * (sums[row + 2, k] + (1.0 - x_i) * C[comp, k])
            safe = denominator if denominator != 0 else 1.0
            sums[row, k] = sums[row, k] / safe if denominator != 0 else x_i  # Xbar, component comp
    _vector_sum(geo, pressure, True, sums[5], sums[6], scratch)
    for k in range(inner.size):  # the first source term and the flux terms, before sums[0..2] are reused
        dh[k] = -2.0 * sums[0, k]
        dqx[k] = sums[1, k]
        dqy[k] = sums[2, k]
    pressure_x, pressure_y = sums[5].copy(), sums[6].copy()
    _vector_sum(geo, dry, True, sums[5], sums[6], scratch)
    for k in range(inner.size):
        x_i, h_i = fraction[inner[k]], big_h[inner[k]]
        source_x = (g * pressure_x[k] - 2.0 * g * sums[3, k] * h_i * sums[5, k]
                    + 2.0 * g * h_i * h_i * sums[3, k] * (1.0 - x_i) * C[0, k])
        source_y = (g * pressure_y[k] - 2.0 * g * sums[4, k] * h_i * sums[6, k]
                    + 2.0 * g * h_i * h_i * sums[4, k] * (1.0 - x_i) * C[1, k])
        dqx[k] = -2.0 * dqx[k] + source_x
        dqy[k] = -2.0 * dqy[k] + source_y


@jit
def sph2d_renormalised_kernel(h, qx, qy, z, dh, dqx, dqy, args):
    """``sph2d.Renormalised2D.rhs``: ordered pairs ``(i, j)`` along the corrected directions
    ``m_ij``, weights ``w_j |B_i^{-T} grad W_ij|``, one accumulation per sum."""
    geo, g, code, first, second, m, weight, slot, inverse_t, workspace = args
    a, b, inner = geo[0], geo[1], geo[2]
    points, pairs, sums, scratch = workspace
    u, v, c = points[0], points[1], points[2]
    for k in range(h.size):
        u[k] = _velocity(h[k], qx[k])
        v[k] = _velocity(h[k], qy[k])
        c[k] = math.sqrt(g * h[k])
    f_mass, mom_x, mom_y = pairs[0], pairs[1], pairs[2]
    if code == HLL:
        _pair_fluxes(HLL, g, first, second, m, h, c, u, v, f_mass, mom_x, mom_y)
    else:
        _pair_fluxes(RUSANOV, g, first, second, m, h, c, u, v, f_mass, mom_x, mom_y)
    sums[0:3] = 0.0
    for p in range(first.size):
        i = first[p]
        hi, ui, vi = h[i], u[i], v[i]
        m0, m1 = m[0, p], m[1, p]
        um = ui * m0 + vi * m1
        own_x = hi * ui * um + 0.5 * g * hi * hi * m0
        own_y = hi * vi * um + 0.5 * g * hi * hi * m1
        k = slot[p]
        sums[0, k] += weight[p] * (f_mass[p] - hi * um)
        sums[1, k] += weight[p] * (mom_x[p] - own_x)
        sums[2, k] += weight[p] * (mom_y[p] - own_y)
    dz = pairs[3]
    for p in range(a.size):
        dz[p] = z[b[p]] - z[a[p]]
    _vector_sum(geo, dz, False, sums[3], sums[4], scratch)
    for k in range(inner.size):
        h_i = h[inner[k]]
        bed_x = inverse_t[k, 0, 0] * sums[3, k] + inverse_t[k, 0, 1] * sums[4, k]
        bed_y = inverse_t[k, 1, 0] * sums[3, k] + inverse_t[k, 1, 1] * sums[4, k]
        dh[k] = -2.0 * sums[0, k]
        dqx[k] = -2.0 * sums[1, k] - g * h_i * bed_x
        dqy[k] = -2.0 * sums[2, k] - g * h_i * bed_y
