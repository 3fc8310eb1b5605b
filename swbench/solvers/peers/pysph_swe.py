"""PySPH's SWE-SPH (Vacondio, Rogers & Stansby) as a swbench plugin: the community's SPH for the
shallow-water equations, on swbench's 1D closed cases.

PySPH (P. Ramachandran, A. Bhosale, K. Puri et al., "PySPH: a Python-based framework for
smoothed particle hydrodynamics", ACM TOMS 47, 2021) ships ``pysph.sph.swe``, the SWE-SPH of
R. Vacondio, B. D. Rogers & P. K. Stansby ("Accurate particle splitting for smoothed particle
hydrodynamics in shallow water with shock capturing", IJNMF 69, 2012): particles of fixed
mass whose depth is the summation density ``rho_i = sum_j m_j W(x_i - x_j, h_i)`` with a
variable smoothing length ``h_i = h0_i (rho0_i / rho_i)^(1/d)`` found by fixed-point
iteration, the momentum equation of Rodriguez-Paz & Bonet (2005) with its correction factor
``alpha_i`` and the bed's gradient and curvature interpolated from bed particles, a
Lax-Friedrichs-type stabilisation (Ata & Soulaimani 2005) and a leap-frog step. The plugin
builds what PySPH's own 1D examples build (``rectangular_dambreak_wetbed_1d``,
``still_water_over_a_hump_1d``) with their parameters (cubic spline, ``h / dx = 1.5``, CFL 0.3,
the density iteration to ``psi <= 1e-3`` in at most 10 sweeps), and swbench's ``g``; the one
change is the bed's kernel-gradient correction run with ``dim = 1`` (the hump example leaves
PySPH's default ``dim = 2``, whose matrix is singular in 1D, so no correction happens).

Particles. One fluid particle at every swbench point with water (``h_i > 0``), of mass
``rho_w h_i dx`` and velocity ``q_i / h_i``; none on dry points. Bed particles at every point of
the grid and its ghost layers carry the case's bed. A wall is PySPH's 1D "closed boundary":
four fixed particles beyond the wall, at swbench's mirrored ghost positions, with the depth and
mass of the wet point next to the wall (none where that point is dry). The cases with open ends
are not run (``cannot_run`` says why): PySPH's inlet and open-boundary equations (``SWEInlet``,
``SubCriticalInFlow``, ``SuperCriticalOutFlow``, ...) are written for and shown on 2D channels
only, and a 1D inflow and outflow built from them would be this plugin's scheme, not PySPH's.

State on swbench's points. Particles move; what swbench judges is PySPH's own particle depth
``dw`` and velocity ``u`` interpolated linearly (in the particles' order along ``x``) onto
swbench's points, with ``q = dw u``. A point is wet when it lies within the water the particles
cover, ``[x_first - A_first / 2, x_last + A_last / 2]`` with ``A = m / rho`` a particle's length;
points outside it are dry. The run's mass is PySPH's own (``own_mass``: the particles' mass over
``rho_w``, constant by construction), not the sum over the interpolated depths.

Time. The operator steps as PySPH's ``Solver.solve`` does (PySPH's adaptive step
``0.3 h_min / max(c + |u|)``, the leap-frog integrator) and never shortens a step except the
last one to end at ``t_end``. Building the particles and compiling the equations (Cython, once
per machine and equation set: compyle keeps the extension under ``~/.pysph`` keyed by the
generated source) is the operator's ``initial_state``, which the runner times apart
(``setup_time``).

Importing this module needs ``pysph`` (``pip install 'swbench[pysph]'``, a source build of a few
minutes); without it the entry point is listed as unavailable, with the reason.
"""

from __future__ import annotations

import contextlib
import io
import logging
from dataclasses import dataclass

import numpy as np

