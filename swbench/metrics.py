"""Error norms, observed orders of convergence, mass and well-balance residuals.

For errors ``e_i`` at the points with volumes ``w_i`` (``dx`` on a uniform grid), the discrete
norms of SWASHES (Delestre et al. 2013): ``L1 = sum w_i |e_i|``, ``L2 = sqrt(sum w_i e_i^2)``,
``Linf = max |e_i|``. The seed's table uses the unweighted ``sqrt(sum e_i^2)``
(``unweighted_l2``). The observed order between resolutions ``n_a < n_b`` is
``log(E_a / E_b) / log(n_b / n_a)`` (``log2(E_n / E_2n)`` for doubling).
"""

from __future__ import annotations

import numpy as np

NORMS = ("L1", "L2", "Linf")


def error_norms(error, w):
    error = np.abs(np.asarray(error, dtype=float))
    return {
        "L1": float(np.sum(w * error)),
        "L2": float(np.sqrt(np.sum(w * error * error))),
        "Linf": float(np.max(error)) if error.size else 0.0,
    }


def unweighted_l2(error):
    error = np.asarray(error, dtype=float)
    return float(np.sqrt(np.sum(error * error)))


def observed_orders(resolutions, errors):
    """Order between each resolution and the previous one (NaN for the first, or a zero error)."""
    n = np.asarray(resolutions, dtype=float)
    e = np.asarray(errors, dtype=float)
    orders = np.full(e.shape, np.nan)
    with np.errstate(divide="ignore", invalid="ignore"):
        ratio = np.log(e[:-1] / e[1:]) / np.log(n[1:] / n[:-1])
    orders[1:] = np.where(np.isfinite(ratio), ratio, np.nan)
    return orders


def mass(h, w):
    return float(np.sum(w * h))


def relative_mass_drift(mass_initial, mass_final):
    return abs(mass_final - mass_initial) / abs(mass_initial) if mass_initial else abs(mass_final)


def well_balance_residual(q):
    """Largest discharge left in a flow that should stay at rest."""
    return float(np.max(np.abs(q)))
