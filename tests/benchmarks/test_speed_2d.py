"""2D speed benchmarks (pytest-benchmark): one evaluation of each 2D operator (rates and, where
fused, the stability bound) and one whole step of the runner's loop (ghosts, operator, update,
checks) at 256 x 256 cells or particles on Thacker's paraboloid, in motion. Measure with

    python -m pytest tests/benchmarks/test_speed_2d.py --benchmark-enable --benchmark-json=bench2d.json
    python tests/benchmarks/ratio_table.py bench2d.json

Throughput: cell-updates/s = n^2 / median; SPH pair evaluations/s = pairs / median
(``extra_info``: n, points, pairs).
"""

import pytest

from swbench import cases, registry, runner
from swbench.boundary import fill_wall_ghosts_2d

SOLVERS_2D = ("hydrostatic-upwind", "sph-naive", "sph-renormalised", "sph-wb")
N = 256


def _bound_2d(name, n=N):
    case = cases.get_case("thacker-2d")
    solver = registry.make_solver(name)
    grid = runner._discretise(case, solver, n)
    op = solver.bind(grid, case.g)
    z = case.topography(grid.x, grid.y)
    # a quarter period in: the lake moves, every flux branch is exercised
    h, q = runner._state(case.exact(grid.x, grid.y, 0.25 * case.period))
    fill_wall_ghosts_2d(h, q, z, grid)
    return case, grid, op, h, q, z


def _info(grid, op):
    return {"n": grid.n, "points": int(grid.interior.size), "pairs": int(getattr(op, "pairs", 0) or 0)}


def _n(benchmark):
    """256 when measuring; a small lattice when the suite only runs the benchmarks to keep them working."""
    return N if not benchmark.disabled else 32


@pytest.mark.parametrize("name", SOLVERS_2D)
def test_2d_operator(benchmark, name):
    case, grid, op, h, q, z = _bound_2d(name, _n(benchmark))
    evaluate = getattr(op, "rates_and_max_dt", None) or op.rhs
    evaluate(h, q, z)  # compile outside the measurement
    benchmark.extra_info.update(_info(grid, op))
    benchmark(evaluate, h, q, z)


@pytest.mark.parametrize("name", SOLVERS_2D)
def test_2d_runner_step(benchmark, name):
    """A forward-Euler step as the runner's loop takes it on a 2D point set (its buffers: the
    ring of states and the rates' pair)."""
    case, grid, op, h, q, z = _bound_2d(name, _n(benchmark))
    ops = runner._CompiledPointOps(grid)
    fused = getattr(op, "rates_and_max_dt", None)

    def step():
        fill_wall_ghosts_2d(h, q, z, grid)
        (dh, dq), bound = fused(h, q, z, out=ops.rates_out(0)) if fused is not None \
            else (op.rhs(h, q, z), op.max_dt(h, q, z))
        h_new, q_new = ops.updated(h, q, dh, dq, 0.5 * bound)
        return ops.summary(h_new, q_new), ops.largest_rate(dq)

    step()
    benchmark.extra_info.update(_info(grid, op))
    benchmark(step)
