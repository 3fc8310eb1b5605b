"""A matrix's output folder is the program's own: a lock, temporaries it can recognise, and a
manifest of what it wrote, so that it deletes only what it created and the folder always shows
one matrix.

- ``lock(folder)`` takes an exclusive ``fcntl`` lock on ``folder/.swbench.lock`` (the file holds
  the holder's pid); a second matrix into the same folder gets an ``InputError`` at once naming
  that pid. The lock dies with its process, so a killed matrix leaves no stale lock.
- Temporary files are named ``.swbench.<pid>.<target>.<random>.tmp`` (``temporary_prefix``);
  ``remove_stale_temporaries`` deletes only such files whose writer is no longer alive.
- ``MANIFEST`` lists the outputs of the last matrix written here; ``replace_outputs`` removes the
  ones the new matrix did not write again (an old figure beside a new results file would show
  two matrices as one).
"""

from __future__ import annotations

import errno
import fcntl
import json
import os
import re
from pathlib import Path

from swbench.errors import InputError

LOCK = ".swbench.lock"
MANIFEST = ".swbench-manifest.json"
_TEMPORARY = re.compile(r"^\.swbench\.(\d+)\..*\.tmp$")


def temporary_prefix(target_name):
    """Prefix of a temporary file for ``target_name`` written by this process."""
    return f".swbench.{os.getpid()}.{target_name}."


def _alive(pid):
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:  # someone else's live process
        return True
    return True


def remove_stale_temporaries(folder):
    """Delete temporaries of this program whose writer died (a killed run); nothing else."""
    removed = []
    for sub in (folder, folder / ".cache", folder / "figures"):
        if not sub.is_dir():
            continue
        for path in sub.iterdir():
            match = _TEMPORARY.match(path.name)
            if match and int(match.group(1)) != os.getpid() and not _alive(int(match.group(1))):
                path.unlink(missing_ok=True)
                removed.append(path)
    return removed


class FolderLock:
    """An exclusive lock on an output folder, held until ``release`` or the process ends."""

    def __init__(self, folder):
        self.path = Path(folder) / LOCK
        self.handle = None

    def acquire(self):
        handle = open(self.path, "a+")
        try:
            fcntl.flock(handle, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except OSError as exc:
            if exc.errno not in (errno.EAGAIN, errno.EACCES):
                handle.close()
                raise
            handle.seek(0)
            holder = handle.read().strip() or "unknown"
            handle.close()
            raise InputError(f"output folder {str(self.path.parent)!r} is in use by another swbench matrix "
                             f"(pid {holder}); wait for it or choose another --out") from None
        handle.seek(0)
        handle.truncate()
        handle.write(f"{os.getpid()}\n")
        handle.flush()
        self.handle = handle
        return self

    def release(self):
        if self.handle is not None:
            fcntl.flock(self.handle, fcntl.LOCK_UN)
            self.handle.close()
            self.handle = None

    def __enter__(self):
        return self.acquire()

    def __exit__(self, *exc):
        self.release()


def _manifest(folder):
    try:
        names = json.loads((folder / MANIFEST).read_text())
    except (OSError, ValueError):
        return []
    return [n for n in names if isinstance(n, str)] if isinstance(names, list) else []


def replace_outputs(folder, written):
    """Record ``written`` (paths inside ``folder``) as this folder's outputs and remove the
    earlier matrix's outputs that are not among them. Returns the removed paths."""
    from swbench.results import write_text

    folder = Path(folder).resolve()
    now = sorted({str(Path(p).resolve().relative_to(folder)) for p in written})
    removed = []
    for name in _manifest(folder):
        if name in now or Path(name).is_absolute() or ".." in Path(name).parts:
            continue
        path = folder / name
        if path.is_file():
            path.unlink()
            removed.append(path)
    write_text(folder / MANIFEST, json.dumps(now, indent=1) + "\n")
    return removed
