"""The compiled (numba) 2D SPH kernels (naive, renormalised, sph-wb): the operators of
``operators2d`` operation for operation, the pair sums accumulating the ``a`` and ``b`` sides
separately in pair order as ``numpy.bincount`` does, so both backends give bit-identical results
(``tests/test_2d.py`` checks every 2D solver on every 2D case). The rules of ``swbench.jit``
apply.
"""
from __future__ import annotations

import math

import numpy as np

from swbench.jit import compiled_variant, jit, jit_body, largest, smallest
from swbench.solvers.fluxes import desingularised_velocities_into, scalar_flux, scalar_velocity
from swbench.solvers.sph.compiled import upwind


@jit
def _finish(inner, total_a, total_b, out):
    for k in range(inner.size):
        out[k] = total_a[inner[k]] + total_b[inner[k]]


@jit
def _pair_flux(f1, fn, n0, n1, ut_a, ut_b):
    """The tangential velocity upwinded by the mass flux and the momentum flux rotated back."""
    ft = f1 * (ut_a if f1 > 0 else ut_b)
    return fn * n0 - ft * n1, fn * n1 + ft * n0


# --- banded pairs (PairGeometry2D.banded): the pairs (k, k + d) of one offset d read through
# contiguous views, i-side values v[:count] and j-side v[d:], count = points - d, so every pass
# vectorises (the scattered pair list's gathers and scatters kept the loops scalar). A sum adds
# the bands of the a side in ascending d and of the b side in descending d: for a point i that is
# the order of its pairs (i, j) and (j, i) in the list (sorted by a, then b), which is bincount's
# order, so the sums are bit-identical to the numpy reference's. The sums run block by block of
# points (``segments``: band, side, first point, first slot, count), all bands of a block at
# once, so the block's accumulators stay in cache. The pass is memory-bound (per pair slot the
# weight and normal are read with the values), so sph-wb computes its pair values once into
# five arrays and its sums derive the rest as they read them, in two passes (scalar and vector
# sums): measured at 256^2 on Thacker, the sph-wb operator 16.4 ms (scattered pairs) -> 10.6 ms
# (bands, a pass per sum) -> 7.2 ms (this), one core.
def sph2d_workspace(n_points, n_bands, n_inner):
    """Per point u, v, c, H, X; per band slot 5 pair values; 12 sums per interior point; sixteen
    accumulators over the points."""
    return (np.empty((5, n_points)), np.empty((5, n_bands, n_points)), np.empty((12, n_inner)),
            np.empty((16, n_points)))


#: relative and absolute slack of ``_largest_speed``'s estimate (module docstring of ``_largest_speed``)
_SPEED_SLACK, _SPEED_FLOOR = 1e-12, 1e-140


@jit
def _speed_estimates(inner, u, v, c, estimate):
    for k in range(inner.size):
        i = inner[k]
        u_i, v_i = u[i], v[i]
        estimate[k] = math.sqrt(u_i * u_i + v_i * v_i) + c[i]


