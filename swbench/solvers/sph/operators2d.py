"""The SPH family in two dimensions: ``W'_ij`` replaced by ``grad W_ij`` (the seed's perspective).

Particles sit at the points of a ``Grid2D`` (a lattice, or jittered inside its cells) with
areas ``w_i``; ghost particles are the mirror images across the walls. Each unordered pair
``(a, b)`` is stored once with its unit vector ``n_ab = (x_b - x_a) / r_ab`` and ``|grad W_ab| =
-dW/dr(r_ab)``, so ``grad_a W_ab = |grad W_ab| n_ab = -grad_b W_ba``.

Hybrid flux divergence in 2D (Vila 1999): ``div F(Phi)_i ~ sum_j 2 w_j G(Phi_i, Phi_j; n_ij)
|grad W_ij|`` with ``G`` the 1D numerical flux in the pair's direction, the tangential velocity
carried upwind by its mass flux (``fluxes.normal_fluxes``; the momentum flux is ``G_n n + G_t
t``, ``t = (-n_y, n_x)``). ``G(Phi_b, Phi_a; -n) = -G(Phi_a, Phi_b; n)``, so a pair adds
``w_b G_ab |grad W|`` to ``a`` and ``-w_a G_ab |grad W|`` to ``b``: conservative as in 1D. On the
lattice with ``h = dx`` the pairs are the four nearest neighbours and the diagonals.

Variants (as in 1D, ``operators``):

- ``sph-naive``: the hybrid sum on ``(h, hu, hv)``, source ``-g h_i sum_j w_j (Z_j - Z_i) grad W_ij``;
- ``sph-renormalised`` (the seed's difference form): with ``B_i = sum_j w_j (x_j - x_i) (x)
  grad W_ij`` the corrected gradient is ``B_i^{-T} grad W_ij`` (then ``sum_j w_j (f_j - f_i)
  B_i^{-T} grad W_ij`` is exact for linear ``f``: ``sum_j w_j (x_j - x_i)_m (B_i^{-T} grad W_ij)_l =
  (B_i B_i^{-1})_ml``). The flux term is ``sum_j 2 w_j [G(Phi_i, Phi_j; m_ij) - F_i m_ij]
  |B_i^{-T} grad W_ij|`` with ``m_ij`` the corrected gradient's direction, evaluated for each
  ordered pair (``B_a != B_b``): exact for constant states, not conservative; the bed is
  ``-g h_i B_i^{-T} sum_j w_j (Z_j - Z_i) grad W_ij``;
- ``sph-wb``: the seed's well-balanced scheme on ``V = (H, Hu, Hv)``, ``X = h / H``, pair values
  ``X_ij, H_ij`` upwinded by the sign of the pair's mass flux, and the source

      S_i = g sum_j w_j X_ij H_ij^2 (1 - X_ij) grad W_ij - 2 g H_i Xbar_i o sum_j w_j H_ij (1 - X_ij) grad W_ij
            + 2 g H_i^2 Xbar_i o (1 - X_i) C_i,     C_i = sum_j w_j grad W_ij,

  where ``Xbar_i`` has one value per component (``o``: component by component).

Derivation of ``Xbar_i`` in 2D (ours). At rest, ``H_j = H`` and ``u = 0``: ``G^H_ij = 0``, the
momentum flux is ``(g H^2 / 2) n_ij``, ``H_ij = H``, and with the vectors ``A = sum_j w_j X_ij^2
grad W_ij``, ``B = sum_j w_j (X_ij - 1) grad W_ij`` the momentum update is, as in 1D but per
component,

    q_i' / (g H^2) = -(B + C) + (B + C) - A + 2 Xbar_i o B + 2 Xbar_i o (1 - X_i) C
                   = -A + 2 Xbar_i o (B + (1 - X_i) C),

(the flux term ``-sum_j w_j X_ij grad W_ij = -(B + C)`` cancels the first source sum's ``X_ij``
part). Each component vanishes with ``Xbar_i^k = A^k / (2 (B^k + (1 - X_i) C^k))``: the ratio
of two vectors is a scalar only where they are parallel, which a bed without symmetry does not
give, so one scalar ``Xbar_i`` cannot balance both components, and the per-component one does
on any bed where ``C_i = 0`` (uniform lattice particles: ``C_i = 0`` by the lattice's symmetry,
to round-off). Where a component's denominator is zero ``Xbar_i^k = X_i``. ``shoreline =
"wet-side"`` takes the wet particle's ``H`` in a pair whose upwind particle is dry, as in 1D.
Only the seed's conservative form without ``renormalise`` is built in 2D.

Stability bound: as in 1D, ``max_dt = 1 / (s max_i sum_j w_j |grad W_ij|)`` (times ``|B_i^{-T}|``
renormalised), the convex-combination argument pair by pair. In 2D a particle can lose water
to every neighbour at once (a draining front): ``sph-wb``'s update is
``h_i' = -2 sum_j w_j X_ij G^H_ij |grad W_ij|`` and an outgoing pair carries ``X_ij = X_i``, so
``h_i^{n+1} >= X_i (H_i - dt L_i)`` with ``L_i = 2 sum_j w_j max(0, G^H_ij) |grad W_ij|``: positive
while ``dt <= H_i / L_i``, which ``max_dt`` adds (the FV scheme's emptying time). Without it the
drying shoreline of Thacker's paraboloid went below zero. So did a dry particle next to a wet
one through ties: a mass flux at round-off (``|G^H| <= tie``) has no direction and takes the
centred ``X_ij = (X_i + X_j) / 2 > X_i = 0``, so a round-off outflow drained it (depths of
-1e-85 to -1e-54 on Thacker and the emerged lake, n = 50..200); in 2D a tie carries no water
(``G^H_ij = 0`` in the mass sum and the emptying time; the momentum sums keep the tie's
centred values, which the balance on irregular particles needs).
"""

