"""Compiled (numba) spatial operators of the built-in solvers: the ``numba`` backend.

Each operator is one kernel ``kernel(h, q, z, dh, dq, args) -> max_dt`` that writes the
interior time derivatives into ``dh``, ``dq`` and returns the operator's stability bound at the
same state (the runner scales it by the CFL number), so a forward-Euler step evaluates the
fluxes once. ``args`` is a tuple of the operator's static data.

The kernels repeat the arithmetic of the numpy reference backend (``swbench.solvers.fluxes``,
``swbench.solvers.hydrostatic_upwind``, ``swbench.solvers.sph``) operation for operation, and the SPH pair sums
accumulate the ``a`` and ``b`` sides separately in pair order, as ``numpy.bincount`` does, so
the two backends give bit-identical results; ``tests/test_backends.py`` checks it on every case.

How they are written, for the vector units (issue #16; each rule measured where it applies):
every quantity in a pass of its own over work arrays allocated once per bound operator (the
``*_workspace`` functions), branch-free (both sides of a select computed, a division's divisor
guarded; flat selects, not nested conditional expressions), the max and min reductions in loops
of their own; indices that are loop counters (views, not ``a[offset + i]``: numba's wraparound
select on an index the compiler cannot prove non-negative turns each load into a gather); the
arrays of a pass passed as 1-D arguments, not as rows of one 2-D array (LLVM gives up the
run-time alias checks beyond a few pairs of arrays); scalars, not arrays, into the small
functions called inside a loop (an array argument costs reference counting per call). Without
fast-math LLVM keeps the order of every floating-point operation, so a vectorised loop gives the
scalar loop's results to the last bit.
"""

from __future__ import annotations

import math

import numpy as np

from swbench import compiled_cache
from swbench.solvers import fluxes

try:
    from numba import njit, types
    from numba.extending import overload

    AVAILABLE = True
except ImportError:  # pragma: no cover - numba is a dependency; this keeps numpy-only installs working
    AVAILABLE = False

    def njit(*args, **kwargs):
        def wrap(function):
            return function

        return wrap if not args or not callable(args[0]) else args[0]

#: numba's options for every compiled function of swbench. ``error_model="numpy"``: a float
#: division follows IEEE 754 (x / 0 is inf or NaN, as in numpy) instead of raising Python's
#: ZeroDivisionError; the test for a zero divisor that Python's model puts before every division
#: keeps a loop with a division from vectorising (measured: a loop of divisions 4.5x slower).
#: Every division in the kernels has a guarded divisor (a select), so no result changes.
#: ``cache``: numba's disk cache, only where ``swbench.compiled_cache`` keys it by the source of
#: every module a run executes (numba's own stamp is the defining file alone: stale code).
JIT_OPTIONS = {"cache": compiled_cache.enabled(), "error_model": "numpy"}


def jit(function):
    """``numba.njit`` with ``JIT_OPTIONS``."""
    return njit(**JIT_OPTIONS)(function)


def jit_body(function):
    """``jit`` for a kernel's body, compiled into the variant's closure that calls it (numba's
    ``inline="always"``, at its IR level) instead of on its own. numba compiles every function
    a compiled function calls as a function of its own, then links its code into the caller's
    module and optimises and generates machine code for the whole again: a body called by a
    closure was optimised and code-generated twice with everything it calls. Measured (numba's
    compile events summed, the paper matrix's six kernels and three time loops compiled in one
    process with an empty cache, three interleaved pairs): 35.9-39.6 -> 29.4-31.8 s. Inlining
    more does not pay: the scalar helpers, inlined at each of their call sites, cost numba's
    typing more than they save (35 -> 41 s), and the passes a body calls once gain nothing
    (31.0-32.3 -> 30.2-31.0 s)."""
    return njit(inline="always", **JIT_OPTIONS)(function)