try:
    with contextlib.redirect_stdout(io.StringIO()):
        from pysph.base.kernels import CubicSpline
        from pysph.base.nnps import LinkedListNNPS
        from pysph.base.utils import get_particle_array_swe
        from pysph.solver.solver import Solver
        from pysph.sph.equation import Group
        from pysph.sph.swe import basic as swe
        from pysph.tools.sph_evaluator import SPHEvaluator
except ImportError as exc:  # the registry lists the plugin as unavailable with this message
    raise ImportError(f"pysph is not installed ({exc}); pip install 'swbench[pysph]'") from None

GRAVITY = 9.81
#: the 3D density of water in PySPH's SWE equations; it cancels from every depth swbench reads
RHO_W = 1000.0
#: fixed particles beyond each wall: the kernel's support (2 h) reaches 3 dx at h / dx = 1.5,
#: and h grows where the water thins
WALL_LAYERS = 4


@dataclass(frozen=True)
class PySPHParams:
    h_over_dx: float = 1.5  # PySPH's examples' hdx
    cfl: float = 0.3  # PySPH's examples' CFL number of the adaptive step


def _gravity(equation, g):
    """``equation`` with swbench's ``g`` (``ParticleAcceleration`` fixes 9.81 in its ``__init__``)."""
    equation.g = g
    if hasattr(equation, "ct"):
        equation.ct = g / (2.0 * equation.rhow)
    if hasattr(equation, "fac"):
        equation.fac = 0.5 * g / equation.rhow
    return equation


def _group(name, equations, **options):
    """A PySPH ``Group`` with a name: an unnamed one is numbered by a process-wide counter, which
    enters the generated source and would recompile the same equations in every later run."""
    return Group(equations=equations, name=name, **options)


def step_equations(g, walls):
    """The equations of one evaluation, as PySPH's ``still_water_over_a_hump_1d`` example
    (``walls``: whether there are wall particles among the sources)."""
    sources = ["fluid", "boundary"] if walls else ["fluid"]
    density = _group("density", [
        _group("density_sum", [swe.GatherDensityEvalNextIteration(dest="fluid", sources=sources)]),
        _group("density_residual", [swe.NonDimensionalDensityResidual(dest="fluid")]),
        _group("smoothing_length", [swe.UpdateSmoothingLength(dim=1, dest="fluid")], update_nnps=True),
        _group("density_converged", [swe.CheckConvergenceDensityResidual(dest="fluid")]),
    ], iterate=True, max_iterations=10)
    return [
        density,
        _group("correction_factor", [swe.CorrectionFactorVariableSmoothingLength(dest="fluid", sources=sources)]),
        _group("state", [_gravity(swe.SWEOS(dest="fluid"), g)]),
        _group("bed_elevation", [swe.FluidBottomElevation(dest="fluid", sources=["bed"])]),
        _group("bed_gradient", [swe.FluidBottomGradient(dest="fluid", sources=["bed"])]),
        _group("bed_curvature", [swe.FluidBottomCurvature(dest="fluid", sources=["bed"])]),
        _group("acceleration", [_gravity(swe.ParticleAcceleration(dim=1, dest="fluid", sources=sources, u_only=True),
                                         g)]),
    ]


def _bed_equations():
    """The bed's elevation under the fluid and its corrected gradient and curvature (once)."""
    return [
        _group("bed_elevation", [swe.FluidBottomElevation(dest="fluid", sources=["bed"])]),
        _group("bed_correction_matrix", [swe.GradientCorrectionPreStep(dest="bed", sources=["bed"], dim=1)]),
        _group("bed_correction", [swe.GradientCorrection(dest="bed", sources=["bed"], dim=1)]),
        _group("bed_slope", [swe.BedGradient(dest="bed", sources=["bed"])]),
        _group("bed_second_derivatives", [swe.BedCurvature(dest="bed", sources=["bed"])]),
    ]


def _evaluate(arrays, equations, kernel):
    with _quiet():
        SPHEvaluator(arrays, equations, dim=1, kernel=kernel).evaluate()


