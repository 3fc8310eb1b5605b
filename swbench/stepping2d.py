"""The runner's per-step state operations on 2D point sets, compiled: the update, the stage
average and the checks, in one pass each over the points.

On a ``Grid2D`` the interior points are an index array (the ghost ring surrounds them), and the
numpy forms of these operations (``h_new[inner] += dt * dh``, the checks on ``h[inner]``) copy
and scatter through it several times a step: measured, 3/4 of a 2D run's wall time at 200 x 200
cells beside the compiled FV kernel. Each function here does the numpy form's arithmetic, point by
point in the same order (an update ``h + dt * dh``, an average ``0.5 * (h + h2)``, exact max and
min), so the loop's results and verdicts are those of the numpy forms.

The update and the average write into arrays the caller owns (``runner._CompiledPointOps``'s
ring of states): new arrays every step cost more than the update itself, their fresh pages
faulted in at every step (measured at 256 x 256: the FV step 3.2 -> 1.95 ms with the allocator
kept from returning memory; the ring does it without touching the allocator).
"""

from __future__ import annotations

import math

import numpy as np

from swbench.jit import jit


@jit
def updated(h, q, dh, dq, dt, inner, h_new, q_new):
    """``h_new, q_new = (h, q)`` with ``dt`` times the interior rates added, the ghosts copied
    (``q`` and ``dq`` with rows ``(qx, qy)``; the outputs the caller's, distinct from the inputs)."""
    h_new[:] = h
    q_new[:] = q
    for k in range(inner.size):
        p = inner[k]
        h_new[p] = h[p] + dt * dh[k]
        q_new[0, p] = q[0, p] + dt * dq[0, k]
        q_new[1, p] = q[1, p] + dt * dq[1, k]


@jit
def average(a, b, out):
    """``out = 0.5 * (a + b)``, the SSP-RK2 stage average (flat arrays)."""
    for k in range(a.size):
        out[k] = 0.5 * (a[k] + b[k])


@jit
def summary(h, qx, qy, inner):
    """Over the interior: the number of non-finite values of ``h``, ``qx``, ``qy``; the smallest
    and largest depth; the largest discharge component and the largest discharge length
    ``sqrt(qx^2 + qy^2)`` (``metrics.magnitude``)."""
    bad, low, high, component, length = 0, np.inf, -np.inf, 0.0, 0.0
    for k in range(inner.size):
        p = inner[k]
        hk, xk, yk = h[p], qx[p], qy[p]
        bad += (not math.isfinite(hk)) + (not math.isfinite(xk)) + (not math.isfinite(yk))
        low, high = min(low, hk), max(high, hk)
        component = max(component, max(abs(xk), abs(yk)))
        length = max(length, math.sqrt(xk * xk + yk * yk))
    return bad, low, high, component, length


@jit
def fastest(h, qx, qy, inner, wet_depth):
    """The largest speed ``sqrt(qx^2 + qy^2) / h`` over the interior where ``h > wet_depth``
    (0 where no point is), ``metrics.magnitude``'s arithmetic."""
    top = 0.0
    for k in range(inner.size):
        p = inner[k]
        if h[p] > wet_depth:
            top = max(top, math.sqrt(qx[p] * qx[p] + qy[p] * qy[p]) / h[p])
    return top


@jit
def smallest_depth(h, inner):
    low = np.inf
    for k in range(inner.size):
        low = min(low, h[inner[k]])
    return low


@jit
def largest_rate(dqx, dqy):
    """``max |dq|`` over both components."""
    top = 0.0
    for k in range(dqx.size):
        top = max(top, max(abs(dqx[k]), abs(dqy[k])))
    return top
