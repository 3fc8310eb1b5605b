"""Hybrid (Riemann-solver) SPH for the 1D Euler equations with gravity: three variants.

Particles at fixed positions ``x_i`` with volumes ``w_i`` (uniform cell centres, or jittered with
Voronoi volumes), mirrored across the walls at both ends into ghost particles. With
``W'_ij = dW/dr (x_i - x_j, h)`` and ``F_ij`` the HLLC flux between the pair's two states, the
left one the particle with the smaller ``x`` (Vila 1999; the flux difference of a uniform set
with the cubic spline at ``h = dx`` is the FV one: ``2 w_j W'_ij = +-1 / dx``):

- ``naive``: ``dU_i/dt = -sum_j 2 w_j F(U_i, U_j) W'_ij + (0, -rho_i, -m_i) phi'(x_i)``;
- ``renormalised``: ``-B_i^{-1} sum_j 2 w_j (F_ij - F_i) W'_ij`` with ``B_i = sum_j w_j (x_j - x_i)
  W'_ij``, the body force as above: exact for a uniform state on any particle set, not
  conservative where ``C_i = sum_j w_j W'_ij != 0``;
- ``well-balanced`` (ours): a hydrostatic reconstruction in each pair. ``phi_ij = phi((x_i + x_j)
  / 2)``; ``U_{i->ij}`` the local equilibrium through particle ``i`` (isothermal or polytropic, as
  ``swbench.solvers.euler_fv.operators.extrapolate``) carried to ``phi_ij``, with ``i``'s
  velocity; then

      d_t U_i = -sum_j 2 w_j F(U_{i->ij}, U_{j->ij}) W'_ij + S_i,
      S^m_i = sum_j 2 w_j p_{i->ij} W'_ij,
      S^E_i = -sum_j 2 w_j F^rho_ij (phi_ij - phi_i) W'_ij .

  *Balance, on any particle set*: on particles holding the point values of an equilibrium of the
  chosen family, ``U_{i->ij}`` and ``U_{j->ij}`` are that equilibrium at ``phi_ij``, equal to
  round-off, so ``F_ij = (0, p_ij, 0)`` and each pair's momentum terms ``-p_ij + p_{i->ij}`` cancel
  one by one: no condition on ``C_i`` (the seed's shallow-water scheme needs ``C_i = 0`` because its
  balancing average is one number per particle; here the balance is pair by pair).
  *Walls*: in a pair of an interior particle ``i`` and a ghost, the ghost's side is the mirror
  of ``i``'s own state at the pair's potential, ``(rho_{i->ij}, -u_i, p_{i->ij})``: the exact
  reflection, whose HLLC flux is ``(0, p*, 0)`` (its mass and energy parts set to 0 exactly, not
  to HLLC's rounding of 0). So no mass or energy crosses a wall on any particle set, and at rest
  the pair is balanced as any other.
  *Consistency*: ``p_{i->ij} = p_i - rho_i (phi_ij - phi_i) + O(dphi^2)``, so ``S^m_i
  = 2 p_i C_i - rho_i sum_j w_j (phi_j - phi_i) W'_ij + ...``: on uniform particles (``C_i = 0``)
  the body force to first order; on irregular ones the ``2 p_i C_i`` it adds is the zeroth-order
  error the conservative flux sum makes on a uniform pressure (``2 F_i C_i``), which it cancels.
  *Conservation*: mass exactly (the flux sum is antisymmetric in the pairs); total energy
  ``E + rho phi`` exactly: ``sum_i w_i S^E_i = -sum_pairs 2 w_a w_b F^rho_ab W'_ab (phi_b - phi_a)``,
  which is minus the change of ``sum_i w_i rho_i phi_i``; momentum up to the external force.
  In the FV limit (uniform, cubic spline, ``h = dx``) the scheme is Käppeli & Mishra's (2014)
  first-order well-balanced finite volumes.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from swbench.errors import InputError
from swbench.jit import BACKEND_FIELD, BACKENDS, DEFAULT_BACKEND
from swbench.solvers.euler_fv.operators import EQUILIBRIUM_FIELD, equilibrium_of, extrapolate, hllc, primitive
from swbench.solvers.layout import JITTER_FIELD, SEED_FIELD, jittered_layout
from swbench.solvers.sph.kernels import SUPPORT, kernel
from swbench.systems import EULER_GRAVITY

VARIANTS = ("naive", "renormalised", "well-balanced")


@dataclass
class EulerSPH:
    """The operator on ``n`` particles of ``[x0, x1]`` between walls (module docstring)."""

    x0: float
    x1: float
    n: int
    phi: object
    dphi: object
    gamma: float = 1.4
    variant: str = "well-balanced"
    equilibrium: str = "isothermal"
    gamma_poly: float = 1.4
    kernel_name: str = "cubic-spline"
    h_over_dx: float = 1.0
    jitter: float = 0.0
    seed: int = 0
    #: the particles' positions and volumes (the harness's points); by default those of
    #: ``jittered_layout`` with ``jitter`` and ``seed``
    points: tuple = None
    #: ``numba`` (the kernels of ``compiled``) or ``numpy`` (this module's form): the same numbers
    backend: str = "numpy"

    def __post_init__(self):
        if self.variant not in VARIANTS:
            raise InputError(f"variant={self.variant!r}: one of {', '.join(VARIANTS)}")
        if self.backend not in BACKENDS:
            raise InputError(f"backend={self.backend!r}: one of {', '.join(BACKENDS)}")
        dx = (self.x1 - self.x0) / self.n
        x, w = self.points if self.points is not None else jittered_layout(self.x0, self.x1, self.n, self.jitter,
                                                                            self.seed)
        x, w = np.asarray(x, dtype=float), np.asarray(w, dtype=float)
        h = self.h_over_dx * dx
        reach = SUPPORT * h
        left, right = np.flatnonzero(x - self.x0 < reach), np.flatnonzero(self.x1 - x < reach)
        self.parent = np.concatenate((np.arange(self.n), left, right))  # the particle each point mirrors
        self.x = np.concatenate((x, 2 * self.x0 - x[left], 2 * self.x1 - x[right]))
        self.w = w[self.parent]
        self.interior_count, self.dx, self.h = self.n, dx, h
        a, b = np.triu_indices(self.x.size, 1)
        keep = (np.abs(self.x[a] - self.x[b]) < reach) & ((a < self.n) | (b < self.n))
        a, b = a[keep], b[keep]
        swap = self.x[a] > self.x[b]  # a is the left particle of every pair
        a, b = np.where(swap, b, a), np.where(swap, a, b)
        w_kernel, dw_kernel = kernel(self.kernel_name)
        self.a, self.b = a, b
        self.dw = dw_kernel(self.x[a] - self.x[b], h)
        self.phi_pair = self.phi(0.5 * (self.x[a] + self.x[b]))
        self.phi_point = self.phi(self.x)
        ones = np.ones_like(self.dw)
        self.C = self._sum(ones)
        self.B = self._sum(self.x[b] - self.x[a], self.x[a] - self.x[b])
        self.rate = np.bincount(a, self.w[b] * np.abs(self.dw), self.x.size)[:self.n] + \
            np.bincount(b, self.w[a] * np.abs(self.dw), self.x.size)[:self.n]
        self.pairs = a.size
        self._slope = np.asarray(self.dphi(self.x[:self.n]), dtype=float)
        self._points_work, self._sums = np.empty((3, self.x.size)), np.empty((10, self.x.size))

    def _sum(self, value_ab, value_ba=None):
        """``sum_j w_j v_ij W'_ij`` at the interior particles from pair values: ``value_ab`` as
        ``a`` sees it, ``value_ba`` as ``b`` does (by default the same: a symmetric value)."""
        value_ba = value_ab if value_ba is None else value_ba
        to_a = self.w[self.b] * value_ab * self.dw
        to_b = -self.w[self.a] * value_ba * self.dw  # W'_ba = -W'_ab
        total = np.bincount(self.a, to_a, self.x.size) + np.bincount(self.b, to_b, self.x.size)
        return total[:self.n]

    def _points(self, U):
        """Primitive states at every point, a ghost holding its parent's (a pair across a wall
        replaces it by the mirror of its interior particle: ``rhs``)."""
        rho, u, p = primitive(U, self.gamma)
        return rho[self.parent], u[self.parent], p[self.parent]

    def rhs(self, U):
        if self.backend == "numba":
            from swbench.solvers.euler_sph import compiled

            U = np.ascontiguousarray(U, dtype=float)
            dU = np.empty_like(U)
            compiled.sph_rates(U[0], U[1], U[2], self.parent, self.a, self.b, self.w, self.dw, self.phi_point,
                               self.phi_pair, self._slope, self.C, self.B, self.gamma, VARIANTS.index(self.variant),
                               self.equilibrium == "isothermal", self.gamma_poly, dU[0], dU[1], dU[2],
                               self._points_work, self._sums)
            return dU
        rho, u, p = self._points(U)
        a, b = self.a, self.b
        if self.variant == "well-balanced":
            rho_a, p_a = extrapolate(rho[a], p[a], self.phi_point[a], self.phi_pair, self.equilibrium, self.gamma_poly)
            rho_b, p_b = extrapolate(rho[b], p[b], self.phi_point[b], self.phi_pair, self.equilibrium, self.gamma_poly)
        else:
            rho_a, p_a, rho_b, p_b = rho[a], p[a], rho[b], p[b]
        u_a, u_b = u[a], u[b]
        # a pair across a wall sees the mirror of its interior particle: the wall's exact
        # reflection, whose flux is (0, p*, 0), so no mass or energy crosses the wall on any
        # particle set (a ghost's own state, its parent's, would let mass through where the
        # particles are not symmetric about the wall: 1.8e-6 of it on sod-gravity at jitter 0.1)
        ghost_a, ghost_b = a >= self.n, b >= self.n
        rho_a, p_a, u_a = np.where(ghost_a, rho_b, rho_a), np.where(ghost_a, p_b, p_a), np.where(ghost_a, -u_b, u_a)
        rho_b, p_b, u_b = np.where(ghost_b, rho_a, rho_b), np.where(ghost_b, p_a, p_b), np.where(ghost_b, -u_a, u_b)
        flux = hllc((rho_a, u_a, p_a), (rho_b, u_b, p_b), self.gamma)
        # and exactly so: HLLC's mass and energy fluxes of a reflection are 0 up to rounding
        wall = ghost_a | ghost_b
        flux[0, wall], flux[2, wall] = 0.0, 0.0
        dU = -2.0 * np.array([self._sum(f) for f in flux])
        interior = slice(0, self.n)
        if self.variant == "renormalised":
            own = np.array([rho * u, rho * u * u + p, (p / (self.gamma - 1) + 0.5 * rho * u * u + p) * u])[:, interior]
            dU = (dU + 2.0 * own * self.C) / self.B
        if self.variant == "well-balanced":
            dU[1] += 2.0 * self._sum(p_a, p_b)
            dU[2] -= 2.0 * self._sum(flux[0] * (self.phi_pair - self.phi_point[a]),
                                     flux[0] * (self.phi_pair - self.phi_point[b]))
        else:
            slope = self._slope
            dU[1] -= rho[interior] * slope
            dU[2] -= rho[interior] * u[interior] * slope
        return dU

    def max_dt(self, U):
        """``1 / (max (|u| + a) max_i sum_j w_j |W'_ij|)``: the FV bound ``dx / max(|u| + a)`` in the FV limit."""
        if self.backend == "numba":
            from swbench.solvers.euler_sph import compiled

            U = np.ascontiguousarray(U, dtype=float)
            return compiled.sph_max_dt(U[0], U[1], U[2], self.gamma, float(np.max(self.rate)))
        rho, u, p = primitive(U, self.gamma)
        return 1.0 / (np.max(np.abs(u) + np.sqrt(self.gamma * p / rho)) * np.max(self.rate))


_KERNEL = {"choices": ("cubic-spline", "wendland")}


@dataclass(frozen=True)
class EulerSPHParams:
    # the cubic spline at h = dx is the FV scheme on uniform particles (module docstring)
    kernel: str = field(default="cubic-spline", metadata=_KERNEL)
    h_over_dx: float = field(default=1.0, metadata={"exclusive_minimum": 0.5, "maximum": 4.0})
    jitter: float = field(default=0.0, metadata=JITTER_FIELD)
    seed: int = field(default=0, metadata=SEED_FIELD)
    equilibrium: str = field(default="case", metadata=EQUILIBRIUM_FIELD)
    backend: str = field(default=DEFAULT_BACKEND, metadata=BACKEND_FIELD)


class _EulerSPHSolver:
    family = "sph"
    system = EULER_GRAVITY
    Params = EulerSPHParams
    # the walls are the operator's own mirrored particles (module docstring): no ghost points
    ghost_layers = 0
    integrator = "ssp-rk2"
    variant = "naive"

    def __init__(self, params=None):
        self.params = params or self.Params()

    def layout(self, x_min, x_max, n):
        return jittered_layout(x_min, x_max, n, self.params.jitter, self.params.seed)

    def bind(self, grid, setting):
        family, gamma_poly = equilibrium_of(self.params.equilibrium, setting)
        inner = grid.interior
        return EulerSPH(setting.x0, setting.x1, grid.n, setting.phi, setting.dphi, setting.gamma, self.variant, family,
                        gamma_poly, self.params.kernel, self.params.h_over_dx, points=(grid.x[inner], grid.w[inner]),
                        backend=self.params.backend)


class EulerSPHNaive(_EulerSPHSolver):
    """Vila's hybrid SPH with the body force ``-rho phi'``: not well balanced."""

    name = "euler-sph-naive"
    well_balanced = False


class EulerSPHRenormalised(_EulerSPHSolver):
    """The renormalised (difference-form) hybrid SPH with the body force: not well balanced."""

    name = "euler-sph-renormalised"
    well_balanced = False
    variant = "renormalised"


class EulerSPHWellBalanced(_EulerSPHSolver):
    """Hybrid SPH with the hydrostatic reconstruction in the pairs (ours): well balanced on any
    particle set (module docstring)."""

    name = "euler-sph-wb"
    well_balanced = True
    variant = "well-balanced"
