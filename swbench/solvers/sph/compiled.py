"""The compiled (numba) 1D SPH kernels of the four variants (naive, difference form, sph-wb and
its difference form): ``operators`` operation for operation, the pair sums accumulating the ``a``
and ``b`` sides separately in pair order as ``numpy.bincount`` does, so both backends give
bit-identical results (``tests/test_backends.py`` checks it on every case).

``sph_kernel(variant, flux_code, one_band)`` is ``kernel(h, q, z, dh, dq, args) -> max_dt``, as
the FV kernels'. The rules of ``swbench.jit`` apply.
"""
from __future__ import annotations

import math

import numpy as np

from swbench.jit import BLOCK, compiled_variant, jit, jit_body, literal_switch
from swbench.solvers.fluxes import desingularised_velocities_into, scalar_flux, scalar_velocity


#: NAIVE: the hybrid sum sum_j 2 w_j F_ij W'_ij; DIFFERENCE: the seed's renormalisation's
#: difference form sum_j 2 w_j (F_ij - F_i) W'_ij (the same pair sums, minus 2 F_i C_i)
#: WELL_BALANCED_DIFFERENCE: sph-wb with every pair sum in difference form (``operators``)
NAIVE, WELL_BALANCED, DIFFERENCE, WELL_BALANCED_DIFFERENCE = 0, 1, 2, 3
#: rows of the point scratch array of ``sph_kernel``
_U, _C, _BIG_H, _FRACTION = range(4)


def sph_workspace(n_points, n_pairs, n_inner, n_bands):
    """Scratch arrays of the SPH kernels, allocated once per bound operator: per point (velocity,
    celerity, H, X), per pair (the values of the up to six pair sums), the six sums
    per interior point of a block (and of the last, shorter block), the two accumulators of
    ``_pair_sums`` and a block's bands."""
    block = min(BLOCK, n_inner)
    rest = n_inner % block or block
    return (np.empty((4, n_points)), np.empty((6, n_pairs)), np.empty((6, block)), np.empty((6, rest)),
            np.empty((2, n_points)), np.empty((n_bands, 4), dtype=np.int64))


@jit
def _block_bands(bands, first_point, stop_point, out):
    """The slots of each band that the points ``first_point .. stop_point - 1`` take part in:
    as a, the slots (a, a + d) with a in the range; as b, those with a + d in it."""
    for band in range(bands.shape[0]):
        d, begin, first = bands[band, 0], bands[band, 1], bands[band, 3]
        a0 = first_point - d
        out[band, 0] = d
        out[band, 1] = begin + (a0 - first)
        out[band, 2] = stop_point - a0
        out[band, 3] = a0


@jit
def upwind(f1, tie, left, right):
    """``swbench.solvers.sph.upwind``: by the sign of the mass flux, the mean where it is a tie.
    Two flat selects: the nested conditional expression kept the pair loop from vectorising
    (measured 3.7x slower)."""
    value = right if f1 < -tie else 0.5 * (left + right)
    return left if f1 > tie else value


@jit
def _sph_points(h, q, z, g, free_surface, u, c, big_h, fraction):
    """Velocity, celerity of the height the fluxes see (h, or H on the free surface) and the
    largest wave speed; the free-surface variants also H, X, and the largest flux scale
    ``H sqrt(g H)`` (their tie threshold). Branch-free selects in one loop per quantity, the
    reductions apart, so that every loop vectorises. Returns (wave height, speed, scale)."""
    n_all = h.size
    if free_surface:  # as ``operators``: the well-balanced variants desingularise u
        desingularised_velocities_into(h, q, u)
        for k in range(n_all):
            big_h[k] = h[k] + z[k]
        for k in range(n_all):
            total = big_h[k]
            positive = total > 0
            ratio = h[k] / (total if positive else 1.0)
            fraction[k] = ratio if positive else 0.0
        wave = big_h
    else:
        for k in range(n_all):
            u[k] = scalar_velocity(h[k], q[k])
        wave = h
    for k in range(n_all):
        c[k] = math.sqrt(g * wave[k])
    speed, scale = _speed_and_flux_scale(u, c, wave, free_surface)
    return wave, speed, scale


