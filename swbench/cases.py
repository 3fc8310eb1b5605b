"""The shallow-water test cases, frozen dataclasses holding the physical set-up, and the catalogue
of every named case (the Euler ones are ``swbench.euler_cases``'s).

A case gives its dimension, domain, topography, initial state, boundary conditions, end time and
exact solution (from ``swbench.reference``). Cases are data: ``with_overrides(case, {"h_out": "0.4"})``
gives a new, validated case.

The protocol (``swbench.case.Case``), in ``dim`` dimensions (1 or 2):

- ``dim`` and ``domain``: ``(x_min, x_max)`` in 1D, ``((x_min, x_max), (y_min, y_max))`` in 2D;
- ``topography(*coordinates)``, ``initial(*coordinates) -> (h, q)`` in 1D and ``(h, qx, qy)`` in
  2D, ``exact(*coordinates, t)`` likewise, on arrays of point coordinates (``x``, or ``x, y``);
- ``left``, ``right`` (1D boundary conditions; a 2D case is a basin with walls on every side);
- ``t_end`` / ``duration``, ``steady``, ``at_rest``, ``stop_when_steady``, ``shorelines``.

The cases of the Euler equations with gravity (``swbench.euler_cases.EulerCase``, ``system``
``EULER_GRAVITY``) give ``initial(x)`` and ``exact(x, t)`` as ``(rho, m, E)``, the potential
``phi`` (their background) and ``setting()``, what their solvers need beyond the points.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass, field

import numpy as np

from swbench.reference import bump, bump2d, dambreak, thacker, thacker2d
from swbench import params
from swbench.boundary import InflowDischarge, OutletHeight, Wall
from swbench.case import _POSITIVE, Case
from swbench.errors import InputError
from swbench.euler_cases import EULER_CASES


@dataclass(frozen=True, kw_only=True)
class LakeAtRest(Case):
    """Water at rest over the Goutal–Maurel bump, closed by walls; nothing may move."""

    free_surface: float = field(default=0.5, metadata=_POSITIVE)
    t_end: float = field(default=100.0, metadata=_POSITIVE)

    steady = True
    at_rest = True
    domain = bump.DOMAIN
    feature = ("bump", bump.WIDTH)
    left = right = Wall()

    def topography(self, x):
        return bump.topography(x)

    def initial(self, x):
        return bump.lake_at_rest(x, self.free_surface)

    def exact(self, x, t):
        return bump.lake_at_rest(x, self.free_surface)


@dataclass(frozen=True, kw_only=True)
class BumpFlow(Case):
    """Goutal & Maurel (1997) flow over the bump from water at rest at the outlet height."""

    q_in: float = field(metadata=_POSITIVE)
    h_out: float = field(metadata=_POSITIVE)
    t_end: float = field(default=600.0, metadata=_POSITIVE)

    steady = True
    stop_when_steady = True
    domain = bump.DOMAIN
    feature = ("bump", bump.WIDTH)

    @property
    def depth_scale(self):
        return max(super().depth_scale, self.h_out)

    @property
    def speed_scale(self):
        """The inflow's speed in the outlet depth, the initial depth at the inlet (the bed is 0 there)."""
        return max(super().speed_scale, self.q_in / self.h_out)

    @property
    def left(self):
        return InflowDischarge(self.q_in)

    @property
    def right(self):
        return OutletHeight(self.h_out)

    def topography(self, x):
        return bump.topography(x)

    def initial(self, x):
        return bump.lake_at_rest(x, self.h_out)

    def exact(self, x, t):
        return bump.steady_state(x, self.q_in, self.h_out, self.g)


