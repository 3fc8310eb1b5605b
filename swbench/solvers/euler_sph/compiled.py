"""numba kernels of the Euler SPH operators (``operators``): the numpy form's arithmetic, pair by
pair in the order of its pair arrays and ``np.bincount``'s accumulation, so the two backends
give the same numbers to the last bit (``tests/test_euler_backends.py``). The scalar flux and
reconstruction are the FV kernels' (``swbench.solvers.euler_fv.compiled``)."""

from __future__ import annotations

from swbench.jit import jit
from swbench.solvers.euler_fv.compiled import extrapolate, hllc, largest_speed, primitive

NAIVE, RENORMALISED, WELL_BALANCED = 0, 1, 2


@jit
def sph_rates(rho, m, energy, parent, a, b, w, dw, phi_point, phi_pair, slope, C, B, gamma, variant, isothermal,
              gamma_poly, d0, d1, d2, points, sums):
    """``EulerSPH.rhs`` into ``d0, d1, d2`` (``points``: ``(3, N)`` scratch for every point's
    ``rho, u, p``; ``sums``: ``(10, N)`` for the pair sums as each side of a pair sees them)."""
    n, count = rho.size, parent.size
    for k in range(count):  # every point's primitive state: its parent's (``operators._points``)
        i = parent[k]
        u, p = primitive(rho[i], m[i], energy[i], gamma)
        points[0, k], points[1, k], points[2, k] = rho[i], u, p
    sums[:] = 0.0
    for k in range(a.size):
        ia, ib = a[k], b[k]
        rho_a, u_a, p_a = points[0, ia], points[1, ia], points[2, ia]
        rho_b, u_b, p_b = points[0, ib], points[1, ib], points[2, ib]
        if variant == WELL_BALANCED:
            rho_a, p_a = extrapolate(rho_a, p_a, phi_point[ia], phi_pair[k], isothermal, gamma_poly)
            rho_b, p_b = extrapolate(rho_b, p_b, phi_point[ib], phi_pair[k], isothermal, gamma_poly)
        wall = ia >= n or ib >= n
        if ia >= n:  # a pair across a wall sees the mirror of its interior particle
            rho_a, p_a, u_a = rho_b, p_b, -u_b
        if ib >= n:
            rho_b, p_b, u_b = rho_a, p_a, -u_a
        f0, f1, f2 = hllc(rho_a, u_a, p_a, rho_b, u_b, p_b, gamma)
        if wall:
            f0, f2 = 0.0, 0.0
        w_a, w_b, d = w[ia], w[ib], dw[k]
        sums[0, ia] += w_b * f0 * d
        sums[1, ia] += w_b * f1 * d
        sums[2, ia] += w_b * f2 * d
        sums[5, ib] += -w_a * f0 * d
        sums[6, ib] += -w_a * f1 * d
        sums[7, ib] += -w_a * f2 * d
        if variant == WELL_BALANCED:
            sums[3, ia] += w_b * p_a * d
            sums[4, ia] += w_b * (f0 * (phi_pair[k] - phi_point[ia])) * d
            sums[8, ib] += -w_a * p_b * d
            sums[9, ib] += -w_a * (f0 * (phi_pair[k] - phi_point[ib])) * d
    for i in range(n):
        r0 = -2.0 * (sums[0, i] + sums[5, i])
        r1 = -2.0 * (sums[1, i] + sums[6, i])
        r2 = -2.0 * (sums[2, i] + sums[7, i])
        rho_i, u_i, p_i = points[0, i], points[1, i], points[2, i]
        if variant == RENORMALISED:
            own0 = rho_i * u_i
            own1 = rho_i * u_i * u_i + p_i
            own2 = (p_i / (gamma - 1) + 0.5 * rho_i * u_i * u_i + p_i) * u_i
            r0 = (r0 + 2.0 * own0 * C[i]) / B[i]
            r1 = (r1 + 2.0 * own1 * C[i]) / B[i]
            r2 = (r2 + 2.0 * own2 * C[i]) / B[i]
        if variant == WELL_BALANCED:
            r1 = r1 + 2.0 * (sums[3, i] + sums[8, i])
            r2 = r2 - 2.0 * (sums[4, i] + sums[9, i])
        else:
            r1 = r1 - rho_i * slope[i]
            r2 = r2 - rho_i * u_i * slope[i]
        d0[i], d1[i], d2[i] = r0, r1, r2


@jit
def sph_max_dt(rho, m, energy, gamma, largest_rate):
    """``EulerSPH.max_dt``: ``1 / (max(|u| + a) max_i sum_j w_j |W'_ij|)``."""
    return 1.0 / (largest_speed(rho, m, energy, gamma) * largest_rate)
