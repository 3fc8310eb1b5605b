"""The discretisation a solver is bound to: points, volumes and ghost layers, in 1D and 2D.

FV cells and SPH particles share the same points (centres of ``n`` equal cells, volumes
``dx``) unless a solver asks for its own layout. Ghost points mirror the interior ones across
each boundary, so a wall's mirror image of point ``k`` sits at ghost ``k``.

In 2D (``Grid2D``) the points are the centres of ``n x n`` cells of a rectangle (``n`` per side,
areas ``dx dy``), or a solver's own points inside them, stored as one flat array over a lattice
of ``(n + 2 ng)^2`` slots, row by row (``y`` slow, ``x`` fast): a ring of ``ng`` ghost slots around
the interior block. Each ghost is the mirror image of one interior point across the wall (or
the two walls, at a corner) it lies behind: ``source`` names that point, ``flip_x`` / ``flip_y``
say which discharge components the mirror reverses. An FV solver reshapes the flat arrays to
``shape``; an SPH solver takes them as a point set.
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

    dim = 1

    @property
    def n(self):
        return self.x.size - 2 * self.ng

    @property
    def interior(self):
        return slice(self.ng, self.x.size - self.ng)

    @property
    def coordinates(self):
        """The points' coordinates, one array per dimension (what a case's functions take)."""
        return (self.x,)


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


@dataclass(frozen=True, eq=False)
class Grid2D:
    x: np.ndarray  # every point's x, ghosts included, flat over the lattice (module docstring)
    y: np.ndarray
    w: np.ndarray  # areas, ghosts included
    ng: int  # ghost rings
    n: int  # cells per side
    dx: float
    dy: float
    domain: tuple  # ((x_min, x_max), (y_min, y_max))
    interior: np.ndarray  # flat indices of the interior points, row by row
    ghost: np.ndarray  # flat indices of the ghost points
    source: np.ndarray  # the interior point each ghost mirrors
    flip_x: np.ndarray  # the ghost lies left or right of the domain: its x-discharge is reversed
    flip_y: np.ndarray

    dim = 2

    @property
    def shape(self):
        """(rows, columns) of the lattice of slots, ghosts included."""
        side = self.n + 2 * self.ng
        return (side, side)

    @property
    def coordinates(self):
        return (self.x, self.y)


def lattice_points(domain, n):
    """Centres ``(x, y)`` and areas of the ``n x n`` equal cells of ``domain``, row by row."""
    (x_min, x_max), (y_min, y_max) = domain
    dx, dy = (x_max - x_min) / n, (y_max - y_min) / n
    cx = x_min + (np.arange(n) + 0.5) * dx
    cy = y_min + (np.arange(n) + 0.5) * dy
    x, y = np.meshgrid(cx, cy)
    return x.ravel(), y.ravel(), np.full(n * n, dx * dy)


def _mirror(index, n, ng):
    """Interior index (0..n-1) a lattice slot mirrors, and whether it lies outside."""
    k = index - ng
    outside = (k < 0) | (k >= n)
    return np.where(k < 0, -1 - k, np.where(k >= n, 2 * n - 1 - k, k)), outside


def with_ghosts_2d(x, y, w, ng, domain, n):
    """A Grid2D from ``n x n`` interior points (row by row) with ``ng`` rings of mirrored ghosts.

    A ghost's position is its source's mirrored across the wall(s) it lies behind, so jittered
    points have mirrored ghosts too, and a pair of a point and its own mirror image straddles
    the wall symmetrically."""
    if ng > n:
        raise InputError(f"{ng} ghost layers need at least {ng} points per side, got n={n}")
    (x_min, x_max), (y_min, y_max) = domain
    side = n + 2 * ng
    rows, cols = np.divmod(np.arange(side * side), side)
    src_col, out_x = _mirror(cols, n, ng)
    src_row, out_y = _mirror(rows, n, ng)
    inside = ~(out_x | out_y)
    src = src_row * n + src_col  # index into the interior arrays
    full_x, full_y = x[src].copy(), y[src].copy()
    full_x = np.where(cols < ng, 2.0 * x_min - full_x, np.where(cols >= n + ng, 2.0 * x_max - full_x, full_x))
    full_y = np.where(rows < ng, 2.0 * y_min - full_y, np.where(rows >= n + ng, 2.0 * y_max - full_y, full_y))
    flat = np.arange(side * side)
    interior = flat[inside]
    ghost = flat[~inside]
    # the flat index of the interior point a ghost mirrors
    source = ((src_row + ng) * side + src_col + ng)[~inside]
    return Grid2D(full_x, full_y, w[src].copy(), ng, n, (x_max - x_min) / n, (y_max - y_min) / n,
                  ((float(x_min), float(x_max)), (float(y_min), float(y_max))), interior, ghost, source,
                  out_x[~inside], out_y[~inside])