from __future__ import annotations

import numpy as np
from scipy.spatial import cKDTree

from swbench.errors import InputError
from swbench.solvers.fluxes import FLUX_CODES, FLUXES, desingularised_velocity, normal_fluxes, velocity
from swbench.solvers.sph.kernels import SUPPORT, kernel

_TIE = 64 * np.finfo(float).eps


class PairGeometry2D:
    """Neighbour pairs of a 2D particle set, their kernel gradients and the static sums."""

    def __init__(self, grid, params):
        if not np.isclose(grid.dx, grid.dy, rtol=1e-12):
            raise InputError(f"SPH in 2D needs square cells: dx={grid.dx!r}, dy={grid.dy!r}")
        self.n_all = grid.x.size
        self.inner = grid.interior
        h_kernel = params.h_over_dx * grid.dx
        # the support's edge, q = 2 up to round-off, holds pairs whose W' is below round-off of
        # the nearest pair's (as in 1D): the margin leaves them out
        radius = SUPPORT * h_kernel * (1.0 - 1e-9)
        points = np.column_stack([grid.x, grid.y])
        pairs = cKDTree(points).query_pairs(radius, output_type="ndarray")
        interior = np.zeros(self.n_all, dtype=bool)
        interior[self.inner] = True
        pairs = pairs[interior[pairs[:, 0]] | interior[pairs[:, 1]]]
        pairs = pairs[np.lexsort((pairs[:, 1], pairs[:, 0]))]
        self.a, self.b = pairs[:, 0], pairs[:, 1]
        offset = points[self.b] - points[self.a]
        r = np.hypot(offset[:, 0], offset[:, 1])
        self.normal = (offset / r[:, None]).T  # n_ab, (2, pairs)
        w_kernel, dw_kernel = kernel(params.kernel, dim=2)
        self.grad = -dw_kernel(r, h_kernel)  # |grad W_ab|
        w = grid.w
        self.w_a, self.w_b = w[self.a], w[self.b]
        self.C = self.vector_sum(np.ones_like(r))
        self.abs_sum = self.scalar_sum(np.ones_like(r), symmetric=False)
        # B_i = sum_j w_j (x_j - x_i) (x) grad W_ij: rows k of (x_j - x_i), columns l of grad W
        self.B = np.empty((2, 2, self.inner.size))
        for k in range(2):
            self.B[k] = self.vector_sum(offset[:, k], symmetric=False)

    def _accumulate(self, to_a, to_b):
        total = np.bincount(self.a, to_a, self.n_all) + np.bincount(self.b, to_b, self.n_all)
        return total[self.inner]

    def banded(self):
        """The pairs as the banded kernels take them: the offsets ``d = b - a`` present (ascending)
        and, per offset, the slots ``k`` of the pairs ``(k, k + d)`` with their static weights
        ``w_b |grad W|``, ``-w_a |grad W|`` and normal at slot ``k = a``, zero where ``(k, k + d)``
        is not a pair (ghost slots, beyond the support). Every pair has its slot, so a sum over
        the bands is a sum over the pairs; the zeros add ``0.0``, which changes no sum of finite
        values (a state with a NaN or an infinity ends the run before another evaluation)."""
        offsets, band = np.unique(self.b - self.a, return_inverse=True)
        shape = (offsets.size, self.n_all)
        weight_a, weight_b, normal = np.zeros(shape), np.zeros(shape), np.zeros((2, *shape))
        weight_a[band, self.a] = self.w_b * self.grad
        weight_b[band, self.a] = -self.w_a * self.grad
        normal[:, band, self.a] = self.normal
        return (offsets.astype(np.int64), weight_a, weight_b, normal, np.asarray(self.inner, dtype=np.int64),
                _segments(offsets, self.n_all))

    def scalar_sum(self, value, symmetric=True):
        """``sum_j w_j v_ij |grad W_ij|`` at interior particles; ``symmetric``: ``v_ba = -v_ab``
        (a flux along ``n_ab``, which is ``-n_ba``), else ``v_ba = v_ab``."""
        to_b = -self.w_a if symmetric else self.w_a
        return self._accumulate(self.w_b * self.grad * value, to_b * self.grad * value)

    def vector_sum(self, value, symmetric=True):
        """``sum_j w_j v_ij grad W_ij`` (rows x, y) for a pair value ``v`` given once per pair,
        ``symmetric`` (``v_ba = v_ab``, an average) or odd (``v_ba = -v_ab``, as ``Z_j - Z_i``)."""
        sign = -1.0 if symmetric else 1.0
        return np.stack([self._accumulate(self.w_b * self.grad * value * n, sign * self.w_a * self.grad * value * n)
                         for n in self.normal])

    def pair_fluxes(self, flux, big_h, u, v, g, a=None, b=None, normal=None):
        """Mass flux and momentum flux vector of every pair, from ``a`` towards ``b`` along ``normal``."""
        a = self.a if a is None else a
        b = self.b if b is None else b
        n = self.normal if normal is None else normal
        un_a, un_b = u[a] * n[0] + v[a] * n[1], u[b] * n[0] + v[b] * n[1]
        ut_a, ut_b = -u[a] * n[1] + v[a] * n[0], -u[b] * n[1] + v[b] * n[0]
        f_mass, f_n, f_t = normal_fluxes(flux, big_h[a], un_a, ut_a, big_h[b], un_b, ut_b, g)
        return f_mass, np.stack([f_n * n[0] - f_t * n[1], f_n * n[1] + f_t * n[0]])


