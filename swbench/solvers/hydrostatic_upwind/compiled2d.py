"""The compiled (numba) 2D hydrostatic upwind kernel: ``operators.HydrostaticUpwind2DOperator``
operation for operation, so both backends give bit-identical results (``tests/test_2d.py``).

The kernel computes the rates and the stability bound from one evaluation of the faces
(``rates_and_max_dt``, which the runner's loop uses where an operator has it). The rules of
``swbench.jit`` apply: passes over work arrays allocated once per bound operator, selects
instead of branches, loop counters as indices.
"""
from __future__ import annotations

import math

import numpy as np

from swbench.jit import compiled_variant, jit, jit_body
from swbench.solvers.fluxes import scalar_desingularised_velocity, scalar_flux, upwind_face_values


def fv2d_workspace(n):
    """Per lattice slot H, X, u, v, c; per x face and per y face the mass flux, X F^H, X F_n,
    X F_t, X, H (``n (n + 1)`` faces each)."""
    side = n + 2
    return np.empty((5, side * side)), np.empty((6, n * (n + 1))), np.empty((6, n * (n + 1)))


@jit
def _fv2d_points(h, qx, qy, z, datum_offset, g, big_h, fraction, u, v, c):
    for k in range(h.size):
        h_k = h[k]
        total = h_k + z[k] + datum_offset
        positive = total > 0
        ratio = h_k / (total if positive else 1.0)
        big_h[k] = total
        fraction[k] = ratio if positive else 0.0
        u[k] = scalar_desingularised_velocity(h_k, qx[k])
        v[k] = scalar_desingularised_velocity(h_k, qy[k])
        c[k] = math.sqrt(g * total)


@jit
def _fv2d_face(f1, f2, wet_side, h_l, x_l, ut_l, h_r, x_r, ut_r):
    """One face's mass flux and X F^H, X F_n, X F_t, X, H from its flux (scalars in and out:
    arrays passed to a function called in a loop cost reference counting at every call)."""
    ft = f1 * (ut_l if f1 > 0 else ut_r)
    xf, hf = upwind_face_values(f1, wet_side, h_l, x_l, h_r, x_r)
    return f1, xf * f1, xf * f2, xf * ft, xf, hf


# One pass for both fluxes: ``code`` is the kernel's literal, so ``scalar_flux`` compiles the chosen
# flux alone into the loop (a flux code tested in the loop kept it from vectorising: measured 19.7
# against 5.3 ns a face); every array a 1-D view indexed by the loop counter (an index computed
# from the row, ``r * side + k``, may be negative as far as the compiler knows, and numba's
# wraparound select on it turns each load into a gather).
@jit
def _fv2d_face_pass(code, g, wet_side, h_l, x_l, un_l, ut_l, c_l, h_r, x_r, un_r, ut_r, c_r, f0, f1, f2, f3, f4, f5):
    for k in range(f0.size):
        mass, normal = scalar_flux(code, h_l[k], un_l[k], c_l[k], h_r[k], un_r[k], c_r[k], g)
        f0[k], f1[k], f2[k], f3[k], f4[k], f5[k] = _fv2d_face(mass, normal, wet_side, h_l[k], x_l[k], ut_l[k],
                                                              h_r[k], x_r[k], ut_r[k])


@jit
def _fv2d_faces(code, g, wet_side, n, big_h, fraction, u, v, c, x_faces, y_faces):
    side = n + 2
    for r in range(1, n + 1):  # x faces of the interior rows: between columns k and k + 1
        lo, out = r * side, (r - 1) * (n + 1)
        lft, rgt, dst = slice(lo, lo + n + 1), slice(lo + 1, lo + n + 2), slice(out, out + n + 1)
        _fv2d_face_pass(code, g, wet_side, big_h[lft], fraction[lft], u[lft], v[lft], c[lft],
                        big_h[rgt], fraction[rgt], u[rgt], v[rgt], c[rgt], x_faces[0, dst], x_faces[1, dst],
                        x_faces[2, dst], x_faces[3, dst], x_faces[4, dst], x_faces[5, dst])
    for r in range(n + 1):  # y faces of the interior columns: between rows r and r + 1
        lo, out = r * side + 1, r * n
        low, up, dst = slice(lo, lo + n), slice(lo + side, lo + side + n), slice(out, out + n)
        _fv2d_face_pass(code, g, wet_side, big_h[low], fraction[low], v[low], u[low], c[low],
                        big_h[up], fraction[up], v[up], u[up], c[up], y_faces[0, dst], y_faces[1, dst],
                        y_faces[2, dst], y_faces[3, dst], y_faces[4, dst], y_faces[5, dst])


