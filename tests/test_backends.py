"""The numba backend repeats the numpy reference arithmetic: results are bit-identical."""

import os
import subprocess
import sys

import numpy as np
import pytest
from conftest import run_case

from swbench import cases, jit, registry, runner
from swbench.euler_cases import EulerCase

pytestmark = pytest.mark.skipif(not jit.AVAILABLE, reason="numba is not installed")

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
# the shallow-water solvers' backends on the shallow-water cases (the Euler solvers':
# tests/test_euler_backends.py)
CASES = [name for name, case in cases.CATALOGUE.items() if case.dim == 1 and not isinstance(case, EulerCase)]


@pytest.mark.slow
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
    # sph_kernel reads the pairs band by band, one band (the default h = dx) in one pass, more
    # (wider kernels, jittered particles: their second neighbours are in the support for some
    # particles, slots weighted 0 for the others) band after band
    def geometry(name, params):
        solver = registry.make_solver(name, params)
        case = cases.get_case("bump-sf")
        op = solver.bind(runner._discretise(case, solver, 60), case.g)
        return op.compiled()[1][8].shape[0], op.geometry

    assert geometry("sph-wb", {})[0] == 1
    assert geometry("sph-wb", SOLVERS["sph-wb"][6])[0] == 2 and geometry("sph-wb", SOLVERS["sph-wb"][7])[0] == 3
    assert geometry("sph-naive", SOLVERS["sph-naive"][1])[0] == 3
    bands, geo = geometry("sph-wb", SOLVERS["sph-wb"][3])  # jittered by 0.3 dx at h = dx
    assert bands == 2 and 0 < geo.n_pairs < geo.a.size  # some second neighbours in the support, some not
    assert np.all(geo.dw[geo.to_a == 0] == 0)


def test_slots_outside_the_support_change_no_state():
    # the zero-weight slots of jittered particles add +-0 to every pair sum: the pair-list sums
    # (bincount over the pairs in the support only) equal the slotted ones, sign bits included
    solver = registry.make_solver("sph-wb", {"jitter": 0.3, "backend": "numpy"})
    case = cases.get_case("bump-sf")
    op = solver.bind(runner._discretise(case, solver, 80), case.g)
    geo = op.geometry
    real = geo.dw != 0
    rng = np.random.default_rng(3)
    value = rng.standard_normal(geo.a.size)
    slotted = geo.pair_sum(value)
    a, b = geo.a[real], geo.b[real]
    pairs_only = (np.bincount(a, geo.to_a[real] * value[real], geo.n_all)
                  + np.bincount(b, geo.to_b[real] * value[real], geo.n_all))[geo.inner]
    assert geo.n_pairs == real.sum() < geo.a.size
    assert np.array_equal(slotted, pairs_only) and np.array_equal(np.signbit(slotted), np.signbit(pairs_only))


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


@pytest.mark.parametrize("name, params", [("sph-wb", {}), ("sph-wb", {"jitter": 0.3, "form": "difference"}),
                                          ("sph-naive", {"h_over_dx": 2.0}), ("sph-renormalised", {"jitter": 0.2}),
                                          ("hydrostatic-upwind", {}), ("hydrostatic-upwind", {"jitter": 0.3})])
