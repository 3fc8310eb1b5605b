"""The runner's time loop in compiled form, for operators that offer a compiled kernel.

``_advance`` repeats ``swbench.runner``'s policy step for step (ghost filling from the boundary
conditions, ``dt = cfl * max_dt`` clipped to ``t_end``, forward Euler or SSP-RK2, the blow-up
and steady-state tests, the residual history every ``HISTORY_EVERY`` steps) for up to
``max_steps`` steps and returns, so the runner keeps the wall-clock limit. The ghost filling
repeats ``swbench.boundary``'s ``fill`` methods; ``inflow_height`` is the very same function,
compiled."""

from __future__ import annotations

import functools
import math

import numpy as np

from swbench import boundary
from swbench.jit import JIT_OPTIONS, largest_magnitudes, smallest, value_range

try:
    import numba
    from numba import njit, types
    from numba.experimental import function_type

    AVAILABLE = True
except ImportError:  # pragma: no cover
    AVAILABLE = False

RUNNING, STEADY, BAD_STEP, NON_FINITE, NEGATIVE, IMPLAUSIBLE, NEGATIVE_STAGE = 0, 1, 2, 3, 4, 5, 6
#: the loop records the steady residual after every HISTORY_EVERY-th step
HISTORY_EVERY = 10

if AVAILABLE:
    _inflow_height = njit(**JIT_OPTIONS)(boundary.inflow_height)

    @njit(**JIT_OPTIONS)
    def _fill_side(h, q, z, ng, code, value, left, g):
        n_all = h.size
        edge = ng if left else n_all - ng - 1
        for k in range(ng):
            ghost = ng - 1 - k if left else n_all - ng + k
            mirror = ng + k if left else n_all - ng - 1 - k
            if code == boundary.WALL:
                h[ghost], q[ghost], z[ghost] = h[mirror], -q[mirror], z[mirror]
            elif code == boundary.TRANSMISSIVE:
                h[ghost], q[ghost], z[ghost] = h[edge], q[edge], z[edge]
        if code == boundary.INFLOW_DISCHARGE:
            h_in = h[edge]
            u_in = q[edge] / h_in if h_in > 0 else 0.0
            sign = 1.0 if left else -1.0
            h_ghost = _inflow_height(sign * value, h_in, sign * u_in, g) if h_in > 0 else h_in
            for k in range(ng):
                ghost = ng - 1 - k if left else n_all - ng + k
                h[ghost], q[ghost], z[ghost] = h_ghost, value, z[edge]
        elif code == boundary.OUTLET_HEIGHT:
            h_in, q_in = h[edge], q[edge]
            h_ghost, q_ghost = h_in, q_in
            if h_in > 0:
                u_in, c_in = q_in / h_in, math.sqrt(g * h_in)
                if abs(u_in) < c_in:
                    sign = 1.0 if not left else -1.0
                    u_ghost = u_in + sign * 2.0 * (c_in - math.sqrt(g * value))
                    h_ghost, q_ghost = value, value * u_ghost
            for k in range(ng):
                ghost = ng - 1 - k if left else n_all - ng + k
                h[ghost], q[ghost], z[ghost] = h_ghost, q_ghost, z[edge]

    @njit(**JIT_OPTIONS)
    def _fill(h, q, z, ng, left_code, left_value, right_code, right_value, g):
        if ng:
            _fill_side(h, q, z, ng, left_code, left_value, True, g)
            _fill_side(h, q, z, ng, right_code, right_value, False, g)

    # Copies as loops, not slice assignments: numba checks a slice assignment's shapes and
    # formats its error message with the shapes, and compiling that string formatting was 4 of
    # the 6 s the time loop took to compile (numba's compile events, cold cache).
    @njit(**JIT_OPTIONS)
    def _copy(source, target):
        for k in range(target.size):
            target[k] = source[k]

    @njit(**JIT_OPTIONS)
    def _copy_ghosts(h, q, ng, h_to, q_to):
        """The ghost layers of ``h``, ``q`` into ``h_to``, ``q_to``."""
        n_all = h.size
        for k in range(ng):
            h_to[k], q_to[k] = h[k], q[k]
            h_to[n_all - 1 - k], q_to[n_all - 1 - k] = h[n_all - 1 - k], q[n_all - 1 - k]

    @njit(**JIT_OPTIONS)
    def _euler_step(state, rate, dt, out):
        """``out = state + dt rate`` (interior views: every index is a loop counter; an offset
        index such as ``h[ng + i]`` may be negative as far as the compiler knows, and numba's
        wraparound select on it turns each load into a gather: measured 3.4x slower)."""
        for i in range(out.size):
            out[i] = state[i] + dt * rate[i]

    @njit(**JIT_OPTIONS)
    def _stage_average(state, stage, rate, dt):
        """SSP-RK2's ``U = (U + (U1 + dt L(U1))) / 2``, as the numpy loop's ``0.5 * (h + h2)``."""
        for i in range(state.size):
            state[i] = 0.5 * (state[i] + (stage[i] + dt * rate[i]))

    @njit(**JIT_OPTIONS)
    def fastest(h, q, wet_depth):
        """The largest speed ``|q| / h`` where ``h > wet_depth`` (0 where no point is), the
        runner's ``_PointOps.fastest`` point by point."""
        top = 0.0
        for i in range(h.size):
            if h[i] > wet_depth:
                top = max(top, abs(q[i]) / h[i])
        return top

    @njit(**JIT_OPTIONS)
    def _check(h, q, dq):
        """(bad, min h, max h, max|q|, max|dq|) of the interior state, in three passes apart
        from the update, so that it vectorises, each extreme in four independent chains (one
        chain is bound by the latency of each comparison; min and max are exact, so any order
        gives the serial result). ``bad`` counts the points where ``x - x`` is not 0, i.e. where
        h or q is infinite or NaN: an integer sum, exact in any order."""
        bad = 0
        for i in range(h.size):
            bad += 0 if (h[i] - h[i]) + (q[i] - q[i]) == 0.0 else 1
        lowest, highest = value_range(h)
        scale, largest = largest_magnitudes(q, dq)
        return float(bad), lowest, highest, scale, largest