@jit
def _speed_and_flux_scale(u, c, wave, with_scale):
    """``max(0, *(|u| + c))`` and, ``with_scale``, ``max(0, *(wave c))`` (``H sqrt(g H)``) in
    one pass, four independent chains each (``_extreme``); the products and sums are the
    numpy reference's, elementwise."""
    s0 = s1 = s2 = s3 = f0 = f1 = f2 = f3 = 0.0
    n = u.size
    k = 0
    while k + 4 <= n:
        s0, s1 = max(s0, abs(u[k]) + c[k]), max(s1, abs(u[k + 1]) + c[k + 1])
        s2, s3 = max(s2, abs(u[k + 2]) + c[k + 2]), max(s3, abs(u[k + 3]) + c[k + 3])
        if with_scale:
            f0, f1 = max(f0, wave[k] * c[k]), max(f1, wave[k + 1] * c[k + 1])
            f2, f3 = max(f2, wave[k + 2] * c[k + 2]), max(f3, wave[k + 3] * c[k + 3])
        k += 4
    while k < n:
        s0 = max(s0, abs(u[k]) + c[k])
        if with_scale:
            f0 = max(f0, wave[k] * c[k])
        k += 1
    return max(max(s0, s1), max(s2, s3)), max(max(f0, f1), max(f2, f3))


@jit
def _pair_fluxes(code, g, bands, points, wave, f1, f2):
    """The flux of every pair, band by band (``operators``' bands: the pairs
    (k, k + d) of consecutive k, those outside the support weighted 0) through views, so that
    every index is the loop counter (an offset index may be negative as far as the compiler
    knows, and numba's wraparound select on it makes every load a gather)."""
    u, c = points[_U], points[_C]
    for band in range(bands.shape[0]):
        d, begin, count, first = bands[band, 0], bands[band, 1], bands[band, 2], bands[band, 3]
        u_i, wave_i, c_i = u[first:first + count], wave[first:first + count], c[first:first + count]
        u_j, wave_j, c_j = u[first + d:first + d + count], wave[first + d:first + d + count], c[first + d:first + d + count]
        out1, out2 = f1[begin:begin + count], f2[begin:begin + count]
        for p in range(count):
            out1[p], out2[p] = scalar_flux(code, wave_i[p], u_i[p], c_i[p], wave_j[p], u_j[p], c_j[p], g)


@jit
def _bed_differences(bands, z, dz):
    """``z_b - z_a`` of every pair (views as in ``_pair_fluxes``)."""
    for band in range(bands.shape[0]):
        d, begin, count, first = bands[band, 0], bands[band, 1], bands[band, 2], bands[band, 3]
        z_i, z_j, out = z[first:first + count], z[first + d:first + d + count], dz[begin:begin + count]
        for p in range(count):
            out[p] = z_j[p] - z_i[p]


@jit
def _free_surface_band(code, g, tie, wet_side, u_i, wave_i, c_i, x_i, u_j, wave_j, c_j, x_j, v0, v1, v2, v3, v4, v5):
    """One band's pair fluxes and six pair values in one loop: with every row a 1-D argument of
    its own the fused loop vectorises (measured 2.2 ns a pair, against 3.3 for the two passes)."""
    for p in range(v0.size):
        f1, f2 = scalar_flux(code, wave_i[p], u_i[p], c_i[p], wave_j[p], u_j[p], c_j[p], g)
        v0[p], v1[p], v2[p], v3[p], v4[p], v5[p] = _free_surface_value(tie, wet_side, f1, f2, wave_i[p], x_i[p],
                                                                       wave_j[p], x_j[p])


