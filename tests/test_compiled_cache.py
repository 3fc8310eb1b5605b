"""numba's disk cache serves only code compiled from the source a run's key names: an edit of a
helper in another module than the kernel's changes the compiled result (swbench.compiled_cache)."""

import ast
import os
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
import xarray as xr

import swbench
from swbench import cache, compiled_cache, jit, stepping, stepping2d
from swbench.solvers import fluxes
from swbench.solvers.hydrostatic_upwind import compiled as upwind_compiled
from swbench.solvers.hydrostatic_upwind import compiled2d as upwind_compiled2d
from swbench.solvers.muscl_hydrostatic import compiled as muscl_compiled
from swbench.solvers.sph import compiled as sph_compiled
from swbench.solvers.sph import compiled2d as sph_compiled2d
from swbench.systems import EULER_GRAVITY, SHALLOW_WATER

numba = pytest.importorskip("numba")

PACKAGE = Path(swbench.__file__).parent


def _copy_package(tmp_path):
    shutil.copytree(PACKAGE, tmp_path / "swbench", ignore=shutil.ignore_patterns("__pycache__"))
    return tmp_path / "swbench"


def _run_in_copy(tmp_path, out, *args):
    env = {**os.environ, "PYTHONPATH": str(tmp_path), "NUMBA_CACHE_DIR": str(tmp_path / "numba-cache")}
    done = subprocess.run([sys.executable, "-m", "swbench.cli", "run", *args, "--out", str(out)],
                          capture_output=True, text=True, env=env, cwd=tmp_path, timeout=600)
    assert done.returncode == 0, done.stderr
    with xr.open_dataset(out) as ds:
        return ds["h"].values.copy(), ds["q"].values.copy()


@pytest.mark.slow
def test_an_edited_helper_in_another_module_changes_the_compiled_run(tmp_path):
    """The issue's reproduction: ``inflow_height`` (swbench/boundary.py) is compiled into the time
    loop of stepping.py; numba's own cache stamped the loop by stepping.py alone and served the
    old code after the edit. Through the real CLI in a copied tree, one numba cache folder."""
    package = _copy_package(tmp_path)
    run = ["--case", "bump-sf", "--solver", "hydrostatic-upwind", "--n", "50", "--t-end", "2"]
    before = _run_in_copy(tmp_path, tmp_path / "before.nc", *run)
    boundary = package / "boundary.py"
    text = boundary.read_text()
    assert text.count("    return c * c / g\n") == 1
    boundary.write_text(text.replace("    return c * c / g\n", "    return 1.05 * c * c / g\n"))
    after = _run_in_copy(tmp_path, tmp_path / "after.nc", *run)
    numpy_after = _run_in_copy(tmp_path, tmp_path / "numpy.nc", *run, "--param", "backend=numpy")
    assert not np.array_equal(before[0], after[0])
    # the backends are bit-identical (tests/test_backends.py): the compiled run is the new code's
    for compiled_field, numpy_field in zip(after, numpy_after):
        np.testing.assert_array_equal(compiled_field, numpy_field)


def _dispatchers(module):
    return [f for f in vars(module).values() if isinstance(f, numba.core.dispatcher.Dispatcher)]


@pytest.mark.parametrize("module", [jit, fluxes, upwind_compiled, upwind_compiled2d, muscl_compiled, sph_compiled,
                                    sph_compiled2d, stepping, stepping2d], ids=lambda m: m.__name__)
def test_every_cached_function_is_located_by_the_source_fingerprint(module):
    """Each compiled function of swbench (the kernels, which call the fluxes' compiled forms,
    included) is cached in the folder of the whole source's fingerprint, with it as stamp."""
    assert compiled_cache.enabled()
    dispatchers = _dispatchers(module)
    assert dispatchers
    stamp = cache.compiled_code_fingerprint()
    for dispatcher in dispatchers:
        locator = dispatcher._cache._impl.locator
        assert type(locator) is compiled_cache.SourceFingerprintLocator, dispatcher
        assert locator.get_source_stamp() == stamp
        assert Path(locator.get_cache_path()).name == compiled_cache.PREFIX + stamp[:24]


def test_functions_outside_swbench_keep_numbas_locator(tmp_path):
    source = tmp_path / "elsewhere.py"
    source.write_text("def f(x):\n    return x + 1\n")
    assert compiled_cache.SourceFingerprintLocator.from_function(lambda x: x, str(source)) is None


@pytest.mark.parametrize("name", ["boundary.py", "solvers/fluxes.py", "solvers/sph/compiled.py", "reference/bump.py",
                                  "stepping.py", "jit.py"])
def test_the_fingerprint_changes_with_every_file_compiled_code_can_execute(tmp_path, monkeypatch, name):
    package = _copy_package(tmp_path)
    monkeypatch.setattr(cache, "_HERE", package)
    before = cache.compiled_code_fingerprint()
    with open(package / name, "a") as handle:
        handle.write("# edited\n")
    assert cache.compiled_code_fingerprint() != before


def _swbench_imports(path):
    names = set()
    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, ast.ImportFrom) and node.module and node.module.split(".")[0] == "swbench":
            parts = node.module.split(".")
            names |= {parts[1]} if len(parts) > 1 else {a.name for a in node.names}
        elif isinstance(node, ast.Import):
            names |= {a.name.split(".")[1] for a in node.names if a.name.startswith("swbench.")}
    return names


def test_the_fingerprint_covers_every_swbench_module_the_run_code_imports():
    """A module the run modules, solvers or references import is fingerprinted, or on the short
    list of modules that change no number (the API's writers, the results schema, file writing, where
    compiled code is cached, the worker processes that carry a run's record back): a new helper module outside the fingerprint would turn stale."""
    every_system = [p for p in cache._harness_sources(EULER_GRAVITY) if p.suffix == ".py"]  # not the npz data
    fingerprinted = {Path(p).stem for p in every_system} | {"solvers", "reference"}
    files = every_system + cache._package_sources(PACKAGE / "solvers")
    imported = set().union(*(_swbench_imports(Path(f)) for f in files))
    assert imported - fingerprinted <= {"api", "results", "files", "compiled_cache", "workers", "GRAVITY"}
    # the shallow-water keys leave out the Euler system's modules alone (its cases and exact solutions)
    shallow_water = {Path(p).name for p in cache._harness_sources(SHALLOW_WATER)}
    left_out = {Path(p).name for p in every_system} - shallow_water
    assert left_out == {f"{name}.py" for name in cache.EULER_MODULES} | set(cache.EULER_REFERENCES)


def test_old_fingerprint_folders_are_pruned_beyond_keep(tmp_path):
    for i in range(compiled_cache.KEEP + 3):
        folder = tmp_path / f"{compiled_cache.PREFIX}{i:024d}"
        folder.mkdir()
        os.utime(folder, (1000 + i, 1000 + i))
    (tmp_path / "other").mkdir()
    compiled_cache._prune.__wrapped__(str(tmp_path))
    left = sorted(p.name for p in tmp_path.iterdir())
    assert left == ["other"] + [f"{compiled_cache.PREFIX}{i:024d}" for i in range(3, compiled_cache.KEEP + 3)]
