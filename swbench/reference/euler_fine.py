"""Fine-grid references for the Euler cases that have no exact solution (a perturbed atmosphere,
a shock tube in a gravity field), as Käppeli & Mishra (2014, §5) judge them: the state of the
well-balanced first-order finite volumes (``swbench.solvers.euler_fv``, SSP-RK2, CFL 0.5) on
``REFERENCE_CELLS`` cells, sampled at a run's points by linear interpolation between the cell
centres (an O(dx_ref^2) sampling error, far below the scheme's O(dx_ref)).

The references are data, committed (``euler_fine/<case>.npz``) and made by the scheme itself
(``swbench.solvers.euler_fv.fine``; ``python scripts/euler_references.py``, ~20 s a case with the
compiled backend, which gives the numpy form's numbers to the last bit). This module only reads
them: each file holds its key, the case's parameters and the hash of the code that computes it
(``code_digest``: the FV scheme's files and ``fine``), and a reference whose key does not match
the case and the code installed now is refused (an InputError naming the command), never served.

How good a reference is (its own convergence): a scheme of order ``p`` errs by ``C / n^p``, so
the distances of the runs on ``n / 4`` and ``n / 2`` cells from the one on ``n`` cells are in the
ratio ``(4^p - 1) / (2^p - 1)``: 3 at first order, 2.41 at ``p = 1/2`` (a contact
discontinuity). ``fine.regenerate`` stores both distances (L1 of ``rho``) beside the reference;
``tests/test_euler_harness.py`` holds the ratio and the reference's own error, ``d(n / 2, n) /
(2^p - 1)``, below a fifth of the finest matrix run's (n = 800, 16 times coarser).
"""

from __future__ import annotations

import hashlib
import json
from pathlib import Path

import numpy as np

from swbench.errors import InputError

REFERENCE_CELLS = 12800
CFL = 0.5
_HERE = Path(__file__).resolve().parent
DATA = _HERE / "euler_fine"
#: the code that computes the references (read as files: nothing here imports a solver)
SCHEME = tuple(_HERE.parent / "solvers" / "euler_fv" / name for name in ("operators.py", "compiled.py", "fine.py"))


def code_digest():
    """The hash of the code a reference is computed by (``SCHEME``)."""
    digest = hashlib.sha256()
    for path in SCHEME:
        digest.update(path.read_bytes())
    return digest.hexdigest()


def data_files():
    """The committed references (they enter the run key as the reference package's code does)."""
    return sorted(DATA.glob("*.npz")) if DATA.is_dir() else []


def key(name, parameters):
    """What a committed reference is of: the case, its parameters, the grid and the code."""
    return json.dumps({"case": name, "parameters": parameters, "cells": REFERENCE_CELLS, "cfl": CFL,
                       "code": code_digest()}, sort_keys=True, default=str)


def reference(name, parameters):
    """``(centres, U)`` of the committed reference of the case ``name`` with ``parameters``; an
    InputError when there is none for them and the code installed now (a stale reference is
    never served: it would judge the runs against another scheme's answer)."""
    path = DATA / f"{name}.npz"
    if path.is_file():
        with np.load(path, allow_pickle=False) as data:
            if str(data["key"]) == key(name, parameters):
                return np.array(data["x"]), np.array(data["U"])
            stored = json.loads(str(data["key"]))
        why = ("the code that computes it changed since" if stored["parameters"] == json.loads(
            json.dumps(parameters, default=str)) else f"it is of the parameters {stored['parameters']}")
    else:
        why = "none is committed"
    raise InputError(f"{name}: no fine reference for these parameters and this code ({why}); "
                     "`python scripts/euler_references.py` computes the catalogue's")


def sample(centres, U, x):
    """The reference state at the points ``x`` (linear interpolation, each variable)."""
    return tuple(np.interp(np.asarray(x, dtype=float), centres, row) for row in U)


def stored_distances(name):
    """The distances stored beside the committed reference of ``name`` (``regenerate``)."""
    with np.load(DATA / f"{name}.npz", allow_pickle=False) as data:
        return tuple(float(v) for v in data["distances"])
