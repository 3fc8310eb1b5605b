"""Reliability: bad input answered in one line, runs that go bad recorded as results, output
files never half-written, and the same matrix giving the same data."""

import subprocess
import sys
from dataclasses import dataclass

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from swbench.solvers.hydrostatic_upwind.operators import HydrostaticUpwind, HydrostaticUpwindOperator
from swbench import cli, matrix, registry, results, runner
from swbench.errors import SpecError


def swbench(*args, cwd=None):
    return subprocess.run([sys.executable, "-m", "swbench.cli", *args], capture_output=True, text=True,
                          timeout=600, cwd=cwd)


GOOD_RUN = ["run", "--case", "bump-tf", "--solver", "sph-wb", "--n", "25", "--max-steps", "2"]
GOOD_SPEC = '[matrix]\ncases = ["lake-at-rest"]\nresolutions = [25]\n[[matrix.solver]]\nname = "sph-wb"\n'


def _files(tmp_path):
    (tmp_path / "a-file").write_text("x")
    (tmp_path / "broken.toml").write_text('[matrix]\ncases = ["lake-at-rest"\nresolutions = [10]\n')
    (tmp_path / "unknown-key.toml").write_text(GOOD_SPEC + "colour = 'red'\n")
    (tmp_path / "bad-label.toml").write_text(GOOD_SPEC + 'label = "../../x"\n')
    (tmp_path / "bad-n.toml").write_text(GOOD_SPEC.replace("[25]", "[0]"))
    (tmp_path / "bad-run.toml").write_text(GOOD_SPEC + "[matrix.run]\ncfl = -1\n")
    (tmp_path / "rules.toml").write_text('[[rule]]\nsolver = "*"\nstatus = "ok"\nseverity = "high"\n')
    (tmp_path / "results.nc").write_text("not netcdf")


BAD_INPUTS = [
    (["run", "--case", "lake", "--solver", "sph-wb", "--n", "10"], "'lake'"),
    (["run", "--case", "bump-tf", "--solver", "sph-wbb", "--n", "25"], "did you mean 'sph-wb'"),
    ([*GOOD_RUN, "--param", "kernel=gauss"], "'gauss'"),
    ([*GOOD_RUN, "--param", "h_over_dx=big"], "'big'"),
    ([*GOOD_RUN, "--param", "h_over_dx=0.1"], "0.1"),
    ([*GOOD_RUN, "--param", "renormalise=maybe"], "'maybe'"),
    ([*GOOD_RUN, "--param", "case.h_out=nan"], "nan"),
    (["run", "--case", "bump-tf", "--solver", "sph-wb", "--n", "0"], "'0'"),
    (["run", "--case", "bump-tf", "--solver", "sph-wb", "--n", "abc"], "'abc'"),
    ([*GOOD_RUN, "--cfl", "-1"], "-1"),
    ([*GOOD_RUN, "--max-wall", "-3"], "-3"),
    ([*GOOD_RUN, "--integrator", "rk4"], "rk4"),
    ([*GOOD_RUN, "--out", "{tmp}/a-file/run.nc"], "a-file"),
    (["run", "--matrix", "{tmp}/missing.toml"], "missing.toml"),
    (["run", "--matrix", "{tmp}/broken.toml"], "line"),
    (["run", "--matrix", "{tmp}/unknown-key.toml", "--out", "{tmp}/o"], "colour"),
    (["run", "--matrix", "{tmp}/bad-label.toml", "--out", "{tmp}/o"], "../../x"),
    (["run", "--matrix", "{tmp}/bad-n.toml", "--out", "{tmp}/o"], "[0]"),
    (["run", "--matrix", "{tmp}/bad-run.toml", "--out", "{tmp}/o"], "-1"),
    (["run", "--matrix", "quick", "--out", "{tmp}/a-file"], "a-file"),
    (["run", "--matrix", "quick", "--out", "{tmp}/o", "--jobs", "0"], "'0'"),
    (["gate", "{tmp}/results.nc"], "results.nc"),
    (["gate", "reports/results.nc", "--rules", "{tmp}/rules.toml"], "severity"),
    (["report", "{tmp}/nothing.nc"], "nothing.nc"),
    (["frobnicate"], "frobnicate"),
]


