"""Compiled (numba) spatial operators of the built-in solvers: the ``numba`` backend.

Each operator is one kernel ``kernel(h, q, z, dh, dq, args) -> max_dt`` that writes the
interior time derivatives into ``dh``, ``dq`` and returns the operator's stability bound at the
same state (the runner scales it by the CFL number), so a forward-Euler step evaluates the
fluxes once. ``args`` is a tuple of the operator's static data.

The kernels repeat the arithmetic of the numpy reference backend (``solvers.fluxes``,
``solvers.hydrostatic_upwind``, ``solvers.sph``) operation for operation, and the SPH pair sums
accumulate the ``a`` and ``b`` sides separately in pair order, as ``numpy.bincount`` does, so
the two backends give bit-identical results; ``tests/test_backends.py`` checks it on every case.
"""

from __future__ import annotations

import math

import numpy as np

try:
    from numba import njit

    AVAILABLE = True
except ImportError:  # pragma: no cover - numba is a dependency; this keeps numpy-only installs working
    AVAILABLE = False

    def njit(*args, **kwargs):
        def wrap(function):
            return function

        return wrap if not args or not callable(args[0]) else args[0]


BACKENDS = ("numba", "numpy") if AVAILABLE else ("numpy",)
DEFAULT_BACKEND = BACKENDS[0]
#: dataclass field metadata of every built-in solver's ``backend`` parameter
BACKEND_FIELD = {"choices": BACKENDS}

HLL, RUSANOV = 0, 1
FLUX_CODES = {"hll": HLL, "rusanov": RUSANOV}
DRY = 1e-12  # as solvers.fluxes.velocity


@njit(cache=True)
def _largest(values, initial):
    """``max(initial, *values)`` in four independent chains. max is exact, so any order gives
    the serial loop's result; the serial loop is one dependency chain, bound by the latency of
    each comparison (a max reduction does not vectorise without fast-math)."""
    m0 = m1 = m2 = m3 = initial
    n = values.size
    k = 0
    while k + 4 <= n:
        m0 = max(m0, values[k])
        m1 = max(m1, values[k + 1])
        m2 = max(m2, values[k + 2])
        m3 = max(m3, values[k + 3])
        k += 4
    while k < n:
        m0 = max(m0, values[k])
        k += 1
    return max(max(m0, m1), max(m2, m3))


@njit(cache=True)
def _smallest(values, initial):
    """``min(initial, *values)``, as ``_largest``."""
    m0 = m1 = m2 = m3 = initial
    n = values.size
    k = 0
    while k + 4 <= n:
        m0 = min(m0, values[k])
        m1 = min(m1, values[k + 1])
        m2 = min(m2, values[k + 2])
        m3 = min(m3, values[k + 3])
        k += 4
    while k < n:
        m0 = min(m0, values[k])
        k += 1
    return min(min(m0, m1), min(m2, m3))


@njit(cache=True)
def _velocity(h, q):
    return q / h if h > DRY else 0.0


@njit(cache=True)
def _hll(h_l, u_l, c_l, h_r, u_r, c_r, g):
    s_l = min(u_l - c_l, u_r - c_r)
    s_r = max(u_l + c_l, u_r + c_r)
    if h_l <= 0:
        s_l = u_r - 2.0 * c_r
    if h_r <= 0:
        s_r = u_l + 2.0 * c_l
    if h_l <= 0 and h_r <= 0:
        return 0.0, 0.0
    hu_l = h_l * u_l
    hu_r = h_r * u_r
    f1_l, f2_l = hu_l, hu_l * u_l + 0.5 * g * h_l * h_l
    f1_r, f2_r = hu_r, hu_r * u_r + 0.5 * g * h_r * h_r
    if s_l >= 0:
        return f1_l, f2_l
    if s_r <= 0:
        return f1_r, f2_r
    width = s_r - s_l
    star1 = (s_r * f1_l - s_l * f1_r + s_l * s_r * (h_r - h_l)) / width
    star2 = (s_r * f2_l - s_l * f2_r + s_l * s_r * (h_r * u_r - h_l * u_l)) / width
    return star1, star2


@njit(cache=True)
def _rusanov(h_l, u_l, c_l, h_r, u_r, c_r, g):
    speed = max(abs(u_l) + c_l, abs(u_r) + c_r)
    hu_l = h_l * u_l
    hu_r = h_r * u_r
    f2_l = hu_l * u_l + 0.5 * g * h_l * h_l
    f2_r = hu_r * u_r + 0.5 * g * h_r * h_r
    f1 = 0.5 * (hu_l + hu_r) - 0.5 * speed * (h_r - h_l)
    f2 = 0.5 * (f2_l + f2_r) - 0.5 * speed * (h_r * u_r - h_l * u_l)
    return f1, f2


