"""swbench: a benchmark and validation harness for 1D shallow-water schemes (SPH and FV)."""

from importlib.metadata import PackageNotFoundError, version

try:
    __version__ = version("swbench")
except PackageNotFoundError:  # running from a source tree that was not installed
    __version__ = "0+unknown"

GRAVITY = 9.81
