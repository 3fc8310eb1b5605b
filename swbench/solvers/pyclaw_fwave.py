"""Clawpack's 1D shallow-water solvers with bathymetry through PyClaw, as swbench plugins.

D. I. Ketcheson et al., "PyClaw: Accessible, Extensible, Scalable Tools for Wave Propagation
Problems", SIAM J. Sci. Comput. 34 (2012) C210–C231, doi:10.1137/110856976. Two Riemann
solvers, both f-wave (the flux difference minus the bed source split into waves: Bale, LeVeque,
Mitran & Rossmanith 2003), second order with a wave limiter (Lax–Wendroff corrections):

- ``pyclaw-fwave``: ``riemann.shallow_bathymetry_fwave_1D``, Roe speeds;
- ``geoclaw-aug``: ``riemann.sw_aug_1D``, GeoClaw's augmented Riemann solver (D. L. George,
  "Augmented Riemann solvers for the shallow water equations over variable topography with
  steady states and inundation", J. Comput. Phys. 227 (2008) 3089–3113,
  doi:10.1016/j.jcp.2007.10.027): the solver of GeoClaw, the code practitioners use for
  tsunamis and floods, built to keep steady states and to wet and dry cells
  (``dry_tolerance``), run here through PyClaw's 1D wave-propagation method (GeoClaw's own
  driver is Fortran with adaptive meshes).

PyClaw steps on its own, so the operator offers ``advance`` (the runner's hook for solvers
with their own time integration) instead of ``rhs``: the runner asks for a few steps at a
time and keeps its policy (end time, steady-state test, limits). The case's boundary
conditions fill PyClaw's ghost cells through its custom boundary callbacks, with the very
``fill`` methods the runner uses. Importing this module needs ``clawpack`` (built from source
with gfortran: ``pip install 'swbench[pyclaw]'``); without it the entry point is listed as
unavailable, with the reason.
"""

from __future__ import annotations

import logging
from dataclasses import dataclass, field

import numpy as np


class _NoLogFile(logging.NullHandler):
    def __init__(self, *args, **kwargs):
        super().__init__()


# PyClaw's package configures logging at import (logging.config.fileConfig of
# clawpack/pyclaw/log.config): a FileHandler opening pyclaw.log in the working directory, the
# root logger at INFO with a console handler (every library's INFO messages then reach stderr,
# e.g. fontTools' while matplotlib writes a PDF), and every logger that existed before disabled.
# swbench writes nothing outside the folder it is given and leaves the host's logging as it
# was: the file handler is a null one while clawpack imports, and the root logger and the
# existing loggers are restored afterwards.
_file_handler = logging.FileHandler
_root = logging.getLogger()
_root_state = (_root.level, list(_root.handlers))
_existing = {name: logger.disabled for name, logger in logging.Logger.manager.loggerDict.items()
             if isinstance(logger, logging.Logger)}
logging.FileHandler = _NoLogFile
try:
    from clawpack import pyclaw, riemann
except ImportError as exc:  # the registry lists the plugin as unavailable with this message
    raise ImportError(f"clawpack is not installed ({exc}); pip install 'swbench[pyclaw]' (needs gfortran)") from None
finally:
    logging.FileHandler = _file_handler
    _root.setLevel(_root_state[0])
    _root.handlers[:] = _root_state[1]
    for _name, _disabled in _existing.items():
        logging.getLogger(_name).disabled = _disabled

GRAVITY = 9.81
LIMITERS = {"van-leer": pyclaw.limiters.tvd.vanleer, "mc": pyclaw.limiters.tvd.MC,
            "minmod": pyclaw.limiters.tvd.minmod}


@dataclass(frozen=True)
class PyClawParams:
    limiter: str = field(default="mc", metadata={"choices": ("mc", "van-leer", "minmod")})
    dry_tolerance: float = field(default=1e-8, metadata={"exclusive_minimum": 0.0})