@njit(cache=True)
def _flux(code, h_l, u_l, c_l, h_r, u_r, c_r, g):
    """Flux between two states with their celerities ``c = sqrt(g h)`` computed once per point."""
    if code == HLL:
        return _hll(h_l, u_l, c_l, h_r, u_r, c_r, g)
    return _rusanov(h_l, u_l, c_l, h_r, u_r, c_r, g)


# --- hydrostatic upwind FV (Berthon & Foucher 2012) ---------------------------------------
@njit(cache=True)
def hydrostatic_upwind_kernel(h, q, z, dh, dq, args):
    w, datum_offset, g, flux_code, wet_side = args
    n_all = h.size
    big_h = np.empty(n_all)
    fraction = np.empty(n_all)
    u = np.empty(n_all)
    c = np.empty(n_all)
    wave_speed = np.empty(n_all)
    # reductions (max, min) sit apart (_largest, _smallest): mixed in, they keep the arithmetic
    # loops from vectorising (measured: 3x slower point loop)
    for k in range(n_all):
        big_h[k] = h[k] + z[k] + datum_offset
        fraction[k] = h[k] / big_h[k] if big_h[k] > 0 else 0.0
        u[k] = _velocity(h[k], q[k])
        c[k] = math.sqrt(g * big_h[k])
        wave_speed[k] = abs(u[k]) + c[k]
    speed = _largest(wave_speed, 0.0)
    n_face = n_all - 1
    f_mass = np.empty(n_face)
    mass = np.empty(n_face)
    mom = np.empty(n_face)
    x_face = np.empty(n_face)
    h_face = np.empty(n_face)
    for k in range(n_face):
        f1, f2 = _flux(flux_code, big_h[k], u[k], c[k], big_h[k + 1], u[k + 1], c[k + 1], g)
        if f1 > 0:
            xf, hf = fraction[k], big_h[k]
        else:
            xf, hf = fraction[k + 1], big_h[k + 1]
        if wet_side and xf == 0:
            if fraction[k] > 0:
                hf = big_h[k]
            if fraction[k + 1] > 0:
                hf = big_h[k + 1]
        f_mass[k] = f1
        mass[k] = xf * f1
        mom[k] = xf * f2
        x_face[k] = xf
        h_face[k] = hf
    for i in range(dh.size):
        j = i + 1
        inner_h, inner_x = big_h[j], fraction[j]
        dh[i] = -(mass[j] - mass[j - 1]) / w[i]
        source = 0.5 * g * inner_h * (h_face[j] * (x_face[j] - inner_x) - h_face[j - 1] * (x_face[j - 1] - inner_x))
        dq[i] = (source - (mom[j] - mom[j - 1])) / w[i]
    dt = np.inf
    w_min = _smallest(w, np.inf)
    if speed > 0:
        dt = w_min / speed
    emptying = np.empty(dh.size)  # the time for a cell's outflow to empty it
    for i in range(dh.size):
        outflow = max(0.0, f_mass[i + 1]) - min(0.0, f_mass[i])
        emptying[i] = w[i] * big_h[i + 1] / outflow if outflow > 0 else np.inf
    return _smallest(emptying, dt)


# --- SPH family -------------------------------------------------------------------------
NAIVE, WELL_BALANCED = 0, 1


@njit(cache=True)
def _accumulate(acc, column, i, j, to_i, to_j, b_row):
    acc[2 * column, i] += to_i
    acc[2 * column + b_row, j] += to_j


@njit(cache=True)
def _pair_total(acc, column, k, b_row):
    """Pair sum ``column`` at point k: a side + b side, or the merged row (whose b row is
    zero, and T + 0.0 == T since a merged total is never -0.0)."""
    return acc[2 * column, k] + acc[2 * column + 1, k] if b_row else acc[2 * column, k]