@dataclass(frozen=True, kw_only=True)
class DamBreak(Case):
    """Dam break on a flat bed closed by walls (waves stay inside until ``t_end``)."""

    length: float = field(default=10.0, metadata=_POSITIVE)
    x_dam: float = field(default=5.0, metadata=_POSITIVE)
    h_left: float = field(default=0.005, metadata=_POSITIVE)
    h_right: float = field(default=0.001, metadata={"minimum": 0.0})
    t_end: float = field(default=6.0, metadata=_POSITIVE)

    left = right = Wall()

    def __post_init__(self):
        if self.h_right > self.h_left:
            raise InputError(f"h_right={self.h_right!r} must not exceed h_left={self.h_left!r}")
        if self.x_dam >= self.length:
            raise InputError(f"x_dam={self.x_dam!r} must lie inside the domain [0, {self.length!r}]")

    @property
    def domain(self):
        return (0.0, self.length)

    def initial(self, x):
        x = np.asarray(x, dtype=float)
        return np.where(x < self.x_dam, self.h_left, self.h_right), np.zeros_like(x)

    def exact(self, x, t):
        if t <= 0:
            return DamBreak.initial(self, x)  # the 1D state, which the 2D dam breaks extend in y
        if self.h_right == 0:
            return dambreak.ritter(x, t, self.h_left, self.x_dam, self.g)
        return dambreak.stoker(x, t, self.h_left, self.h_right, self.x_dam, self.g)

    @property
    def error_times(self):
        return _error_times(self.duration, self.duration / ERROR_SAMPLES_PER_RUN)


#: the shoreline records of an oscillating case: equally spaced times, this many a period
SAMPLES_PER_PERIOD = 24
#: the space-time errors: this many samples a period of an oscillating case, and over the run of
#: a dam break (t = 0, where the error is the sampling of the initial data, is not one of them)
ERROR_SAMPLES_PER_PERIOD = 8
ERROR_SAMPLES_PER_RUN = 8


def _error_times(duration, spacing):
    """``spacing, 2 spacing, ...`` up to ``duration`` (the last at ``duration`` itself)."""
    count = max(1, math.ceil(duration / spacing - 1e-9))
    return np.minimum(np.arange(1, count + 1) * spacing, duration)


def _times_a_period(duration, period):
    """``SAMPLES_PER_PERIOD`` equally spaced times a period, from 0 to the end."""
    count = max(1, math.ceil(SAMPLES_PER_PERIOD * duration / period))
    return np.linspace(0.0, duration, count + 1)


@dataclass(frozen=True, kw_only=True)
class Thacker(Case):
    """Thacker's planar surface oscillating in a parabolic bowl without friction (SWASHES 4.2.1),
    between walls the water never reaches; moving shorelines at both ends of the lake."""

    length: float = field(default=thacker.LENGTH, metadata=_POSITIVE)
    h0: float = field(default=thacker.DEPTH, metadata=_POSITIVE)
    a: float = field(default=thacker.HALF_WIDTH, metadata=_POSITIVE)
    amplitude: float = field(default=0.5 * thacker.HALF_WIDTH, metadata={"minimum": 0.0})
    periods: float = field(default=5.0, metadata=_POSITIVE)  # SWASHES' end time: 5 periods
    t_end: float = field(default=0.0, metadata={"minimum": 0.0})  # 0: ``periods`` periods

    left = right = Wall()

    def __post_init__(self):
        if self.amplitude + self.a > 0.5 * self.length:
            raise InputError(f"amplitude={self.amplitude!r} plus a={self.a!r} must not exceed length/2="
                             f"{0.5 * self.length!r}: the water would reach the walls")

    @property
    def domain(self):
        return (0.0, self.length)

    @property
    def period(self):
        return thacker.period(self.h0, self.a, self.g)

    @property
    def duration(self):
        return self.t_end if self.t_end > 0 else self.periods * self.period

    def topography(self, x):
        return thacker.topography(x, self.length, self.h0, self.a)

    def initial(self, x):
        return self.exact(x, 0.0)

    def exact(self, x, t):
        return thacker.thacker(x, t, self.length, self.h0, self.a, self.amplitude, self.g)

    @property
    def shoreline_times(self):
        return _times_a_period(self.duration, self.period)

    @property
    def error_times(self):
        return _error_times(self.duration, self.period / ERROR_SAMPLES_PER_PERIOD)

    def shorelines(self, t):
        return thacker.shorelines(t, self.length, self.h0, self.a, self.amplitude, self.g)