@jit
def _largest_speed(inner, u, v, c, work):
    """``max_i |u_i| + c_i`` over the interior points with ``np.hypot``'s length (NaN if any is
    NaN, as ``np.max``), the speed of the operators' ``_stable_dt``; ``work``: scratch of at least
    ``inner.size``.

    ``hypot`` is a libm call per point (1.5 of the sph-wb operator's 9.7 ms at 256^2), so it is
    taken only where it can be the largest. The estimate ``t_i = sqrt(u^2 + v^2) + c_i`` (a
    vectorised pass) is within a few ulps of ``s_i = hypot(u_i, v_i) + c_i`` but where ``u^2``
    under- or overflows: ``|t_i - s_i| <= d s_i + e`` with ``d`` ~ 1e-15 and ``e`` ~ 1e-154 (both
    squares below the smallest normal), an overflow giving ``t_i = inf``. For the largest ``s_k``,
    ``t_k >= s_k (1 - d) - e >= t_j (1 - d)^2 - 2 e`` for every ``j``, so every ``i`` with ``t_i >=
    max t (1 - 1e-12) - 1e-140`` (and every NaN ``t_i``: ``hypot(inf, nan)`` is ``inf``) holds ``k``;
    the exact ``s_i`` of those alone give the same maximum, bit for bit. The estimates are ``>= 0``
    (``c_i >= 0``), so their maximum starts at 0."""
    n = inner.size
    estimate = work[:n]
    _speed_estimates(inner, u, v, c, estimate)
    top = largest(estimate, 0.0)
    # an infinite (or NaN) estimate bounds nothing (an overflowed u^2 beside a finite c_j above
    # its hypot): every point is then taken exactly
    threshold = top - (_SPEED_SLACK * top + _SPEED_FLOOR) if top < np.inf else -np.inf
    exact_top, invalid = -np.inf, False
    for k in range(n):
        t = estimate[k]
        if t >= threshold or t != t:
            i = inner[k]
            s = math.hypot(u[i], v[i]) + c[i]
            invalid |= s != s
            exact_top = max(exact_top, s)
    return np.nan if invalid else exact_top


@jit
def _add_vector(total_x, total_y, weight, value, sign, n0, n1):
    for k in range(total_x.size):
        t = (sign * weight[k]) * value[k]
        total_x[k] += t * n0[k]
        total_y[k] += t * n1[k]


@jit
def _add3(t0, t1, t2, weight, v0, v1, v2):
    for k in range(t0.size):
        t0[k] += weight[k] * v0[k]
        t1[k] += weight[k] * v1[k]
        t2[k] += weight[k] * v2[k]


@jit
def _band_scalar_sums3(bands, v0, v1, v2, out, acc):
    """``PairGeometry2D.scalar_sum`` (symmetric) of three pair values, into ``out[0:3]``:
    ``(w_b |grad W|) v`` to ``a`` (rows 0-2 of ``acc``), ``(-w_a |grad W|) v`` to ``b`` (rows 3-5)."""
    offsets, weight_a, weight_b, normal, inner, segments = bands
    for r in range(6):
        acc[r, :] = 0.0
    for s in range(segments.shape[0]):
        m, side, at, slot, count = segments[s, 0], segments[s, 1], segments[s, 2], segments[s, 3], segments[s, 4]
        weight = weight_a[m] if side == 0 else weight_b[m]
        r, stop, end = 3 * side, at + count, slot + count
        _add3(acc[r, at:stop], acc[r + 1, at:stop], acc[r + 2, at:stop], weight[slot:end], v0[m, slot:end],
              v1[m, slot:end], v2[m, slot:end])
    for r in range(3):
        _finish(inner, acc[r], acc[3 + r], out[r])


@jit
def _band_vector_sum(bands, value, symmetric, out_x, out_y, acc):
    """``PairGeometry2D.vector_sum(value, symmetric)``: rows ``((w_b |grad W|) v) n_k`` to ``a``
    and ``((-+w_a |grad W|) v) n_k`` to ``b``."""
    offsets, weight_a, weight_b, normal, inner, segments = bands
    for r in range(4):
        acc[r, :] = 0.0
    sign_b = 1.0 if symmetric else -1.0
    for s in range(segments.shape[0]):
        m, side, at, slot, count = segments[s, 0], segments[s, 1], segments[s, 2], segments[s, 3], segments[s, 4]
        weight = weight_a[m] if side == 0 else weight_b[m]
        sign = 1.0 if side == 0 else sign_b
        stop, end = at + count, slot + count
        _add_vector(acc[side, at:stop], acc[2 + side, at:stop], weight[slot:end], value[m, slot:end], sign,
                    normal[0, m, slot:end], normal[1, m, slot:end])
    _finish(inner, acc[0], acc[1], out_x)
    _finish(inner, acc[2], acc[3], out_y)