@jit
def _free_surface_bands(code, g, tie, wet_side, bands, points, values):
    """``_free_surface_band`` for every band, through views (as ``_pair_fluxes``)."""
    u, c, wave, fraction = points[_U], points[_C], points[_BIG_H], points[_FRACTION]
    for band in range(bands.shape[0]):
        d, begin, count, first = bands[band, 0], bands[band, 1], bands[band, 2], bands[band, 3]
        i, j, out = slice(first, first + count), slice(first + d, first + d + count), slice(begin, begin + count)
        _free_surface_band(code, g, tie, wet_side, u[i], wave[i], c[i], fraction[i], u[j], wave[j], c[j], fraction[j],
                           values[0, out], values[1, out], values[2, out], values[3, out], values[4, out],
                           values[5, out])


@jit
def _free_surface_value(tie, wet_side, f1, f2, wave_i, x_i, wave_j, x_j):
    """The six pair values of the well-balanced variants (``wave`` is H there): X_ij F_ij (two),
    X_ij^2, X_ij - 1, X_ij H_ij^2 (1 - X_ij), H_ij (1 - X_ij), with X_ij and H_ij upwinded by the
    sign of the mass flux and, for ``wet_side``, a dry upwind side taking the wet side's H
    (``operators``)."""
    xp = upwind(f1, tie, x_i, x_j)
    hp = upwind(f1, tie, wave_i, wave_j)
    upwind_dry = wet_side & (xp == 0)  # & of booleans, not ``and``: no branch
    hp = wave_i if upwind_dry & (x_i > 0) else hp
    hp = wave_j if upwind_dry & (x_j > 0) else hp
    dry = 1.0 - xp
    return xp * f1, xp * f2, xp * xp, xp - 1.0, xp * hp * hp * dry, hp * dry


@jit
def _one_band_value(weight_a, value_a, weight_b, value_b, sign):
    """A point's pair sum when it is the a of one pair and the b of one (one band): the two
    bincounts ``(0 + w_a v_a) + (0 + w_b (sign v_b))``, as ``_pair_sums`` adds them."""
    return (0.0 + weight_a * value_a) + (0.0 + weight_b * (sign * value_b))


@jit
def _pair_sums(n_sums, odd, bands, start, to_a, to_b, values, acc, sums):
    """``sums[m, i] = bincount(a, to_a v_m)[k] + bincount(b, to_b v_m)[k]`` at interior point
    ``k = start + i``, each bincount summed in pair order, as ``operators``'
    ``pair_sum``; the sum ``odd`` (if any) has an odd pair value, which b sees negated
    (``to_b (-v)``, the same number as ``(-to_b) v``).

    Banded pairs: every interior point is the a of one pair and the b of one pair in each band
    (``sph_kernel``'s caller checks it), and pair order is band order, so each bincount is
    ``((0 + x_band1) + x_band2) + ...``: one accumulation per band over contiguous views, which
    vectorises. Two bands or more: one band (one pair per side, the default h = dx) is summed in
    the rates' own pass (``_rates_pass_one_band``)."""
    n_inner = sums.shape[1]
    for m in range(n_sums):
        sign = -1.0 if m == odd else 1.0  # an exact negation
        total_a, total_b, total = acc[0, :n_inner], acc[1, :n_inner], sums[m]
        n_bands = bands.shape[0]
        for band in range(n_bands):
            d, begin, first = bands[band, 0], bands[band, 1], bands[band, 3]
            at = begin + start - first  # the pair whose a is the first interior point
            weight, value = to_a[at:at + n_inner], values[m, at:at + n_inner]
            if band == 0:
                for i in range(n_inner):
                    total_a[i] = 0.0 + weight[i] * value[i]
            else:
                for i in range(n_inner):
                    total_a[i] += weight[i] * value[i]
        for band in range(n_bands):
            d, begin, first = bands[band, 0], bands[band, 1], bands[band, 3]
            at = begin + start - d - first  # the pair whose b is the first interior point
            weight, value = to_b[at:at + n_inner], values[m, at:at + n_inner]
            # the last band's pass adds the two bincounts
            if band == 0:
                for i in range(n_inner):
                    total_b[i] = 0.0 + weight[i] * (sign * value[i])
            elif band < n_bands - 1:
                for i in range(n_inner):
                    total_b[i] += weight[i] * (sign * value[i])
            else:
                for i in range(n_inner):
                    total[i] = total_a[i] + (total_b[i] + weight[i] * (sign * value[i]))