#: points per block of the banded sums: a block's accumulators (up to eight rows) stay in cache
SUM_BLOCK = 1024


def _segments(offsets, n_points, block=SUM_BLOCK):
    """The banded sums' order (``compiled2d``), rows ``(band, side, first point,
    first slot, count, block start, block stop)``: block by block of points, the a side's bands
    ascending (pair ``(k, k + d)`` adds to point ``k`` from slot ``k``) then the b side's
    descending (to point ``k + d``), which for every point is the order of its pairs in the list
    (bincount's); every row's points lie in its block, and every block has rows (the b side of
    the smallest offset reaches each), which the compiled sums' per-block finish relies on."""
    rows = []
    for start in range(0, n_points, block):
        stop = min(start + block, n_points)
        for m, d in enumerate(offsets):
            end = min(stop, n_points - d)
            if end > start:
                rows.append((m, 0, start, start, end - start, start, stop))
        for m in range(len(offsets) - 1, -1, -1):
            d = int(offsets[m])
            first = max(start, d)
            if stop > first:
                rows.append((m, 1, first, first - d, stop - first, start, stop))
    return np.array(rows, dtype=np.int64).reshape(-1, 7)


class _Operator2D:
    renormalise = False
    kernel = None  # the name of the compiled kernel (``compiled2d.sph2d_kernel``)

    def __init__(self, grid, params, g):
        if params.jitter and params.h_over_dx < 1.0:
            raise InputError(f"h_over_dx={params.h_over_dx!r} with jitter: a jittered 2D set needs h >= dx")
        self.params, self.g = params, g
        self.geometry = PairGeometry2D(grid, params)
        self.flux = FLUXES[params.flux]
        self._args = None
        if params.backend == "numba" and self.kernel is not None:
            self.rhs = self._compiled_rhs
            self.rates_and_max_dt = self._compiled_rates_and_max_dt

    def _static(self, bands):
        """The kernel's arguments between ``g`` and the workspace."""
        return ()

    def _compiled_rhs(self, h, q, z, with_bound=False, out=None):
        if self._args is None:  # built at the first call, once the subclass's static data exist
            from swbench.solvers.sph import compiled2d

            geo = self.geometry
            self._kernel = compiled2d.sph2d_kernel(self.kernel, FLUX_CODES[self.params.flux])
            bands = geo.banded()
            workspace = compiled2d.sph2d_workspace(geo.n_all, bands[0].size, geo.inner.size)
            self._args = (bands, float(self.g), *self._static(bands), workspace)
        size = self.geometry.inner.size
        dh, dq = (np.empty(size), np.empty((2, size))) if out is None else out
        bound = self._kernel(h, q[0], q[1], z, dh, dq[0], dq[1], self._args)
        return ((dh, dq), bound) if with_bound else (dh, dq)

    def _compiled_rates_and_max_dt(self, h, q, z, out=None):
        """The rates and ``max_dt`` from one compiled evaluation: the kernel returns the emptying
        time (``inf`` but for sph-wb) and the largest wave speed of the interior particles. ``out``:
        the caller's ``(dh, dq)`` to write the rates into (the runner's loop: no allocation a step)."""
        rates, (emptying, speed) = self._compiled_rhs(h, q, z, with_bound=True, out=out)
        return rates, min(self._dt_for_speed(float(speed)), float(emptying))

    @property
    def pairs(self):
        return int(self.geometry.a.size)

    def _rate(self):
        return float(np.max(self.geometry.abs_sum))

    def _stable_dt(self, speed):
        return self._dt_for_speed(float(np.max(speed[self.geometry.inner])))

    def _dt_for_speed(self, s):
        return 1.0 / (s * self._rate()) if s > 0 else np.inf


