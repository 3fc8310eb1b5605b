"""ANUGA's shallow-water finite volumes on triangles as a swbench plugin (1D strips and 2D basins).

ANUGA (Geoscience Australia and the Australian National University; S. G. Roberts, O. M.
Nielsen, D. Gray, J. Sexton, G. Davies, "ANUGA", 2015, doi:10.13140/RG.2.2.12401.99686) is a
code practitioners use for floods and tsunami inundation: a finite-volume scheme on
unstructured triangles with central-upwind fluxes (Kurganov, Noelle & Petrova 2001) and its
"discontinuous elevation" flow algorithms ``DE0`` (first-order in time: Euler, CFL 0.9),
``DE1`` (SSP-RK2, CFL 1), ``DE2`` (SSP-RK3, CFL 1), each a second-order limited reconstruction
built to keep a lake at rest and to wet and dry cells (G. Davies & S. Roberts, "Open source
flood simulation with a 2D discontinuous-elevation hydrodynamic model", MODSIM 2015).
ANUGA steps on its own: the operator offers ``advance`` (swbench's hook for codes with their
own time integration) and runs ANUGA with its algorithm's defaults (CFL, minimum allowed
height), with swbench's ``g``. The plugin's default ``flow_algorithm`` is ANUGA's own, ``DE0``.

Mesh. Every swbench cell is a square of ANUGA's ``rectangular_cross_domain``, cut into four
triangles of equal area by its diagonals: ``n x 1`` cells on a strip one cell wide for a 1D
case (its long sides are reflecting walls, so the flow stays one-dimensional), ``n x n`` for a
2D case. What swbench reads back is the cell mean of ANUGA's conserved quantities over the
four triangles (depth ``stage - elevation`` and momentum), which are ANUGA's own numbers, so
mass is ANUGA's mass.

Bed. swbench's convention, as for its own finite volumes, is that a cell's bed ``z_i`` is the
case's bed at the cell centre. With ``bed = "vertices"`` ANUGA gets a continuous
piecewise-linear bed whose mean over each cell is exactly ``z_i``: the cell corners take the
mean of the (up to four) neighbouring ``z_i`` (linearly extrapolated at the domain's edge), and
the cross's centre vertex ``z_c = 3 z_i - 2 c`` with ``c`` the mean of the cell's four corners,
because a linear function's mean over a triangle is the mean of its vertices and the four
triangles then average to ``(2 c + z_c) / 3 = z_i``. The bed is second-order accurate (its
vertices differ from the exact bed by ``O(dx^2)``). With ``bed = "centroids"`` every triangle
of a cell has ``z_i``: a staircase, ANUGA's discontinuous-elevation form.

Initial state. The lake's stage ``eta_i = h_i + z_i`` of every wet cell is given to each of its
triangles as ``max(eta_i, elevation)`` (how ANUGA's users set a still lake: a flat surface, dry
where the bed is above it), a dry cell's triangles are dry, and the cell's discharge goes to
its triangles in proportion to their depth (its mean is the cell's discharge). Where a cell is
partly dry that state holds a little more water than ``h_i w_i``; ``initial_state`` writes
ANUGA's initial cell means back, so the run's initial mass is ANUGA's own.

Boundaries. Walls are ANUGA's ``Reflective_boundary``. swbench's other conditions (inflow of a
discharge, outlet height with free outflow when supercritical, transmissive) are applied by
``CaseBoundary``, an ANUGA ``Boundary`` that calls the case's own ``fill`` on the edge's inner
state: ANUGA's set-stage boundaries never turn into a free outflow for supercritical flow.

Importing this module needs ``anuga`` (``pip install 'swbench[anuga]'``, a wheel); without it
the entry point is listed as unavailable, with the reason.
"""

from __future__ import annotations

import contextlib
import io
from dataclasses import dataclass, field

import numpy as np

from swbench.boundary import LEFT, RIGHT

try:
    # its import prints a warning to stdout when mpi4py is absent (it then runs sequentially,
    # as swbench does): the message would land in swbench's own output
    with contextlib.redirect_stdout(io.StringIO()):
        import anuga
        from anuga.abstract_2d_finite_volumes.generic_boundary_conditions import Boundary
        from anuga.operators.base_operator import Operator
except ImportError as exc:  # the registry lists the plugin as unavailable with this message
    raise ImportError(f"anuga is not installed ({exc}); pip install 'swbench[anuga]'") from None

GRAVITY = 9.81
#: ANUGA's evaluations of its fluxes per step for each flow algorithm (euler, rk2, rk3)
STAGES = {"DE0": 1, "DE1": 2, "DE2": 3}


@dataclass(frozen=True)
class ANUGAParams:
    flow_algorithm: str = field(default="DE0", metadata={"choices": tuple(STAGES)})
    bed: str = field(default="vertices", metadata={"choices": ("vertices", "centroids")})


