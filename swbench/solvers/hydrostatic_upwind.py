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
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from swbench.solvers import compiled
from swbench.solvers.fluxes import FLUXES, velocity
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
    backend: str = field(default=compiled.DEFAULT_BACKEND, metadata=compiled.BACKEND_FIELD)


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
        args = (self.w, float(np.min(self.w)), float(p.datum_offset), float(self.g), compiled.FLUX_CODES[p.flux],
                p.shoreline == "wet-side", compiled.hydrostatic_upwind_workspace(self.w.size + 2))
        return compiled.hydrostatic_upwind_kernel, args

    def max_dt(self, h, q, z):
        big_h, _, u, f_mass, *_ = self._interfaces(h, q, z)
        speed = np.max(np.abs(u) + np.sqrt(self.g * big_h))
        dt = np.min(self.w) / speed if speed > 0 else np.inf
        outflow = np.maximum(0.0, f_mass[1:]) - np.minimum(0.0, f_mass[:-1])
        active = outflow > 0
        if np.any(active):
            dt = min(dt, np.min(self.w[active] * big_h[1:-1][active] / outflow[active]))
        return float(dt)


class HydrostaticUpwind:
    """First-order hydrostatic upwind FV scheme (Berthon & Foucher 2012) with HLL or Rusanov."""

    name = "hydrostatic-upwind"
    family = "fv"
    well_balanced = True
    Params = HydrostaticUpwindParams
    ghost_layers = 1

    def __init__(self, params=None):
        self.params = params or HydrostaticUpwindParams()

    def layout(self, x_min, x_max, n):
        """Uniform cells (None: the harness's own) or the Voronoi cells of jittered points."""
        if self.params.jitter == 0:
            return None
        return jittered_layout(x_min, x_max, n, self.params.jitter, self.params.seed)

    def bind(self, grid, g=GRAVITY):
        return HydrostaticUpwindOperator(grid, self.params, g)