@pytest.mark.slow
@pytest.mark.parametrize("args, named", BAD_INPUTS, ids=[" ".join(a[:1] + a[-2:]) for a, _ in BAD_INPUTS])
def test_bad_input_exits_2_with_one_line_and_no_traceback(args, named, tmp_path, request):
    _files(tmp_path)
    root = request.config.rootpath
    done = swbench(*[a.replace("{tmp}", str(tmp_path)) for a in args], cwd=root)
    lines = done.stderr.strip().splitlines()
    assert done.returncode == 2, done.stdout + done.stderr
    assert len(lines) == 1 and named in lines[0], lines
    assert "Traceback" not in done.stderr


def test_debug_shows_the_traceback():
    done = swbench("--debug", "run", "--case", "nope", "--solver", "sph-wb", "--n", "10")
    assert done.returncode != 0 and "Traceback" in done.stderr


# --- generated input never escapes as an exception ----------------------------------------
toml_values = st.one_of(
    st.integers(-5, 2000), st.floats(allow_nan=False, allow_infinity=False, width=32), st.booleans(),
    st.text(alphabet="abcdefghijklmnopqrstuvwxyz-_./ 0123456789", max_size=12),
    st.lists(st.integers(-3, 300), max_size=3),
    st.lists(st.sampled_from(["lake-at-rest", "bump-sf", "bump-x", ""]), max_size=3),
)


def _toml(value):
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, str):
        return '"' + value.replace("\\", "\\\\").replace('"', '\\"') + '"'
    if isinstance(value, list):
        return "[" + ", ".join(_toml(v) for v in value) + "]"
    return repr(value)


@settings(max_examples=150, deadline=None)
@given(
    keys=st.dictionaries(st.sampled_from(["cases", "resolutions", "run", "colour"]), toml_values, max_size=3),
    solver=st.dictionaries(st.sampled_from(["name", "label", "params", "run", "x"]), toml_values, max_size=3),
    tail=st.text(alphabet="[]=\"'{}.,\n abc123", max_size=20),
)
def test_generated_matrix_specs_give_a_spec_or_a_spec_error(keys, solver, tail):
    text = "[matrix]\n" + "".join(f"{k} = {_toml(v)}\n" for k, v in keys.items())
    text += "[[matrix.solver]]\n" + "".join(f"{k} = {_toml(v)}\n" for k, v in solver.items()) + tail
    try:
        spec = matrix.parse_spec(text)
    except SpecError as exc:
        assert "\n" not in str(exc)
    else:
        assert spec.cases and spec.resolutions and spec.solvers


@settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(param=st.text(alphabet="abcdefghijklmnopqrstuvwxyz_.=-+0123456789 eE", max_size=24))
def test_generated_param_strings_never_raise(param, capsys):
    code = cli.main(["run", "--case", "lake-at-rest", "--solver", "sph-wb", "--n", "8", "--max-steps", "1",
                     "--param", param])
    assert code in (0, 1, 2)
    err = capsys.readouterr().err
    assert "Traceback" not in err and "internal error" not in err


# --- runs that go bad are results ---------------------------------------------------------
DIVERGING = """
[matrix]
cases = ["dam-break-wet", "bump-tf"]
resolutions = [40]
[[matrix.solver]]
name = "test-unstable"
label = "fv-cfl-5"
[[matrix.solver]]
name = "hydrostatic-upwind"
[[matrix.solver]]
name = "test-raises"
"""


@dataclass(frozen=True)
class NoParams:
    pass


class UnstableOperator(HydrostaticUpwindOperator):
    """Claims five times its stability bound (``cfl > 1`` is refused at the CLI, so a plugin that
    misstates its bound is how a run diverges now): the run must be recorded as diverged."""

    compiled = None

    def max_dt(self, h, q, z):
        return 5.0 * super().max_dt(h, q, z)