class CaseBoundary(Boundary):
    """An ANUGA boundary applying a swbench boundary condition (``fill``) on one side.

    ANUGA asks for the outside state of each boundary edge; the edge's own values (ANUGA's
    reconstruction at the edge, as its transmissive boundary uses) are the inner point, one
    ghost is filled by the condition, and the ghost's stage is taken over the edge's bed."""

    def __init__(self, domain, condition, side, g):
        super().__init__()
        self.domain, self.condition, self.side, self.g = domain, condition, side, g

    def __repr__(self):
        return f"CaseBoundary({self.condition!r}, {self.side})"

    def evaluate(self, vol_id=None, edge_id=None):
        quantities = self.domain.quantities
        stage = quantities["stage"].edge_values[vol_id, edge_id]
        bed = quantities["elevation"].edge_values[vol_id, edge_id]
        xmom = quantities["xmomentum"].edge_values[vol_id, edge_id]
        ymom = quantities["ymomentum"].edge_values[vol_id, edge_id]
        inner = 1 if self.side == LEFT else 0  # one ghost and the inner point, in x order
        h, q, z = np.zeros(2), np.zeros(2), np.full(2, bed)
        h[inner], q[inner] = max(stage - bed, 0.0), xmom
        self.condition.fill(h, q, z, 1, self.side, self.g)
        return np.array([bed + h[1 - inner], q[1 - inner], ymom])


def _extend_linearly(values, axis):
    """``values`` with one more row at each end along ``axis``, extrapolated linearly (copied
    when there is one row)."""
    first, last = np.take(values, [0], axis), np.take(values, [-1], axis)
    if values.shape[axis] > 1:
        first = 2 * first - np.take(values, [1], axis)
        last = 2 * last - np.take(values, [-2], axis)
    return np.concatenate([first, values, last], axis=axis)


def vertex_bed(z_cells):
    """(corner values ``(rows + 1, cols + 1)``, centre values ``(rows, cols)``) of the continuous
    piecewise-linear bed on the cross mesh whose mean over each cell is ``z_cells`` (module
    docstring)."""
    padded = _extend_linearly(_extend_linearly(z_cells, 0), 1)
    corners = 0.25 * (padded[:-1, :-1] + padded[1:, :-1] + padded[:-1, 1:] + padded[1:, 1:])
    corner_mean = 0.25 * (corners[:-1, :-1] + corners[1:, :-1] + corners[:-1, 1:] + corners[1:, 1:])
    return corners, 3.0 * z_cells - 2.0 * corner_mean


