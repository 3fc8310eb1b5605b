"""First-order Rusanov finite volumes on (h, q) with the bed slope taken pointwise.

    dU_i/dt = -(F_{i+1/2} - F_{i-1/2}) / dx + (0, -g h_i (Z_{i+1} - Z_{i-1}) / (2 dx)),
    F_{i+1/2} = (f(U_i) + f(U_{i+1})) / 2 - a / 2 (U_{i+1} - U_i),  a = max(|u| + sqrt(g h)).

Consistent and conservative in h, but not well balanced: the lake at rest moves (the
pressure flux difference and the centred source do not cancel), which swbench shows.
"""

from dataclasses import dataclass, field

import numpy as np


@dataclass(frozen=True)
class Params:
    dry: float = field(default=1e-12, metadata={"minimum": 0.0})  # depth below which u = 0


class Operator:
    def __init__(self, grid, params, g):
        self.g, self.dry = g, params.dry
        self.dx = grid.w[grid.interior]

    def _fluxes(self, h, q):
        u = np.divide(q, h, out=np.zeros_like(q), where=h > self.dry)
        c = np.sqrt(self.g * h)
        f_h, f_q = q, q * u + 0.5 * self.g * h * h
        a = np.maximum(np.abs(u[:-1]) + c[:-1], np.abs(u[1:]) + c[1:])
        flux_h = 0.5 * (f_h[:-1] + f_h[1:]) - 0.5 * a * (h[1:] - h[:-1])
        flux_q = 0.5 * (f_q[:-1] + f_q[1:]) - 0.5 * a * (q[1:] - q[:-1])
        return flux_h, flux_q, np.max(np.abs(u) + c)

    def rhs(self, h, q, z):
        flux_h, flux_q, _ = self._fluxes(h, q)
        source = -self.g * h[1:-1] * (z[2:] - z[:-2]) / (2.0 * self.dx)
        return -(flux_h[1:] - flux_h[:-1]) / self.dx, -(flux_q[1:] - flux_q[:-1]) / self.dx + source

    def max_dt(self, h, q, z):
        *_, speed = self._fluxes(h, q)
        return float(np.min(self.dx) / speed)


class RusanovPointwise:
    name = "rusanov-pointwise"   # must equal the entry point's name
    family = "fv"
    well_balanced = False
    Params = Params
    ghost_layers = 1             # the stencil reaches one cell beyond each side

    def __init__(self, params):
        self.params = params

    def bind(self, grid, g):
        return Operator(grid, self.params, g)