@contextlib.contextmanager
def _quiet():
    """PySPH's compiler prints and logs its progress: swbench's output stays its own."""
    logger = logging.getLogger("pysph")
    level = logger.level
    logger.setLevel(logging.ERROR)
    try:
        with contextlib.redirect_stdout(io.StringIO()):
            yield
    finally:
        logger.setLevel(level)


def points_state(x_points, x, dw, u, length):
    """(depth, discharge) at ``x_points`` from particles at ``x`` with depth ``dw``, velocity ``u``
    and lengths ``length`` (module docstring): linear interpolation in the particles' order, dry
    outside the water they cover."""
    h = np.zeros_like(x_points)
    q = np.zeros_like(x_points)
    if x.size == 0:
        return h, q
    order = np.argsort(x, kind="stable")
    x, dw, u, length = x[order], dw[order], u[order], length[order]
    wet = (x_points >= x[0] - 0.5 * length[0]) & (x_points <= x[-1] + 0.5 * length[-1])
    h[wet] = np.interp(x_points[wet], x, dw)
    q[wet] = h[wet] * np.interp(x_points[wet], x, u)
    return h, q


class PySPHOperator:
    stages = 1  # one evaluation of the equations per leap-frog step

    def __init__(self, grid, params, g):
        if grid.dim != 1:
            raise ValueError("pysph-swe runs 1D cases")
        self.grid, self.params, self.g = grid, params, g
        self.fluid = None

    def _particles(self, h, q, z, left, right):
        grid, hdx = self.grid, self.params.h_over_dx
        inner = np.arange(grid.x.size)[grid.interior]
        x_in, h_in, q_in, w_in = grid.x[inner], h[inner], q[inner], grid.w[inner]
        wet = h_in > 0
        depth = h_in[wet]
        rho = RHO_W * depth
        fluid = get_particle_array_swe(
            name="fluid", x=x_in[wet], m=rho * w_in[wet], rho=rho.copy(), rho0=rho.copy(),
            h=hdx * w_in[wet], h0=hdx * w_in[wet], u=q_in[wet] / depth, uh=q_in[wet] / depth, dw=depth.copy())
        bed = get_particle_array_swe(name="bed", x=grid.x.copy(), V=grid.w.copy(), b=np.asarray(z, float).copy(),
                                     h=hdx * grid.w)
        # the kernel-gradient correction's 3x3 matrix per bed particle; PySPH's example makes it a
        # constant of 9 N values, which enters the generated code and recompiles it for every N
        bed.add_property("m_mat", stride=9)
        walls = []
        for side, condition in ((0, left), (1, right)):
            edge = inner[0] if side == 0 else inner[-1]
            if not condition.closed or not h[edge] > 0:
                continue
            if side == 0:
                x_wall = 2.0 * grid.x_min - grid.x[inner[:WALL_LAYERS]]
            else:
                x_wall = 2.0 * grid.x_max - grid.x[inner[-WALL_LAYERS:]]
            walls.append((x_wall, np.full(x_wall.size, h[edge]), np.full(x_wall.size, grid.w[edge])))
        x_b = np.concatenate([wall[0] for wall in walls]) if walls else np.zeros(0)
        d_b = np.concatenate([wall[1] for wall in walls]) if walls else np.zeros(0)
        w_b = np.concatenate([wall[2] for wall in walls]) if walls else np.zeros(0)
        # PySPH's 1D closed boundary (its dam-break and hump examples): fixed particles whose
        # correction factor is that of a uniform lattice, alpha = d rho
        boundary = get_particle_array_swe(
            name="boundary", x=x_b, m=RHO_W * d_b * w_b, h=hdx * w_b, rho=RHO_W * d_b, dw=d_b,
            cs=np.sqrt(self.g * d_b), alpha=RHO_W * d_b)
        # an empty array would make PySPH's smallest smoothing length 0, hence its step
        return [fluid, bed] + ([boundary] if x_b.size else [])

    def initial_state(self, h, q, z, left, right):
        """Build PySPH's particles and equations from ``h, q, z`` and write its initial state back."""
        kernel = CubicSpline(dim=1)
        arrays = self._particles(h, q, z, left, right)
        fluid = arrays[0]
        _evaluate(arrays, _bed_equations(), kernel)
        _evaluate([fluid], [_group("state", [_gravity(swe.SWEOS(dest="fluid"), self.g)])], kernel)
        integrator = swe.SWEIntegrator(fluid=swe.SWEStep())
        solver = Solver(kernel=kernel, dim=1, integrator=integrator, cfl=self.params.cfl, adaptive_timestep=True)
        solver.set_parallel_manager(None)  # a serial run (PySPH's Application sets it)
        with _quiet():
            solver.setup(particles=arrays, equations=step_equations(self.g, walls=len(arrays) > 2),
                         nnps=LinkedListNNPS(dim=1, particles=arrays, radius_scale=kernel.radius_scale), kernel=kernel)
            integrator.initial_acceleration(0.0, 0.0)
        self.fluid, self.integrator, self.solver = fluid, integrator, solver
        self.dt = integrator.compute_time_step(0.0, self.params.cfl)
        self._read_state(h, q)

    def _finite(self):
        fluid = self.fluid
        return bool(np.all(np.isfinite(fluid.x)) and np.all(np.isfinite(fluid.u)) and np.all(np.isfinite(fluid.dw)))

    def _read_state(self, h, q):
        """The particles' state on swbench's points; NaN everywhere once a particle is not finite,
        which the runner reports as the run's divergence."""
        fluid, inner = self.fluid, self.grid.interior
        if not self._finite():
            h[inner], q[inner] = np.nan, np.nan
            return
        h[inner], q[inner] = points_state(self.grid.x[inner], fluid.x.copy(), fluid.dw.copy(), fluid.u.copy(),
                                          fluid.m / fluid.rho)

    def own_mass(self):
        """The water PySPH moves: its particles' mass over ``rho_w`` (a volume per unit width)."""
        return float(np.sum(self.fluid.m) / RHO_W) if self.fluid is not None else float("nan")

    def advance(self, h, q, z, left, right, t, t_end, max_steps, cfl):
        """Up to ``max_steps`` PySPH steps from ``t``, the last one shortened to end at ``t_end``.

        ``cfl`` is swbench's and is not used: PySPH runs with its own (``Params.cfl``)."""
        if self.fluid is None:
            self.initial_state(h, q, z, left, right)
        integrator, steps = self.integrator, 0
        while steps < max_steps and t < t_end:
            dt = self.dt
            if dt is None or not dt > 0:
                raise FloatingPointError(f"PySPH's adaptive step is {dt!r}")
            dt = min(dt, t_end - t)
            integrator.step(t, dt)
            t, steps = t + dt, steps + 1
            if not self._finite():
                break  # a NaN position would crash PySPH's neighbour search in the next step
            self.dt = integrator.compute_time_step(dt, self.params.cfl)
        self._read_state(h, q)
        return t, steps


class PySPHSWE:
    """PySPH's SWE-SPH (Vacondio et al. 2012) on 1D closed cases."""

    name = "pysph-swe"
    family = "sph"
    well_balanced = False
    Params = PySPHParams
    ghost_layers = WALL_LAYERS
    #: its equations are PySPH's, compiled by compyle with Cython: their versions enter the run key
    depends_on = ("pysph", "compyle", "cython")

    def __init__(self, params=None):
        self.params = params or PySPHParams()

    @staticmethod
    def cannot_run(case):
        if not (case.left.closed and case.right.closed):
            return ("open boundaries: PySPH's SWE inlets and outflows are built for and shown on 2D channels "
                    "only; its 1D examples are closed")
        return None

    def bind(self, grid, g=GRAVITY):
        return PySPHOperator(grid, self.params, g)
