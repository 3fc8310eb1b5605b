"""A matrix's output folder is the program's own: a lock, temporaries it can recognise, and a
manifest of what it wrote, so that it deletes only what it created and the folder always shows
one matrix.

- ``lock(folder)`` takes an exclusive ``fcntl`` lock on ``folder/.swbench.lock`` (the file holds
  the holder's pid; opened without following links, and only a regular file); a second matrix into the same folder gets an ``InputError`` at once naming
  that pid. The lock dies with its process, so a killed matrix leaves no stale lock.
- Temporary files are named ``.swbench.<pid>.<target>.<random>.tmp`` (``swbench.files.temporary_prefix``);
  ``remove_stale_temporaries`` deletes only such files whose writer is no longer alive.
- ``MANIFEST`` lists the outputs of the last matrix written here; ``replace_outputs`` removes the
  ones the new matrix did not write again (an old figure beside a new results file would show
  two matrices as one): regular files whose real path is the entry inside the real folder, no
  link followed out of it.
"""

from __future__ import annotations

import contextlib
import errno
import fcntl
import json
import os
import re
import stat
from pathlib import Path

from swbench.errors import InputError
from swbench.files import temporary_prefix, write_text

LOCK = ".swbench.lock"
MANIFEST = ".swbench-manifest.json"
_TEMPORARY = re.compile(r"^\.swbench\.(\d+)\..*\.tmp$")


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


def _open_lock_file(path):
    """The lock file opened for reading and writing without following a link (``O_NOFOLLOW``): a
    link planted in its place would have the pid written into its target. Anything but a regular
    file, or a file that cannot be opened, is an ``InputError`` naming it."""
    try:
        fd = os.open(path, os.O_RDWR | os.O_CREAT | os.O_NOFOLLOW | os.O_CLOEXEC | getattr(os, "O_NONBLOCK", 0), 0o644)
    except OSError as exc:
        why = "is a symbolic link" if exc.errno == errno.ELOOP else (exc.strerror or str(exc)).lower()
        raise InputError(f"output folder's lock {str(path)!r} {why}: remove it or choose another --out") from None
    if not stat.S_ISREG(os.fstat(fd).st_mode):
        os.close(fd)
        raise InputError(f"output folder's lock {str(path)!r} is not a regular file: remove it or choose another --out")
    return os.fdopen(fd, "r+")


class FolderLock:
    """An exclusive lock on an output folder, held until ``release`` or the process ends."""

    def __init__(self, folder):
        self.path = Path(folder) / LOCK
        self.handle = None

    def acquire(self):
        handle = _open_lock_file(self.path)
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
    folder = Path(folder).resolve()
    now = sorted({str(Path(p).resolve().relative_to(folder)) for p in written})
    removed = []
    for name in _manifest(folder):
        if name in now:
            continue
        path = _own_file(folder, name)
        if path is not None:
            path.unlink()
            removed.append(path)
    write_text(folder / MANIFEST, json.dumps(now, indent=1) + "\n")
    return removed


def _own_file(folder, name):
    """The manifest entry ``name`` as a path to delete: only a regular file (not a link) whose
    real path, every link on the way resolved, is inside the real ``folder`` and is the entry
    itself (an entry ``lnk/v.txt`` with ``lnk`` a link to another folder is not the folder's);
    else None."""
    relative = Path(name)
    if relative.is_absolute() or ".." in relative.parts or not relative.parts:
        return None
    path = folder / relative
    try:
        real = path.resolve(strict=True)
        mode = os.lstat(path).st_mode
    except (OSError, RuntimeError):
        return None
    if real != path or not real.is_relative_to(folder) or not stat.S_ISREG(mode):
        return None
    return path


def _add_outputs(folder, written):
    """Add ``written`` to the folder's manifest, removing nothing (a report drawn again from the
    folder's results belongs with them)."""
    folder = Path(folder).resolve()
    now = sorted(set(_manifest(folder)) | {str(Path(p).resolve().relative_to(folder)) for p in written})
    write_text(folder / MANIFEST, json.dumps(now, indent=1) + "\n")
    return []


def probe(folder, files=(), folders=()):
    """Check before any work that ``folder`` can take what will be written: it is (or can be
    made) a writable folder; each name of ``files`` is absent or a regular file; each of
    ``folders`` is absent or a writable folder. An ``InputError`` naming the path otherwise (the
    runs' results were computed and then lost when a results file turned out to be a folder)."""
    folder = Path(folder)
    if folder.exists() and not folder.is_dir():
        raise InputError(f"output folder {str(folder)!r} exists and is not a folder")
    try:
        folder.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise InputError(f"cannot make output folder {str(folder)!r}: {exc.strerror or exc}") from None
    for name in (LOCK, MANIFEST, *files):
        path = folder / name
        if os.path.lexists(path) and not stat.S_ISREG(os.lstat(path).st_mode):
            raise InputError(f"{str(path)!r} is in the way: it is not a regular file (swbench writes a file there)")
    for place in (folder, *(folder / name for name in folders)):
        if os.path.lexists(place) and not place.is_dir():
            raise InputError(f"{str(place)!r} is in the way: it is not a folder (swbench writes a folder there)")
        if not place.is_dir():
            continue
        test = place / f"{temporary_prefix('probe')}write-test.tmp"
        try:
            test.write_text("")
            test.unlink()
        except OSError as exc:
            raise InputError(f"cannot write to {str(place)!r}: {exc.strerror or exc}") from None


class Writing:
    """What one writer of a folder wrote (``writing``): ``record(paths)``, then ``removed``."""

    def __init__(self):
        self.paths, self.removed = [], []

    def record(self, paths):
        self.paths += list(paths)
        return paths


@contextlib.contextmanager
def writing(folder, files=(), folders=(), replace=True):
    """The one way into an output folder, for every writer (a matrix from the command line or
    the API, a report drawn again): ``probe``, the lock, stale temporaries removed; on leaving
    without an exception the manifest lists what was ``record``-ed and, with ``replace`` (a new
    matrix), the earlier outputs not written again are removed, else (a report) are kept."""
    folder = Path(folder)
    probe(folder, files, folders)
    with FolderLock(folder):
        remove_stale_temporaries(folder)
        done = Writing()
        yield done
        done.removed = replace_outputs(folder, done.paths) if replace else _add_outputs(folder, done.paths)
