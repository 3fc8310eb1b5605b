"""Second-order well-balanced FV: MUSCL reconstruction with the hydrostatic reconstruction.

E. Audusse, F. Bouchut, M.-O. Bristeau, R. Klein, B. Perthame, "A fast and stable well-balanced
scheme with hydrostatic reconstruction for shallow water flows", SIAM J. Sci. Comput. 25 (2004)
2050–2065, doi:10.1137/S1064827503431090, §2.4 (second order).

Per cell, limited slopes of ``h``, ``eta = h + Z`` and ``u`` (minmod, or van Leer's harmonic
limiter) give the interface states ``h_{i+1/2-} = h_i + s^h_i / 2`` etc., with the bed
``Z_{i+1/2-} = eta_{i+1/2-} - h_{i+1/2-}``. At each interface ``Z* = max(Z_-, Z_+)`` and
``h*_± = max(0, eta_± - Z*)``; the HLL (or Rusanov) flux ``F`` of the states ``(h*, h* u)``
gives, for the cell on each side,

    F_{i+1/2-} = F + (0, g/2 (h_{i+1/2-}^2 - h*_{i+1/2-}^2)),
    F_{i-1/2+} = F + (0, g/2 (h_{i-1/2+}^2 - h*_{i-1/2+}^2)),
    dU_i/dt = -(F_{i+1/2-} - F_{i-1/2+}) / dx + (0, -g (h_{i-1/2+} + h_{i+1/2-}) / 2 (Z_{i+1/2-} - Z_{i-1/2+}) / dx).

At rest (``eta`` constant, ``u = 0``) the two reconstructed sides see the same ``h*``, so
``F = (0, g h*^2 / 2)``, and with ``Z_{i+1/2-} - Z_{i-1/2+} = h_{i-1/2+} - h_{i+1/2-}`` the centred
source ``-g/2 (h_{i-1/2+}^2 - h_{i+1/2-}^2)`` cancels the flux difference: the lake at rest is
kept, wet or dry. The cell velocity is ``swbench.solvers.fluxes.desingularised_velocity`` (Kurganov &
Petrova 2007), not ``q / h`` with a dry threshold: see there for the drying front it saves.

Positivity (Audusse et al. 2004, §2.4): ``h_i`` is the mean of its two reconstructed face depths,
so one forward-Euler step is the mean of two first-order updates of the half cells with the
ratio ``2 dt / dx``; with ``h* <= h`` at each face it keeps ``h >= 0`` when
``dt <= dx / (2 max(|u| + sqrt(g h)))`` over the reconstructed states: ``cfl <= 1/2`` of
``max_dt`` (the runner's default is 1/2). The second SSP-RK2 stage uses the first stage's
speeds, so its bound is not guaranteed by the first; the runner checks every stage's depth.

Forward in time with SSP-RK2 (``integrator``, which the runner uses unless told
otherwise); ``max_dt = dx / max(|u| + sqrt(g h))`` over cells and reconstructed states.

Non-uniform cells (``jitter > 0``: the Voronoi cells of jittered points, ``swbench.solvers.layout``, whose
faces are the midpoints between points): the slope is per unit length,
``sigma_i = limiter((v_i - v_{i-1}) / (x_i - x_{i-1}), (v_{i+1} - v_i) / (x_{i+1} - x_i))``, and the
face values ``v_i + sigma_i (x_{i+1} - x_i) / 2``, ``v_i - sigma_i (x_i - x_{i-1}) / 2`` (both
limiters are homogeneous of degree one, so on a uniform mesh this is the formula above; the
uniform mesh keeps its own arithmetic). The balance at rest is face by face, so it holds on any
mesh; ``dx`` becomes each cell's width. Second order needs the slope at the cell's centroid,
which the point is not (the exact solution is compared at the points): measured orders below.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from swbench.jit import BACKEND_FIELD, DEFAULT_BACKEND
from swbench.solvers.fluxes import FLUX_CODES, FLUXES, desingularised_velocity
from swbench.solvers.muscl_hydrostatic import compiled
from swbench.solvers.layout import JITTER_FIELD, SEED_FIELD, jittered_layout

GRAVITY = 9.81


@dataclass(frozen=True)
class MUSCLParams:
    limiter: str = field(default="minmod", metadata={"choices": ("minmod", "van-leer")})
    flux: str = field(default="hll", metadata={"choices": ("hll", "rusanov")})
    jitter: float = field(default=0.0, metadata=JITTER_FIELD)
    seed: int = field(default=0, metadata=SEED_FIELD)
    backend: str = field(default=DEFAULT_BACKEND, metadata=BACKEND_FIELD)


def minmod(a, b):
    return np.where(a * b > 0, np.where(np.abs(a) < np.abs(b), a, b), 0.0)


def van_leer(a, b):
    product = a * b
    total = a + b
    safe = np.where(product > 0, total, 1.0)
    return np.where(product > 0, 2.0 * product / safe, 0.0)


LIMITERS = {"minmod": minmod, "van-leer": van_leer}


def reconstruct(values, limiter, spacing=None):
    """Right and left interface values of cells 1 .. N-2 from limited slopes; ``spacing``
    (``x[1:] - x[:-1]``, None on a uniform mesh) for slopes per unit length."""
    if spacing is None:
        slope = limiter(values[1:-1] - values[:-2], values[2:] - values[1:-1])
        return values[1:-1] + 0.5 * slope, values[1:-1] - 0.5 * slope
    left_gap, right_gap = spacing[:-1], spacing[1:]
    slope = limiter((values[1:-1] - values[:-2]) / left_gap, (values[2:] - values[1:-1]) / right_gap)
    return values[1:-1] + 0.5 * slope * right_gap, values[1:-1] - 0.5 * slope * left_gap


class MUSCLOperator:
    def __init__(self, grid, params, g):
        self.params = params
        self.g = g
        self.flux = FLUXES[params.flux]
        self.limiter = LIMITERS[params.limiter]
        self.w = grid.w[grid.interior]
        self.spacing = np.diff(grid.x) if params.jitter > 0 else None

    def _faces(self, h, q, z):
        g = self.g
        u = desingularised_velocity(h, q)
        eta = h + z
        # reconstructed values of cells 1 .. N-2 (the two ghost layers feed the outer slopes)
        h_right, h_left = reconstruct(h, self.limiter, self.spacing)
        eta_right, eta_left = reconstruct(eta, self.limiter, self.spacing)
        u_right, u_left = reconstruct(u, self.limiter, self.spacing)
        z_right, z_left = eta_right - h_right, eta_left - h_left
        # face k joins reconstructed cell k (its right side) and cell k + 1 (its left side)
        hm, hp = h_right[:-1], h_left[1:]
        zm, zp = z_right[:-1], z_left[1:]
        z_star = np.maximum(zm, zp)
        hm_star = np.maximum(0.0, eta_right[:-1] - z_star)
        hp_star = np.maximum(0.0, eta_left[1:] - z_star)
        um, up = u_right[:-1], u_left[1:]
        f_mass, f_mom = self.flux(hm_star, um, hp_star, up, g)
        minus = f_mom + 0.5 * g * (hm * hm - hm_star * hm_star)
        plus = f_mom + 0.5 * g * (hp * hp - hp_star * hp_star)
        speed = max(np.max(np.abs(u) + np.sqrt(g * h)),
                    np.max(np.abs(um) + np.sqrt(g * hm_star)), np.max(np.abs(up) + np.sqrt(g * hp_star)))
        return f_mass, minus, plus, h_right, h_left, z_right, z_left, speed

    def rhs(self, h, q, z):
        f_mass, minus, plus, h_right, h_left, z_right, z_left, _ = self._faces(h, q, z)
        # interior cell k (reconstructed index k - 1) has faces k - 1 (left) and k (right) of
        # the face arrays, which start at reconstructed cell 0 = full cell 1
        right, left = slice(1, None), slice(None, -1)
        rc = slice(1, -1)  # reconstructed interior cells
        source = -self.g * 0.5 * (h_left[rc] + h_right[rc]) * (z_right[rc] - z_left[rc])
        dh = -(f_mass[right] - f_mass[left]) / self.w
        dq = (source - (minus[right] - plus[left])) / self.w
        return dh, dq

    def max_dt(self, h, q, z):
        *_, speed = self._faces(h, q, z)
        return float(np.min(self.w) / speed) if speed > 0 else np.inf

    def compiled(self):
        if self.params.backend != "numba":
            return None
        uniform = self.spacing is None
        spacing = np.ones(0) if uniform else self.spacing
        args = (self.w, float(np.min(self.w)), float(self.g), spacing,
                compiled.muscl_workspace(self.w.size + 2 * MUSCLHydrostatic.ghost_layers))
        kernel = compiled.muscl_kernel(FLUX_CODES[self.params.flux],
                                       compiled.LIMITER_CODES[self.params.limiter], uniform)
        return kernel, args


class MUSCLHydrostatic:
    """Second-order MUSCL FV with hydrostatic reconstruction (Audusse et al. 2004), SSP-RK2."""

    name = "muscl-hydrostatic"
    family = "fv"
    well_balanced = True
    Params = MUSCLParams
    ghost_layers = 2
    integrator = "ssp-rk2"

    def __init__(self, params=None):
        self.params = params or MUSCLParams()

    def layout(self, x_min, x_max, n):
        """Uniform cells (None: the harness's own) or the Voronoi cells of jittered points."""
        if self.params.jitter == 0:
            return None
        return jittered_layout(x_min, x_max, n, self.params.jitter, self.params.seed)

    def bind(self, grid, g=GRAVITY):
        return MUSCLOperator(grid, self.params, g)