def literal_switch(name, choices):
    """``switch(code, *args)``, calling ``choices[code](*args)`` (``choices``: a mapping of the
    codes to functions of one signature), for a ``code`` that the compiled caller holds as a
    literal (a variant's closure cell, passed down; ``True`` and ``False`` are the codes 1 and 0). numba types and compiles both sides of an ``if`` on a literal argument (its
    dead-branch pruning resolves only comparisons with None), so every kernel compiled and
    optimised each branch of every such ``if`` in it (the SPH rates' four variants, both fluxes):
    here numba's typing sees the literal and compiles the chosen function alone into the caller
    (``overload``). Called from Python it calls the choice; compiled, the code must be a literal
    (numba's typing error names the switch otherwise)."""
    def switch(code, *args):
        return choices[int(code)](*args)

    switch.__name__ = switch.__qualname__ = name
    if AVAILABLE:
        @overload(switch, prefer_literal=True)
        def _typed(code, *args):
            if isinstance(code, (types.IntegerLiteral, types.BooleanLiteral)):
                chosen = choices[int(code.literal_value)]

                def call_chosen(code, *args):
                    return chosen(*args)

                return call_chosen
            return None

    return switch


BACKENDS = ("numba", "numpy") if AVAILABLE else ("numpy",)
DEFAULT_BACKEND = BACKENDS[0]
#: dataclass field metadata of every built-in solver's ``backend`` parameter
BACKEND_FIELD = {"choices": BACKENDS}

#: points a block of a kernel's passes after its point pass (first-order FV: faces, rates and
#: emptying times; SPH: pair values, sums and rates), so that a block's intermediate values are
#: still in cache when the next pass reads them (measured at n = 10^5: the README's table)
_BLOCK = 2048

HLL, RUSANOV = 0, 1
FLUX_CODES = {"hll": HLL, "rusanov": RUSANOV}
DRY = 1e-12  # as swbench.solvers.fluxes.velocity
_DESINGULARISATION_DEPTH = fluxes.DESINGULARISATION_DEPTH
_DESINGULARISATION_DEPTH4 = fluxes.DESINGULARISATION_DEPTH ** 4


@jit
def _pick(a, b, largest):
    return max(a, b) if largest else min(a, b)


@jit
def _extreme(values, initial, largest):
    """``max(initial, *values)`` (or ``min``) in four independent chains. max and min are exact,
    so any order gives the serial loop's result; the serial loop is one dependency chain, bound
    by the latency of each comparison (the reduction does not vectorise without fast-math)."""
    m0 = m1 = m2 = m3 = initial
    n = values.size
    k = 0
    while k + 4 <= n:
        m0 = _pick(m0, values[k], largest)
        m1 = _pick(m1, values[k + 1], largest)
        m2 = _pick(m2, values[k + 2], largest)
        m3 = _pick(m3, values[k + 3], largest)
        k += 4
    while k < n:
        m0 = _pick(m0, values[k], largest)
        k += 1
    return _pick(_pick(m0, m1, largest), _pick(m2, m3, largest), largest)


@jit
def _largest(values, initial):
    return _extreme(values, initial, True)


@jit
def _smallest(values, initial):
    return _extreme(values, initial, False)


#: the bits of a double but its sign
_MAGNITUDE_BITS = 0x7FFFFFFFFFFFFFFF


@jit
def _order_key(bits):
    """An integer whose order is the double's: the bits of a non-negative double read as int64
    order as the values; for a negative one, xor-ing all but the sign bit reverses theirs (-0 keys
    just below +0, a NaN beyond the infinities). The map is its own inverse."""
    return bits ^ ((bits >> 63) & _MAGNITUDE_BITS)


@jit
def _range(values):
    """``(min, max)`` of ``values`` in one pass over their order keys (``_order_key``): an integer
    min and max vectorise, where a float one does not without fast-math (LLVM's vectoriser wants
    the function attribute "no-nans-fp-math", which numba does not set; measured: 0.16 against
    0.4 ns an element for four independent float chains). The values are those of the float
    reduction but for -0 (below +0 here) and NaN (beyond the infinities): ``stepping._check``,
    the caller, has counted the NaNs and compares the minimum with 0 only."""
    if values.size == 0:
        return np.inf, -np.inf
    bits = values.view(np.int64)
    lowest = highest = _order_key(bits[0])
    for k in range(bits.size):
        key = _order_key(bits[k])
        lowest = key if key < lowest else lowest
        highest = key if key > highest else highest
    return np.int64(_order_key(lowest)).view(np.float64), np.int64(_order_key(highest)).view(np.float64)