@jit
def _band_fluxes_pass(code, g, n0, n1, wave_i, c_i, u_i, v_i, wave_j, c_j, u_j, v_j, f_mass, mom_x, mom_y):
    for k in range(wave_i.size):
        f1, fn = scalar_flux(code, wave_i[k], u_i[k] * n0[k] + v_i[k] * n1[k], c_i[k], wave_j[k],
                       u_j[k] * n0[k] + v_j[k] * n1[k], c_j[k], g)
        f_mass[k] = f1
        mom_x[k], mom_y[k] = _pair_flux(f1, fn, n0[k], n1[k], -u_i[k] * n1[k] + v_i[k] * n0[k],
                                        -u_j[k] * n1[k] + v_j[k] * n0[k])


@jit
def _band_fluxes(code, g, bands, wave, c, u, v, f_mass, mom_x, mom_y):
    """``PairGeometry2D.pair_fluxes`` band by band (the flux a literal, as the FV faces')."""
    offsets, normal = bands[0], bands[3]
    for m in range(offsets.size):
        d = offsets[m]
        count = wave.size - d
        n0, n1 = normal[0, m, :count], normal[1, m, :count]
        _band_fluxes_pass(code, g, n0, n1, wave[:count], c[:count], u[:count], v[:count], wave[d:], c[d:], u[d:], v[d:],
                          f_mass[m, :count], mom_x[m, :count], mom_y[m, :count])


@jit
def _band_differences(value_i, value_j, out):
    for k in range(out.size):
        out[k] = value_j[k] - value_i[k]


@jit
def _velocities_and_celerities(h, qx, qy, g, u, v, c):
    """The point pass of the naive and renormalised kernels: ``u``, ``v`` (``q / h``) and ``c = sqrt(g h)``."""
    for k in range(h.size):
        u[k] = scalar_velocity(h[k], qx[k])
        v[k] = scalar_velocity(h[k], qy[k])
        c[k] = math.sqrt(g * h[k])


@jit_body
def _sph2d_naive_kernel(code, h, qx, qy, z, dh, dqx, dqy, args):
    """``sph2d.Naive2D.rhs``; returns ``inf`` (no emptying time) and the largest speed of ``max_dt``."""
    bands, g, workspace = args
    offsets, inner = bands[0], bands[4]
    points, pairs, sums, scratch = workspace
    u, v, c = points[0], points[1], points[2]
    _velocities_and_celerities(h, qx, qy, g, u, v, c)
    f_mass, mom_x, mom_y, dz = pairs[0], pairs[1], pairs[2], pairs[3]
    _band_fluxes(code, g, bands, h, c, u, v, f_mass, mom_x, mom_y)
    for m in range(offsets.size):
        d = offsets[m]
        _band_differences(z[:h.size - d], z[d:], dz[m, :h.size - d])
    _band_scalar_sums3(bands, f_mass, mom_x, mom_y, sums[0:3], scratch)
    _band_vector_sum(bands, dz, False, sums[3], sums[4], scratch)
    for k in range(inner.size):
        h_i = h[inner[k]]
        dh[k] = -2.0 * sums[0, k]
        dqx[k] = -2.0 * sums[1, k] - g * h_i * sums[3, k]
        dqy[k] = -2.0 * sums[2, k] - g * h_i * sums[4, k]
    return np.inf, _largest_speed(inner, u, v, c, scratch[0])


@jit
def _wb_pair(f1, tie, wet_side, x_i, x_j, h_i, h_j):
    """``WellBalanced2D._pairs`` for one pair: ``X_ij``, ``H_ij`` upwinded by the mass flux (the
    wet side's ``H`` across a dry upwind particle with ``wet_side``) and the carried mass flux
    (a tie carries none: module docstring of sph2d)."""
    xp = upwind(f1, tie, x_i, x_j)
    hp = upwind(f1, tie, h_i, h_j)
    upwind_dry = wet_side & (xp == 0)
    hp = h_i if upwind_dry & (x_i > 0) else hp
    hp = h_j if upwind_dry & (x_j > 0) else hp
    return xp, hp, (f1 if abs(f1) > tie else 0.0)