# The rates at a point from its pair sums: one function per variant on scalars, behind one
# signature ``(h_i, H_i, X_i, u_i, g, C_i, s0 .. s5)`` (a variant reads what it needs; the loads
# of the others are dead code, which the compiler removes), and the two passes every variant
# shares: from the sums' rows (two bands or more), or from the pair values themselves with one
# band, each sum formed where it is read (``_one_band_value``): six (three) rows of sums
# written and read again cost sph-wb 11 % at n = 800 and 5-9 % at 10^4 (measured, the kernel
# alone). The same operations in the same order either way, so the rates are the same numbers;
# ``scale`` multiplies each rate once it is formed (``x * 1.0`` is exact).
@jit
def _naive_rate(h_i, big_h_i, x_i, u_i, g, c, s0, s1, s2, s3, s4, s5):
    return -2.0 * s0, -2.0 * s1 - g * h_i * s2


@jit
def _difference_rate(h_i, big_h_i, x_i, u_i, g, c, s0, s1, s2, s3, s4, s5):
    f1 = h_i * u_i  # the physical flux F_i, as swbench.solvers.fluxes.physical_flux
    f2 = f1 * u_i + 0.5 * g * h_i * h_i
    return -2.0 * (s0 - f1 * c), -2.0 * (s1 - f2 * c) - g * h_i * s2


@jit
def _well_balanced_rate(h_i, big_h_i, x_i, u_i, g, c, s0, s1, s2, s3, s4, s5):
    """The seed's sph-wb from its six sums (mass, momentum, A, B, P1, P2), Xbar_i = A / 2 (B + (1 - X_i) C_i)."""
    denominator = 2.0 * (s3 + (1.0 - x_i) * c)
    nonzero = denominator != 0
    ratio = s2 / (denominator if nonzero else 1.0)
    x_bar = ratio if nonzero else x_i
    source = g * s4 - 2.0 * g * x_bar * big_h_i * s5 + 2.0 * g * big_h_i * big_h_i * x_bar * (1.0 - x_i) * c
    return -2.0 * s0, -2.0 * s1 + source


@jit
def _well_balanced_difference_rate(h_i, big_h_i, x_i, u_i, g, c, s0, s1, s2, s3, s4, s5):
    """sph-wb with every sum in difference form, Xbar_i = A' / 2 B' (``operators``)."""
    f1 = big_h_i * u_i  # the physical flux of V_i = (H_i, H_i u_i), as swbench.solvers.fluxes.physical_flux
    f2 = f1 * u_i + 0.5 * g * big_h_i * big_h_i
    mass_d = s0 - x_i * f1 * c
    mom_d = s1 - x_i * f2 * c
    a_d = s2 - x_i * x_i * c
    b_d = s3 + (1.0 - x_i) * c
    p1_d = s4 - x_i * big_h_i * big_h_i * (1.0 - x_i) * c
    p2_d = s5 - big_h_i * (1.0 - x_i) * c
    nonzero = b_d != 0
    ratio = a_d / (2.0 * (b_d if nonzero else 1.0))
    x_bar = ratio if nonzero else x_i
    source = g * p1_d - 2.0 * g * x_bar * big_h_i * p2_d
    return -2.0 * mass_d, -2.0 * mom_d + source


#: ``_rate(variant, h_i, H_i, X_i, u_i, g, C_i, s0 .. s5) -> (dh_i, dq_i)``, unscaled
_rate = literal_switch("_rate", {NAIVE: _naive_rate, WELL_BALANCED: _well_balanced_rate,
                                 DIFFERENCE: _difference_rate, WELL_BALANCED_DIFFERENCE: _well_balanced_difference_rate})