@jit
def _largest_magnitudes(first, second):
    """``(max(0, *|first|), max(0, *|second|))`` of two arrays of one size in one pass: the bits of
    ``|x|`` (the sign bit cleared) order as the values (``_order_key``), so an integer max, which
    vectorises, gives the float maximum exactly (a NaN's bits are beyond the infinities')."""
    a = b = np.int64(0)  # the bits of +0.0
    first_bits, second_bits = first.view(np.int64), second.view(np.int64)
    for k in range(first_bits.size):
        x, y = first_bits[k] & _MAGNITUDE_BITS, second_bits[k] & _MAGNITUDE_BITS
        a = x if x > a else a
        b = y if y > b else b
    return np.int64(a).view(np.float64), np.int64(b).view(np.float64)


@jit
def _velocity(h, q):
    """``swbench.solvers.fluxes.velocity``: both sides of the select computed (the division
    guarded), so that a loop of it vectorises."""
    wet = h > DRY
    ratio = q / (h if wet else 1.0)
    return ratio if wet else 0.0


@jit
def _desingularised_velocity(h, q):
    """``swbench.solvers.fluxes.desingularised_velocity``, the same operations in the same order."""
    wet = h >= _DESINGULARISATION_DEPTH
    damped = math.sqrt(2.0) * h * q / math.sqrt((h * h) * (h * h) + _DESINGULARISATION_DEPTH4)
    ratio = q / (h if wet else 1.0)
    return ratio if wet else damped


@jit
def _desingularised_velocities(h, q, u):
    """``u = _desingularised_velocity(h, q)`` at every point: ``q / h`` in one loop, then the
    damped value at the points below the desingularisation depth, if there are any. Computed
    for every point, as a select, the damped branch's square root and division cost 3x the
    whole of the usual case. The points below are counted in the loop (an integer sum
    vectorises; a float minimum in a pass of its own was a tenth of the MUSCL kernel), and a NaN
    depth cannot hide one as it could hide behind a minimum."""
    shallow = 0
    for k in range(h.size):
        h_k = h[k]
        wet = h_k >= _DESINGULARISATION_DEPTH
        u[k] = q[k] / (h_k if wet else 1.0)
        shallow += 0 if wet | (h_k != h_k) else 1
    if shallow:
        for k in range(h.size):
            u[k] = _desingularised_velocity(h[k], q[k])


@jit
def _hll(h_l, u_l, c_l, h_r, u_r, c_r, g):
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
def _rusanov(h_l, u_l, c_l, h_r, u_r, c_r, g):
    speed = max(abs(u_l) + c_l, abs(u_r) + c_r)
    hu_l = h_l * u_l
    hu_r = h_r * u_r
    f2_l = hu_l * u_l + 0.5 * g * h_l * h_l
    f2_r = hu_r * u_r + 0.5 * g * h_r * h_r
    f1 = 0.5 * (hu_l + hu_r) - 0.5 * speed * (h_r - h_l)
    f2 = 0.5 * (f2_l + f2_r) - 0.5 * speed * (h_r * u_r - h_l * u_l)
    return f1, f2


#: ``_flux(code, h_l, u_l, c_l, h_r, u_r, c_r, g)``: the flux ``code`` (HLL, RUSANOV) between two
#: states with their celerities ``c = sqrt(g h)`` computed once per point
_flux = literal_switch("_flux", {HLL: _hll, RUSANOV: _rusanov})


# A kernel per variant: ``kernel(h, q, z, dh, dq, args)`` is a closure over the variant's codes
# calling the shared body with them. numba compiles a closure's cells in as literals (a tuple of
# them it would not) and each body passes them down to its loops, so a kernel compiles only its
# own variant: numba types both sides of an ``if`` on a literal, so one kernel of every variant
# compiled all of them, most of a cold start's compile time (numba's compile events). The cells
# are numbers only, the body a global: numba's disk cache keys a closure by the pickle of what
# it closes over, and a dispatcher's pickle differs from process to process (a closure over the
# body missed the cache in every new process). The name gives each variant an index file of
# its own, so workers compiling different variants do not write one.
_VARIANTS = {}