class Naive2D(_Operator2D):
    kernel = "naive"

    def rhs(self, h, q, z):
        geo, inner = self.geometry, self.geometry.inner
        u, v = velocity(h, q[0]), velocity(h, q[1])
        f_mass, f_mom = geo.pair_fluxes(self.flux, h, u, v, self.g)
        dh = -2.0 * geo.scalar_sum(f_mass)
        dq = np.stack([-2.0 * geo.scalar_sum(f) for f in f_mom])
        dq -= self.g * h[inner] * geo.vector_sum(z[geo.b] - z[geo.a], symmetric=False)
        return dh, dq

    def max_dt(self, h, q, z):
        speed = np.hypot(velocity(h, q[0]), velocity(h, q[1])) + np.sqrt(self.g * h)
        return self._stable_dt(speed)


class Renormalised2D(_Operator2D):
    """The seed's difference form with corrected gradients ``B_i^{-T} grad W_ij`` (docstring)."""

    renormalise = True
    kernel = "renormalised"

    def _static(self, bands):
        """The ordered pairs as bands (``compiled2d.sph2d_kernel('renormalised', ...)``): per band slot
        ``k`` the direction and weight of ``(k, k + d)`` (forward, from the pairs' a sides) and of
        ``(k + d, k)`` (backward), zero where there is no such pair with an interior first point."""
        geo, offsets = self.geometry, bands[0]
        sides = []
        for first, count in ((0, self.forward), (self.forward, self.i.size - self.forward)):
            a = np.minimum(self.i[first:first + count], self.j[first:first + count])
            b = np.maximum(self.i[first:first + count], self.j[first:first + count])
            band = np.searchsorted(offsets, b - a)
            direction, weight = np.zeros((2, offsets.size, geo.n_all)), np.zeros((offsets.size, geo.n_all))
            direction[:, band, a] = self.m[:, first:first + count]
            weight[band, a] = self.weight[first:first + count]
            sides.append((direction, weight))
        return (*sides, np.ascontiguousarray(self.inverse_t))

    def __init__(self, grid, params, g):
        super().__init__(grid, params, g)
        if params.form != "difference":
            raise InputError(f"form={params.form!r}: sph-renormalised in 2D has the difference form only")
        geo = self.geometry
        inverse_t = self._corrections()
        position = np.full(geo.n_all, -1)
        position[geo.inner] = np.arange(geo.inner.size)
        # ordered pairs (i, j) with i interior: the pair's gradient at i is +-grad_a W_ab
        sides = []
        for i, j, sign in ((geo.a, geo.b, 1.0), (geo.b, geo.a, -1.0)):
            keep = position[i] >= 0
            grad = sign * geo.normal[:, keep] * geo.grad[keep]  # grad_i W_ij
            corrected = np.einsum("pkl,lp->kp", inverse_t[position[i[keep]]], grad)
            size = np.hypot(*corrected)
            sides.append((i[keep], j[keep], corrected / size, (geo.w_b if sign > 0 else geo.w_a)[keep] * size))
        self.forward = int(sides[0][0].size)  # the first ordered pairs are (a, b), the rest (b, a)
        self.i = np.concatenate([s[0] for s in sides])
        self.j = np.concatenate([s[1] for s in sides])
        self.m = np.concatenate([s[2] for s in sides], axis=1)
        self.weight = np.concatenate([s[3] for s in sides])  # w_j |B_i^{-T} grad W_ij|
        self.position = position
        self.inverse_t = inverse_t
        self.rate = np.bincount(position[self.i], self.weight, geo.inner.size)

    def _corrections(self):
        """``B_i^{-T}`` of every interior particle, shape (n, 2, 2)."""
        return np.linalg.inv(np.moveaxis(self.geometry.B, -1, 0)).transpose(0, 2, 1)

    def _rate(self):
        return float(np.max(self.rate))

    def _sum(self, value):
        return np.bincount(self.position[self.i], self.weight * value, self.geometry.inner.size)

    def rhs(self, h, q, z):
        geo, inner, g = self.geometry, self.geometry.inner, self.g
        u, v = velocity(h, q[0]), velocity(h, q[1])
        f_mass, f_mom = geo.pair_fluxes(self.flux, h, u, v, g, self.i, self.j, self.m)
        m = self.m
        # the physical flux of i along m_ij: h u_m and (h u u_m + g h^2 / 2 m)
        hi, ui, vi = h[self.i], u[self.i], v[self.i]
        um = ui * m[0] + vi * m[1]
        own_mass = hi * um
        own_mom = np.stack([hi * ui * um + 0.5 * g * hi * hi * m[0], hi * vi * um + 0.5 * g * hi * hi * m[1]])
        dh = -2.0 * self._sum(f_mass - own_mass)
        dq = np.stack([-2.0 * self._sum(f - o) for f, o in zip(f_mom, own_mom)])
        return dh, dq - g * h[inner] * self.corrected(geo.vector_sum(z[geo.b] - z[geo.a], symmetric=False))

    def corrected(self, vector):
        """``B_i^{-T} v_i`` at every interior particle, two products and a sum per component."""
        m = self.inverse_t
        return np.stack([m[:, 0, 0] * vector[0] + m[:, 0, 1] * vector[1], m[:, 1, 0] * vector[0] + m[:, 1, 1] * vector[1]])

    def max_dt(self, h, q, z):
        speed = np.hypot(velocity(h, q[0]), velocity(h, q[1])) + np.sqrt(self.g * h)
        return self._stable_dt(speed)