def _advance(kernel, args, h, q, z, ng, left_code, left_value, right_code, right_value, g,
             cfl, t, t_end, max_steps, steady_tol, check_steady, rk2, step0, history, t_pause, q_scale,
             depth_bound, discharge_bound, wet_depth, speed_bound):
    """Up to ``max_steps`` steps in place, returning after the first step that reaches
    ``t_pause`` (the runner's next check); returns (t, steps, status, residual, rows).

    The steady residual is ``max|dq/dt| / max(max|q|, q_scale)``, ``q_scale`` the case's discharge
    scale (``swbench.runner``); a depth above ``depth_bound``, a discharge above
    ``discharge_bound`` or a speed above ``speed_bound`` where the depth exceeds ``wet_depth``
    after any step stops the loop as IMPLAUSIBLE, as the numpy loop checks. Writes ``(step, t, residual)`` into ``history`` after every step whose number (counted
    from ``step0``) is a multiple of ``HISTORY_EVERY``; ``rows`` is how many it wrote.
    """
    n_all = h.size
    n = n_all - 2 * ng
    dh = np.empty(n)
    dq = np.empty(n)
    dh2 = np.empty(n)
    dq2 = np.empty(n)
    h1 = np.empty(n_all)
    q1 = np.empty(n_all)
    steps = 0
    rows = 0
    status = RUNNING
    residual = np.nan
    # the interiors' views made once: sliced where used, in the loop, they were a fifth of the
    # loop's compile time (numba's compile events for its three types: 5.3-5.6 -> 4.2-4.6 s)
    interior = slice(ng, ng + n)
    h_in, q_in, h1_in, q1_in = h[interior], q[interior], h1[interior], q1[interior]
    while steps < max_steps and t < t_end:
        _fill(h, q, z, ng, left_code, left_value, right_code, right_value, g)
        dt = cfl * kernel(h, q, z, dh, dq, args)
        if not (math.isfinite(dt) and dt > 0):
            status = BAD_STEP
            break
        dt = min(dt, t_end - t)
        if rk2:
            # the first stage h + dt dh; its ghost layers as h's, then filled from its interior
            _copy_ghosts(h, q, ng, h1, q1)
            _euler_step(h_in, dh, dt, h1_in)
            _euler_step(q_in, dq, dt, q1_in)
            if smallest(h1_in, np.inf) < 0:
                # the state is left at the failed stage, as the numpy loop leaves it
                _copy(h1, h)
                _copy(q1, q)
                steps += 1
                t = t + dt if t_end - t > dt else t_end
                status = NEGATIVE_STAGE
                break
            _fill(h1, q1, z, ng, left_code, left_value, right_code, right_value, g)
            kernel(h1, q1, z, dh2, dq2, args)
            # the ghost layers are left: the next step fills them from the interior
            _stage_average(h_in, h1_in, dh2, dt)
            _stage_average(q_in, q1_in, dq2, dt)
        else:
            _euler_step(h_in, dh, dt, h_in)
            _euler_step(q_in, dq, dt, q_in)
        bad, lowest, highest, scale, largest = _check(h_in, q_in, dq)
        steps += 1
        t = t + dt if t_end - t > dt else t_end
        if bad != 0.0:
            status = NON_FINITE
            break
        if lowest < 0:
            status = NEGATIVE
            break
        if highest > depth_bound or scale > discharge_bound or fastest(h_in, q_in, wet_depth) > speed_bound:
            status = IMPLAUSIBLE
            break
        scale = max(scale, q_scale)
        residual = largest / scale if scale > 0 else largest
        if (step0 + steps) % HISTORY_EVERY == 0 and rows < history.shape[0]:
            history[rows, 0] = step0 + steps
            history[rows, 1] = t
            history[rows, 2] = residual
            rows += 1
        if check_steady and residual < steady_tol:
            status = STEADY
            break
        if t >= t_pause:
            break
    return t, steps, status, residual, rows


