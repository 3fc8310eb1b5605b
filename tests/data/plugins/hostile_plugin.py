"""A solver plugin that misbehaves on request (``mode``), for the tests of what a run may do to
the harness: exit, die, hang, raise swbench's own errors, return rates of a wrong shape."""

import os
import signal
import sys
import time
from dataclasses import dataclass

import numpy as np

from swbench.errors import InputError

#: the discharge's rate of change in mode "ok" (0: the lake stays at rest); a module constant, for
#: the test that a plugin's fingerprint covers its module's code beyond the class
DRIFT = 0.0


@dataclass(frozen=True)
class HostileParams:
    mode: str = "ok"
    # seconds each rhs sleeps in mode "slow"
    pause: float = 0.02


class Hostile:
    name = "hostile"
    family = "fv"
    well_balanced = True
    Params = HostileParams
    ghost_layers = 1

    def __init__(self, params):
        self.params = params

    def bind(self, grid, g):
        return self

    def max_dt(self, h, q, z):
        if self.params.mode == "bad-dt":
            return np.array([0.1, 0.2])
        return 0.1

    def rhs(self, h, q, z):
        mode = self.params.mode
        inner = slice(1, h.size - 1)
        if mode == "exit7":
            os._exit(7)
        if mode == "sysexit":
            sys.exit(3)
        if mode == "input-error":
            raise InputError("raised inside rhs")
        if mode == "sleep":
            time.sleep(1000)
        if mode == "stuck":  # a wait the run's alarm cannot end: only killing the process can
            signal.pthread_sigmask(signal.SIG_BLOCK, {signal.SIGALRM})
            time.sleep(1000)
        if mode == "slow":
            time.sleep(self.params.pause)
        if mode == "drain":  # a negative depth after the first step: diverged, its state still finite
            return np.full_like(h[inner], -1e3), np.zeros_like(q[inner])
        if mode == "shape":
            return np.zeros(1), np.zeros(1)
        if mode == "int-rates":
            return np.zeros(h[inner].size, dtype=int), np.zeros(q[inner].size, dtype=int)
        return np.zeros_like(h[inner]), np.full_like(q[inner], DRIFT)