@jit
def _wb_band(code, g, tie, wet_side, n0, n1, wave_i, c_i, u_i, v_i, x_i, wave_j, c_j, u_j, v_j, x_j,
             f_mass, mom_x, mom_y, x_pair, h_pair):
    for k in range(wave_i.size):
        f1, fn = scalar_flux(code, wave_i[k], u_i[k] * n0[k] + v_i[k] * n1[k], c_i[k], wave_j[k],
                       u_j[k] * n0[k] + v_j[k] * n1[k], c_j[k], g)
        mom_x[k], mom_y[k] = _pair_flux(f1, fn, n0[k], n1[k], -u_i[k] * n1[k] + v_i[k] * n0[k],
                                        -u_j[k] * n1[k] + v_j[k] * n0[k])
        x_pair[k], h_pair[k], f_mass[k] = _wb_pair(f1, tie, wet_side, x_i[k], x_j[k], wave_i[k], wave_j[k])


@jit
def _wb_bands(code, g, tie, wet_side, bands, big_h, c, u, v, fraction, f_mass, mom_x, mom_y, x_pair, h_pair):
    """Every band's pair fluxes and pair values in one pass (one loop per flux): the carried mass
    flux, the momentum fluxes (times ``X_ij`` in the sums), ``X_ij`` and ``H_ij`` (the flux a literal)."""
    offsets, normal = bands[0], bands[3]
    for m in range(offsets.size):
        d = offsets[m]
        count = big_h.size - d
        n0, n1 = normal[0, m, :count], normal[1, m, :count]
        _wb_band(code, g, tie, wet_side, n0, n1, big_h[:count], c[:count], u[:count], v[:count], fraction[:count],
                 big_h[d:], c[d:], u[d:], v[d:], fraction[d:], f_mass[m, :count], mom_x[m, :count],
                 mom_y[m, :count], x_pair[m, :count], h_pair[m, :count])


@jit
def _add_wb_scalars(t0, t1, t2, t3, weight, sign, f_mass, x_pair, mom_x, mom_y):
    for k in range(t0.size):
        w, xp, f = weight[k], x_pair[k], f_mass[k]
        t0[k] += w * (xp * f)
        t1[k] += w * (xp * mom_x[k])
        t2[k] += w * (xp * mom_y[k])
        t3[k] += (sign * w) * max(0.0, sign * f)  # the outflow of the emptying time


@jit
def _finish_block(inner, k, start, stop, rows, acc, out):
    """``out[r, j] = acc[r, p] + acc[rows + r, p]`` (``p = inner[j] - start``: the a and b sides
    of a block's accumulators, rows ``0:rows`` and ``rows:2 rows``) for the interior points
    ``inner[j]`` of the block ``[start, stop)``, ``j`` from ``k``; returns the next ``j``."""
    end = k
    while end < inner.size and inner[end] < stop:
        end += 1
    for r in range(rows):
        a, b, total = acc[r], acc[rows + r], out[r]
        for j in range(k, end):
            p = inner[j] - start
            total[j] = a[p] + b[p]
    return end


@jit
def _wb_scalar_sums(bands, f_mass, x_pair, mom_x, mom_y, out, acc):
    """``scalar_sum`` of ``X_ij G^H_ij`` and ``X_ij`` times the momentum fluxes (``out[0:3]``) and
    the outflow ``sum_j w_j max(0, G^H_ij) |grad W_ij|`` of ``WellBalanced2D._emptying_time``
    (``out[3]``), in one pass, block by block of points (the segments' blocks): ``acc`` holds a
    block's accumulators (the a side's four rows, then the b side's), zeroed at its first row
    and added into ``out`` after its last, so they stay in cache (the same additions in the
    same order as over whole rows)."""
    offsets, weight_a, weight_b, normal, inner, segments = bands
    k, block = 0, -1
    for s in range(segments.shape[0]):
        m, side, at, slot, count = segments[s, 0], segments[s, 1], segments[s, 2], segments[s, 3], segments[s, 4]
        start, stop = segments[s, 5], segments[s, 6]
        if start != block:
            if block >= 0:
                k = _finish_block(inner, k, block, start, 4, acc, out)
            block = start
            for r in range(8):
                acc[r, :stop - start] = 0.0
        weight = weight_a[m] if side == 0 else weight_b[m]
        r, first, end = 4 * side, at - start, slot + count
        last = first + count
        _add_wb_scalars(acc[r, first:last], acc[r + 1, first:last], acc[r + 2, first:last], acc[r + 3, first:last],
                        weight[slot:end], 1.0 if side == 0 else -1.0, f_mass[m, slot:end], x_pair[m, slot:end],
                        mom_x[m, slot:end], mom_y[m, slot:end])
    if block >= 0:
        _finish_block(inner, k, block, segments[segments.shape[0] - 1, 6], 4, acc, out)


