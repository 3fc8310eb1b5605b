"""Shared helpers of the test suite."""

import numpy as np
import pytest

from swbench import cases, registry, runner


def run_case(solver, case, n, **settings):
    """Run a named case with a solver (name or instance) and runner settings."""
    if isinstance(solver, str):
        solver = registry.make_solver(solver)
    if isinstance(case, str):
        case = cases.get_case(case)
    return runner.run(case, solver, n, runner.RunSettings(**settings))


def unweighted_l2(e):
    return float(np.sqrt(np.sum(np.asarray(e) ** 2)))


@pytest.fixture
def published():
    import tomllib
    from importlib.resources import files

    table = tomllib.loads(files("reference").joinpath("published.toml").read_text())
    return {(e["solver"], e["case"]): e for e in table["entry"]}