class WellBalanced2D(_Operator2D):
    kernel = "well-balanced"

    def _static(self, bands):
        return float(_TIE), self.params.shoreline == "wet-side", np.ascontiguousarray(self.geometry.C)

    def __init__(self, grid, params, g):
        super().__init__(grid, params, g)
        if params.renormalise or params.form != "conservative":
            raise InputError(f"renormalise={params.renormalise!r}, form={params.form!r}: sph-wb in 2D is the "
                             "seed's conservative form without renormalisation")

    def _pairs(self, h, q, z):
        geo = self.geometry
        big_h = h + z
        fraction = np.divide(h, big_h, out=np.zeros_like(h), where=big_h > 0)
        u, v = desingularised_velocity(h, q[0]), desingularised_velocity(h, q[1])
        f_mass, f_mom = geo.pair_fluxes(self.flux, big_h, u, v, self.g)
        # a round-off mass flux has no direction: ties take the centred average (as in 1D)
        tie = _TIE * np.max(big_h * np.sqrt(self.g * big_h))
        a, b = geo.a, geo.b

        def upwind(left, right):
            return np.where(f_mass > tie, left, np.where(f_mass < -tie, right, 0.5 * (left + right)))

        x_pair, h_pair = upwind(fraction[a], fraction[b]), upwind(big_h[a], big_h[b])
        f_mass = self._carried(f_mass, tie)
        if self.params.shoreline == "wet-side":
            upwind_dry = x_pair == 0
            h_pair = np.where(upwind_dry & (fraction[a] > 0), big_h[a], h_pair)
            h_pair = np.where(upwind_dry & (fraction[b] > 0), big_h[b], h_pair)
        return big_h, fraction, f_mass, f_mom, x_pair, h_pair

    @staticmethod
    def _carried(f_mass, tie):
        """The mass flux a pair carries: none at a tie (with the centred X_ij a round-off flux out
        of a dry particle next to a wet one drained it below zero: module docstring)."""
        return np.where(np.abs(f_mass) > tie, f_mass, 0.0)

    def x_bar(self, x_pair, x_i):
        """The per-component average that keeps the lake at rest (module docstring)."""
        geo = self.geometry
        big_a = geo.vector_sum(x_pair * x_pair)
        denominator = 2.0 * (geo.vector_sum(x_pair - 1.0) + (1.0 - x_i) * geo.C)
        safe = np.where(denominator != 0, denominator, 1.0)
        return np.where(denominator != 0, big_a / safe, x_i)

    def rhs(self, h, q, z):
        geo, inner, g = self.geometry, self.geometry.inner, self.g
        big_h, fraction, f_mass, f_mom, x_pair, h_pair = self._pairs(h, q, z)
        x_i, h_i = fraction[inner], big_h[inner]
        x_bar = self.x_bar(x_pair, x_i)
        dry_pair = 1.0 - x_pair
        source = (g * geo.vector_sum(x_pair * h_pair * h_pair * dry_pair)
                  - 2.0 * g * x_bar * h_i * geo.vector_sum(h_pair * dry_pair)
                  + 2.0 * g * h_i * h_i * x_bar * (1.0 - x_i) * geo.C)
        dh = -2.0 * geo.scalar_sum(x_pair * f_mass)
        dq = np.stack([-2.0 * geo.scalar_sum(x_pair * f) for f in f_mom]) + source
        return dh, dq

    def _speed_bound(self, h, q, z):
        speed = np.hypot(desingularised_velocity(h, q[0]), desingularised_velocity(h, q[1])) + np.sqrt(self.g * (h + z))
        return self._stable_dt(speed)

    def max_dt(self, h, q, z):
        big_h, _, f_mass, *_ = self._pairs(h, q, z)
        return min(self._speed_bound(h, q, z), self._emptying_time(big_h, f_mass))

    def _emptying_time(self, big_h, f_mass):
        """The time for a particle's outflow to empty it (module docstring's positivity bound)."""
        geo = self.geometry
        outflow = 2.0 * geo._accumulate(geo.w_b * geo.grad * np.maximum(0.0, f_mass),
                                        geo.w_a * geo.grad * np.maximum(0.0, -f_mass))
        active = outflow > 0
        return float(np.min(big_h[geo.inner][active] / outflow[active])) if np.any(active) else np.inf

