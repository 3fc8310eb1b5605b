"""The numba backend repeats the numpy reference arithmetic: results are bit-identical."""

import numpy as np
import pytest
from conftest import run_case

from swbench.solvers import compiled
from swbench import cases, registry, runner

pytestmark = pytest.mark.skipif(not compiled.AVAILABLE, reason="numba is not installed")

SOLVERS = {
    "hydrostatic-upwind": [{}, {"flux": "rusanov", "shoreline": "wet-side"}, {"datum_offset": 0.01}, {"jitter": 0.3}],
    "sph-naive": [{}, {"kernel": "cubic-spline", "h_over_dx": 1.7, "flux": "rusanov"}],
    "sph-renormalised": [{}, {"jitter": 0.4, "h_over_dx": 1.3}, {"jitter": 0.4, "form": "conservative"}],
    "sph-wb": [{}, {"jitter": 0.4, "h_over_dx": 1.3, "renormalise": True}, {"form": "difference"},
               {"form": "difference", "renormalise": True, "jitter": 0.3},
               {"shoreline": "wet-side"}, {"shoreline": "wet-side", "jitter": 0.3, "h_over_dx": 1.3, "form": "difference"},
               {"h_over_dx": 1.5, "shoreline": "wet-side"}, {"h_over_dx": 2.0, "form": "difference", "flux": "rusanov"}],
    "muscl-hydrostatic": [{}, {"limiter": "van-leer", "flux": "rusanov"}, {"jitter": 0.3}, {"jitter": 0.3, "limiter": "van-leer"}],
}
# the 1D cases (tests/test_2d.py checks the 2D backends)
CASES = [name for name, case in cases.CATALOGUE.items() if case.dim == 1]


@pytest.mark.parametrize("case", CASES)
@pytest.mark.parametrize("name", sorted(SOLVERS))
@pytest.mark.parametrize("integrator", ["euler", "ssp-rk2"])
def test_numba_and_numpy_backends_are_bit_identical(name, case, integrator):
    for params in SOLVERS[name]:
        runs = [
            run_case(registry.make_solver(name, {**params, "backend": backend}), case, 60,
                     max_steps=400, integrator=integrator)
            for backend in ("numpy", "numba")
        ]
        reference, fast = runs
        assert (reference.status, reference.steps, reference.stop_reason) == (fast.status, fast.steps, fast.stop_reason)
        assert reference.t == fast.t
        assert np.array_equal(reference.h, fast.h) and np.array_equal(reference.q, fast.q), params
        assert np.array_equal(reference.residual_history, fast.residual_history, equal_nan=True)


def test_backend_parameter_is_validated():
    with pytest.raises(ValueError, match="backend"):
        registry.make_solver("sph-wb", {"backend": "cuda"})


def test_the_bit_identity_cases_exercise_every_sph_pair_loop():
    # sph_kernel reads banded pairs (k, k + d) band by band, one band (the default h = dx) in one
    # pass, and takes the general pair loop for the other pair sets (jittered particles whose
    # supports take some of the neighbours at one offset and not others)
    def bands(name, params):
        solver = registry.make_solver(name, params)
        case = cases.get_case("bump-sf")
        _, args = solver.bind(runner._discretise(case, solver, 60), case.g).compiled()
        return args[12].shape[0]

    assert bands("sph-wb", {}) == 1
    assert bands("sph-wb", SOLVERS["sph-wb"][6]) == 2 and bands("sph-wb", SOLVERS["sph-wb"][7]) == 3
    assert bands("sph-naive", SOLVERS["sph-naive"][1]) == 3
    assert bands("sph-wb", SOLVERS["sph-wb"][1]) == 2  # jittered by +-0.2 dx, all second neighbours in 2.6 dx
    assert bands("sph-wb", SOLVERS["sph-wb"][3]) == 0 and bands("sph-renormalised", SOLVERS["sph-renormalised"][2]) == 0


def test_the_bound_compiled_loop_refuses_arrays_of_another_type():
    # stepping.bind calls the loop's entry point, which does not type its arguments: it checks them
    from swbench import stepping

    solver = registry.make_solver("hydrostatic-upwind")
    case = cases.get_case("lake-at-rest")
    grid = runner._discretise(case, solver, 20)
    kernel, args = solver.bind(grid, case.g).compiled()
    advance = stepping.bind(kernel, args)
    z = np.zeros(grid.x.size)
    with pytest.raises(TypeError, match="float32"):
        advance(z.astype(np.float32), z.copy(), z, grid.ng, 0, 0.0, 0, 0.0, 9.81, 0.5, 0.0, 1.0, 1, 1e-8, False,
                False, 0, np.empty((0, 3)), np.inf, 0.0, np.inf, np.inf)