# Each pass takes the interior points' values (views from the block's first interior point:
# indices are loop counters) and every row as a 1-D argument of its own.
@jit
def _rates_pass(variant, h, big_h, fraction, u, g, c_sum, scale, s0, s1, s2, s3, s4, s5, dh, dq):
    for i in range(dh.size):
        rate_h, rate_q = _rate(variant, h[i], big_h[i], fraction[i], u[i], g, c_sum[i], s0[i], s1[i], s2[i], s3[i],
                               s4[i], s5[i])
        dh[i], dq[i] = rate_h * scale[i], rate_q * scale[i]


# One band: ``ta``, ``tb`` the weights of the pairs whose a (b) is the point, ``aK``, ``bK`` their
# K-th pair values; the naive variants' third value (the bed difference) is odd: b sees it
# times ``sign2`` = -1 (1 for the others: an exact product).
@jit
def _rates_pass_one_band(variant, sign2, h, big_h, fraction, u, g, c_sum, scale, ta, tb, a0, b0, a1, b1, a2, b2, a3,
                         b3, a4, b4, a5, b5, dh, dq):
    for i in range(dh.size):
        rate_h, rate_q = _rate(
            variant, h[i], big_h[i], fraction[i], u[i], g, c_sum[i], _one_band_value(ta[i], a0[i], tb[i], b0[i], 1.0),
            _one_band_value(ta[i], a1[i], tb[i], b1[i], 1.0), _one_band_value(ta[i], a2[i], tb[i], b2[i], sign2),
            _one_band_value(ta[i], a3[i], tb[i], b3[i], 1.0), _one_band_value(ta[i], a4[i], tb[i], b4[i], 1.0),
            _one_band_value(ta[i], a5[i], tb[i], b5[i], 1.0))
        dh[i], dq[i] = rate_h * scale[i], rate_q * scale[i]


@jit
def _one_band_slots(bands, start, n_inner):
    """The slots of the pairs whose a (b) is the interior points ``start .. start + n_inner - 1``."""
    d, begin, first = bands[0, 0], bands[0, 1], bands[0, 3]
    at_a, at_b = begin + start - first, begin + start - d - first
    return slice(at_a, at_a + n_inner), slice(at_b, at_b + n_inner)


@jit
def _block_rates_one_band(variant, n_sums, odd, h, g, c_sum, scale, start, points, bands, to_a, to_b, values, acc,
                          sums, dh, dq):
    a, b = _one_band_slots(bands, start, dh.size)
    inner = slice(start, start + dh.size)
    sign2 = -1.0 if odd == 2 else 1.0
    _rates_pass_one_band(variant, sign2, h[inner], points[_BIG_H, inner], points[_FRACTION, inner], points[_U, inner],
                         g, c_sum, scale, to_a[a], to_b[b], values[0, a], values[0, b], values[1, a], values[1, b],
                         values[2, a], values[2, b], values[3, a], values[3, b], values[4, a], values[4, b],
                         values[5, a], values[5, b], dh, dq)


@jit
def _block_rates_of_sums(variant, n_sums, odd, h, g, c_sum, scale, start, points, bands, to_a, to_b, values, acc,
                         sums, dh, dq):
    _pair_sums(n_sums, odd, bands, start, to_a, to_b, values, acc, sums)
    inner = slice(start, start + dh.size)
    _rates_pass(variant, h[inner], points[_BIG_H, inner], points[_FRACTION, inner], points[_U, inner], g, c_sum, scale,
                sums[0], sums[1], sums[2], sums[3], sums[4], sums[5], dh, dq)


#: ``_block_rates(one_band, variant, n_sums, odd, ...)``: a block's rates from its pair values, the
#: sums formed in the rates' pass with one band (the default ``h = dx``), or summed band by band
#: first (``_pair_sums``; wider kernels, jittered particles). A literal of the kernel's variant,
#: chosen where the bands are known (``operators``), so that a one-band kernel does not
#: compile the band-by-band sums: measured (numba's compile events summed, the paper matrix's
#: kernels and loops in one process, empty cache, four interleaved pairs) 32.1-35.8 -> 27.6-32.1 s.
_block_rates = literal_switch("_block_rates", {True: _block_rates_one_band, False: _block_rates_of_sums})