@njit(cache=True)
def _sph_pair_sums(flux_code, variant, geometry, points, tie, g, acc, b_row):
    """The pair loop of ``sph_kernel``. Each of its two call sites passes a constant
    ``flux_code``, so that the compiler specialises it and the flux is not chosen anew in every
    pair (measured: the per-pair choice cost 5 % of the sph-wb kernel)."""
    a, b, to_a, to_b = geometry
    wave, u, c, z, fraction, big_h = points
    for p in range(a.size):
        i, j = a[p], b[p]
        f1, f2 = _flux(flux_code, wave[i], u[i], c[i], wave[j], u[j], c[j], g)
        wi, wj = to_a[p], to_b[p]
        if variant == NAIVE:
            _accumulate(acc, 0, i, j, wi * f1, wj * f1, b_row)
            _accumulate(acc, 1, i, j, wi * f2, wj * f2, b_row)
            dz = z[j] - z[i]
            _accumulate(acc, 2, i, j, wi * dz, -wj * dz, b_row)
        else:
            if f1 > tie:
                xp, hp = fraction[i], big_h[i]
            elif f1 < -tie:
                xp, hp = fraction[j], big_h[j]
            else:
                xp, hp = 0.5 * (fraction[i] + fraction[j]), 0.5 * (big_h[i] + big_h[j])
            dry = 1.0 - xp
            v = xp * f1
            _accumulate(acc, 0, i, j, wi * v, wj * v, b_row)
            v = xp * f2
            _accumulate(acc, 1, i, j, wi * v, wj * v, b_row)
            v = xp * xp
            _accumulate(acc, 2, i, j, wi * v, wj * v, b_row)
            v = xp - 1.0
            _accumulate(acc, 3, i, j, wi * v, wj * v, b_row)
            v = xp * hp * hp * dry
            _accumulate(acc, 4, i, j, wi * v, wj * v, b_row)
            v = hp * dry
            _accumulate(acc, 5, i, j, wi * v, wj * v, b_row)


@njit(cache=True)
def sph_kernel(h, q, z, dh, dq, args):
    (a, b, to_a, to_b, c_sum, b_factor, abs_sum, start, stop, g, flux_code, variant,
     renormalise, tie_factor, acc, one_pair_per_side) = args
    n_all = h.size
    u = np.empty(n_all)
    wave = np.empty(n_all)
    c = np.empty(n_all)
    big_h = np.empty(n_all)
    fraction = np.empty(n_all)
    wave_speed = np.empty(n_all)
    for k in range(n_all):
        u[k] = _velocity(h[k], q[k])
        if variant == WELL_BALANCED:
            big_h[k] = h[k] + z[k]
            fraction[k] = h[k] / big_h[k] if big_h[k] > 0 else 0.0
            wave[k] = big_h[k]
        else:
            wave[k] = h[k]
        c[k] = math.sqrt(g * wave[k])
        wave_speed[k] = abs(u[k]) + c[k]
    # reductions apart, so that the loop above vectorises
    speed = _largest(wave_speed, 0.0)
    tie = 0.0
    if variant == WELL_BALANCED:
        flux_scale = np.empty(n_all)
        for k in range(n_all):
            flux_scale[k] = big_h[k] * c[k]  # H sqrt(g H): c = sqrt(g H) in this variant
        tie = tie_factor * _largest(flux_scale, 0.0)
    # acc[2 m, k] and acc[2 m + 1, k]: the a-side and b-side parts of pair sum m at point k,
    # summed apart in pair order as numpy.bincount(a) + numpy.bincount(b) does. When no point
    # has two pairs on one side (one pair per neighbour offset: the default h = dx), both sides
    # go to row 2 m and the total (0 + x_first) + x_second is (0 + x_a) + (0 + x_b) exactly;
    # row 2 m + 1 then stays zero from allocation, and half the rows need zeroing each step.
    used = 6 if variant == NAIVE else 12
    b_row = 0 if one_pair_per_side else 1
    for m in range(0, used, 2 - b_row):
        acc[m, :] = 0.0
    geometry = (a, b, to_a, to_b)
    points = (wave, u, c, z, fraction, big_h)
    if flux_code == HLL:
        _sph_pair_sums(HLL, variant, geometry, points, tie, g, acc, b_row)
    else:
        _sph_pair_sums(RUSANOV, variant, geometry, points, tie, g, acc, b_row)
    for i in range(stop - start):
        k = start + i
        mass = _pair_total(acc, 0, k, b_row)
        mom = _pair_total(acc, 1, k, b_row)
        if variant == NAIVE:
            dz_sum = _pair_total(acc, 2, k, b_row)
            dh[i] = -2.0 * mass
            dq[i] = -2.0 * mom - g * h[k] * dz_sum
        else:
            A = _pair_total(acc, 2, k, b_row)
            B = _pair_total(acc, 3, k, b_row)
            P1 = _pair_total(acc, 4, k, b_row)
            P2 = _pair_total(acc, 5, k, b_row)
            x_i, h_i = fraction[k], big_h[k]
            denominator = 2.0 * (B + (1.0 - x_i) * c_sum[i])
            x_bar = A / denominator if denominator != 0 else x_i
            source = g * P1 - 2.0 * g * x_bar * h_i * P2 + 2.0 * g * h_i * h_i * x_bar * (1.0 - x_i) * c_sum[i]
            dh[i] = -2.0 * mass
            dq[i] = -2.0 * mom + source
    if renormalise:
        rates = np.empty(stop - start)
        for i in range(stop - start):
            scale = 1.0 / b_factor[i]
            dh[i] = dh[i] * scale
            dq[i] = dq[i] * scale
            rates[i] = abs_sum[i] * abs(scale)
        rate = _largest(rates, 0.0)
    else:
        rate = _largest(abs_sum[: stop - start], 0.0)
    return 1.0 / (speed * rate) if speed > 0 else np.inf