class UnstableSolver(HydrostaticUpwind):
    name = "test-unstable"

    def bind(self, grid, g=9.81):
        return UnstableOperator(grid, self.params, g)


class RaisingSolver:
    """A plugin whose operator raises: the run is recorded as an error."""

    name, family, well_balanced, Params, ghost_layers = "test-raises", "fv", False, NoParams, 1

    def __init__(self, params):
        self.params = params

    def bind(self, grid, g):
        return self

    def max_dt(self, h, q, z):
        return 0.01

    def rhs(self, h, q, z):
        raise ZeroDivisionError("the plugin divided by zero")


@pytest.mark.slow
def test_failed_runs_are_recorded_and_the_matrix_goes_on(tmp_path, capsys):
    spec = tmp_path / "diverging.toml"
    spec.write_text(DIVERGING)
    registry.register(RaisingSolver)
    registry.register(UnstableSolver)
    try:
        code = cli.main(["run", "--matrix", str(spec), "--out", str(tmp_path / "out"), "--jobs", "1", "--quiet"])
    finally:
        registry.unregister("test-raises")
        registry.unregister("test-unstable")
    out = capsys.readouterr().out
    assert code == 1 and "failed: fv-cfl-5" in out
    with results.read_dataset(tmp_path / "out" / "results.nc") as ds:
        def statuses(label):
            return set(ds.status.sel(solver=label).values.ravel())

        assert statuses("fv-cfl-5") == {"diverged"}
        assert statuses("hydrostatic-upwind") == {"ok"}
        assert statuses("test-raises") == {"error"}
        message = str(ds.message.sel(solver="fv-cfl-5", case="bump-tf", n=40).values)
        assert "at step" in message and "t=" in message
        assert "divided by zero" in str(ds.message.sel(solver="test-raises", case="bump-tf", n=40).values)
    assert "runs failed" in (tmp_path / "out" / "summary.md").read_text()


def test_wall_clock_limit_gives_timeout():
    from swbench import cases

    # a limit of 1 ns has passed before the first step whatever the machine's speed: the
    # test checks the mechanism (status, message, no step past the limit), not a speed
    solver = registry.make_solver("hydrostatic-upwind", {"backend": "numpy"})
    result = runner.run(cases.get_case("bump-sf"), solver, 400, runner.RunSettings(max_wall=1e-9))
    assert result.status == "timeout" and "wall-clock" in result.message
    assert result.steps == 0 and result.t == 0.0


@pytest.mark.slow
def test_a_torn_cache_entry_is_recomputed(tmp_path, capsys):
    spec = tmp_path / "spec.toml"
    spec.write_text(GOOD_SPEC)
    args = ["run", "--matrix", str(spec), "--out", str(tmp_path / "out"), "--quiet", "--jobs", "1"]
    assert cli.main(args) == 0
    capsys.readouterr()
    (entry,) = (tmp_path / "out" / ".cache").glob("*.npz")
    entry.write_bytes(entry.read_bytes()[:100])
    assert cli.main(args) == 0
    assert "(1 computed, 0 from cache)" in capsys.readouterr().out
    assert cli.main(args) == 0
    assert "(0 computed, 1 from cache)" in capsys.readouterr().out


@pytest.mark.slow
def test_two_identical_matrix_runs_give_identical_data(tmp_path):
    spec = tmp_path / "spec.toml"
    spec.write_text(DIVERGING.replace('[[matrix.solver]]\nname = "test-raises"\n', ""))
    datasets = []
    registry.register(UnstableSolver)
    try:
        for k in range(2):
            cli.main(["run", "--matrix", str(spec), "--out", str(tmp_path / f"out{k}"), "--quiet", "--jobs", "1"])
            with results.read_dataset(tmp_path / f"out{k}" / "results.nc") as ds:
                datasets.append(ds.load())
    finally:
        registry.unregister("test-unstable")
    first, second = datasets
    for name in first.data_vars:
        if name in ("wall_time", "setup_time"):  # the measurements of the machine, not of the scheme
            continue
        a, b = first[name].values, second[name].values
        assert np.array_equal(a, b, equal_nan=a.dtype.kind == "f"), name