# The SPH kernels work block by block of BLOCK interior points after the point pass: the
# pair values of the block's slots (those of a slot two blocks share are computed by both, the
# same operations giving the same numbers), its sums, its rates; with one band the sums are
# formed in the rates' pass (``_rates_pass_one_band``). Measured on sph-wb at n = 10^5
# (memory-bound: the six pair values of every slot written and read again): see the README's table.
@jit_body
def _sph_free_surface_kernel(variant, flux_code, one_band, h, q, z, dh, dq, args):
    """The well-balanced SPH operators (``operators``) in passes over arrays allocated
    once: point quantities, then block by block the pair values (fluxes and pair values in one
    pass a band), the six pair sums and the rates (one pass with one band). ``scale`` is ``1 / B_i`` when renormalised and 1
    otherwise (``x * 1.0`` is exact); ``rate`` is the static ``max_i sum_j w_j |W'_ij| |scale_i|``."""
    to_a, to_b, c_sum, scale, rate, start, g, tie_factor, bands, wet_side, workspace = args
    points, contributions, sums, last_sums, acc, block = workspace
    wave, speed, flux_scale = _sph_points(h, q, z, g, True, points[_U], points[_C], points[_BIG_H],
                                          points[_FRACTION])
    tie = tie_factor * flux_scale
    n_inner = dh.size
    for s in range(0, n_inner, sums.shape[1]):
        e = min(s + sums.shape[1], n_inner)
        block_sums = sums if e - s == sums.shape[1] else last_sums
        _block_bands(bands, start + s, start + e, block)
        _free_surface_bands(flux_code, g, tie, wet_side, block, points, contributions)
        _block_rates(one_band, variant, 6, -1, h, g, c_sum[s:e], scale[s:e], start + s, points, bands, to_a, to_b,
                     contributions, acc, block_sums, dh[s:e], dq[s:e])
    return 1.0 / (speed * rate) if speed > 0 else np.inf


@jit_body
def _sph_naive_kernel(variant, flux_code, one_band, h, q, z, dh, dq, args):
    """The naive and renormalised SPH operators: as ``_sph_free_surface_kernel``, the pair
    values being the fluxes themselves and the bed difference."""
    to_a, to_b, c_sum, scale, rate, start, g, _, bands, _, workspace = args
    points, contributions, sums, last_sums, acc, block = workspace
    wave, speed, _ = _sph_points(h, q, z, g, False, points[_U], points[_C], points[_BIG_H], points[_FRACTION])
    n_inner = dh.size
    for s in range(0, n_inner, sums.shape[1]):
        e = min(s + sums.shape[1], n_inner)
        block_sums = sums if e - s == sums.shape[1] else last_sums
        _block_bands(bands, start + s, start + e, block)
        _pair_fluxes(flux_code, g, block, points, wave, contributions[0], contributions[1])
        _bed_differences(block, z, contributions[2])
        _block_rates(one_band, variant, 3, 2, h, g, c_sum[s:e], scale[s:e], start + s, points, bands, to_a, to_b,
                     contributions, acc, block_sums, dh[s:e], dq[s:e])
    return 1.0 / (speed * rate) if speed > 0 else np.inf


def sph_kernel(variant, flux_code, one_band):
    """The SPH kernel of one variant and flux, for one band of pairs or more (``compiled_variant``)."""
    variant, flux_code, one_band = int(variant), int(flux_code), bool(one_band)
    if variant in (WELL_BALANCED, WELL_BALANCED_DIFFERENCE):
        def kernel(h, q, z, dh, dq, args):
            return _sph_free_surface_kernel(variant, flux_code, one_band, h, q, z, dh, dq, args)
    else:
        def kernel(h, q, z, dh, dq, args):
            return _sph_naive_kernel(variant, flux_code, one_band, h, q, z, dh, dq, args)

    return compiled_variant("sph_kernel", (variant, flux_code, one_band), kernel)