def test_the_kernels_blocks_are_bit_identical(name, params):
    # the compiled SPH and first-order FV kernels work block by block of points
    # (swbench.jit.BLOCK); the runs above are one block: here three, the last one shorter, on a
    # moving state
    from swbench.boundary import fill_ghosts

    n = 2 * jit.BLOCK + 317
    case = cases.get_case("bump-sf")
    values = {}
    for backend in ("numpy", "numba"):
        solver = registry.make_solver(name, {**params, "backend": backend})
        grid = runner._discretise(case, solver, n)
        op = solver.bind(grid, case.g)
        z = case.topography(grid.x)
        h, q = (np.asarray(a, float).copy() for a in case.initial(grid.x))
        q += 0.3 * np.sin(grid.x)
        fill_ghosts(h, q, z, grid.ng, case.left, case.right, case.g)
        if backend == "numpy":
            values[backend] = (*op.rhs(h, q, z), op.max_dt(h, q, z))
        else:
            kernel, args = op.compiled()
            dh, dq = np.empty(n), np.empty(n)
            values[backend] = (dh, dq, kernel(h, q, z, dh, dq, args))
    (dh0, dq0, dt0), (dh1, dq1, dt1) = values["numpy"], values["numba"]
    assert np.array_equal(dh0, dh1) and np.array_equal(dq0, dq1) and dt0 == dt1


@pytest.mark.slow
def test_a_literal_switch_compiles_the_chosen_function_alone(tmp_path):
    # numba compiles both sides of an `if` on a literal argument; literal_switch's overload
    # compiles the choice alone into its caller (a fresh process and cache: nothing compiled before)
    script = """
from numba import njit
from swbench.solvers.muscl_hydrostatic import compiled

code = compiled.MINMOD  # a constant, as the kernels' codes (closure cells): numba types it as a literal


def slope(a, b):
    return compiled._limit(code, a, b)


minmod_slope = njit(slope)

assert minmod_slope(1.0, 3.0) == 1.0 and minmod_slope(-1.0, 3.0) == 0.0
assert compiled._minmod.signatures and not compiled._van_leer.signatures, compiled._van_leer.signatures
# called from Python it dispatches on the code
assert compiled._limit(compiled.VAN_LEER, 1.0, 3.0) == compiled._van_leer.py_func(1.0, 3.0) == 1.5


@njit
def branches(code, a, b):
    if code == compiled.MINMOD:
        return compiled._minmod(a, b)
    return compiled._van_leer(a, b)


def slope_by_branches(a, b):
    return branches(code, a, b)


# the premise: the same choice as an `if` on the literal compiles the branch not taken too
assert njit(slope_by_branches)(1.0, 3.0) == 1.0 and compiled._van_leer.signatures
print("ok")
"""
    _run_with_a_fresh_numba_cache(script, tmp_path)


@pytest.mark.slow
def test_a_kernel_body_compiles_into_its_variant_alone(tmp_path):
    # compiled on its own, a body called by its variant's closure was optimised and code-generated
    # twice with all it calls (swbench.jit.jit_body); a fresh process and cache: nothing compiled before
    script = """
import numpy as np
from swbench.solvers.fluxes import FLUX_CODES
from swbench.solvers.muscl_hydrostatic import compiled

kernel = compiled.muscl_kernel(FLUX_CODES["hll"], compiled.MINMOD, True)
n = 12
args = (np.ones(n - 4), 1.0, 9.81, np.ones(0), compiled.muscl_workspace(n))
dh, dq = np.full(n - 4, np.nan), np.full(n - 4, np.nan)
dt = kernel(np.ones(n), np.zeros(n), np.zeros(n), dh, dq, args)
assert np.all(dh == 0) and np.all(dq == 0) and dt > 0  # a lake at rest, evaluated
assert kernel.signatures and not compiled._muscl_kernel.signatures, compiled._muscl_kernel.signatures
# the premise: a function the body calls, compiled with jit, is compiled on its own
assert compiled._muscl_faces.signatures
print("ok")
"""
    _run_with_a_fresh_numba_cache(script, tmp_path)


def _run_with_a_fresh_numba_cache(script, cache_dir):
    """Run ``script`` in a new process whose numba cache is the empty ``cache_dir`` (so nothing
    is compiled before it); the script prints ``ok`` when its assertions hold."""
    env = {**os.environ, "NUMBA_CACHE_DIR": str(cache_dir)}
    done = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True, env=env, timeout=300)
    assert done.returncode == 0 and done.stdout.strip() == "ok", done.stdout + done.stderr