@jit
def _add_wb_vectors(t, at, stop, weight, x_pair, h_pair, n0, n1):
    """Rows ``t[0:8]`` (x, y of ``X^2``, ``X - 1``, ``X H^2 (1 - X)``, ``H (1 - X)``) over points
    ``at:stop``."""
    a0, a1, b0, b1 = t[0, at:stop], t[1, at:stop], t[2, at:stop], t[3, at:stop]
    p0, p1, d0, d1 = t[4, at:stop], t[5, at:stop], t[6, at:stop], t[7, at:stop]
    for k in range(a0.size):
        xp, hp, w = x_pair[k], h_pair[k], weight[k]
        e0, e1 = n0[k], n1[k]
        square = w * (xp * xp)
        less = w * (xp - 1.0)
        d = 1.0 - xp
        pressure = w * (xp * hp * hp * d)
        dry = w * (hp * d)
        a0[k] += square * e0
        a1[k] += square * e1
        b0[k] += less * e0
        b1[k] += less * e1
        p0[k] += pressure * e0
        p1[k] += pressure * e1
        d0[k] += dry * e0
        d1[k] += dry * e1


@jit
def _wb_vector_sums(bands, x_pair, h_pair, out, acc):
    """The four symmetric ``vector_sum`` of the source, the pair values computed from ``X_ij``,
    ``H_ij`` as the sum reads them: ``out`` rows 0-1 ``A``, 2-3 ``B`` (``x_bar``), 4-5 of ``X H^2
    (1 - X)``, 6-7 of ``H (1 - X)`` (``acc``: the a side's eight rows, then the b side's)."""
    offsets, weight_a, weight_b, normal, inner, segments = bands
    k, block = 0, -1
    for s in range(segments.shape[0]):
        m, side, at, slot, count = segments[s, 0], segments[s, 1], segments[s, 2], segments[s, 3], segments[s, 4]
        start, stop = segments[s, 5], segments[s, 6]
        if start != block:  # block by block, as _wb_scalar_sums
            if block >= 0:
                k = _finish_block(inner, k, block, start, 8, acc, out)
            block = start
            for r in range(16):
                acc[r, :stop - start] = 0.0
        weight = weight_a[m] if side == 0 else weight_b[m]
        end = slot + count
        _add_wb_vectors(acc[8 * side:8 * side + 8], at - start, at - start + count, weight[slot:end],
                        x_pair[m, slot:end], h_pair[m, slot:end], normal[0, m, slot:end], normal[1, m, slot:end])
    if block >= 0:
        _finish_block(inner, k, block, segments[segments.shape[0] - 1, 6], 8, acc, out)


@jit
def _emptying_times(inner, big_h, outflow, out):
    """``H_i / (2 outflow_i)`` where a particle loses water, else inf, into ``out[:inner.size]``: a
    pass of its own, so that it vectorises, its minimum taken apart (``smallest``)."""
    times = out[:inner.size]
    for k in range(inner.size):
        loss = 2.0 * outflow[k]
        active = loss > 0
        ratio = big_h[inner[k]] / (loss if active else 1.0)
        times[k] = ratio if active else np.inf
    return times