def _variant(name, codes, kernel):
    """The compiled kernel ``kernel`` of the variant ``codes``, compiled when first called."""
    key = (name, *codes)
    if key not in _VARIANTS:
        kernel.__qualname__ = kernel.__name__ = "_".join(map(str, key))
        _VARIANTS[key] = jit(kernel)
    return _VARIANTS[key]


# --- hydrostatic upwind FV (Berthon & Foucher 2012) ---------------------------------------
def hydrostatic_upwind_workspace(n_points):
    """Scratch of ``hydrostatic_upwind_kernel``, allocated once per bound operator: per point
    H, X, u, c, |u| + c; per face the mass flux, X F (two), X, H; per cell its emptying time."""
    return np.empty((5, n_points)), np.empty((5, n_points - 1)), np.empty(n_points - 2)


@jit_body
def _hydrostatic_upwind_kernel(flux_code, wet_side, h, q, z, dh, dq, args):
    """``swbench.solvers.hydrostatic_upwind`` in passes over arrays allocated once, each pass
    branch-free (selects), the max and min reductions in loops of their own: mixed in, they keep
    the arithmetic loops from vectorising. ``w_min`` is the static ``min(w)``."""
    w, w_min, datum_offset, g, workspace = args
    points, faces, emptying = workspace
    big_h, fraction, u, c, wave_speed = points[0], points[1], points[2], points[3], points[4]
    f_mass, mass, mom, x_face, h_face = faces[0], faces[1], faces[2], faces[3], faces[4]
    _upwind_points(h, q, z, datum_offset, g, big_h, fraction, u, c, wave_speed)
    speed = _largest(wave_speed, 0.0)
    dt = w_min / speed if speed > 0 else np.inf
    # the face and cell passes block by block (as the SPH kernels'), views from the block's start
    n_faces, n_cells = f_mass.size, dh.size  # faces i and i + 1 are cell i's
    for start in range(0, n_faces, _BLOCK):
        stop = min(start + _BLOCK, n_faces)
        _upwind_faces(flux_code, g, wet_side, big_h[start:], fraction[start:], u[start:], c[start:],
                      f_mass[start:stop], mass[start:stop], mom[start:stop], x_face[start:stop], h_face[start:stop])
        first, last = max(start - 1, 0), min(stop - 1, n_cells)  # the cells both of whose faces are done
        _upwind_rates(w[first:last], g, big_h[first:], fraction[first:], mass[first:], mom[first:], x_face[first:],
                      h_face[first:], dh[first:last], dq[first:last])
        _emptying_times(w[first:last], big_h[first:], f_mass[first:], emptying[first:last])
        dt = _smallest(emptying[first:last], dt)
    return dt


def hydrostatic_upwind_kernel(flux_code, wet_side):
    """The hydrostatic upwind kernel of one flux and shoreline treatment (``_variant``)."""
    flux_code, wet_side = int(flux_code), bool(wet_side)

    def kernel(h, q, z, dh, dq, args):
        return _hydrostatic_upwind_kernel(flux_code, wet_side, h, q, z, dh, dq, args)

    return _variant("hydrostatic_upwind_kernel", (flux_code, wet_side), kernel)


# Each pass below takes its arrays as 1-D arguments of their own, not as rows of the work
# arrays: so passed, its loop vectorises without checking every row against every other at
# run time (measured on the SPH pair loop: 3.4 -> 2.2 ns a pair).
@jit
def _upwind_points(h, q, z, datum_offset, g, big_h, fraction, u, c, wave_speed):
    for k in range(h.size):
        h_k = h[k]
        total = h_k + z[k] + datum_offset
        positive = total > 0
        ratio = h_k / (total if positive else 1.0)
        velocity = _velocity(h_k, q[k])
        celerity = math.sqrt(g * total)
        big_h[k] = total
        fraction[k] = ratio if positive else 0.0
        u[k] = velocity
        c[k] = celerity
        wave_speed[k] = abs(velocity) + celerity


