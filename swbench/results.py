"""The results schema: xarray Datasets for one run and for a matrix, written atomically.

Every file is written to a temporary file in the target folder and renamed over the target
(``os.replace`` is atomic on POSIX), so a reader never sees half a file.
"""

from __future__ import annotations

import datetime
import os
import platform
import subprocess
import tempfile
from pathlib import Path

import numpy as np
import xarray as xr

import swbench
from swbench.errors import InputError

VARIABLES = ("h", "q")
NORMS = ("L1", "L2", "Linf")

#: units and long names of the matrix results (CF-style attributes)
MATRIX_ATTRS = {
    "error": ("1", "error against the exact solution (dx-weighted L1, L2; max for Linf)"),
    "error_unweighted_l2": ("1", "unweighted discrete L2 error sqrt(sum_i e_i^2), the seed's norm"),
    "order": ("1", "observed order of convergence against the next coarser resolution"),
    "steps": ("1", "number of time steps"),
    "wall_time": ("s", "wall-clock time of the run"),
    "t_final": ("s", "simulated time reached"),
    "mass_drift": ("1", "relative change of total water volume (closed domains only)"),
    "well_balance": ("m2 s-1", "max |q| at the end of a lake-at-rest run"),
    "status": ("", "run status: ok, diverged, timeout, error, missing"),
}
# units of the errors themselves depend on the variable: m for h, m^2/s for q (and times m for
# the dx-weighted norms); the error variable records them per variable in its attributes.
ERROR_UNITS = {"h": {"L1": "m2", "L2": "m3/2", "Linf": "m"}, "q": {"L1": "m3 s-1", "L2": "m5/2 s-1", "Linf": "m2 s-1"}}


def _attr(value):
    """netCDF attributes hold numbers and strings only."""
    if isinstance(value, bool):
        return int(value)
    if isinstance(value, (int, float, str, np.integer, np.floating)):
        return value
    return str(value)


def git_commit():
    try:
        out = subprocess.run(
            ["git", "rev-parse", "HEAD"], capture_output=True, text=True, timeout=5,
            cwd=Path(__file__).resolve().parent,
        )
    except (OSError, subprocess.SubprocessError):
        return "unknown"
    return out.stdout.strip() if out.returncode == 0 else "unknown"


def provenance():
    import scipy

    return {
        "swbench_version": swbench.__version__,
        "git_commit": git_commit(),
        "numpy_version": np.__version__,
        "scipy_version": scipy.__version__,
        "xarray_version": xr.__version__,
        "python_version": platform.python_version(),
        "platform": platform.platform(),
        "created_utc": datetime.datetime.now(datetime.timezone.utc).isoformat(timespec="seconds"),
        "Conventions": "CF-1.8",
    }


def write_atomic(path, write):
    """Call ``write(temporary_path)``, then rename the temporary file onto ``path``."""
    path = Path(path)
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp", dir=path.parent)
        os.close(fd)
    except OSError as exc:
        raise InputError(f"cannot write to {str(path.parent)!r}: {exc.strerror or exc}") from None
    try:
        write(tmp)
        os.replace(tmp, path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise
    return path


def write_text(path, text):
    return write_atomic(path, lambda tmp: Path(tmp).write_text(text))


def write_netcdf(ds, path):
    return write_atomic(path, lambda tmp: ds.to_netcdf(tmp))


def run_dataset(result, case, solver, n):
    """One run's final state, exact solution and metadata as a Dataset on coordinate ``x``."""
    coords = {"x": ("x", result.x, {"units": "m", "long_name": "position"})}
    data = {
        "h": ("x", result.h, {"units": "m", "long_name": "water depth"}),
        "q": ("x", result.q, {"units": "m2 s-1", "long_name": "discharge"}),
        "z": ("x", result.z, {"units": "m", "long_name": "bed elevation"}),
        "h_exact": ("x", result.h_exact, {"units": "m", "long_name": "exact water depth"}),
        "q_exact": ("x", result.q_exact, {"units": "m2 s-1", "long_name": "exact discharge"}),
    }
    attrs = {
        "solver": solver.name, "case": case.name, "n": n, "status": result.status,
        "stop_reason": result.stop_reason, "message": result.message, "steps": result.steps,
        "t_final": result.t, "wall_time": result.wall_time,
    }
    attrs.update({f"solver_{k}": v for k, v in _params(solver).items()})
    attrs.update({f"case_{k}": v for k, v in case.parameters().items()})
    for var, norms in result.errors().items():
        attrs.update({f"error_{var}_{norm}": value for norm, value in norms.items()})
    attrs.update(provenance())
    return xr.Dataset(data, coords=coords, attrs={k: _attr(v) for k, v in attrs.items()})


def _params(solver):
    from swbench.params import as_dict

    return as_dict(solver.params)