@jit_body
def _sph2d_well_balanced_kernel(code, h, qx, qy, z, dh, dqx, dqy, args):
    """``sph2d.WellBalanced2D.rhs``; returns the emptying time and the largest speed of ``max_dt``."""
    bands, g, tie_factor, wet_side, C, workspace = args
    inner = bands[4]
    points, pairs, sums, scratch = workspace
    u, v, c, big_h, fraction = points[0], points[1], points[2], points[3], points[4]
    # the point pass without a reduction, so that it vectorises (its maximum apart), and the
    # velocities as in 1D: q / h, the damped value only where some point is shallow
    scale = scratch[0, :h.size]
    for k in range(h.size):
        h_k = h[k]
        total = h_k + z[k]
        positive = total > 0
        ratio = h_k / (total if positive else 1.0)
        celerity = math.sqrt(g * total)
        big_h[k] = total
        fraction[k] = ratio if positive else 0.0
        c[k] = celerity
        scale[k] = total * celerity
    desingularised_velocities_into(h, qx, u)
    desingularised_velocities_into(h, qy, v)
    tie = tie_factor * largest(scale, -np.inf)
    f_mass, mom_x, mom_y, x_pair, h_pair = pairs[0], pairs[1], pairs[2], pairs[3], pairs[4]
    _wb_bands(code, g, tie, wet_side, bands, big_h, c, u, v, fraction, f_mass, mom_x, mom_y, x_pair, h_pair)
    _wb_scalar_sums(bands, f_mass, x_pair, mom_x, mom_y, sums[0:4], scratch)
    emptying = smallest(_emptying_times(inner, big_h, sums[3], scratch[0]), np.inf)
    _wb_vector_sums(bands, x_pair, h_pair, sums[4:12], scratch)
    for k in range(inner.size):
        x_i, h_i = fraction[inner[k]], big_h[inner[k]]
        for comp in range(2):
            denominator = 2.0 * (sums[6 + comp, k] + (1.0 - x_i) * C[comp, k])
            safe = denominator if denominator != 0 else 1.0
            sums[4 + comp, k] = sums[4 + comp, k] / safe if denominator != 0 else x_i  # Xbar, component comp
        source_x = (g * sums[8, k] - 2.0 * g * sums[4, k] * h_i * sums[10, k]
                    + 2.0 * g * h_i * h_i * sums[4, k] * (1.0 - x_i) * C[0, k])
        source_y = (g * sums[9, k] - 2.0 * g * sums[5, k] * h_i * sums[11, k]
                    + 2.0 * g * h_i * h_i * sums[5, k] * (1.0 - x_i) * C[1, k])
        dh[k] = -2.0 * sums[0, k]
        dqx[k] = -2.0 * sums[1, k] + source_x
        dqy[k] = -2.0 * sums[2, k] + source_y
    return emptying, _largest_speed(inner, u, v, c, scratch[0])


@jit
def _renormalised_band(code, g, weight, m0, m1, h_i, u_i, v_i, c_i, h_j, u_j, v_j, c_j, t0, t1, t2):
    """Ordered pairs ``(i, j)`` of one band segment: the flux along ``m_ij`` less ``i``'s own,
    times ``w_j |B_i^{-T} grad W_ij|``, added to ``i``'s sums (``Renormalised2D.rhs``)."""
    for k in range(weight.size):
        n0, n1 = m0[k], m1[k]
        hi, ui, vi = h_i[k], u_i[k], v_i[k]
        f1, fn = scalar_flux(code, hi, ui * n0 + vi * n1, c_i[k], h_j[k], u_j[k] * n0 + v_j[k] * n1, c_j[k], g)
        mom_x, mom_y = _pair_flux(f1, fn, n0, n1, -ui * n1 + vi * n0, -u_j[k] * n1 + v_j[k] * n0)
        um = ui * n0 + vi * n1
        own_x = hi * ui * um + 0.5 * g * hi * hi * n0
        own_y = hi * vi * um + 0.5 * g * hi * hi * n1
        w = weight[k]
        t0[k] += w * (f1 - hi * um)
        t1[k] += w * (mom_x - own_x)
        t2[k] += w * (mom_y - own_y)