@dataclass(frozen=True, kw_only=True)
class Case2D(Case):
    """Common fields of the 2D cases: basins closed by walls on every side."""

    dim = 2
    domain = ((0.0, 1.0), (0.0, 1.0))
    left = right = Wall()  # and the two other sides: a 2D case is a closed basin

    def topography(self, x, y):
        return np.zeros_like(np.asarray(x, dtype=float))


@dataclass(frozen=True, kw_only=True)
class LakeAtRest2D(Case2D):
    """Water at rest over a smooth round bump in a square basin (``swbench.reference.bump2d``);
    nothing may move. ``free_surface`` below the crest (0.8 m) leaves it dry."""

    free_surface: float = field(default=1.0, metadata=_POSITIVE)
    t_end: float = field(default=1.0, metadata=_POSITIVE)

    steady = True
    at_rest = True
    domain = bump2d.DOMAIN
    feature = ("bump", bump2d.WIDTH)

    def topography(self, x, y):
        return bump2d.topography(x, y)

    def initial(self, x, y):
        return bump2d.lake_at_rest(x, y, self.free_surface)

    def exact(self, x, y, t):
        return bump2d.lake_at_rest(x, y, self.free_surface)


@dataclass(frozen=True, kw_only=True)
class DamBreak2D(Case2D):
    """Stoker's (wet) or Ritter's (dry) dam break across a square basin, the dam along ``x =
    x_dam``: the flow is invariant in ``y`` and the exact solution is the 1D one."""

    length: float = field(default=10.0, metadata=_POSITIVE)
    x_dam: float = field(default=5.0, metadata=_POSITIVE)
    h_left: float = field(default=0.005, metadata=_POSITIVE)
    h_right: float = field(default=0.001, metadata={"minimum": 0.0})
    t_end: float = field(default=6.0, metadata=_POSITIVE)

    def __post_init__(self):
        DamBreak.__post_init__(self)

    @property
    def domain(self):
        return ((0.0, self.length), (0.0, self.length))

    def initial(self, x, y):
        h, q = DamBreak.initial(self, x)
        return h, q, np.zeros_like(h)

    def exact(self, x, y, t):
        h, q = DamBreak.exact(self, x, t)
        return h, q, np.zeros_like(h)

    @property
    def error_times(self):
        return DamBreak.error_times.fget(self)


