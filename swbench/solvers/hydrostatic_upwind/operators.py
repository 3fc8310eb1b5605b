"""Hydrostatic upwind finite-volume scheme of Berthon & Foucher (2012), first order.

C. Berthon, F. Foucher, "Efficient well-balanced hydrostatic upwind schemes for shallow-water
equations", J. Comput. Phys. 231 (2012) 4993–5015, doi:10.1016/j.jcp.2012.02.031.

The scheme works on the free surface ``H = h + Z`` and the water fraction ``X = h / H``: a flux
``F`` of the flat-bottom system is applied to ``V = (H, H u)`` (so the lake at rest, ``V``
constant, sees no numerical diffusion), and the interface values are upwinded by the sign of the
mass flux, ``X_{i+1/2}, H_{i+1/2} = X_i, H_i`` when ``F^H_{i+1/2} > 0``, else ``X_{i+1}, H_{i+1}``:

    h_i' = -[X_{i+1/2} F^H_{i+1/2} - X_{i-1/2} F^H_{i-1/2}] / dx
    q_i' = -[X_{i+1/2} F^Hu_{i+1/2} - X_{i-1/2} F^Hu_{i-1/2}] / dx
           + (g/2) H_i [H_{i+1/2} (X_{i+1/2} - X_i) - H_{i-1/2} (X_{i-1/2} - X_i)] / dx

At rest (``F^H = 0``, ``F^Hu = g H^2 / 2``, ``H`` constant) the two momentum terms cancel: the
lake at rest is kept where water covers the bed.

Stability (derivation): ``h_i`` loses at most ``X_i [max(0, F^H_{i+1/2}) - min(0, F^H_{i-1/2})]``
per unit time (the outgoing fluxes carry the upwind fraction ``X_i``), so ``h_i^{n+1} >= 0``
whenever ``dt [max(0, F^H_{i+1/2}) - min(0, F^H_{i-1/2})] <= dx H_i``. ``max_dt`` returns the
smaller of that bound and ``dx / max(|u| + sqrt(g H))``; the runner scales it by the CFL number.

Datum: ``X`` lies in ``[0, 1]`` only if ``Z >= 0``, and the wave speeds ``sqrt(g H)`` depend on
the datum. ``datum_offset`` adds a constant to ``Z`` (and so to ``H``) inside the scheme. On a
dry flat bed (``h = Z = 0``) ``H`` vanishes: there ``X`` is taken as 0 (no water) and the HLL
flux uses its dry-bed wave speeds, so the default ``datum_offset = 0`` works for Ritter's case.

Shoreline: at a wet cell next to a dry cell whose bed stands above the wet surface, the mass flux
points into the wet cell, the upwind side is dry (``X = 0``) and the source term receives the
dry cell's ``H = Z``, which does not balance the pressure: (F1)–(F2) as written move the lake at
rest there. ``shoreline = "wet-side"`` takes ``H_{i+1/2}`` of the wet side at such an interface
(the dry bank then acts as a wall, ``-(g/2) H_i^2``); every other interface is unchanged.

Non-uniform cells (``jitter > 0``): the cells are the Voronoi cells of jittered points
(``swbench.solvers.layout``), ``dx`` above becomes each cell's width ``w_i``, and the point value is the
cell's value. The update stays conservative (fluxes cancel between neighbours) and the lake at
rest is kept (the balance is face by face); the exact solution is compared at the points,
which are not the cells' centroids: a first-order difference, of the scheme's own order.

Two dimensions (Berthon & Foucher 2012, § 5: the scheme face by face). On Cartesian cells of
sides ``dx, dy`` each face applies the 1D scheme in its normal direction: the flux on
``V = (H, H u, H v)`` in the normal velocity with the tangential velocity upwinded by the mass
flux (``fluxes.normal_fluxes``), ``X`` and ``H`` of the face upwinded by the sign of its mass
flux, and the hydrostatic source of each direction from that direction's faces:

    h_i' = -[X F^H]_x / dx - [X F^H]_y / dy,
    (hu)_i' = (S^x_i - [X F^{Hu}]_x) / dx - [X G^{Hu}]_y / dy,   S^x_i = (g/2) H_i [H (X - X_i)]_x

and the same for ``hv`` with the roles of the directions exchanged (``[.]_x`` is the difference
of the east and west faces' values). At rest (``F^H = 0``, the normal momentum flux ``g H^2 / 2``,
no tangential flux) each direction's source cancels its pressure terms as in 1D: the lake is at
rest on any bed where water covers it. A flow invariant in ``y`` (``v = 0``, walls at ``y``) has
no mass and no tangential flux through the ``y`` faces, so its ``h`` and ``hu`` updates are the 1D
scheme's (to round-off: the HLL normal flux of two equal states is ``g H^2 / 2`` up to rounding).
Stability: with outgoing fluxes carrying ``X_i`` as in 1D, ``h_i^{n+1} >= 0`` while
``dt [(max(0, F_e) - min(0, F_w)) / dx + (max(0, F_n) - min(0, F_s)) / dy] <= H_i``; the wave bound
is ``dt max_i((|u| + c) / dx + (|v| + c) / dy) <= 1``. Only uniform cells (``jitter = 0``) in 2D.

Velocities at drying fronts in 2D: ``u`` and ``v`` are each desingularised from their discharge
(``fluxes.desingularised_velocity``, Kurganov & Petrova 2007), as MUSCL's and sph-wb's 1D
velocities are. With ``q / h`` above 1e-12 m instead, the round-off water that a dry bank's cells
hold (``0 < h < 1e-6`` m, in most cells of Thacker's basin half a period in) moved faster than
the water (a round-off discharge over a round-off depth), and the wave bound of those films, not
of the water, set the time step: the step count on Thacker grew faster than ``n``; now a doubling
of ``n`` at most doubles it (``tests/test_2d.py``; the counts are reports/2d's ``steps``). Where ``h >= 1e-6``
m the velocity is ``q / h`` bit for bit, so a flow wet everywhere is unchanged, and so is the 1D
scheme (``q / h`` above 1e-12 m, as Berthon & Foucher write it).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from swbench.errors import InputError
from swbench.jit import BACKEND_FIELD, DEFAULT_BACKEND
from swbench.solvers.fluxes import FLUX_CODES, FLUXES, desingularised_velocity, normal_fluxes, velocity
from swbench.solvers.hydrostatic_upwind import compiled
from swbench.solvers.layout import JITTER_FIELD, SEED_FIELD, jittered_layout

GRAVITY = 9.81


@dataclass(frozen=True)
class HydrostaticUpwindParams:
    flux: str = field(default="hll", metadata={"choices": ("hll", "rusanov")})
    datum_offset: float = field(default=0.0, metadata={"minimum": 0.0})
    shoreline: str = field(default="as-written", metadata={"choices": ("as-written", "wet-side")})
    # the Voronoi cells of jittered points as a non-uniform mesh (swbench.solvers.layout), 0: uniform
    jitter: float = field(default=0.0, metadata=JITTER_FIELD)
    seed: int = field(default=0, metadata=SEED_FIELD)
    backend: str = field(default=DEFAULT_BACKEND, metadata=BACKEND_FIELD)


def interface_state(h, q, z, datum_offset):
    """Free surface ``H``, fraction ``X`` and velocity ``u`` of every point."""
    big_h = h + z + datum_offset
    fraction = np.divide(h, big_h, out=np.zeros_like(h), where=big_h > 0)
    return big_h, fraction, velocity(h, q)


class HydrostaticUpwindOperator:
    def __init__(self, grid, params, g):
        self.params = params
        self.flux = FLUXES[params.flux]
        self.w = grid.w[grid.interior]
        self.g = g

    def _interfaces(self, h, q, z):
        big_h, fraction, u = interface_state(h, q, z, self.params.datum_offset)
        f_mass, f_mom = self.flux(big_h[:-1], u[:-1], big_h[1:], u[1:], self.g)
        from_left = f_mass > 0
        x_face = np.where(from_left, fraction[:-1], fraction[1:])
        h_face = np.where(from_left, big_h[:-1], big_h[1:])
        if self.params.shoreline == "wet-side":
            upwind_dry = x_face == 0
            h_face = np.where(upwind_dry & (fraction[:-1] > 0), big_h[:-1], h_face)
            h_face = np.where(upwind_dry & (fraction[1:] > 0), big_h[1:], h_face)
        return big_h, fraction, u, f_mass, f_mom, x_face, h_face

    def rhs(self, h, q, z):
        big_h, fraction, _, f_mass, f_mom, x_face, h_face = self._interfaces(h, q, z)
        mass = x_face * f_mass
        mom = x_face * f_mom
        inner_h, inner_x = big_h[1:-1], fraction[1:-1]
        source = 0.5 * self.g * inner_h * (
            h_face[1:] * (x_face[1:] - inner_x) - h_face[:-1] * (x_face[:-1] - inner_x)
        )
        return -(mass[1:] - mass[:-1]) / self.w, (source - (mom[1:] - mom[:-1])) / self.w

    def compiled(self):
        """The numba kernel and its static data, or None for the numpy backend."""
        if self.params.backend != "numba":
            return None
        p = self.params
        args = (self.w, float(np.min(self.w)), float(p.datum_offset), float(self.g),
                compiled.hydrostatic_upwind_workspace(self.w.size + 2))
        return compiled.hydrostatic_upwind_kernel(FLUX_CODES[p.flux], p.shoreline == "wet-side"), args

    def max_dt(self, h, q, z):
        big_h, _, u, f_mass, *_ = self._interfaces(h, q, z)
        speed = np.max(np.abs(u) + np.sqrt(self.g * big_h))
        dt = np.min(self.w) / speed if speed > 0 else np.inf
        outflow = np.maximum(0.0, f_mass[1:]) - np.minimum(0.0, f_mass[:-1])
        active = outflow > 0
        if np.any(active):
            dt = min(dt, np.min(self.w[active] * big_h[1:-1][active] / outflow[active]))
        return float(dt)


class HydrostaticUpwind2DOperator:
    """The scheme on the Cartesian cells of a ``Grid2D`` with one ghost ring (module docstring)."""

    def __init__(self, grid, params, g):
        self.params, self.g = params, g
        self.flux = FLUXES[params.flux]
        self.shape, self.dx, self.dy = grid.shape, grid.dx, grid.dy
        self.n = grid.n
        if params.backend == "numba":
            from swbench.solvers.hydrostatic_upwind import compiled2d

            self._kernel = compiled2d.fv2d_kernel(FLUX_CODES[params.flux])
            self._args = (int(grid.n), float(grid.dx), float(grid.dy), float(params.datum_offset), float(g),
                          params.shoreline == "wet-side", compiled2d.fv2d_workspace(grid.n))
            self.rates_and_max_dt = self._compiled_rates_and_max_dt

    def _compiled_rates_and_max_dt(self, h, q, z, out=None):
        """``(rhs(h, q, z), max_dt(h, q, z))`` from one compiled evaluation of the faces; ``out``:
        the caller's ``(dh, dq)`` to write the rates into (the runner's loop: no allocation a step)."""
        size = self.n * self.n
        dh, dq = (np.empty(size), np.empty((2, size))) if out is None else out
        dt = self._kernel(h, q[0], q[1], z, dh, dq[0], dq[1], self._args)
        return (dh, dq), float(dt)

    def _faces(self, big_h, fraction, un, ut, axis):
        """Upwinded fluxes and face values of every face normal to ``axis`` (1: x, 0: y) between
        interior cells and their neighbours, as arrays over the faces."""
        inner = slice(1, -1)
        pick = (lambda a: (a[inner, :-1], a[inner, 1:])) if axis == 1 else (lambda a: (a[:-1, inner], a[1:, inner]))
        (h_l, h_r), (x_l, x_r) = pick(big_h), pick(fraction)
        (un_l, un_r), (ut_l, ut_r) = pick(un), pick(ut)
        f_mass, f_normal, f_tangent = normal_fluxes(self.flux, h_l, un_l, ut_l, h_r, un_r, ut_r, self.g)
        from_left = f_mass > 0
        x_face = np.where(from_left, x_l, x_r)
        h_face = np.where(from_left, h_l, h_r)
        if self.params.shoreline == "wet-side":
            upwind_dry = x_face == 0
            h_face = np.where(upwind_dry & (x_l > 0), h_l, h_face)
            h_face = np.where(upwind_dry & (x_r > 0), h_r, h_face)
        return f_mass, x_face * f_mass, x_face * f_normal, x_face * f_tangent, x_face, h_face

    def _fields(self, h, q, z):
        big_h, fraction, _ = interface_state(h, q[0], z, self.params.datum_offset)
        u, v = desingularised_velocity(h, q[0]), desingularised_velocity(h, q[1])
        return [a.reshape(self.shape) for a in (big_h, fraction, u, v)]

    def rhs(self, h, q, z):
        big_h, fraction, u, v = self._fields(h, q, z)
        inner_h, inner_x = big_h[1:-1, 1:-1], fraction[1:-1, 1:-1]
        _, mass_x, normal_x, tangent_x, x_fx, h_fx = self._faces(big_h, fraction, u, v, axis=1)
        _, mass_y, normal_y, tangent_y, x_fy, h_fy = self._faces(big_h, fraction, v, u, axis=0)
        half_g = 0.5 * self.g
        source_x = half_g * inner_h * (h_fx[:, 1:] * (x_fx[:, 1:] - inner_x) - h_fx[:, :-1] * (x_fx[:, :-1] - inner_x))
        source_y = half_g * inner_h * (h_fy[1:] * (x_fy[1:] - inner_x) - h_fy[:-1] * (x_fy[:-1] - inner_x))
        dh = -(mass_x[:, 1:] - mass_x[:, :-1]) / self.dx - (mass_y[1:] - mass_y[:-1]) / self.dy
        dqx = (source_x - (normal_x[:, 1:] - normal_x[:, :-1])) / self.dx - (tangent_y[1:] - tangent_y[:-1]) / self.dy
        dqy = -(tangent_x[:, 1:] - tangent_x[:, :-1]) / self.dx + (source_y - (normal_y[1:] - normal_y[:-1])) / self.dy
        return dh.ravel(), np.stack([dqx.ravel(), dqy.ravel()])

    def max_dt(self, h, q, z):
        big_h, fraction, u, v = self._fields(h, q, z)
        c = np.sqrt(self.g * big_h[1:-1, 1:-1])
        rate = np.max((np.abs(u[1:-1, 1:-1]) + c) / self.dx + (np.abs(v[1:-1, 1:-1]) + c) / self.dy)
        dt = 1.0 / rate if rate > 0 else np.inf
        f_x = self._faces(big_h, fraction, u, v, axis=1)[0]
        f_y = self._faces(big_h, fraction, v, u, axis=0)[0]
        outflow = ((np.maximum(0.0, f_x[:, 1:]) - np.minimum(0.0, f_x[:, :-1])) / self.dx
                   + (np.maximum(0.0, f_y[1:]) - np.minimum(0.0, f_y[:-1])) / self.dy)
        active = outflow > 0
        if np.any(active):
            dt = min(dt, float(np.min(big_h[1:-1, 1:-1][active] / outflow[active])))
        return float(dt)


class HydrostaticUpwind:
    """First-order hydrostatic upwind FV scheme (Berthon & Foucher 2012) with HLL or Rusanov."""

    name = "hydrostatic-upwind"
    family = "fv"
    well_balanced = True
    Params = HydrostaticUpwindParams
    ghost_layers = 1

    @property
    def dims(self):
        """1D; 2D too on uniform Cartesian cells (``jitter = 0``)."""
        return (1, 2) if self.params.jitter == 0 else (1,)

    def __init__(self, params=None):
        self.params = params or HydrostaticUpwindParams()

    def layout(self, x_min, x_max, n):
        """Uniform cells (None: the harness's own) or the Voronoi cells of jittered points."""
        if self.params.jitter == 0:
            return None
        return jittered_layout(x_min, x_max, n, self.params.jitter, self.params.seed)

    def bind(self, grid, g=GRAVITY):
        if grid.dim == 2:
            if self.params.jitter != 0:
                raise InputError(f"jitter={self.params.jitter!r}: {self.name} runs on uniform Cartesian cells in 2D (jitter = 0)")
            return HydrostaticUpwind2DOperator(grid, self.params, g)
        return HydrostaticUpwindOperator(grid, self.params, g)
