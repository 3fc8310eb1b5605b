"""numba's on-disk cache of swbench's compiled functions, keyed by the source of every module
a run executes, so that compiled code always comes from the source a run's key names.

numba's own cache stamps an entry with the file that defines the function alone (its content
hash) and keys it by the function's bytecode and closure: a helper it calls in another module
(``swbench.boundary.inflow_height`` in the compiled time loop, ``fluxes.DESINGULARISATION_DEPTH``
in the MUSCL kernel, ``compiled._hll`` in the 2D kernels) can change while numba serves the code
compiled from its old source. Here every function defined in a swbench source file is cached by
``SourceFingerprintLocator``: its entries live in a folder named by
``swbench.cache.compiled_code_fingerprint()`` (the hash of the run key's harness modules, the
reference package and the built-in solvers' package) inside the folder numba would have used
(``NUMBA_CACHE_DIR`` when set, else ``__pycache__`` beside the file, else the user's cache), and
that hash is each entry's source stamp too. An edit of any of those files gives a new folder,
so no entry compiled from other source is ever looked at; two source trees never share one.

The fingerprint is taken once per process, when the first compiled function is defined (at
import: the code the process runs is the code it imported). The ``KEEP`` folders most recently
imported beside one another are kept and older ones removed (one of the solvers' folders held
616 KB after a hydrostatic-upwind run, measured with du).

When the locator cannot be installed first among numba's locators (a numba without the
locator list this relies on, or ``NUMBA_CACHE_LOCATOR_CLASSES`` set by the user), swbench
compiles without a disk cache (``enabled()`` is False): slower, never stale.
"""

from __future__ import annotations

import functools
import os
import shutil
from pathlib import Path

#: prefix of the cache folders of one source fingerprint
PREFIX = "swbench-src-"
#: the folders of this many fingerprints are kept beside each other (the newest imported)
KEEP = 4
_PACKAGE = Path(__file__).resolve().parent

try:
    from numba.core import caching, config
except ImportError:  # pragma: no cover - numba is a dependency
    caching = config = None


@functools.lru_cache(maxsize=None)
def source_stamp():
    """The fingerprint of the source a compiled function of this process came from."""
    from swbench import cache

    return cache.compiled_code_fingerprint()


def is_swbench_source(py_file):
    """Whether ``py_file`` is a module of the swbench package."""
    try:
        return Path(py_file).resolve().is_relative_to(_PACKAGE)
    except (OSError, ValueError):
        return False


@functools.lru_cache(maxsize=None)
def _prune(parent):
    """Remove fingerprint folders in ``parent`` beyond the ``KEEP`` most recently used (once a
    process and folder)."""
    try:
        folders = [p for p in Path(parent).iterdir() if p.name.startswith(PREFIX) and p.is_dir()]
        folders.sort(key=lambda p: p.stat().st_mtime, reverse=True)
    except OSError:
        return
    for stale in folders[KEEP:]:
        shutil.rmtree(stale, ignore_errors=True)


if caching is not None:
    class SourceFingerprintLocator(caching._CacheLocator):
        """Locates a swbench function's cache in a folder of its source fingerprint, inside the
        folder the next of numba's locators would use."""

        def __init__(self, inner, stamp):
            self._inner = inner
            self._stamp = stamp
            self._path = os.path.join(inner.get_cache_path(), PREFIX + stamp[:24])

        def get_cache_path(self):
            return self._path

        def get_source_stamp(self):
            return self._stamp

        def get_disambiguator(self):
            return self._inner.get_disambiguator()

        @classmethod
        def from_function(cls, py_func, py_file):
            if not is_swbench_source(py_file):
                return None
            for other in _locator_list():
                if other is cls:
                    continue
                inner = other.from_function(py_func, py_file)
                if inner is not None:
                    break
            else:
                return None
            self = cls(inner, source_stamp())
            try:
                self.ensure_cache_path()
                _touch(self._path)
            except OSError:
                return None
            _prune(os.path.dirname(self._path))
            return self


@functools.lru_cache(maxsize=None)
def _touch(path):
    """Mark a fingerprint folder as used now (its mtime orders ``_prune``), once a process."""
    os.utime(path)


def _locator_list():
    impl = getattr(caching, "CacheImpl", None) or getattr(caching, "_CacheImpl", None)
    return getattr(impl, "_locator_classes", None)


@functools.lru_cache(maxsize=None)
def enabled():
    """Install ``SourceFingerprintLocator`` first among numba's locators; whether swbench's
    compiled functions may use numba's disk cache (only with that locator in charge)."""
    if caching is None:
        return False
    locators = _locator_list()
    if not isinstance(locators, list) or getattr(config, "CACHE_LOCATOR_CLASSES", None):
        return False
    if SourceFingerprintLocator not in locators:
        locators.insert(0, SourceFingerprintLocator)
    return locators[0] is SourceFingerprintLocator
