"""The compiled (numba) 1D hydrostatic upwind kernel: ``operators.HydrostaticUpwindOperator``
operation for operation, so both backends give bit-identical results (``tests/test_backends.py``).

``hydrostatic_upwind_kernel(flux_code, wet_side)`` is ``kernel(h, q, z, dh, dq, args) -> max_dt``:
it writes the interior time derivatives into ``dh``, ``dq`` and returns the operator's stability
bound at the same state (the runner scales it by the CFL number), so a forward-Euler step
evaluates the faces once. ``args`` is a tuple of the operator's static data. The rules of
``swbench.jit`` apply.
"""
from __future__ import annotations

import math

import numpy as np

from swbench.jit import BLOCK, compiled_variant, jit, jit_body, largest, smallest
from swbench.solvers.fluxes import scalar_flux, scalar_velocity


def hydrostatic_upwind_workspace(n_points):
    """Scratch of ``hydrostatic_upwind_kernel``, allocated once per bound operator: per point
    H, X, u, c, |u| + c; per face the mass flux, X F (two), X, H; per cell its emptying time."""
    return np.empty((5, n_points)), np.empty((5, n_points - 1)), np.empty(n_points - 2)


@jit_body
def _hydrostatic_upwind_kernel(flux_code, wet_side, h, q, z, dh, dq, args):
    """``operators`` in passes over arrays allocated once, each pass
    branch-free (selects), the max and min reductions in loops of their own: mixed in, they keep
    the arithmetic loops from vectorising. ``w_min`` is the static ``min(w)``."""
    w, w_min, datum_offset, g, workspace = args
    points, faces, emptying = workspace
    big_h, fraction, u, c, wave_speed = points[0], points[1], points[2], points[3], points[4]
    f_mass, mass, mom, x_face, h_face = faces[0], faces[1], faces[2], faces[3], faces[4]
    _upwind_points(h, q, z, datum_offset, g, big_h, fraction, u, c, wave_speed)
    speed = largest(wave_speed, 0.0)
    dt = w_min / speed if speed > 0 else np.inf
    # the face and cell passes block by block (as the SPH kernels'), views from the block's start
    n_faces, n_cells = f_mass.size, dh.size  # faces i and i + 1 are cell i's
    for start in range(0, n_faces, BLOCK):
        stop = min(start + BLOCK, n_faces)
        _upwind_faces(flux_code, g, wet_side, big_h[start:], fraction[start:], u[start:], c[start:],
                      f_mass[start:stop], mass[start:stop], mom[start:stop], x_face[start:stop], h_face[start:stop])
        first, last = max(start - 1, 0), min(stop - 1, n_cells)  # the cells both of whose faces are done
        _upwind_rates(w[first:last], g, big_h[first:], fraction[first:], mass[first:], mom[first:], x_face[first:],
                      h_face[first:], dh[first:last], dq[first:last])
        _emptying_times(w[first:last], big_h[first:], f_mass[first:], emptying[first:last])
        dt = smallest(emptying[first:last], dt)
    return dt


def hydrostatic_upwind_kernel(flux_code, wet_side):
    """The hydrostatic upwind kernel of one flux and shoreline treatment (``compiled_variant``)."""
    flux_code, wet_side = int(flux_code), bool(wet_side)

    def kernel(h, q, z, dh, dq, args):
        return _hydrostatic_upwind_kernel(flux_code, wet_side, h, q, z, dh, dq, args)

    return compiled_variant("hydrostatic_upwind_kernel", (flux_code, wet_side), kernel)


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
        velocity = scalar_velocity(h_k, q[k])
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
        f1, f2 = scalar_flux(code, h_l, u[k], c[k], h_r, u[k + 1], c[k + 1], g)
        # fluxes.upwind_face_values written out: called here it kept this loop from vectorising
        # (the kernel 1.5x slower at n = 10^5, three interleaved pairs of runs); the 2D faces call it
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
