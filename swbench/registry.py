"""Solver plugins: the protocol, discovery through the ``swbench.solvers`` entry points, lookup.

A solver plugin is a class (named by an entry point of the group ``swbench.solvers``) with

- class attributes ``name`` (kebab-case), ``family`` (``"fv"`` or ``"sph"``), ``well_balanced``
  (claimed; the tests check it; an instance may narrow the claim for its parameters, as
  ``sph-wb`` does on jittered particles) and ``Params``, a frozen dataclass of parameters with
  defaults;
- ``__init__(self, params)`` taking a ``Params`` instance;
- ``ghost_layers``: ghost points needed on each side (stencil or kernel support);
- optionally ``dims``, the space dimensions it runs (default ``(1,)``; an instance may narrow it
  for its parameters); in 2D ``bind`` receives a ``swbench.grid.Grid2D`` and the operator works
  on ``h`` and ``q`` with rows ``(qx, qy)``, returning ``dq`` with two rows; ``layout_2d(domain,
  n) -> (x, y, w)`` gives its own points;
- ``bind(grid, g) -> operator`` where the operator has ``max_dt(h, q, z)`` (its stability bound,
  which the runner scales by the CFL number) and ``rhs(h, q, z) -> (dh/dt, dq/dt)`` on arrays that
  carry the ghost layers, returning interior values only;
- optionally ``layout(x_min, x_max, n) -> (x, w)``, its own interior points and volumes (or
  None for the default uniform cell centres); ``depends_on``, the names of the distributions
  whose code it runs beyond its own package (a peer's library): their versions enter the run key;
  a class attribute ``integrator`` (``"euler"`` or ``"ssp-rk2"``) the runner uses unless told
  otherwise; an operator method ``rates_and_max_dt(h, q, z, out=None) -> ((dh, dq), max_dt)``,
  both from one evaluation, the rates written into ``out`` when given (the runner's loop passes
  buffers it owns), which the loop then calls instead of ``rhs`` and ``max_dt``; an operator method ``compiled() -> (kernel, args)`` with a numba kernel
  ``kernel(h, q, z, dh, dq, args) -> max_dt`` for the compiled time loop (the loop calls it as
  a first-class function of C-contiguous float64 arrays and ``args``, a tuple numba can type,
  so it must compile for that signature); or, for a solver
  with its own time integration, an operator method
  ``advance(h, q, z, left, right, t, t_end, max_steps, cfl) -> (t, steps)`` (in place), which
  the runner calls a few steps at a time; such an operator may also have
  ``initial_state(h, q, z, left, right)``, writing into ``h, q`` (in place) the cell values of
  its own discretisation of the initial data (a code on its own mesh), which the runner calls
  before the first step and takes as the run's initial state and mass; ``bind`` and
  ``initial_state`` are timed apart from the steps (``setup_time``, not ``wall_time``: a peer
  that compiles its equations does it there); and ``own_mass()``, the water of its own
  unknowns (particles of fixed mass read onto swbench's points), which the runner then
  takes for the run's mass instead of the sum over the points;
- optionally a solver method ``cannot_run(case) -> reason or None``: a case it cannot run (a
  boundary condition it lacks); the matrix skips the pair with the reason, ``run`` refuses it;
- optionally ``system``, the ``swbench.systems.System`` of its equations (shallow water when it
  does not say); a case of another system is skipped as one of another dimension is. A solver
  of the Euler system (``swbench.systems.EULER_GRAVITY``) has ``bind(grid, setting) ->
  operator`` (``setting``: the case's ``euler_cases.EulerSetting``, its potential, ``gamma`` and
  equilibrium family), an operator with ``rhs(U) -> dU/dt`` and ``max_dt(U)`` on the state's
  rows ``(rho, m, E)`` at the interior points, and closes its walls itself (``ghost_layers = 0``).

Discovery follows xarray's backend plugins: entry points are read once and cached, merged with
solvers registered in-process by ``register``; a duplicate name warns and the first one wins.
"""

from __future__ import annotations

import functools
import warnings
from importlib.metadata import entry_points

from swbench import params
from swbench.errors import InputError

GROUP = "swbench.solvers"
_REQUIRED = ("name", "family", "well_balanced", "Params", "bind")
_registered = {}
#: entry points that failed to load: name -> reason (listed by ``swbench list``)
unavailable = {}
#: solver class -> the name of the distribution whose entry point named it
_entry_point_distributions = {}


def _check_plugin(cls, origin):
    missing = [attr for attr in _REQUIRED if not hasattr(cls, attr)]
    if missing:
        raise InputError(f"solver plugin {origin} lacks {', '.join(missing)}")
    return cls


@functools.lru_cache(maxsize=None)
def _discovered():
    found = {}
    for ep in entry_points(group=GROUP):
        try:
            cls = _check_plugin(ep.load(), ep.value)
        except Exception as exc:  # a broken plugin must not break the harness
            unavailable[ep.name] = f"{type(exc).__name__}: {exc}".splitlines()[0]
            continue
        if cls.name in found:
            warnings.warn(f"solver {cls.name!r} registered twice; keeping {found[cls.name].__module__}", stacklevel=2)
            continue
        found[cls.name] = cls
        if ep.dist is not None:
            _entry_point_distributions[cls] = ep.dist.name
    return found


def entry_point_distribution(cls):
    """The distribution whose entry point named the solver class ``cls``, or None (a class
    registered in-process, or one no entry point has loaded)."""
    return _entry_point_distributions.get(cls)


def register(cls):
    """Register a solver class in this process (for plugins that are not installed)."""
    _check_plugin(cls, repr(cls))
    if cls.name in solvers() and solvers()[cls.name] is not cls:
        warnings.warn(f"solver {cls.name!r} registered twice; the newer one replaces it", stacklevel=2)
    _registered[cls.name] = cls
    return cls


def unregister(name):
    _registered.pop(name, None)


def registered_names():
    """Names registered in this process (``register``), without loading any entry point."""
    return list(_registered)


def solvers():
    """Name -> solver class, entry points first, then in-process registrations."""
    return {**_discovered(), **_registered}


def get_solver_class(name):
    known = solvers()
    if name not in known:
        raise InputError(f"unknown solver {name!r}{params.suggest(name, sorted(known))}")
    return known[name]


def make_solver(name, overrides=None):
    """A solver instance with parameters from ``overrides`` (strings or values), validated."""
    cls = get_solver_class(name)
    instance = params.build(cls.Params, overrides or {}, f"solver {name}")
    return cls(instance)