@jit
def _upwind_rates(w, g, big_h, fraction, mass, mom, x_face, h_face, dh, dq):
    for i in range(dh.size):
        j = i + 1
        inner_h, inner_x = big_h[j], fraction[j]
        dh[i] = -(mass[j] - mass[j - 1]) / w[i]
        source = 0.5 * g * inner_h * (h_face[j] * (x_face[j] - inner_x) - h_face[j - 1] * (x_face[j - 1] - inner_x))
        dq[i] = (source - (mom[j] - mom[j - 1])) / w[i]


@jit
def _emptying_times(w, big_h, f_mass, emptying):
    """The time for a cell's outflow to empty it (inf where nothing flows out)."""
    for i in range(emptying.size):
        outflow = max(0.0, f_mass[i + 1]) - min(0.0, f_mass[i])
        active = outflow > 0
        time = w[i] * big_h[i + 1] / (outflow if active else 1.0)
        emptying[i] = time if active else np.inf


@jit
def _upwind_faces(code, g, wet_side, big_h, fraction, u, c, f_mass, mass, mom, x_face, h_face):
    """Fluxes of H and X, H upwinded by the sign of the mass flux (Berthon & Foucher 2012);
    ``wet_side``: a dry upwind side takes the wet side's H."""
    for k in range(f_mass.size):
        h_l, h_r, x_l, x_r = big_h[k], big_h[k + 1], fraction[k], fraction[k + 1]
        f1, f2 = _flux(code, h_l, u[k], c[k], h_r, u[k + 1], c[k + 1], g)
        from_left = f1 > 0
        xf = x_l if from_left else x_r
        hf = h_l if from_left else h_r
        upwind_dry = wet_side & (xf == 0)
        hf = h_l if upwind_dry & (x_l > 0) else hf
        hf = h_r if upwind_dry & (x_r > 0) else hf
        f_mass[k] = f1
        mass[k] = xf * f1
        mom[k] = xf * f2
        x_face[k] = xf
        h_face[k] = hf


# --- SPH family -------------------------------------------------------------------------
#: NAIVE: the hybrid sum sum_j 2 w_j F_ij W'_ij; DIFFERENCE: the seed's renormalisation's
#: difference form sum_j 2 w_j (F_ij - F_i) W'_ij (the same pair sums, minus 2 F_i C_i)
#: WELL_BALANCED_DIFFERENCE: sph-wb with every pair sum in difference form (swbench.solvers.sph)
NAIVE, WELL_BALANCED, DIFFERENCE, WELL_BALANCED_DIFFERENCE = 0, 1, 2, 3
#: rows of the point scratch array of ``sph_kernel``
_U, _C, _BIG_H, _FRACTION = range(4)