@dataclass(frozen=True, kw_only=True)
class DamBreakRotated2D(Case2D):
    """Stoker's dam break along the square basin's diagonal ``x + y = L``, at 45 degrees to the
    lattice: across the dam (``n = (1, 1) / sqrt(2)``, ``s = (x + y - L) / sqrt(2)``) the exact
    solution is the 1D one, ``(h, q_s)(s, t)`` with ``qx = qy = q_s / sqrt(2)``, wherever the walls
    have not disturbed it.

    The window (ours): a wall at 45 degrees to the flow turns it, so it disturbs the 1D solution
    wherever a wave has reached it. The dam meets the walls at the corners ``C = (0, L)`` and
    ``(L, 0)``; along each wall from ``C`` the waves (the fan's head, ``c_L``, on the deep side,
    the shock on the shallow side, both at most ``s_max``, ``dambreak.largest_speed``) reach
    the distance ``sqrt(2) v tau`` by the time ``tau`` (the wall cuts the fronts at 45 degrees).
    A disturbance from there travels at most ``s_max`` (the characteristic cone's ``|u| + c``),
    so by the time ``t`` every disturbed point lies within ``s_max (t - tau) + sqrt(2) v tau <=
    sqrt(2) s_max t`` of ``C``. The exact solution is known outside the two discs of radius
    ``2 s_max t`` about the corners (``sqrt(2)`` with a margin for the disturbed flow's own
    speeds) and ``exact`` is NaN inside them: the errors are taken where it is known
    (``RunResult.known``). The other two corners stay at rest while the waves are short of
    them (``__post_init__``)."""

    length: float = field(default=10.0, metadata=_POSITIVE)
    h_left: float = field(default=0.005, metadata=_POSITIVE)
    h_right: float = field(default=0.001, metadata=_POSITIVE)
    t_end: float = field(default=6.0, metadata=_POSITIVE)

    def __post_init__(self):
        if self.h_right > self.h_left:
            raise InputError(f"h_right={self.h_right!r} must not exceed h_left={self.h_left!r}")
        # every wave is slower than 2 c_L (u_m + c_m = 2 c_L - c_m): a bound without Stoker's root
        reach = 2.0 * math.sqrt(self.g * self.h_left) * self.t_end
        if reach >= self.length / math.sqrt(2.0):
            raise InputError(f"t_end={self.t_end!r}: the waves (up to 2 sqrt(g h_left) fast) may reach the far corners "
                             f"of the basin (length {self.length!r}) before it; the 1D solution would not hold there")

    @property
    def domain(self):
        return ((0.0, self.length), (0.0, self.length))

    def across(self, x, y):
        """The signed distance ``s`` from the dam, positive on the shallow side."""
        return (np.asarray(x, dtype=float) + np.asarray(y, dtype=float) - self.length) / math.sqrt(2.0)

    def window_radius(self, t):
        """The radius about the corners (0, L) and (L, 0) within which the walls may have
        disturbed the 1D solution by the time ``t`` (class docstring)."""
        return 2.0 * dambreak.largest_speed(self.h_left, self.h_right, self.g) * t

    def initial(self, x, y):
        h = np.where(self.across(x, y) < 0, self.h_left, self.h_right)
        return h, np.zeros_like(h), np.zeros_like(h)

    def exact(self, x, y, t):
        if t <= 0:
            return self.initial(x, y)
        x, y = np.asarray(x, dtype=float), np.asarray(y, dtype=float)
        h, q = dambreak.stoker(self.across(x, y), t, self.h_left, self.h_right, 0.0, self.g)
        radius = self.window_radius(t)
        disturbed = (np.hypot(x, y - self.length) < radius) | (np.hypot(x - self.length, y) < radius)
        h, q = np.where(disturbed, np.nan, h), np.where(disturbed, np.nan, q / math.sqrt(2.0))
        return h, q, q.copy()

    @property
    def error_times(self):
        return DamBreak.error_times.fget(self)


@dataclass(frozen=True, kw_only=True)
class _Paraboloid2D(Case2D):
    """Common fields of Thacker's two solutions in the paraboloid bowl ``Z = h0 r^2 / a^2``."""

    length: float = field(default=thacker2d.LENGTH, metadata=_POSITIVE)
    h0: float = field(default=thacker2d.DEPTH, metadata=_POSITIVE)
    a: float = field(default=thacker2d.HALF_WIDTH, metadata=_POSITIVE)
    periods: float = field(default=1.0, metadata=_POSITIVE)
    t_end: float = field(default=0.0, metadata={"minimum": 0.0})  # 0: ``periods`` periods

    @property
    def domain(self):
        return ((0.0, self.length), (0.0, self.length))

    @property
    def duration(self):
        return self.t_end if self.t_end > 0 else self.periods * self.period

    def topography(self, x, y):
        return thacker2d.topography(x, y, self.length, self.length, self.h0, self.a)

    @property
    def shoreline_times(self):
        return _times_a_period(self.duration, self.period)

    @property
    def error_times(self):
        return _error_times(self.duration, self.period / ERROR_SAMPLES_PER_PERIOD)

    def initial(self, x, y):
        return self.exact(x, y, 0.0)


