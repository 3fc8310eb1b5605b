"""One run: a case and a solver meet here. Time loop, CFL step, steady-state stop, blow-up guard.

The runner owns the time-stepping policy (forward Euler, the seed's integrator, or SSP-RK2 of
Shu & Osher 1988), the step ``dt = cfl * operator.max_dt``, and when to stop: at ``t_end``, at a
steady state (relative residual ``max|q^{n+1} - q^n| / (dt max|q|) = max|dq/dt| / max|q|`` below
``steady_tol``, only for steady cases), on a non-finite or negative depth (status ``diverged``),
after ``max_steps`` (a requested stop), or on a wall-clock limit (status ``timeout``). An exception inside a solver
plugin gives status ``error`` with its message. The solver owns only its spatial operator.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field

import numpy as np

from swbench import metrics
from swbench.boundary import fill_ghosts
from swbench.errors import SwbenchError
from swbench.grid import uniform_points, with_ghosts

OK, DIVERGED, TIMEOUT, ERROR = "ok", "diverged", "timeout", "error"
STATUSES = (OK, DIVERGED, TIMEOUT, ERROR)
_HISTORY_EVERY = 10


@dataclass(frozen=True)
class RunSettings:
    cfl: float = field(default=0.5, metadata={"exclusive_minimum": 0.0})
    integrator: str = field(default="euler", metadata={"choices": ("euler", "ssp-rk2")})
    steady_tol: float = field(default=1e-8, metadata={"exclusive_minimum": 0.0})
    steady_stop: bool = True
    t_end: float = field(default=0.0, metadata={"minimum": 0.0})  # 0: the case's own
    max_steps: int = field(default=0, metadata={"minimum": 0})  # 0: no limit
    max_wall: float = field(default=0.0, metadata={"minimum": 0.0})  # seconds, 0: no limit


@dataclass
class RunResult:
    x: np.ndarray
    w: np.ndarray
    h: np.ndarray
    q: np.ndarray
    z: np.ndarray
    h_exact: np.ndarray
    q_exact: np.ndarray
    t: float
    steps: int
    status: str
    stop_reason: str  # t_end, steady, max_steps, wall, non-finite, negative-depth, exception
    message: str
    wall_time: float
    mass_initial: float
    mass_final: float
    residual_history: np.ndarray  # (k, 3): step, time, steady residual

    def errors(self):
        """Norms of the errors of ``h`` and ``q`` against the exact solution."""
        return {
            "h": metrics.error_norms(self.h - self.h_exact, self.w),
            "q": metrics.error_norms(self.q - self.q_exact, self.w),
        }


def _discretise(case, solver, n):
    x_min, x_max = case.domain
    if hasattr(solver, "layout"):
        x, w = solver.layout(x_min, x_max, n)
    else:
        x, w = uniform_points(x_min, x_max, n)
    return with_ghosts(np.asarray(x, float), np.asarray(w, float), int(solver.ghost_layers), x_min, x_max)


def run(case, solver, n, settings=RunSettings()):
    """Run ``solver`` on ``case`` with ``n`` points; never raises for a run that goes bad."""
    grid = _discretise(case, solver, n)
    inner, ng, g = grid.interior, grid.ng, case.g
    z = case.topography(grid.x).astype(float)
    h, q = (np.asarray(a, dtype=float).copy() for a in case.initial(grid.x))
    fill_ghosts(h, q, z, ng, case.left, case.right, g)
    w = grid.w[inner]
    mass_initial = metrics.mass(h[inner], w)
    t_end = settings.t_end or case.t_end
    check_steady = case.steady and settings.steady_stop
    history = []
    t, steps, status, reason, message = 0.0, 0, OK, "t_end", ""
    started = time.perf_counter()

    def advance(h, q, dt, op):
        dh, dq = op.rhs(h, q, z)
        h_new, q_new = h.copy(), q.copy()
        h_new[inner] += dt * dh
        q_new[inner] += dt * dq
        return h_new, q_new, dq

    try:
        op = solver.bind(grid, g)
        while t < t_end:
            if settings.max_steps and steps >= settings.max_steps:
                reason = "max_steps"  # a requested stop, not a failure
                break
            if settings.max_wall and time.perf_counter() - started > settings.max_wall:
                status, reason = TIMEOUT, "wall"
                message = f"wall-clock limit {settings.max_wall:g} s reached at step {steps}, t={t:.6g}"
                break
            fill_ghosts(h, q, z, ng, case.left, case.right, g)
            dt = settings.cfl * op.max_dt(h, q, z)
            if not np.isfinite(dt) or dt <= 0:
                status, reason = DIVERGED, "non-finite"
                message = f"time step {dt!r} at step {steps}, t={t:.6g}"
                break
            dt = min(dt, t_end - t)
            if settings.integrator == "euler":
                h_new, q_new, dq = advance(h, q, dt, op)
            else:
                h1, q1, dq = advance(h, q, dt, op)
                fill_ghosts(h1, q1, z, ng, case.left, case.right, g)
                h2, q2, _ = advance(h1, q1, dt, op)
                h_new, q_new = 0.5 * (h + h2), 0.5 * (q + q2)
            steps += 1
            t = t + dt if t_end - t > dt else t_end
            h_inner = h_new[inner]
            if not (np.all(np.isfinite(h_inner)) and np.all(np.isfinite(q_new[inner]))):
                status, reason = DIVERGED, "non-finite"
                message = f"non-finite state at step {steps}, t={t:.6g}"
                break
            if np.min(h_inner) < 0:
                status, reason = DIVERGED, "negative-depth"
                message = f"negative depth {np.min(h_inner):.3g} at step {steps}, t={t:.6g}"
                h, q = h_new, q_new
                break
            h, q = h_new, q_new
            scale = np.max(np.abs(q[inner]))
            residual = float(np.max(np.abs(dq)) / scale) if scale > 0 else float(np.max(np.abs(dq)))
            if steps % _HISTORY_EVERY == 0:
                history.append((steps, t, residual))
            if check_steady and residual < settings.steady_tol:
                reason = "steady"
                history.append((steps, t, residual))
                break
    except SwbenchError:
        raise
    except Exception as exc:  # a plugin's failure is a result, not a crash
        status, reason = ERROR, "exception"
        message = f"{type(exc).__name__}: {exc}".splitlines()[0]
    wall = time.perf_counter() - started
    x = grid.x[inner]
    h_exact, q_exact = case.exact(x, t if t > 0 else 0.0)
    return RunResult(
        x=x, w=w, h=h[inner].copy(), q=q[inner].copy(), z=z[inner].copy(),
        h_exact=np.asarray(h_exact, float), q_exact=np.asarray(q_exact, float),
        t=float(t), steps=steps, status=status, stop_reason=reason, message=message,
        wall_time=wall, mass_initial=mass_initial, mass_final=metrics.mass(h[inner], w),
        residual_history=np.array(history, dtype=float).reshape(-1, 3),
    )