class PyClawOperator:
    #: Clawpack's classic wave-propagation method is one-step (Lax-Wendroff with limited
    #: corrections, LeVeque 2002, ch. 6): one evaluation of the Riemann solvers a step
    stages = 1

    def __init__(self, grid, params, g, riemann_solver, problem_keys):
        self.grid, self.params, self.g = grid, params, g
        self.riemann_solver, self.problem_keys = riemann_solver, problem_keys
        self.solution = None
        self.solver = None

    def _callbacks(self, left, right):
        ng = self.grid.ng

        def fill(side, bc):
            def callback(state, dim, t, qbc, auxbc, num_ghost):
                z = auxbc[0].copy()
                h, q = qbc[0], qbc[1]
                bc.fill(h, q, z, num_ghost, side, self.g)

            return callback

        assert ng >= 2
        return fill("left", left), fill("right", right)

    def _setup(self, h, q, z, left, right, cfl):
        inner = self.grid.interior
        logging.getLogger("pyclaw").setLevel(logging.ERROR)
        solver = pyclaw.ClawSolver1D(self.riemann_solver)
        solver.fwave = True
        solver.num_waves = 2
        solver.num_eqn = 2
        solver.limiters = LIMITERS[self.params.limiter]
        solver.cfl_desired = cfl
        solver.cfl_max = max(1.0, cfl)
        solver.bc_lower[0] = solver.bc_upper[0] = pyclaw.BC.custom
        solver.user_bc_lower, solver.user_bc_upper = self._callbacks(left, right)
        # the bed's ghosts: mirrored at a wall, extrapolated elsewhere, as swbench.boundary does
        solver.aux_bc_lower[0] = pyclaw.BC.wall if left.closed else pyclaw.BC.extrap
        solver.aux_bc_upper[0] = pyclaw.BC.wall if right.closed else pyclaw.BC.extrap
        x = pyclaw.Dimension(self.grid.x_min, self.grid.x_max, self.grid.n, name="x")
        domain = pyclaw.Domain(x)
        state = pyclaw.State(domain, 2, 1)
        # the Riemann solver's common block takes exactly these (set_cparam sets every key given)
        values = {"grav": self.g, "dry_tolerance": self.params.dry_tolerance, "sea_level": 0.0}
        for key in self.problem_keys:
            state.problem_data[key] = values[key]
        state.aux[0, :] = z[inner]
        state.q[0, :] = h[inner]
        state.q[1, :] = q[inner]
        self.solution = pyclaw.Solution(state, domain)
        solver.dt_initial = 0.1 * cfl * self.grid.dx / max(np.max(np.sqrt(self.g * h[inner]) + np.abs(q[inner]) / np.maximum(h[inner], 1e-12)), 1e-12)
        solver.setup(self.solution)
        self.solver = solver

    def advance(self, h, q, z, left, right, t, t_end, max_steps, cfl):
        """Up to ``max_steps`` PyClaw steps from ``t``, never past ``t_end``; updates h, q in place."""
        if self.solver is None:
            self._setup(h, q, z, left, right, cfl)
        solution, solver = self.solution, self.solver
        steps = 0
        while steps < max_steps and solution.t < t_end:
            before = solver.status["numsteps"]  # cumulative over the solver's life
            if solution.t + solver.dt >= t_end:
                solver.evolve_to_time(solution, t_end)
            else:
                solver.evolve_to_time(solution, None)
            steps += int(solver.status["numsteps"] - before)
        inner = self.grid.interior
        h[inner] = solution.state.q[0, :]
        q[inner] = solution.state.q[1, :]
        return float(solution.t), steps


class PyClawFWave:
    """Clawpack's second-order f-wave scheme (PyClaw, shallow_bathymetry_fwave_1D)."""

    name = "pyclaw-fwave"
    family = "fv"
    well_balanced = True
    Params = PyClawParams
    ghost_layers = 2
    #: its Riemann solvers are clawpack's compiled Fortran: its version enters the run key
    depends_on = ("clawpack",)

    def __init__(self, params=None):
        self.params = params or PyClawParams()

    def bind(self, grid, g=GRAVITY):
        return PyClawOperator(grid, self.params, g, riemann.shallow_bathymetry_fwave_1D,
                              ("grav", "dry_tolerance", "sea_level"))


class GeoClawAug(PyClawFWave):
    """GeoClaw's augmented Riemann solver (George 2008; ``riemann.sw_aug_1D``) in PyClaw's
    second-order wave-propagation method."""

    name = "geoclaw-aug"

    def bind(self, grid, g=GRAVITY):
        return PyClawOperator(grid, self.params, g, riemann.sw_aug_1D, ("grav", "dry_tolerance"))