@jit_body
def _fv2d_kernel(code, h, qx, qy, z, dh, dqx, dqy, args):
    """Rates of the interior cells (row by row) and the stability bound, as the numpy operator's
    ``rhs`` and ``max_dt``."""
    n, dx, dy, datum_offset, g, wet_side, workspace = args
    points, x_faces, y_faces = workspace
    big_h, fraction, u, v, c = points[0], points[1], points[2], points[3], points[4]
    _fv2d_points(h, qx, qy, z, datum_offset, g, big_h, fraction, u, v, c)
    _fv2d_faces(code, g, wet_side, n, big_h, fraction, u, v, c, x_faces, y_faces)
    _fv2d_rates(n, dx, dy, 0.5 * g, big_h, fraction, x_faces[1], x_faces[2], x_faces[3], x_faces[4], x_faces[5],
                y_faces[1], y_faces[2], y_faces[3], y_faces[4], y_faces[5], dh, dqx, dqy)
    return _fv2d_bound(n, dx, dy, big_h, u, v, c, x_faces[0], y_faces[0])


def fv2d_kernel(flux_code):
    """The 2D hydrostatic upwind kernel of one flux (``swbench.jit.compiled_variant``)."""
    flux_code = int(flux_code)

    def kernel(h, qx, qy, z, dh, dqx, dqy, args):
        return _fv2d_kernel(flux_code, h, qx, qy, z, dh, dqx, dqy, args)

    return compiled_variant("fv2d_kernel", (flux_code,), kernel)


@jit
def _fv2d_rates(n, dx, dy, half_g, big_h, fraction, mx, nx, tx, xx, hx, my, ny, ty, xy, hy, dh, dqx, dqy):
    """The rates of the interior cells, row by row, from the faces' values (row views)."""
    side = n + 2
    for i in range(n):
        p, o, w, s = (i + 1) * side + 1, i * n, i * (n + 1), i * n
        _fv2d_rate_row(dx, dy, half_g, big_h[p:p + n], fraction[p:p + n], mx[w:w + n + 1], nx[w:w + n + 1],
                       tx[w:w + n + 1], xx[w:w + n + 1], hx[w:w + n + 1], my[s:s + 2 * n], ny[s:s + 2 * n],
                       ty[s:s + 2 * n], xy[s:s + 2 * n], hy[s:s + 2 * n], dh[o:o + n], dqx[o:o + n], dqy[o:o + n])


@jit
def _fv2d_rate_row(dx, dy, half_g, big_h, fraction, mx, nx, tx, xx, hx, my, ny, ty, xy, hy, dh, dqx, dqy):
    n = dh.size
    for j in range(n):
        inner_h, inner_x = big_h[j], fraction[j]
        source_x = half_g * inner_h * (hx[j + 1] * (xx[j + 1] - inner_x) - hx[j] * (xx[j] - inner_x))
        source_y = half_g * inner_h * (hy[j + n] * (xy[j + n] - inner_x) - hy[j] * (xy[j] - inner_x))
        dh[j] = -(mx[j + 1] - mx[j]) / dx - (my[j + n] - my[j]) / dy
        dqx[j] = (source_x - (nx[j + 1] - nx[j])) / dx - (ty[j + n] - ty[j]) / dy
        dqy[j] = -(tx[j + 1] - tx[j]) / dx + (source_y - (ny[j + n] - ny[j])) / dy


@jit
def _fv2d_bound(n, dx, dy, big_h, u, v, c, mass_x, mass_y):
    """``max_dt``: the wave bound and the time for a cell's outflow to empty it (reductions apart)."""
    side = n + 2
    rate, emptying = 0.0, np.inf
    for i in range(n):
        for j in range(n):
            p = (i + 1) * side + j + 1
            rate = max(rate, (abs(u[p]) + c[p]) / dx + (abs(v[p]) + c[p]) / dy)
    for i in range(n):
        for j in range(n):
            p = (i + 1) * side + j + 1
            west = i * (n + 1) + j
            south = i * n + j
            outflow = ((max(0.0, mass_x[west + 1]) - min(0.0, mass_x[west])) / dx
                       + (max(0.0, mass_y[south + n]) - min(0.0, mass_y[south])) / dy)
            active = outflow > 0
            emptying = min(emptying, big_h[p] / (outflow if active else 1.0) if active else np.inf)
    dt = 1.0 / rate if rate > 0 else np.inf
    return min(dt, emptying)
