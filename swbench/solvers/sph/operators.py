"""The SPH family for the shallow-water equations: one pair-sum core, three variants.

Particles sit at the case's points with volumes ``w_i`` (uniform; ``jitter`` perturbs the
positions and takes Voronoi volumes). Ghost particles mirrored across each boundary fill the
whole kernel support; the runner gives them values from the boundary conditions. Particles do
not move, so the neighbour pairs and kernel derivatives ``W'_ij = dW/dr (x_i - x_j, h)`` are
computed once, in ``bind``. Each unordered pair ``(a, b)``, ``x_a < x_b``, is stored once: a pair
value ``v_ab`` that is symmetric (a flux between ``a`` on the left and ``b`` on the right, an
upwinded average) adds ``w_b v_ab W'_ab`` to ``a`` and ``w_a v_ab W'_ba = -w_a v_ab W'_ab`` to
``b``, so interior–interior contributions cancel in ``sum_i w_i (...)``: the discrete
conservation identity holds by construction for the conservative sums (``sph-naive``,
``sph-wb``), not for the difference form of ``sph-renormalised``.

Slots: the pairs are stored by neighbour offset ``d`` (``b = a + d``), and for every offset at
which some pair is in the support, every ``(k, k + d)`` touching the interior is stored, those
outside the support with ``W'_ab = 0`` (so ``W_ab = 0`` too). A slot adds ``+-0`` to each sum,
which changes no sum but the sign of a zero one, and so no state (checked on jittered runs
against the pair list without slots: every ``h`` and ``q`` equal, sign bits included). Jittered
particles thereby get the compiled kernel's banded sums, which read contiguous views: 1.6-1.9x
faster than their scatter through the pair list (``bump-sf``, n = 200). The work measure
(``pairs``) counts the pairs in the support only.

Hybrid flux divergence (Vila 1999; the seed talk): ``d_x F ~ sum_j 2 w_j F_ij W'_ij`` with
``F_ij = F(Phi_left, Phi_right)`` any conservative FV flux. On a uniform grid with the cubic
spline and ``h = dx`` only the nearest neighbours interact, with ``2 w_j W'_ij = +-1/dx``: the sum
is the FV flux difference. For a linear ``F`` the sum gives ``B_i F'`` with
``B_i = sum_j w_j (x_j - x_i) W'_ij``; ``B_i != 1`` (Wendland at ``h = dx``: ``B = 0.9375``) scales
every wave speed. A constant state gives ``2 F C_i`` with ``C_i = sum_j w_j W'_ij``: zero on uniform
particles (by symmetry, to round-off), not on irregular ones, where the conservative sum is
inconsistent at zeroth order and a uniform flow does not stay put.

Variants:

- ``sph-naive``: the hybrid sum on ``Phi = (h, q)``, source ``-g h_i sum_j w_j (Z_j - Z_i) W'_ij``;
- ``sph-renormalised``: the seed's renormalised operator ``D_{h,r}(f)_i = B_i^{-1} sum_j w_j (f_j -
  f_i) W'_ij`` in hybrid form, ``B_i^{-1} sum_j 2 w_j (F_ij - F_i) W'_ij`` for the flux divergence
  (``F_i`` the physical flux at ``i``) and ``-g h_i B_i^{-1} sum_j w_j (Z_j - Z_i) W'_ij`` for the
  bed. It is exact for constant states and linear functions on any particle set (each term of a
  constant state vanishes: ``F_ij = F_i`` for a consistent flux), first order on smooth flows, and
  not conservative where ``C_i != 0``: the pair terms ``-F_i`` do not cancel in ``sum_i w_i (...)``
  (the trade the seed names). ``form = "conservative"`` keeps the earlier variant, the conservative
  sum divided by ``B_i``: conservative on uniform particles only (``B_i`` varies on irregular
  ones) and inconsistent there (it keeps ``2 F C_i / B_i``). On uniform particles both forms are
  the same to round-off;
- ``sph-wb``: the well-balanced conservative scheme of the seed, on ``V = (H, Hu)`` with the water
  fraction ``X = h / H`` and the source (averages: ``Htilde_i = H_i``, ``Xtilde_i = X_i``,
  ``H_ij, X_ij`` upwinded by the sign of ``(Hu)_ij``)

      S_i = (g/2) sum_j 2 w_j (X_ij H_ij - 2 Xbar_i H_i) H_ij (1 - X_ij) W'_ij
            + g sum_j 2 w_j H_i^2 Xbar_i (1 - X_i) W'_ij .

Derivation of ``Xbar_i`` (ours). Put ``H_j = H`` and ``u = 0`` for every particle: ``(Hu)_ij = 0``
and the consistent flux gives ``(Hu^2 + g H^2/2)_ij = g H^2 / 2``, ``H_ij = H``. With
``A = sum_j w_j X_ij^2 W'_ij``, ``B = sum_j w_j (X_ij - 1) W'_ij``, ``C = sum_j w_j W'_ij`` (so that
``sum_j w_j X_ij W'_ij = B + C``) the momentum update is

    q_i' = g H^2 [ -(B + C) + (B + C) - A - 2 Xbar_i C + 2 Xbar_i (B + C) + 2 Xbar_i (1 - X_i) C ]
         = g H^2 [ -A + 2 Xbar_i (B + (1 - X_i) C) ],

which vanishes when ``Xbar_i = A / (2 (B + (1 - X_i) C))``. On uniform particles ``C = 0`` and this
is ``A / (2 B)``: the lake is at rest to round-off for every bed, and ``Xbar_i`` is consistent
with ``X`` (``A ~ X d_x X``, ``B ~ d_x X / 2`` up to the factor ``B_i``). On irregular particles
the formula still balances wherever its denominator is not zero (a bed rough at every particle,
``tests/test_sph.py``), but a lake needs it everywhere and the seed's theorem needs ``C_i = 0``:
where the bed is flat inside a support, ``X_ij = X_i = 1``,
so ``A = C`` and ``B = 0`` and the update is ``g H^2 (-C)`` whatever ``Xbar_i``; and where the bed
is gentle the denominator ``2 (B + (1 - X_i) C)`` is small while ``A ~ C`` is not, so ``Xbar_i`` is
far from ``X_i`` (measured: max ``|Xbar|`` 57 on a gentle slope at jitter 0.3, 1.5e7 on a 1e-6
slope). Where the denominator is exactly zero the code takes ``Xbar_i = X_i``. The term
``2 g H_i^2 Xbar_i (1 - X_i) C_i`` vanishes on uniform particles: only irregular particles show it,
and without it the jittered scheme blows up within steps (``tests/mutants.py``). So ``sph-wb``
claims well-balance for ``jitter = 0`` only; with jitter its ``well_balanced`` is false, and the
lake at rest with 2 % jitter carries ``|q| ~ 0.5`` at n = 200. ``renormalise`` divides both
momentum terms by ``B_i``: it keeps the balance where there is one (uniform particles), and
repairs nothing on irregular ones.

What a renormalised ``sph-wb`` must be to be both (ours; ``form = "difference"``, with
``renormalise`` for first-order consistency). Take every pair
sum in difference form, ``sum_j w_j (v_ij - v_i) W'_ij`` with ``v_i`` the pair value at ``j = i``
(``X_i``, ``H_i``), then divide by ``B_i``. At rest the flux term is
``-g H^2 sum_j w_j (X_ij - X_i) W'_ij``, the second source term (a constant pair value) drops,
and the first gives ``g H^2 sum_j w_j [(X_ij - 2 Xbar_i)(1 - X_ij) - (X_i - 2 Xbar_i)(1 - X_i)]
W'_ij``, so

    q_i' B_i / (g H^2) = -A' + 2 Xbar_i B',   A' = sum_j w_j (X_ij^2 - X_i^2) W'_ij,
                                              B' = sum_j w_j (X_ij - X_i) W'_ij,

with no ``C`` at all: ``Xbar_i = A' / (2 B')`` balances the lake on any particle set. Where ``X``
is constant in the support (a flat bed) ``A' = B' = 0`` exactly and any ``Xbar_i`` balances
(take ``X_i``). Writing ``A' = sum_j c_j (X_ij + X_i)`` with ``c_j = w_j (X_ij - X_i) W'_ij`` and
``B' = sum_j c_j``: where ``X`` is monotone in the support the ``c_j`` share a sign and ``Xbar_i``
is a weighted mean of ``(X_ij + X_i) / 2``, inside the range of ``X`` there: consistent. At an
extremum of ``X`` (the crest) ``B'`` can vanish while ``A'`` does not, as for the seed's ``A / 2B``
on uniform particles. Every sum is exact for constant states; the price is conservation (the
``-v_i`` terms do not cancel between particles), as for ``sph-renormalised``. In code each
difference-form sum is the seed's pair sum minus ``v_i C_i``, so ``A' = A - X_i^2 C_i`` and
``B' = B + (1 - X_i) C_i`` (the seed's denominator): the two forms differ by terms in ``C_i``
alone and agree to round-off on uniform particles. Measured (the particle study, seed 1): the
lake at rest stays at rest to ~1e-15 at jitter 0.1 and 0.3, where the seed's form diverges; the
Stoker and SF errors are those of ``sph-renormalised``, with a mass drift of 3-5e-4 (Stoker,
jitter 0.3).

Shorelines (ours). At the edge of an emerged lake a dry particle ``j`` (``h_j = 0``, ``X_j = 0``)
stands on a bed above the surface: ``H_j = Z_j > H``. The flat-bottom flux on ``V`` then carries
mass from ``j`` to ``i`` (a dam of height ``Z_j - H``), so the pair is upwinded to ``j``:
``X_ij = 0``, ``H_ij = Z_j``. The flux terms vanish with ``X_ij``, but the source's pair term
``-2 g Xbar_i H_i H_ij (1 - X_ij)`` holds ``Z_j`` where the balance above needs ``H``, and the
lake moves on uniform particles too (its max|q| after 100 s at every n is the paper matrix's
``well_balance`` of ``sph-wb`` on ``lake-at-rest-emerged``, judged by the rule
``sph-wb-shoreline-residual``). ``shoreline = "wet-side"`` takes ``H_ij = H_i`` of the wet particle of a pair whose
upwind particle is dry, the FV scheme's option of that name (Berthon & Foucher's upwinding
leaves the same gap). At rest every pair of a wet particle then has ``H_ij = H``, and the
derivation of ``Xbar_i`` holds unchanged (its sums run over the pair fractions, the zeros
included): the emerged lake stays at rest to round-off (measured max|q| ~1e-17 at n = 100..400).
A dry particle has ``X_ij = 0`` in every pair, so ``A = 0``, ``Xbar_i`` is ``A / 2B = 0`` or
``X_i = 0``, and its update is 0. Only ``H_ij`` changes, a value the pair's two particles share,
and the mass sums carry ``X_ij = 0`` there: the scheme stays conservative, and the dry bank acts
as a wall for the wet particle.

Velocity at wet/dry fronts: ``sph-wb`` takes ``u`` from ``swbench.solvers.fluxes.desingularised_velocity``
(Kurganov & Petrova 2007), not ``q / h`` with a dry threshold. Its fluxes are on ``V = (H, H u)``
with ``H ~ Z`` at a nearly dry particle, so a round-off ``q`` over a tiny ``h`` became a large
flux and a large ``|u|`` in ``max_dt``: on Thacker's lake the time step collapsed, 6446, 20561,
76965 steps at n = 100, 200, 400 (``~n^1.9``); desingularised, 3466, 5317, 9163, the errors
unchanged to 1 % (L1(h) 0.631 -> 0.636). The naive variants (fluxes of ``h``, ``h u``) show no
such collapse and keep ``q / h``.

Stability bound (derivation). Write the update of a monotone flux in incremental form: the
pair ``(i, j)`` contributes ``dt 2 w_j |W'_ij| c_ij (Phi_j - Phi_i)`` with ``0 <= c_ij <= s``, the
largest wave speed, and for the left and right neighbours at one distance the two
coefficients add to at most ``s`` (as for the two faces of an FV cell). The update is a convex
combination when ``dt s sum_j w_j |W'_ij| <= 1``, so ``max_dt = 1 / (s max_i sum_j w_j |W'_ij|)``
(divided by ``B_i`` when renormalised). With the cubic spline at ``h = dx`` it is ``dx / s``, the FV
bound. Speeds are ``|u| + sqrt(g h)`` (naive) or ``|u| + sqrt(g H)`` (well-balanced, fluxes on V).

Defaults: the Wendland kernel with ``h_over_dx = 1``, for which ``B = 0.9375``: naive SPH then
shows the seed's inconsistency (wave speeds 6 % slow, the dam-break error stops converging),
renormalisation removes it, and the well-balanced scheme keeps the lake at rest on uniform
particles whatever ``B``. On particles jittered by 30 % of dx (seed 1), the Stoker dam break at
n = 100..800: naive L1(h) 1.72e-3 -> 1.51e-3 (stalled), the seed's renormalisation 5.72e-4 ->
1.34e-4 (order 0.70) with a relative mass drift of 3-5e-4, the conservative form 1.58e-3 ->
1.33e-3 (stalled) with a drift of 1-2e-3.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from swbench.jit import BACKEND_FIELD, DEFAULT_BACKEND
from swbench.solvers.fluxes import FLUX_CODES, FLUXES, desingularised_velocity, physical_flux, velocity
from swbench.solvers.sph import compiled
from swbench.solvers.sph.kernels import SUPPORT, kernel
from swbench.solvers.layout import JITTER_FIELD, SEED_FIELD, jittered_lattice, jittered_layout

GRAVITY = 9.81
_KERNEL = {"choices": ("wendland", "cubic-spline")}
_FLUX = {"choices": ("hll", "rusanov")}
_TIE = 64 * np.finfo(float).eps


@dataclass(frozen=True)
class SPHParams:
    kernel: str = field(default="wendland", metadata=_KERNEL)
    h_over_dx: float = field(default=1.0, metadata={"exclusive_minimum": 0.5, "maximum": 4.0})
    flux: str = field(default="hll", metadata=_FLUX)
    jitter: float = field(default=0.0, metadata=JITTER_FIELD)
    seed: int = field(default=0, metadata=SEED_FIELD)
    backend: str = field(default=DEFAULT_BACKEND, metadata=BACKEND_FIELD)


@dataclass(frozen=True)
class SPHWellBalancedParams(SPHParams):
    renormalise: bool = False
    # "conservative": the seed's scheme; "difference": every pair sum in difference form (the
    # module docstring's derivation), well balanced on any particle set and not conservative
    form: str = field(default="conservative", metadata={"choices": ("conservative", "difference")})
    # "wet-side": a pair whose upwind particle is dry takes the wet particle's H (module docstring)
    shoreline: str = field(default="as-written", metadata={"choices": ("as-written", "wet-side")})


@dataclass(frozen=True)
class SPHRenormalisedParams(SPHParams):
    # "difference": the seed's operator B_i^-1 sum_j 2 w_j (F_ij - F_i) W'_ij, exact for constant
    # states on any particle set, not conservative; "conservative": B_i^-1 sum_j 2 w_j F_ij W'_ij,
    # conservative on uniform particles only and not exact for constants where C_i != 0
    form: str = field(default="difference", metadata={"choices": ("difference", "conservative")})


class PairGeometry:
    """Neighbour pairs of a particle set, their kernel derivatives and the static sums."""

    def __init__(self, grid, params):
        self.n_all = grid.x.size
        self.inner = grid.interior
        radius = SUPPORT * params.h_over_dx * grid.dx
        w_kernel, dw_kernel = kernel(params.kernel)
        x, w = grid.x, grid.w
        left, right, real = [], [], []
        for offset in range(1, grid.ng + 1):
            a = np.arange(self.n_all - offset)
            b = a + offset
            touches_interior = ((a >= grid.ng) & (a < self.n_all - grid.ng)) | (
                (b >= grid.ng) & (b < self.n_all - grid.ng)
            )
            # A pair at the edge of the support, q = 2 up to round-off (every second neighbour
            # of Wendland or the cubic spline at h = dx), has W' ~ (2 - q)^3 or (2 - q)^2, below
            # 4e-18 of the nearest pair's: its contributions are far below round-off, so it is
            # left out. The margin 1e-9 exceeds the round-off of x_b - x_a relative to the
            # spacing at any n (~1e-16 |x| / dx: 2e-12 at n = 10^5 on a 25 m domain, where 1e-12
            # let every second neighbour in and broke the nearest-neighbour chain of the
            # compiled kernel).
            near = (x[b] - x[a] < radius * (1.0 - 1e-9)) & touches_interior
            if near.any():
                # every (k, k + offset) touching the interior, the absent pairs weighted 0
                # (module docstring: slots)
                left.append(a[touches_interior])
                right.append(b[touches_interior])
                real.append(near[touches_interior])
        self.a, self.b = np.concatenate(left), np.concatenate(right)
        real = np.concatenate(real)
        #: the pairs in the support, the others being slots of a band (the work measure counts these)
        self.n_pairs = int(np.count_nonzero(real))
        h_kernel = params.h_over_dx * grid.dx
        self.dw = np.where(real, dw_kernel(x[self.a] - x[self.b], h_kernel), 0.0)  # W'_ab; W'_ba = -W'_ab
        self.w_a, self.w_b = w[self.a], w[self.b]
        # the static factors of a pair sum: w_b W'_ab to a, w_a W'_ba = -w_a W'_ab to b
        self.to_a, self.to_b = self.w_b * self.dw, -1.0 * self.w_a * self.dw
        self_term = w[self.inner] * w_kernel(0.0, h_kernel)  # j = i belongs to sum_j w_j W_ij
        pairs = self.pair_sum(np.ones_like(self.dw), of=np.where(real, w_kernel(x[self.a] - x[self.b], h_kernel), 0.0))
        self.kernel_sum = pairs + self_term
        self.B = self.pair_sum(x[self.b] - x[self.a], symmetric=False)  # sum_j w_j (x_j - x_i) W'_ij
        self.C = self.pair_sum(np.ones_like(self.dw))  # sum_j w_j W'_ij
        self.abs_sum = self._accumulate(self.w_b * np.abs(self.dw), self.w_a * np.abs(self.dw))
        self.bands = _bands(left, right)

    def _accumulate(self, to_a, to_b):
        total = np.bincount(self.a, to_a, self.n_all) + np.bincount(self.b, to_b, self.n_all)
        return total[self.inner]

    def pair_sum(self, value, symmetric=True, of=None):
        """``sum_j w_j v_ij K_ij`` at interior particles for a pair value ``v`` given once per pair.

        ``K`` is ``W'`` (odd) unless ``of`` gives an even pair quantity such as ``W`` itself.
        ``symmetric``: ``v_ab = v_ba`` (a flux or an average); otherwise ``v`` is odd
        (``v_ba = -v_ab``, as ``x_j - x_i``).
        """
        if of is None:
            to_a, to_b = self.to_a, self.to_b if symmetric else -self.to_b
        else:
            to_a, to_b = self.w_b * of, (1.0 if symmetric else -1.0) * self.w_a * of
        return self._accumulate(to_a * value, to_b * value)


def _bands(left, right):
    """The pairs as bands: rows (offset d, index of the band's first pair, its number of pairs,
    its first a), the pairs of each neighbour offset d being (k, k + d) for consecutive k (every
    slot touching the interior, those outside the support weighted 0); the compiled kernel reads
    every band through contiguous views."""
    rows, begin = [], 0
    for a, b in zip(left, right):
        assert np.all(np.diff(a) == 1) and np.all(b - a == b[0] - a[0])
        rows.append((int(b[0] - a[0]), begin, a.size, int(a[0])))
        begin += a.size
    return np.array(rows, dtype=np.int64).reshape(-1, 4)


def _upwind(flux, tie, left, right):
    """Upwind pair value by the sign of the mass flux; the centred mean where it is a tie."""
    return np.where(flux > tie, left, np.where(flux < -tie, right, 0.5 * (left + right)))


class _SPHOperator:
    def __init__(self, grid, params, g):
        self.params = params
        self.geometry = PairGeometry(grid, params)
        self.flux = FLUXES[params.flux]
        self.g = g
        self.renormalise = False

    def _scale(self):
        return 1.0 / self.geometry.B if self.renormalise else 1.0

    @property
    def pairs(self):
        """Interacting pairs per evaluation (the runner's work measure, ``pair_steps``): the
        pairs in the support, not the band slots weighted 0."""
        return self.geometry.n_pairs

    variant = compiled.NAIVE

    def compiled(self):
        """The numba kernel and its static data, or None for the numpy backend."""
        if self.params.backend != "numba":
            return None
        geo = self.geometry
        start, stop = int(geo.inner.start), int(geo.inner.stop)
        # the banded sums need every interior point to be the a and the b of one slot in each band
        bands = geo.bands
        if not all(first <= start - d and first + count >= stop for d, _, count, first in bands):  # pragma: no cover
            raise RuntimeError("swbench: internal error: a band of SPH pairs does not cover the interior")
        scale = np.broadcast_to(self._scale(), (stop - start,)).astype(float)
        args = (
            geo.to_a, geo.to_b, geo.C, scale, float(np.max(geo.abs_sum * np.abs(scale))), start, float(self.g),
            float(_TIE), bands, getattr(self.params, "shoreline", "as-written") == "wet-side",
            compiled.sph_workspace(geo.n_all, geo.a.size, stop - start, bands.shape[0]),
        )
        # one band (h = dx on uniform particles): the kernel that forms the sums in the rates' pass
        return compiled.sph_kernel(self.variant, FLUX_CODES[self.params.flux], bands.shape[0] == 1), args

    def _stable_dt(self, speed):
        s = float(np.max(speed))
        rate = np.max(self.geometry.abs_sum * (np.abs(self._scale()) if self.renormalise else 1.0))
        return 1.0 / (s * rate) if s > 0 else np.inf


class NaiveOperator(_SPHOperator):
    def rhs(self, h, q, z):
        geo, inner = self.geometry, self.geometry.inner
        u = velocity(h, q)
        f_mass, f_mom = self.flux(h[geo.a], u[geo.a], h[geo.b], u[geo.b], self.g)
        dz = self.geometry.pair_sum(z[geo.b] - z[geo.a], symmetric=False)
        dh = -2.0 * geo.pair_sum(f_mass)
        dq = -2.0 * geo.pair_sum(f_mom) - self.g * h[inner] * dz
        scale = self._scale()
        return dh * scale, dq * scale

    def max_dt(self, h, q, z):
        return self._stable_dt(np.abs(velocity(h, q)) + np.sqrt(self.g * h))


class RenormalisedOperator(NaiveOperator):
    def __init__(self, grid, params, g):
        super().__init__(grid, params, g)
        self.renormalise = True
        self.form = params.form
        self.variant = compiled.DIFFERENCE if self.form == "difference" else compiled.NAIVE

    def rhs(self, h, q, z):
        if self.form != "difference":
            return super().rhs(h, q, z)
        geo, inner, g = self.geometry, self.geometry.inner, self.g
        u = velocity(h, q)
        f_mass, f_mom = self.flux(h[geo.a], u[geo.a], h[geo.b], u[geo.b], g)
        dz = geo.pair_sum(z[geo.b] - z[geo.a], symmetric=False)
        # sum_j w_j (F_ij - F_i) W'_ij = sum_j w_j F_ij W'_ij - F_i C_i (the seed's difference form)
        f1, f2 = physical_flux(h[inner], u[inner], g)
        dh = -2.0 * (geo.pair_sum(f_mass) - f1 * geo.C)
        dq = -2.0 * (geo.pair_sum(f_mom) - f2 * geo.C) - g * h[inner] * dz
        scale = self._scale()
        return dh * scale, dq * scale


class WellBalancedOperator(_SPHOperator):
    variant = compiled.WELL_BALANCED

    def __init__(self, grid, params, g):
        super().__init__(grid, params, g)
        self.renormalise = params.renormalise
        self.form = params.form
        if self.form == "difference":
            self.variant = compiled.WELL_BALANCED_DIFFERENCE

    def _pairs(self, h, q, z):
        geo = self.geometry
        big_h = h + z
        fraction = np.divide(h, big_h, out=np.zeros_like(h), where=big_h > 0)
        u = desingularised_velocity(h, q)
        f_mass, f_mom = self.flux(big_h[geo.a], u[geo.a], big_h[geo.b], u[geo.b], self.g)
        # A mass flux at round-off level (a surface flat to the last bit still gives HLL
        # fluxes of ~eps c H) has no direction. Upwinding by the sign of the rounding error
        # can make X_ij = X_i for every pair of a particle (all its pairs "from" it), and
        # then no Xbar_i balances the lake on non-uniform particles (A = X_i^2 C, B + (1 -
        # X_i) C = 0). Such ties take the centred average, the mean of both upwind choices.
        tie = _TIE * np.max(big_h * np.sqrt(self.g * big_h))
        x_pair = _upwind(f_mass, tie, fraction[geo.a], fraction[geo.b])
        h_pair = _upwind(f_mass, tie, big_h[geo.a], big_h[geo.b])
        if self.params.shoreline == "wet-side":
            upwind_dry = x_pair == 0
            h_pair = np.where(upwind_dry & (fraction[geo.a] > 0), big_h[geo.a], h_pair)
            h_pair = np.where(upwind_dry & (fraction[geo.b] > 0), big_h[geo.b], h_pair)
        return big_h, fraction, f_mass, f_mom, x_pair, h_pair

    def _x_bar(self, x_pair, x_i):
        """The average Xbar_i that keeps the lake at rest (module docstring)."""
        geo = self.geometry
        A = geo.pair_sum(x_pair * x_pair)
        B = geo.pair_sum(x_pair - 1.0)
        denominator = 2.0 * (B + (1.0 - x_i) * geo.C)
        safe = np.where(denominator != 0, denominator, 1.0)
        return np.where(denominator != 0, A / safe, x_i)

    def x_bar(self, h, q, z):
        _, fraction, _, _, x_pair, _ = self._pairs(h, q, z)
        return self._x_bar(x_pair, fraction[self.geometry.inner])

    def _rhs_difference(self, h, q, z):
        """Every pair sum as sum_j w_j (v_ij - v_i) W'_ij = sum_j w_j v_ij W'_ij - v_i C_i, with
        Xbar_i = A' / (2 B') (module docstring); the same sums as the seed's form."""
        geo, inner, g = self.geometry, self.geometry.inner, self.g
        big_h, fraction, f_mass, f_mom, x_pair, h_pair = self._pairs(h, q, z)
        x_i, h_i, c = fraction[inner], big_h[inner], geo.C
        f1, f2 = physical_flux(h_i, desingularised_velocity(h, q)[inner], g)
        dry_pair = 1.0 - x_pair
        mass = geo.pair_sum(x_pair * f_mass) - x_i * f1 * c
        mom = geo.pair_sum(x_pair * f_mom) - x_i * f2 * c
        a_d = geo.pair_sum(x_pair * x_pair) - x_i * x_i * c
        b_d = geo.pair_sum(x_pair - 1.0) + (1.0 - x_i) * c
        p1_d = geo.pair_sum(x_pair * h_pair * h_pair * dry_pair) - x_i * h_i * h_i * (1.0 - x_i) * c
        p2_d = geo.pair_sum(h_pair * dry_pair) - h_i * (1.0 - x_i) * c
        x_bar = np.where(b_d != 0, a_d / (2.0 * np.where(b_d != 0, b_d, 1.0)), x_i)
        source = g * p1_d - 2.0 * g * x_bar * h_i * p2_d
        scale = self._scale()
        return -2.0 * mass * scale, (-2.0 * mom + source) * scale

    def rhs(self, h, q, z):
        if self.form == "difference":
            return self._rhs_difference(h, q, z)
        geo, inner, g = self.geometry, self.geometry.inner, self.g
        big_h, fraction, f_mass, f_mom, x_pair, h_pair = self._pairs(h, q, z)
        x_i, h_i = fraction[inner], big_h[inner]
        x_bar = self._x_bar(x_pair, x_i)
        dry_pair = 1.0 - x_pair
        source = (
            g * geo.pair_sum(x_pair * h_pair * h_pair * dry_pair)
            - 2.0 * g * x_bar * h_i * geo.pair_sum(h_pair * dry_pair)
            + 2.0 * g * h_i * h_i * x_bar * (1.0 - x_i) * geo.C
        )
        dh = -2.0 * geo.pair_sum(x_pair * f_mass)
        dq = -2.0 * geo.pair_sum(x_pair * f_mom) + source
        scale = self._scale()
        return dh * scale, dq * scale

    def max_dt(self, h, q, z):
        return self._stable_dt(np.abs(desingularised_velocity(h, q)) + np.sqrt(self.g * (h + z)))