@dataclass(frozen=True, kw_only=True)
class Thacker2D(_Paraboloid2D):
    """Thacker's radially symmetric paraboloid (SWASHES 2D oscillation case 1): the water's free
    surface, a paraboloid, breathes in the bowl with a circular moving shoreline."""

    r0: float = field(default=thacker2d.RADIUS, metadata=_POSITIVE)

    def __post_init__(self):
        radius = thacker2d.largest_radius(self.a, self.r0)
        if radius > 0.5 * self.length:
            raise InputError(f"r0={self.r0!r} with a={self.a!r} gives a largest shoreline radius {radius:.4g} beyond "
                             f"length/2={0.5 * self.length!r}: the water would reach the walls")

    @property
    def period(self):
        return thacker2d.period(self.h0, self.a, self.g)

    def exact(self, x, y, t):
        return thacker2d.radial(x, y, t, self.length, self.length, self.h0, self.a, self.r0, self.g)

    def shorelines(self, t):
        return thacker2d.radial_shoreline(t, self.length, self.length, self.h0, self.a, self.r0, self.g)


@dataclass(frozen=True, kw_only=True)
class ThackerPlanar2D(_Paraboloid2D):
    """Thacker's planar surface in the paraboloid (SWASHES 2D oscillation case 2): a disc of water
    with a plane surface circling the bowl, its shoreline a moving circle."""

    eta: float = field(default=thacker2d.PLANAR_AMPLITUDE, metadata={"minimum": 0.0})

    def __post_init__(self):
        if self.eta + self.a > 0.5 * self.length:
            raise InputError(f"eta={self.eta!r} plus a={self.a!r} exceeds length/2={0.5 * self.length!r}: "
                             "the water would reach the walls")

    @property
    def period(self):
        return 2.0 * math.pi / thacker2d.planar_frequency(self.h0, self.a, self.g)

    def exact(self, x, y, t):
        return thacker2d.planar(x, y, t, self.length, self.length, self.h0, self.a, self.eta, self.g)

    def shorelines(self, t):
        return thacker2d.planar_shoreline(t, self.length, self.length, self.h0, self.a, self.eta, self.g)


CATALOGUE = {
    case.name: case
    for case in (
        LakeAtRest(name="lake-at-rest", free_surface=0.5),
        LakeAtRest(name="lake-at-rest-emerged", free_surface=0.1),
        DamBreak(name="dam-break-wet", h_right=0.001),
        DamBreak(name="dam-break-dry", h_right=0.0),
        BumpFlow(name="bump-sf", q_in=4.42, h_out=2.0),
        BumpFlow(name="bump-tf", q_in=1.53, h_out=0.66),
        BumpFlow(name="bump-tfs", q_in=0.18, h_out=0.33),
        Thacker(name="thacker"),
        LakeAtRest2D(name="lake-at-rest-2d", free_surface=1.0),
        LakeAtRest2D(name="lake-at-rest-2d-emerged", free_surface=0.5),
        DamBreak2D(name="dam-break-wet-2d", h_right=0.001),
        DamBreakRotated2D(name="dam-break-wet-2d-rotated"),
        Thacker2D(name="thacker-2d"),
        ThackerPlanar2D(name="thacker-planar-2d"),
        *EULER_CASES,
    )
}


def get_case(name):
    try:
        return CATALOGUE[name]
    except KeyError:
        raise InputError(f"unknown case {name!r}{params.suggest(name, CATALOGUE)}") from None


def with_overrides(case, overrides):
    """A new case with parameters from ``overrides`` (strings or values), validated."""
    if not overrides:
        return case
    fields = {f.name for f in dataclasses.fields(case) if not f.metadata.get("fixed")}
    unknown = [k for k in overrides if k not in fields]
    if unknown:
        raise InputError(
            f"unknown case parameter {unknown[0]!r} for {case.name}{params.suggest(unknown[0], sorted(fields))}"
        )
    hints = {f.name: f for f in dataclasses.fields(case)}
    changes = {}
    for key, raw in overrides.items():
        value = params.convert(raw, type(getattr(case, key)), f"case parameter {key}")
        params.check_field(hints[key], value, f"case parameter {key}")
        changes[key] = value
    return dataclasses.replace(case, **changes)
