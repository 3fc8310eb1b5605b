"""Worker processes that the parent watches: a matrix's runs each in a worker, so that what a
solver does to its process (exits, dies, hangs past its wall-clock limit) ends that run alone.

``WorkerPool(jobs)`` forks ``jobs`` workers (fork: they inherit solvers registered in-process);
``pool.map(calls, on_result, on_lost, time_limit)`` sends each ``(function, argument)`` to an idle
worker and waits on every busy worker's pipe and process at once:

- a result is handed to ``on_result(index, value)`` as it arrives (the matrix caches it then, so
  an interrupted matrix keeps every run that finished);
- a worker that dies (``os._exit``, a signal, the OOM killer) or passes the call's
  ``time_limit(argument)`` (seconds, None for none) is killed if need be and replaced, and
  ``on_lost(index, status, message)`` records that call as failed; the others go on;
- an exception the function raised is re-raised in the parent (a harness error, not a run's);
- on leaving the pool (normally, by an exception, or Ctrl-C: workers ignore SIGINT, the parent
  takes it) every worker still running is killed at once.

Workers die with the parent even when it is killed by SIGKILL (``die_with_parent``), as do the
figure workers of ``swbench.report``.
"""

from __future__ import annotations

import ctypes
import multiprocessing
import os
import signal
import time
from multiprocessing.connection import wait

from swbench.status import ERROR, TIMEOUT

_PR_SET_PDEATHSIG = 1  # linux/prctl.h
#: seconds a worker is given to exit after the pool closes before it is killed
_EXIT_WAIT = 2.0


def die_with_parent(parent):
    """In a worker: the kernel kills this process when the process ``parent`` dies, even by
    SIGKILL (``prctl(PR_SET_PDEATHSIG)``, Linux); elsewhere workers end when their pipe closes."""
    try:
        ctypes.CDLL(None, use_errno=True).prctl(_PR_SET_PDEATHSIG, signal.SIGKILL)
    except (OSError, AttributeError):  # pragma: no cover - not Linux
        pass
    if os.getppid() != parent:  # the parent died before the call took effect
        os._exit(1)


def _serve(connection, parent):
    die_with_parent(parent)
    signal.signal(signal.SIGINT, signal.SIG_IGN)  # Ctrl-C is the parent's to handle
    while True:
        try:
            task = connection.recv()
        except (EOFError, OSError):
            return
        if task is None:
            return
        function, argument = task
        try:
            reply = ("done", function(argument))
        except BaseException as exc:  # noqa: BLE001 - handed to the parent, which decides
            reply = ("raised", exc)
        try:
            connection.send(reply)
        except Exception as exc:  # noqa: BLE001 - an unpicklable result or exception
            connection.send(("raised", RuntimeError(f"a worker's reply could not be sent: {type(exc).__name__}: {exc}")))


class _Worker:
    def __init__(self, context):
        ours, theirs = context.Pipe()
        self.process = context.Process(target=_serve, args=(theirs, os.getpid()), daemon=True)
        self.process.start()
        theirs.close()
        self.connection = ours
        self.index = None  # the call it is running
        self.deadline = None
        self.limit = None

    def kill(self):
        self.process.kill()
        self.process.join()
        self.connection.close()


def _death(exitcode):
    if exitcode is not None and exitcode < 0:
        try:
            return f"killed by signal {signal.Signals(-exitcode).name}"
        except ValueError:
            return f"killed by signal {-exitcode}"
    return f"exit code {exitcode}"


class WorkerPool:
    """``jobs`` watched worker processes (module docstring); a context manager."""

    def __init__(self, jobs):
        self._context = multiprocessing.get_context("fork")
        self._workers = [_Worker(self._context) for _ in range(max(1, int(jobs)))]

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close(kill=exc[0] is not None)

    def close(self, kill=False):
        """Stop every worker: at once when ``kill`` (or when it is still running a call), else
        after asking it to exit."""
        for worker in self._workers:
            if kill or worker.index is not None:
                worker.process.kill()
            else:
                try:
                    worker.connection.send(None)
                except OSError:
                    worker.process.kill()
        for worker in self._workers:
            worker.process.join(_EXIT_WAIT)
            if worker.process.is_alive():  # pragma: no cover - a worker that ignored its pipe
                worker.process.kill()
                worker.process.join()
            worker.connection.close()
        self._workers = []

    def _replace(self, worker):
        worker.kill()
        self._workers[self._workers.index(worker)] = _Worker(self._context)

    def map(self, calls, on_result, on_lost, time_limit=None):
        """Run every ``(function, argument)`` of ``calls`` (module docstring)."""
        pending = list(enumerate(calls))[::-1]
        while True:
            for worker in self._workers:
                if worker.index is None and pending:
                    index, (function, argument) = pending.pop()
                    worker.connection.send((function, argument))
                    worker.index = index
                    worker.limit = time_limit(argument) if time_limit else None
                    worker.deadline = time.monotonic() + worker.limit if worker.limit else None
            busy = [w for w in self._workers if w.index is not None]
            if not busy:
                return
            deadlines = [w.deadline for w in busy if w.deadline is not None]
            timeout = max(0.0, min(deadlines) - time.monotonic()) if deadlines else None
            wait([w.connection for w in busy] + [w.process.sentinel for w in busy], timeout)
            for worker in busy:
                self._collect(worker, on_result, on_lost)

    def _collect(self, worker, on_result, on_lost):
        index = worker.index
        reply, closed = None, False
        if worker.connection.poll():
            try:
                reply = worker.connection.recv()
            except (EOFError, OSError):  # the worker's end closed: it is dying
                closed = True
                worker.process.join(_EXIT_WAIT)
        if reply is not None:
            worker.index = None
            kind, value = reply
            if kind == "raised":
                raise value
            on_result(index, value)
        elif closed or not worker.process.is_alive():
            worker.process.kill()
            worker.process.join()
            message = f"the run's worker process died ({_death(worker.process.exitcode)})"
            worker.index = None
            self._replace(worker)
            on_lost(index, ERROR, message)
        elif worker.deadline is not None and time.monotonic() >= worker.deadline:
            worker.index = None
            self._replace(worker)
            on_lost(index, TIMEOUT, f"still running {worker.limit:g} s after it began: its worker process was killed")