class _SPHSolver:
    family = "sph"
    Params = SPHParams
    operator = NaiveOperator
    #: the space dimensions of these parameters (a subclass narrows it where 2D lacks a variant)
    dims = (1, 2)
    #: the 2D operator class's name in swbench.solvers.sph.operators2d
    operator_2d = "Naive2D"

    def __init__(self, params=None):
        self.params = params or self.Params()

    @property
    def ghost_layers(self):
        # the support 2h, in particle spacings, shrinks by at most (1 - jitter) between
        # jittered neighbours; one more layer covers the mirrored jitter at the boundary
        return int(math.ceil(SUPPORT * self.params.h_over_dx / (1.0 - self.params.jitter))) + 1

    def layout(self, x_min, x_max, n):
        return jittered_layout(x_min, x_max, n, self.params.jitter, self.params.seed)

    def layout_2d(self, domain, n):
        return jittered_lattice(domain, n, self.params.jitter, self.params.seed)

    def bind(self, grid, g=GRAVITY):
        if grid.dim == 2:
            from swbench.solvers.sph import operators2d as sph2d

            return getattr(sph2d, self.operator_2d)(grid, self.params, g)
        return self.operator(grid, self.params, g)


class SPHNaive(_SPHSolver):
    """Hybrid SPH on (h, q) with the plain SPH source term: inconsistent where B != 1, not well balanced."""

    name = "sph-naive"
    well_balanced = False


