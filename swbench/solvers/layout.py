"""Irregular point sets shared by the SPH particles and the FV cells of the built-in solvers.

``jittered_layout`` moves the centres of ``n`` equal cells by up to ``jitter * dx / 2`` (a fixed
seed) and gives each point its Voronoi volume: the cell between the midpoints to its
neighbours (the domain ends for the first and last). SPH takes the points as particles with
those volumes; the FV solvers take the Voronoi cells as a non-uniform mesh whose faces are the
midpoints, so both families are compared on the same points.

In 2D, ``jittered_lattice`` moves the centres of ``n x n`` equal cells by up to ``jitter * dx / 2``
in each direction and keeps the cell areas ``dx dy`` as the particles' volumes (the points stay
inside their cells, so the areas still tile the domain).
"""

from __future__ import annotations

import numpy as np

#: dataclass field metadata of the ``jitter`` and ``seed`` parameters
JITTER_FIELD = {"minimum": 0.0, "maximum": 0.8}
SEED_FIELD = {"minimum": 0}


def jittered_layout(x_min, x_max, n, jitter, seed):
    """Cell centres moved by up to ``jitter * dx / 2``, with Voronoi volumes."""
    dx = (x_max - x_min) / n
    x = x_min + (np.arange(n) + 0.5) * dx
    if jitter > 0:
        x = x + jitter * dx * (np.random.default_rng(seed).random(n) - 0.5)
    mid = 0.5 * (x[1:] + x[:-1])
    edges = np.concatenate([[x_min], mid, [x_max]])
    return x, np.diff(edges)


def jittered_lattice(domain, n, jitter, seed):
    """Cell centres of an ``n x n`` lattice moved by up to ``jitter * dx / 2`` in x and y, with the
    cells' areas, row by row."""
    from swbench.grid import lattice_points

    x, y, w = lattice_points(domain, n)
    if jitter > 0:
        (x0, x1), (y0, y1) = domain
        shift = np.random.default_rng(seed).random((2, n * n)) - 0.5
        x = x + jitter * (x1 - x0) / n * shift[0]
        y = y + jitter * (y1 - y0) / n * shift[1]
    return x, y, w