@jit_body
def _sph2d_renormalised_kernel(code, h, qx, qy, z, dh, dqx, dqy, args):
    """``sph2d.Renormalised2D.rhs``: the ordered pairs ``(i, j)`` as two sets of bands, ``i = k``
    (forward) and ``i = k + d`` (backward), along the corrected directions ``m_ij`` with weights
    ``w_j |B_i^{-T} grad W_ij|`` (zero where ``i`` is not interior), each added to ``i`` only. The
    reference's bincount over the ordered pairs (the forward ones, then the backward) adds, for a
    point, its forward pairs in ascending d and then its backward ones in descending d: the
    segments' order, into one accumulator."""
    bands, g, forward, backward, inverse_t, workspace = args
    offsets, inner, segments = bands[0], bands[4], bands[5]
    points, pairs, sums, scratch = workspace
    u, v, c = points[0], points[1], points[2]
    _velocities_and_celerities(h, qx, qy, g, u, v, c)
    n = h.size
    for r in range(3):
        scratch[r, :] = 0.0
    t0, t1, t2 = scratch[0], scratch[1], scratch[2]
    for s in range(segments.shape[0]):
        m, side, at, slot, count = segments[s, 0], segments[s, 1], segments[s, 2], segments[s, 3], segments[s, 4]
        d, stop, end = offsets[m], at + count, slot + count
        direction, weight = forward if side == 0 else backward
        # forward: i = the slot's point (at == slot), j = i + d; backward: i = slot + d (at), j = slot
        j = slot + d if side == 0 else slot
        _renormalised_band(code, g, weight[m, slot:end], direction[0, m, slot:end], direction[1, m, slot:end],
                           h[at:stop], u[at:stop], v[at:stop], c[at:stop], h[j:j + count], u[j:j + count],
                           v[j:j + count], c[j:j + count], t0[at:stop], t1[at:stop], t2[at:stop])
    dz = pairs[0]
    for m in range(offsets.size):
        d = offsets[m]
        _band_differences(z[:n - d], z[d:], dz[m, :n - d])
    _band_vector_sum(bands, dz, False, sums[3], sums[4], scratch[3:7])
    for k in range(inner.size):
        i = inner[k]
        h_i = h[i]
        bed_x = inverse_t[k, 0, 0] * sums[3, k] + inverse_t[k, 0, 1] * sums[4, k]
        bed_y = inverse_t[k, 1, 0] * sums[3, k] + inverse_t[k, 1, 1] * sums[4, k]
        dh[k] = -2.0 * t0[i]
        dqx[k] = -2.0 * t1[i] - g * h_i * bed_x
        dqy[k] = -2.0 * t2[i] - g * h_i * bed_y
    return np.inf, _largest_speed(inner, u, v, c, scratch[0])



def sph2d_kernel(name, flux_code):
    """The 2D SPH kernel ``name`` (``naive``, ``well-balanced`` or ``renormalised``) of one flux
    (``swbench.jit.compiled_variant``: the body a global, the code a closure cell)."""
    flux_code = int(flux_code)
    if name == "naive":
        def kernel(h, qx, qy, z, dh, dqx, dqy, args):
            return _sph2d_naive_kernel(flux_code, h, qx, qy, z, dh, dqx, dqy, args)
    elif name == "well-balanced":
        def kernel(h, qx, qy, z, dh, dqx, dqy, args):
            return _sph2d_well_balanced_kernel(flux_code, h, qx, qy, z, dh, dqx, dqy, args)
    elif name == "renormalised":
        def kernel(h, qx, qy, z, dh, dqx, dqy, args):
            return _sph2d_renormalised_kernel(flux_code, h, qx, qy, z, dh, dqx, dqy, args)
    else:
        raise ValueError(f"no 2D SPH kernel {name!r}")
    return compiled_variant("sph2d_kernel_" + name.replace("-", "_"), (flux_code,), kernel)