class SPHRenormalised(_SPHSolver):
    """Hybrid SPH on (h, q) with every sum divided by B_i: consistent, not well balanced."""

    name = "sph-renormalised"
    well_balanced = False
    Params = SPHRenormalisedParams
    operator = RenormalisedOperator
    operator_2d = "Renormalised2D"

    def __init__(self, params=None):
        super().__init__(params)
        self.dims = (1, 2) if self.params.form == "difference" else (1,)  # 2D: the difference form


class SPHWellBalanced(_SPHSolver):
    """The seed's conservative well-balanced hybrid SPH scheme on (H, Hu) with X = h / H."""

    name = "sph-wb"
    well_balanced = True
    Params = SPHWellBalancedParams
    operator = WellBalancedOperator
    operator_2d = "WellBalanced2D"

    def __init__(self, params=None):
        super().__init__(params)
        # The seed's balance needs C_i = sum_j w_j W'_ij = 0, which holds on uniform particles
        # only: where the bed is flat inside a support, A = C and B = 0, so no Xbar_i solves
        # -A + 2 Xbar_i (B + (1 - X_i) C) = 0 when C_i != 0. Jittered, the seed's form claims
        # nothing; the difference form balances on any particle set (module docstring).
        self.well_balanced = self.params.jitter == 0 or self.params.form == "difference"
        # 2D has the seed's conservative form without renormalisation (swbench.solvers.sph.operators2d)
        self.dims = (1, 2) if not self.params.renormalise and self.params.form == "conservative" else (1,)