# --- MUSCL with hydrostatic reconstruction (Audusse et al. 2004) ---------------------------
MINMOD, VAN_LEER = 0, 1
LIMITER_CODES = {"minmod": MINMOD, "van-leer": VAN_LEER}


@njit(cache=True)
def _limit(code, a, b):
    product = a * b
    if code == MINMOD:
        if product > 0:
            return a if abs(a) < abs(b) else b
        return 0.0
    if product > 0:
        return 2.0 * product / (a + b)
    return 0.0


@njit(cache=True)
def _reconstruct(values, code, right, left):
    for r in range(values.size - 2):
        k = r + 1
        slope = _limit(code, values[k] - values[k - 1], values[k + 1] - values[k])
        right[r] = values[k] + 0.5 * slope
        left[r] = values[k] - 0.5 * slope


@njit(cache=True)
def muscl_kernel(h, q, z, dh, dq, args):
    w, g, flux_code, limiter = args
    n_all = h.size
    u = np.empty(n_all)
    eta = np.empty(n_all)
    for k in range(n_all):
        u[k] = _velocity(h[k], q[k])
        eta[k] = h[k] + z[k]
    wave_speed = np.empty(n_all)
    for k in range(n_all):  # reductions apart, so that the loop above vectorises
        wave_speed[k] = abs(u[k]) + math.sqrt(g * h[k])
    speed = _largest(wave_speed, 0.0)
    m = n_all - 2
    h_right, h_left = np.empty(m), np.empty(m)
    eta_right, eta_left = np.empty(m), np.empty(m)
    u_right, u_left = np.empty(m), np.empty(m)
    _reconstruct(h, limiter, h_right, h_left)
    _reconstruct(eta, limiter, eta_right, eta_left)
    _reconstruct(u, limiter, u_right, u_left)
    n_face = m - 1
    f_mass, minus, plus = np.empty(n_face), np.empty(n_face), np.empty(n_face)
    speed_m, speed_p = np.empty(n_face), np.empty(n_face)
    for f in range(n_face):
        hm, hp = h_right[f], h_left[f + 1]
        zm, zp = eta_right[f] - h_right[f], eta_left[f + 1] - h_left[f + 1]
        z_star = max(zm, zp)
        hm_star = max(0.0, eta_right[f] - z_star)
        hp_star = max(0.0, eta_left[f + 1] - z_star)
        um, up = u_right[f], u_left[f + 1]
        cm, cp = math.sqrt(g * hm_star), math.sqrt(g * hp_star)
        f1, f2 = _flux(flux_code, hm_star, um, cm, hp_star, up, cp, g)
        f_mass[f] = f1
        minus[f] = f2 + 0.5 * g * (hm * hm - hm_star * hm_star)
        plus[f] = f2 + 0.5 * g * (hp * hp - hp_star * hp_star)
        speed_m[f] = abs(um) + cm
        speed_p[f] = abs(up) + cp
    speed = max(speed, max(_largest(speed_m, 0.0), _largest(speed_p, 0.0)))
    w_min = _smallest(w, np.inf)
    for i in range(dh.size):
        r = i + 1
        z_r = eta_right[r] - h_right[r]
        z_l = eta_left[r] - h_left[r]
        source = -g * 0.5 * (h_left[r] + h_right[r]) * (z_r - z_l)
        dh[i] = -(f_mass[i + 1] - f_mass[i]) / w[i]
        dq[i] = (source - (minus[i + 1] - plus[i])) / w[i]
    return w_min / speed if speed > 0 else np.inf
