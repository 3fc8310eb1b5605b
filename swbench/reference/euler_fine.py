"""Fine-grid references for the Euler cases that have no exact solution (a perturbed atmosphere,
a shock tube in a gravity field), as Käppeli & Mishra (2014, §5) judge them: the state of the
well-balanced first-order finite volumes (``swbench.solvers.euler_fv``, SSP-RK2, CFL 0.5) on
``REFERENCE_CELLS`` cells, sampled at a run's points by linear interpolation between the cell
centres (an O(dx_ref^2) sampling error, far below the scheme's O(dx_ref)).

How good the reference is (the reference's own convergence): a first-order scheme's error is
``C / n``, so the distance of the runs on ``n / 4`` and ``n / 2`` cells from the one on ``n``
cells is ``3 C / n`` and ``C / n``; their ratio 3 shows the scheme in its asymptotic range, and
the ``C / n`` then bounds the reference's own error by ``d(n / 2, n)``. ``regenerate`` computes
the three runs and stores both distances (L1 of ``rho``) beside the reference; the test
``tests/test_euler_fine.py`` holds the ratio near 3 and the reference's error below a
sixteenth of the coarsest matrix run's. The matrix's finest runs (n = 800) are 16 times
coarser than the reference, so its error shifts their observed orders by at most ~0.1.

The references are committed (``euler_fine/<case>.npz``, made by
``scripts/euler_references.py``): a run of the finest grid takes ~1 min, and every worker of a
matrix would compute it again. Each file holds the case's parameters and the hash of the code
that made it (this module and the FV scheme); a reference whose key does not match the case
and the code now installed is not used: it is computed here (and kept for the process).
"""

from __future__ import annotations

import functools
import hashlib
import json
from pathlib import Path

import numpy as np

from swbench.errors import InputError

REFERENCE_CELLS = 12800
CFL = 0.5
_HERE = Path(__file__).resolve().parent
DATA = _HERE / "euler_fine"
_SCHEME = _HERE.parent / "solvers" / "euler_fv" / "operators.py"


def code_digest():
    """The hash of the code a reference is computed by (this module and the FV scheme)."""
    digest = hashlib.sha256()
    for path in (Path(__file__).resolve(), _SCHEME):
        digest.update(path.read_bytes())
    return digest.hexdigest()


def data_files():
    """The committed references (they enter the run key as the reference package's code does)."""
    return sorted(DATA.glob("*.npz")) if DATA.is_dir() else []


def solve(setting, initial, t_end, n):
    """The well-balanced FV state ``(centres, U)`` at ``t_end`` on ``n`` cells: ``setting`` is the
    case's ``EulerSetting`` (domain, potential, gamma, equilibrium family), ``initial(x) -> (rho,
    m, E)`` its initial data as point values at the cell centres."""
    # the reference is the scheme's own output by design (the issue's "reference computed by the
    # well-balanced FV scheme on a fine grid"): the one import of a solver below the solvers' layer
    from swbench.solvers.euler_fv.operators import EulerGravityFV, step_ssp_rk2

    op = EulerGravityFV(setting.x0, setting.x1, n, setting.phi, setting.gamma, True, setting.equilibrium,
                        setting.gamma_poly)
    U = np.array(initial(op.centres), dtype=float)
    t = 0.0
    while t < t_end:
        dt = CFL * op.max_dt(U)
        if not np.isfinite(dt) or dt <= 0:
            raise InputError(f"the fine reference broke down at t={t:.6g} (time step {dt!r})")
        dt = min(dt, t_end - t)
        U = step_ssp_rk2(op, U, dt)
        t = t + dt if t_end - t > dt else t_end
    return op.centres, U


def _key(name, parameters):
    return json.dumps({"case": name, "parameters": parameters, "cells": REFERENCE_CELLS, "cfl": CFL,
                       "code": code_digest()}, sort_keys=True, default=str)


@functools.lru_cache(maxsize=None)
def _computed(key, setting, initial, t_end):
    return solve(setting, initial, t_end, REFERENCE_CELLS)


def reference(name, parameters, setting, initial, t_end):
    """``(centres, U)`` of the reference of the case ``name`` with ``parameters``: the committed
    one when its key matches, else computed (module docstring)."""
    key = _key(name, parameters)
    path = DATA / f"{name}.npz"
    if path.is_file():
        with np.load(path, allow_pickle=False) as data:
            if str(data["key"]) == key:
                return np.array(data["x"]), np.array(data["U"])
    return _computed(key, setting, initial, t_end)


def sample(centres, U, x):
    """The reference state at the points ``x`` (linear interpolation, each variable)."""
    return tuple(np.interp(np.asarray(x, dtype=float), centres, row) for row in U)


def distances(setting, initial, t_end, fine=None):
    """``(d(n/4, n), d(n/2, n))``: the L1 distances of ``rho`` of the runs on ``n / 4`` and
    ``n / 2`` cells from the one on ``n = REFERENCE_CELLS`` (module docstring)."""
    centres, U = fine if fine is not None else solve(setting, initial, t_end, REFERENCE_CELLS)
    out = []
    for coarse in (REFERENCE_CELLS // 4, REFERENCE_CELLS // 2):
        x, V = solve(setting, initial, t_end, coarse)
        out.append(float(np.sum(np.abs(V[0] - np.interp(x, centres, U[0]))) * (setting.x1 - setting.x0) / coarse))
    return tuple(out)


def regenerate(case):
    """Compute and write the committed reference of ``case`` (an Euler case with a fine reference)."""
    from swbench.files import write_atomic

    setting, t_end = case.setting(), case.duration
    fine = solve(setting, case.initial, t_end, REFERENCE_CELLS)
    near = distances(setting, case.initial, t_end, fine)
    DATA.mkdir(exist_ok=True)

    def write(tmp):
        with open(tmp, "wb") as handle:
            np.savez(handle, key=np.array(_key(case.name, case.parameters())), x=fine[0], U=fine[1],
                     distances=np.array(near))

    write_atomic(DATA / f"{case.name}.npz", write)
    return near


def stored_distances(name):
    """The distances stored beside the committed reference of ``name`` (``regenerate``)."""
    with np.load(DATA / f"{name}.npz", allow_pickle=False) as data:
        return tuple(float(v) for v in data["distances"])
