"""SPH kernels in 1D: value ``W(r, h)`` and derivative ``dW/dr``, vectorised, chosen by name.

With ``q = |r| / h`` and support ``|r| < 2h``:

- cubic spline (Monaghan 1992, *Annu. Rev. Astron. Astrophys.* 30, 543, eq. 2.6 in 1D):
  ``W = (4 - 6 q^2 + 3 q^3) / (6h)`` on ``[0, 1)``, ``(2 - q)^3 / (6h)`` on ``[1, 2)``;
- Wendland C2 (Wendland 1995, *Adv. Comput. Math.* 4, 389), 1D normalisation:
  ``W = 3 (2 - q)^4 (1 + 2q) / (64 h)`` on ``[0, 2]``, so ``dW/dq = -30 q (2 - q)^3 / (64 h)``.

Both integrate to one and are even, so ``dW/dr`` is odd: ``W'(-r) = -W'(r)``.

In 2D (``kernel(name, dim=2)``) the same polynomials in ``q = |r| / h`` carry the planar
normalisations: the cubic spline's ``10 / (7 pi h^2)`` (Monaghan 1992, eq. 2.6) and Wendland
C2's ``7 / (4 pi h^2)`` for ``(1 - q/2)^4 (1 + 2q)`` (Dehnen & Aly 2012, MNRAS 425, 1068, table 1,
with support ``2h``), so each 2D kernel is its 1D form times ``15 / (7 pi h)`` and ``7 / (3 pi h)``;
``2 pi int_0^2h W(r) r dr = 1`` is checked by a test. ``dW/dr`` is then the radial derivative.

The powers are products (``u * u * u``, not ``u ** 3``): numpy computes ``x ** 3`` with the
``power`` function of the CPU's build target (SVML's on an AVX-512 machine, libm's on an AVX2
one), whose last bits differ between them, so the particles' weights, and every SPH result that
amplifies them (the seed's sph-wb on jittered particles, on Thacker's planar surface), differed
between machines; a product of IEEE operations is the same number everywhere.
"""

from __future__ import annotations

import numpy as np

SUPPORT = 2.0  # in units of h


def _q(r, h):
    return np.abs(np.asarray(r, dtype=float)) / h


def cubic_spline(r, h):
    q = _q(r, h)
    q2, u = q * q, 2.0 - q
    inner = (4.0 - 6.0 * q2 + 3.0 * (q2 * q)) / (6.0 * h)
    outer = (u * u * u) / (6.0 * h)
    return np.where(q < 1.0, inner, np.where(q < 2.0, outer, 0.0))


def cubic_spline_derivative(r, h):
    r = np.asarray(r, dtype=float)
    q = _q(r, h)
    u = 2.0 - q
    inner = (-12.0 * q + 9.0 * (q * q)) / (6.0 * h)
    outer = -(u * u) / (2.0 * h)
    dwdq = np.where(q < 1.0, inner, np.where(q < 2.0, outer, 0.0))
    return np.sign(r) * dwdq / h


def wendland(r, h):
    q = _q(r, h)
    u = 2.0 - q
    u2 = u * u
    return np.where(q < 2.0, 3.0 * (u2 * u2) * (1.0 + 2.0 * q) / (64.0 * h), 0.0)


def wendland_derivative(r, h):
    r = np.asarray(r, dtype=float)
    q = _q(r, h)
    u = 2.0 - q
    dwdq = np.where(q < 2.0, -30.0 * q * (u * u * u) / (64.0 * h), 0.0)
    return np.sign(r) * dwdq / h


KERNELS = {
    "cubic-spline": (cubic_spline, cubic_spline_derivative),
    "wendland": (wendland, wendland_derivative),
}


#: the 2D normalisation over the 1D one, times h (module docstring)
PLANAR_FACTOR = {"cubic-spline": 15.0 / (7.0 * np.pi), "wendland": 7.0 / (3.0 * np.pi)}


def kernel(name, dim=1):
    """``(W, dW/dr)`` of the kernel called ``name`` in ``dim`` dimensions (1 or 2)."""
    try:
        value, derivative = KERNELS[name]
    except KeyError:
        raise ValueError(f"unknown kernel {name!r}; known: {', '.join(KERNELS)}") from None
    if dim == 1:
        return value, derivative
    factor = PLANAR_FACTOR[name]
    return (lambda r, h: factor / h * value(r, h)), (lambda r, h: factor / h * derivative(r, h))