def sph_workspace(n_points, n_pairs, n_inner, n_bands):
    """Scratch arrays of the SPH kernels, allocated once per bound operator: per point (velocity,
    celerity, H, X), per pair (the values of the up to six pair sums), the six sums
    per interior point of a block (and of the last, shorter block), the two accumulators of
    ``_pair_sums`` and a block's bands."""
    block = min(_BLOCK, n_inner)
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
def _upwind(f1, tie, left, right):
    """``swbench.solvers.sph._upwind``: by the sign of the mass flux, the mean where it is a tie.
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
    if free_surface:  # as swbench.solvers.sph: the well-balanced variants desingularise u
        _desingularised_velocities(h, q, u)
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
            u[k] = _velocity(h[k], q[k])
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
    """The flux of every pair, band by band (``swbench.solvers.sph``'s bands: the pairs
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
            out1[p], out2[p] = _flux(code, wave_i[p], u_i[p], c_i[p], wave_j[p], u_j[p], c_j[p], g)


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
        f1, f2 = _flux(code, wave_i[p], u_i[p], c_i[p], wave_j[p], u_j[p], c_j[p], g)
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
    (``swbench.solvers.sph``)."""
    xp = _upwind(f1, tie, x_i, x_j)
    hp = _upwind(f1, tie, wave_i, wave_j)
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
    ``k = start + i``, each bincount summed in pair order, as ``swbench.solvers.sph``'s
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
    """sph-wb with every sum in difference form, Xbar_i = A' / 2 B' (``swbench.solvers.sph``)."""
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
#: chosen where the bands are known (``swbench.solvers.sph``), so that a one-band kernel does not
#: compile the band-by-band sums: measured (numba's compile events summed, the paper matrix's
#: kernels and loops in one process, empty cache, four interleaved pairs) 32.1-35.8 -> 27.6-32.1 s.
_block_rates = literal_switch("_block_rates", {True: _block_rates_one_band, False: _block_rates_of_sums})


# The SPH kernels work block by block of _BLOCK interior points after the point pass: the
# pair values of the block's slots (those of a slot two blocks share are computed by both, the
# same operations giving the same numbers), its sums, its rates; with one band the sums are
# formed in the rates' pass (``_rates_pass_one_band``). Measured on sph-wb at n = 10^5
# (memory-bound: the six pair values of every slot written and read again): see the README's table.
@jit_body
def _sph_free_surface_kernel(variant, flux_code, one_band, h, q, z, dh, dq, args):
    """The well-balanced SPH operators (``swbench.solvers.sph``) in passes over arrays allocated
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
    """The SPH kernel of one variant and flux, for one band of pairs or more (``_variant``)."""
    variant, flux_code, one_band = int(variant), int(flux_code), bool(one_band)
    if variant in (WELL_BALANCED, WELL_BALANCED_DIFFERENCE):
        def kernel(h, q, z, dh, dq, args):
            return _sph_free_surface_kernel(variant, flux_code, one_band, h, q, z, dh, dq, args)
    else:
        def kernel(h, q, z, dh, dq, args):
            return _sph_naive_kernel(variant, flux_code, one_band, h, q, z, dh, dq, args)

    return _variant("sph_kernel", (variant, flux_code, one_band), kernel)


# --- MUSCL with hydrostatic reconstruction (Audusse et al. 2004) ---------------------------
MINMOD, VAN_LEER = 0, 1
LIMITER_CODES = {"minmod": MINMOD, "van-leer": VAN_LEER}


@jit
def _minmod(a, b):
    """``swbench.solvers.muscl_hydrostatic.minmod`` as selects."""
    product = a * b
    positive = product > 0
    smaller = a if abs(a) < abs(b) else b
    return smaller if positive else 0.0


@jit
def _van_leer(a, b):
    """``swbench.solvers.muscl_hydrostatic.van_leer`` as selects (the division guarded)."""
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
#: face values from its limited slope, as ``swbench.solvers.muscl_hydrostatic.reconstruct``: per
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
        f1, f2 = _flux(code, hm_star, um, cm, hp_star, up, cp, g)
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
    """``swbench.solvers.muscl_hydrostatic`` in three passes over arrays allocated once,
    branch-free, the reduction apart; ``w_min`` is the static ``min(w)``."""
    w, w_min, g, spacing, workspace = args
    u, faces = workspace
    f_mass, minus, plus, face_speed = faces[0], faces[1], faces[2], faces[3]
    _desingularised_velocities(h, q, u)
    _muscl_faces(flux_code, limiter, uniform, g, h, z, u, spacing, f_mass, minus, plus, face_speed)
    _muscl_rates(limiter, uniform, g, h, z, w, spacing, f_mass, minus, plus, dh, dq)
    # the points the face pass does not see: the outer ghost and the last two
    n_all = h.size
    outer = max(abs(u[0]) + math.sqrt(g * h[0]), abs(u[n_all - 2]) + math.sqrt(g * h[n_all - 2]))
    speed = max(max(outer, abs(u[n_all - 1]) + math.sqrt(g * h[n_all - 1])), _largest(face_speed, 0.0))
    return w_min / speed if speed > 0 else np.inf


def muscl_kernel(flux_code, limiter, uniform):
    """The MUSCL kernel of one flux, limiter and kind of mesh (``_variant``)."""
    flux_code, limiter, uniform = int(flux_code), int(limiter), bool(uniform)

    def kernel(h, q, z, dh, dq, args):
        return _muscl_kernel(flux_code, limiter, uniform, h, q, z, dh, dq, args)

    return _variant("muscl_kernel", (flux_code, limiter, uniform), kernel)
