"""Thacker's oscillating lake (moving shorelines at both ends) through every built-in scheme:
which ones converge, keep their water and follow the shorelines, measured at n = 100..800
after SWASHES' five periods."""

import numpy as np
import pytest
from conftest import run_case

from swbench import cases, metrics, registry

RESOLUTIONS = (100, 200, 400, 800)


def _runs(name, params):
    case = cases.get_case("thacker")
    runs = [run_case(registry.make_solver(name, params), case, n) for n in RESOLUTIONS]
    errors = np.array([r.errors()["h"]["L1"] for r in runs])
    shoreline = np.array([metrics.shoreline_error(r.x, r.w, r.h, case.shorelines(r.t), case.wet_threshold) for r in runs])
    return runs, errors, shoreline


# measured L1(h) at n = 100 -> 800: FV 0.093 -> 0.0107, renormalised SPH 0.109 -> 0.0192,
# sph-wb renormalised 0.112 -> 0.0108, MUSCL (minmod) 0.0195 -> 0.0020; shoreline errors
# 0.089 -> 0.010, 0.129 -> 0.022, 0.130 -> 0.020, 0.035 -> 0.0035
@pytest.mark.parametrize("name, params", [
    ("hydrostatic-upwind", {}), ("hydrostatic-upwind", {"shoreline": "wet-side"}), ("muscl-hydrostatic", {}),
    ("sph-renormalised", {}), ("sph-wb", {"renormalise": True}),
])
def test_consistent_schemes_converge_on_thacker_and_keep_their_water(name, params):
    runs, errors, shoreline = _runs(name, params)
    assert all(r.status == "ok" for r in runs)
    assert all(abs(r.mass_final - r.mass_initial) <= 1e-13 * r.mass_initial for r in runs)
    order = np.log(errors[0] / errors[-1]) / np.log(RESOLUTIONS[-1] / RESOLUTIONS[0])
    assert np.all(errors[1:] < errors[:-1]) and order > 0.7, errors  # first order: ~0.9-1.05
    assert shoreline[-1] < 0.3 * shoreline[0] and shoreline[-1] < 0.03, shoreline


@pytest.mark.parametrize("name", ["sph-naive", "sph-wb"])
def test_the_inconsistent_sph_sum_does_not_converge_on_thacker(name):
    # Wendland at h = dx: B = 0.9375, every wave 6 % slow, so after five periods the lake is out of
    # phase by ~0.3 of a period whatever n (measured L1(h) 0.63-0.70, shoreline errors ~0.71 m)
    runs, errors, shoreline = _runs(name, {})
    assert all(r.status == "ok" for r in runs)
    assert np.all(errors > 0.5) and np.all(shoreline > 0.5), (errors, shoreline)
