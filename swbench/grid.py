"""The discretisation a solver is bound to: points, volumes and ghost layers.

FV cells and SPH particles share the same points (centres of ``n`` equal cells, volumes
``dx``) unless a solver asks for its own layout. Ghost points mirror the interior ones across
each boundary, so a wall's mirror image of point ``k`` sits at ghost ``k``.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from swbench.errors import InputError


@dataclass(frozen=True, eq=False)
class Grid:
    x: np.ndarray  # every point, ghosts included, increasing
    w: np.ndarray  # volumes (cell widths), ghosts included
    ng: int  # ghost points on each side
    dx: float  # nominal spacing: domain length / n
    x_min: float
    x_max: float

    @property
    def n(self):
        return self.x.size - 2 * self.ng

    @property
    def interior(self):
        return slice(self.ng, self.x.size - self.ng)


def uniform_points(x_min, x_max, n):
    """Centres and widths of ``n`` equal cells on ``[x_min, x_max]``."""
    dx = (x_max - x_min) / n
    return x_min + (np.arange(n) + 0.5) * dx, np.full(n, dx)


def with_ghosts(x, w, ng, x_min, x_max):
    """A Grid from interior points and volumes, with ``ng`` mirrored ghost points each side."""
    n = x.size
    if ng > n:
        raise InputError(f"{ng} ghost layers need at least {ng} points, got n={n}")
    k = np.arange(ng)
    x_left = 2.0 * x_min - x[k][::-1]
    x_right = 2.0 * x_max - x[n - 1 - k]
    full_x = np.concatenate([x_left, x, x_right])
    full_w = np.concatenate([w[k][::-1], w, w[n - 1 - k]])
    return Grid(full_x, full_w, ng, (x_max - x_min) / n, x_min, x_max)