_compiled_loops = {}


def _kernel_type(args_type):
    vector = types.float64[::1]
    return types.FunctionType(types.float64(vector, vector, vector, vector, vector, args_type))


def args_type(args):
    """The numba type of a kernel's static data: one compiled time loop per type."""
    return numba.typeof(args)


def compiled_loop(args):
    """The time loop compiled (and cached on disk) for kernels taking ``args`` of this type.

    The kernel reaches the loop as a first-class function of an explicit signature, not as a
    dispatcher: a dispatcher in a signature has a type unique to the process, so numba's disk
    cache would miss in every new process (numba issues #6264, #9348) and the loop would be
    compiled anew, about a second per kernel, in every worker of a matrix.
    """
    args_type = numba.typeof(args)
    loop = _compiled_loops.get(args_type)
    if loop is None:
        signature = (_kernel_type(args_type), args_type, types.float64[::1], types.float64[::1], types.float64[::1],
                     types.int64, types.int64, types.float64, types.int64, types.float64, types.float64,
                     types.float64, types.float64, types.float64, types.int64, types.float64, types.boolean,
                     types.boolean, types.int64, types.float64[:, ::1], types.float64, types.float64,
                     types.float64, types.float64, types.float64, types.float64)
        loop = _compiled_loops[args_type] = njit(signature, **JIT_OPTIONS)(_advance)
    return loop


class _KernelAddress:
    """A compiled kernel by the address of its C wrapper (numba's wrapper address protocol).

    Passing the dispatcher itself costs ~60 us a call: the loop's entry resolves the kernel's
    compile result twice, and types the ``args`` tuple again (``numba.typeof``), on every call.
    """

    __slots__ = ("_address", "kernel")

    def __init__(self, kernel, signature):
        self.kernel = kernel  # keeps the compiled code alive
        self._address = function_type._get_wrapper_address(kernel, signature)

    def __wrapper_address__(self):
        return self._address


def bind(kernel, args):
    """``_advance`` for this kernel and its ``args`` as a callable of the remaining arguments,
    typed once: each call then costs ~15 us instead of ~75 us (the runner calls it once per
    chunk of steps, and a small run's chunks are short)."""
    loop = compiled_loop(args)
    try:
        entry = loop.overloads[loop.signatures[0]].entry_point
        address = _KernelAddress(kernel, _kernel_type(numba.typeof(args)).signature)
    except (AttributeError, KeyError, IndexError, TypeError, NotImplementedError):  # pragma: no cover - another numba
        return functools.partial(loop, kernel, args)

    def advance_bound(h, q, z, *rest):
        # the entry point takes its signature's types on trust: check what the dispatcher would
        for state in (h, q, z):
            if state.dtype != np.float64 or state.ndim != 1 or not state.flags.c_contiguous:
                raise TypeError(f"the compiled loop takes 1-D C-contiguous float64 arrays, not {state.dtype} {state.shape}")
        return entry(address, args, h, q, z, *rest)

    return advance_bound
