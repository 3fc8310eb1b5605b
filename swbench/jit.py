"""The numba compile helpers of every compiled function of swbench (its time loops and the
built-in solvers' kernels): ``jit`` with swbench's options and disk cache, ``jit_body``,
``literal_switch`` and ``compiled_variant`` (a kernel per variant of literal codes), the
backends a solver may choose, and the exact compiled reductions (``largest``, ``smallest``,
``value_range``, ``largest_magnitudes``).

Without numba (``AVAILABLE`` False) ``jit`` returns the function itself and only the numpy
backend exists.

How swbench's kernels are written, for the vector units (each rule measured where it applies):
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

import numpy as np

from swbench import compiled_cache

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
BLOCK = 2048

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
def largest(values, initial):
    return _extreme(values, initial, True)


@jit
def smallest(values, initial):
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
def value_range(values):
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
def largest_magnitudes(first, second):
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


def compiled_variant(name, codes, kernel):
    """The compiled kernel ``kernel`` of the variant ``codes``, compiled when first called."""
    key = (name, *codes)
    if key not in _VARIANTS:
        kernel.__qualname__ = kernel.__name__ = "_".join(map(str, key))
        _VARIANTS[key] = jit(kernel)
    return _VARIANTS[key]