class ANUGAOperator:
    def __init__(self, grid, params, g):
        self.grid, self.params, self.g = grid, params, g
        self.stages = STAGES[params.flow_algorithm]
        self.domain = None
        if grid.dim == 1:
            self.rows, self.cols = 1, grid.n
            (self.x_min, self.x_max), (self.y_min, self.y_max) = (grid.x_min, grid.x_max), (0.0, grid.dx)
        else:
            self.rows = self.cols = grid.n
            (self.x_min, self.x_max), (self.y_min, self.y_max) = grid.domain

    def _cell_mean(self, values):
        """The area-weighted mean over each swbench cell of values on ANUGA's triangles."""
        return np.bincount(self.cell, values * self.area, minlength=self.cell_area.size) / self.cell_area

    def _cells(self, values):
        """Interior values as ``(rows, cols)`` (swbench's 2D points are row by row)."""
        return np.asarray(values, dtype=float).reshape(self.rows, self.cols)

    def _build(self, z, left, right):
        dx = (self.x_max - self.x_min) / self.cols
        dy = (self.y_max - self.y_min) / self.rows
        domain = anuga.rectangular_cross_domain(self.cols, self.rows, len1=self.x_max - self.x_min,
                                                len2=self.y_max - self.y_min, origin=(self.x_min, self.y_min))
        domain.set_flow_algorithm(self.params.flow_algorithm)
        domain.g = self.g
        domain.set_store(False)  # no .sww file: swbench writes nothing outside its output folder
        domain.set_name("swbench")
        centroids = domain.centroid_coordinates
        col = np.clip(np.floor((centroids[:, 0] - self.x_min) / dx).astype(int), 0, self.cols - 1)
        row = np.clip(np.floor((centroids[:, 1] - self.y_min) / dy).astype(int), 0, self.rows - 1)
        self.cell = row * self.cols + col
        self.area = np.asarray(domain.areas, dtype=float)
        self.cell_area = np.bincount(self.cell, self.area, minlength=self.rows * self.cols)
        z_cells = self._cells(z[self.grid.interior])
        if self.params.bed == "centroids":
            domain.set_quantity("elevation", z_cells.ravel()[self.cell], location="centroids")
        else:
            corners, centres = vertex_bed(z_cells)
            nodes = domain.get_nodes(absolute=True)
            u = (nodes[:, 0] - self.x_min) / dx
            v = (nodes[:, 1] - self.y_min) / dy
            is_corner = np.isclose(u, np.round(u), atol=1e-6) & np.isclose(v, np.round(v), atol=1e-6)
            node_bed = np.where(
                is_corner,
                corners[np.clip(np.round(v), 0, self.rows).astype(int), np.clip(np.round(u), 0, self.cols).astype(int)],
                centres[np.clip(np.floor(v), 0, self.rows - 1).astype(int), np.clip(np.floor(u), 0, self.cols - 1).astype(int)])
            domain.set_quantity("elevation", node_bed[domain.triangles], location="vertices")
        walls = anuga.Reflective_boundary(domain)
        if self.grid.dim == 1:
            sides = {"left": walls if left.closed else CaseBoundary(domain, left, LEFT, self.g),
                     "right": walls if right.closed else CaseBoundary(domain, right, RIGHT, self.g),
                     "bottom": walls, "top": walls}
        else:  # a 2D case is a closed basin
            sides = dict.fromkeys(("left", "right", "bottom", "top"), walls)
        domain.set_boundary(sides)
        self.budget = StepBudget(domain)
        return domain

    def _set_state(self, h, q):
        """The cells' depths and discharges on the triangles (module docstring)."""
        domain = self.domain
        inner = self.grid.interior
        bed = domain.quantities["elevation"].centroid_values
        h_cells = np.asarray(h[inner], dtype=float)[self.cell]
        eta = h_cells + self._cell_mean(bed)[self.cell]
        stage = np.where(h_cells > 0, np.maximum(eta, bed), bed)
        depth = stage - bed
        mean_depth = self._cell_mean(depth)
        share = np.divide(depth, mean_depth[self.cell], out=np.zeros_like(depth), where=mean_depth[self.cell] > 0)
        discharge = np.atleast_2d(q[..., inner])
        domain.set_quantity("stage", stage, location="centroids")
        domain.set_quantity("xmomentum", discharge[0][self.cell] * share, location="centroids")
        ymom = discharge[1][self.cell] * share if discharge.shape[0] > 1 else np.zeros_like(depth)
        domain.set_quantity("ymomentum", ymom, location="centroids")

    def _read_state(self, h, q):
        """ANUGA's cell means of depth and momentum written into swbench's interior points."""
        quantities = self.domain.quantities
        inner, mean = self.grid.interior, self._cell_mean
        h[inner] = mean(quantities["stage"].centroid_values - quantities["elevation"].centroid_values)
        if self.grid.dim == 1:
            q[inner] = mean(quantities["xmomentum"].centroid_values)
        else:
            q[0, inner] = mean(quantities["xmomentum"].centroid_values)
            q[1, inner] = mean(quantities["ymomentum"].centroid_values)

    def initial_state(self, h, q, z, left, right):
        """Set ANUGA up from the initial ``h, q, z`` and write its own initial cell means back."""
        self.domain = self._build(z, left, right)
        self._set_state(h, q)
        self._read_state(h, q)

    def advance(self, h, q, z, left, right, t, t_end, max_steps, cfl):
        """Up to ``max_steps`` ANUGA steps from ``t``, never past ``t_end``; updates h, q in place.

        One ``evolve`` to ``t_end`` that ``StepBudget`` ends after ``max_steps`` steps: ANUGA's
        steps are the ones of an uninterrupted run (``evolve``'s yields would shorten a step at
        each yield time). ``cfl`` is swbench's and is not used: ANUGA runs with its flow
        algorithm's own CFL number."""
        if self.domain is None:
            self.initial_state(h, q, z, left, right)
        domain = self.domain
        if t >= t_end or max_steps < 1:
            return t, 0
        self.budget.left = int(max_steps)
        steps = 0
        for _ in domain.evolve(yieldstep=t_end - t, finaltime=t_end):
            steps += int(domain.number_of_steps)
        self.budget.left = None
        self._read_state(h, q)
        return float(domain.get_time()), steps


class StepBudget(Operator):
    """An ANUGA fractional-step operator that ends the running ``evolve`` after ``left`` more
    steps, at the end of the last one.

    ANUGA calls its fractional-step operators once a step, after the step and before it adds
    the step to its time; ``evolve`` yields and returns once its relative time reaches
    ``relative_finaltime``. Setting that to the time the step is about to reach (the same sum
    ``relative_time + timestep`` ANUGA forms next) ends the evolve there, with no step
    shortened."""

    def __init__(self, domain):
        super().__init__(domain, description="swbench's step budget")
        self.left = None

    def __call__(self):
        if self.left is None:
            return
        self.left -= 1
        if self.left <= 0:
            domain = self.domain
            domain.relative_finaltime = domain.relative_time + domain.timestep
            domain.finaltime = domain.relative_finaltime + domain.starttime

    def parallel_safe(self):
        return True

    def statistics(self):
        return "swbench's step budget"

    def timestepping_statistics(self):
        return ""


class ANUGA:
    """ANUGA's discontinuous-elevation finite volumes on a cross mesh of triangles."""

    name = "anuga"
    family = "fv"
    well_balanced = True
    Params = ANUGAParams
    ghost_layers = 1
    dims = (1, 2)
    #: its flux, reconstruction and wetting-drying are ANUGA's compiled code: its version enters the run key
    depends_on = ("anuga",)

    def __init__(self, params=None):
        self.params = params or ANUGAParams()

    def bind(self, grid, g=GRAVITY):
        return ANUGAOperator(grid, self.params, g)
