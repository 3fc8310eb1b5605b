"""Writing a file so that no reader ever sees half of it, at the bottom of swbench's layers.

Every file swbench writes (results, tables, figures, cache entries, manifests, JUnit reports)
is written to a temporary file in the target's folder and renamed over the target
(``os.replace`` is atomic on POSIX). Temporaries are named ``.swbench.<pid>.<target>.<random>.tmp``
(``temporary_prefix``), so ``swbench.outdir`` can recognise the ones a killed writer left.
"""

from __future__ import annotations

import os
import tempfile
from pathlib import Path

from swbench.errors import InputError


def temporary_prefix(target_name):
    """Prefix of a temporary file for ``target_name`` written by this process."""
    return f".swbench.{os.getpid()}.{target_name}."


def write_atomic(path, write, same=None):
    """Call ``write(temporary_path)``, then rename the temporary file onto ``path``; with
    ``same(temporary_path, path)`` true of an existing ``path``, keep that file instead."""
    path = Path(path)
    if path.is_dir():
        raise InputError(f"cannot write {str(path)!r}: it is a directory, not a file")
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        fd, tmp = tempfile.mkstemp(prefix=temporary_prefix(path.name), suffix=".tmp", dir=path.parent)
        os.close(fd)
        umask = os.umask(0)
        os.umask(umask)
        os.chmod(tmp, 0o666 & ~umask)  # mkstemp's 0600 would make the reports private
    except OSError as exc:
        raise InputError(f"cannot write to {str(path.parent)!r}: {exc.strerror or exc}") from None
    try:
        write(tmp)
        if same is not None and path.is_file() and same(tmp, path):
            Path(tmp).unlink()
        else:
            os.replace(tmp, path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise
    return path


def check_writable(path, what):
    """An InputError, before any work, when ``path`` cannot be written as a file."""
    path = Path(path)
    if path.is_dir():
        raise InputError(f"{what} {str(path)!r} is a directory; name a file")
    folder = path.parent
    while not folder.exists() and folder != folder.parent:
        folder = folder.parent
    if not folder.is_dir():
        raise InputError(f"{what} {str(path)!r}: {str(folder)!r} is not a folder")
    if not os.access(folder, os.W_OK) or (path.exists() and not os.access(path, os.W_OK)):
        raise InputError(f"{what} {str(path)!r} is not writable")


def write_text(path, text):
    return write_atomic(path, lambda tmp: Path(tmp).write_text(text))
