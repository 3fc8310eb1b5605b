"""Test cases: frozen dataclasses holding the physical set-up, and the catalogue of named cases.

A case gives its dimension, domain, topography, initial state, boundary conditions, end time and
exact solution (from ``swbench.reference``). Cases are data: ``with_overrides(case, {"h_out": "0.4"})``
gives a new, validated case.

The protocol, in ``dim`` dimensions (1 or 2):

- ``dim`` and ``domain``: ``(x_min, x_max)`` in 1D, ``((x_min, x_max), (y_min, y_max))`` in 2D;
- ``topography(*coordinates)``, ``initial(*coordinates) -> (h, q)`` in 1D and ``(h, qx, qy)`` in
  2D, ``exact(*coordinates, t)`` likewise, on arrays of point coordinates (``x``, or ``x, y``);
- ``left``, ``right`` (1D boundary conditions; a 2D case is a basin with walls on every side);
- ``t_end`` / ``duration``, ``steady``, ``at_rest``, ``stop_when_steady``, ``shorelines``.

The cases of the Euler equations with gravity (``EulerCase``, ``system`` ``EULER_GRAVITY``) give
``initial(x)`` and ``exact(x, t)`` as ``(rho, m, E)``, the potential ``phi`` (their background)
and ``setting()``, what their solvers need beyond the points (``EulerSetting``).
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass, field

import numpy as np

from swbench.reference import bump, bump2d, dambreak, euler, euler_fine, thacker, thacker2d
from swbench import GRAVITY, params
from swbench.boundary import InflowDischarge, OutletHeight, Wall
from swbench.errors import InputError
from swbench.systems import EULER_GRAVITY, SHALLOW_WATER

_POSITIVE = {"exclusive_minimum": 0.0}


#: the fewest points across a case's smallest feature for a run of it to be evidence: three
#: sample a bump's rise, crest and fall, one more puts a crest between two slopes, so that a
#: scheme's imbalance or error on it can show (with one or two a bump is a step or a spike, and
#: on the coarsest grids none: ``--n 3`` puts no point on the Goutal–Maurel bump, so every
#: scheme keeps the lake at rest)
POINTS_ACROSS_FEATURE = 4


@dataclass(frozen=True, kw_only=True)
class Case:
    """Common fields; subclasses define the physics."""

    name: str = field(metadata={"fixed": True})
    g: float = field(default=GRAVITY, metadata=_POSITIVE)
    t_end: float = field(default=1.0, metadata=_POSITIVE)

    #: stop when the flow is steady (the runner's residual test)
    steady = False
    #: the exact solution is water at rest (the well-balance residual max|q| applies)
    at_rest = False
    #: stop the run once that steady state is reached (a lake at rest runs to ``t_end`` instead:
    #: the point is to watch it stay at rest)
    stop_when_steady = False
    #: space dimensions: the points are ``x`` (1) or ``(x, y)`` (2)
    dim = 1
    #: the system of equations (``swbench.systems``): its variables are the state's
    system = SHALLOW_WATER
    #: (x_min, x_max); every subclass sets it, as a class attribute or a property
    domain = (0.0, 1.0)

    def topography(self, x):
        return np.zeros_like(np.asarray(x, dtype=float))

    def background(self, *coordinates):
        """The system's field beside the state (``System.background``): the bed."""
        return self.topography(*coordinates)

    @property
    def feature(self):
        """``(name, length)`` of the smallest feature a grid must resolve (a bump's width, the
        wet region of a basin), or None: a Riemann problem has none, every ``n`` resolves its data."""
        if self.shorelines is None or self.shoreline_times is None:
            return None
        times = np.linspace(0.0, self.period, 65)
        if self.dim == 1:
            width = min(right - left for left, right in (self.shorelines(t) for t in times))
        else:
            width = 2.0 * min(self.shorelines(t)[2] for t in times)
        return "wet region", float(width)

    @property
    def _extent(self):
        """The domain's length (its shorter side in 2D)."""
        return self.domain[1] - self.domain[0] if self.dim == 1 else min(b - a for a, b in self.domain)

    def resolving_n(self):
        """The smallest ``n`` (per side in 2D) putting ``POINTS_ACROSS_FEATURE`` points across
        ``feature``: ``n >= P L / l`` for a feature of length ``l`` in a domain of side ``L``."""
        if self.feature is None:
            return 1
        return math.ceil(POINTS_ACROSS_FEATURE * self._extent / self.feature[1] - 1e-9)

    def check_resolution(self, n, what):
        """An InputError naming ``n`` when it puts fewer than ``POINTS_ACROSS_FEATURE`` points
        across the case's feature: such a run is no evidence, and it could look like it is."""
        least = self.resolving_n()
        if n < least:
            name, length = self.feature
            raise InputError(f"{what}: n={n} puts {n * length / self._extent:.2g} points across {self.name}'s "
                             f"{name} ({length:.3g} m of {self._extent:.3g} m); it needs n >= {least} for "
                             f"{POINTS_ACROSS_FEATURE} points across it")

    @property
    def closed(self):
        """True when no mass crosses the boundaries (both are walls)."""
        return self.left.closed and self.right.closed

    @property
    def duration(self):
        """The simulated time a run covers (``t_end``; a case may derive it from its data)."""
        return self.t_end

    #: the case's moving shorelines: ``shorelines(t) -> (x_left, x_right)`` in 1D, the circle
    #: ``(x_centre, y_centre, radius)`` in 2D (``metrics.shorelines``), or None
    shorelines = None

    @property
    def wet_threshold(self):
        """The depth above which a point is wet for the shoreline metrics: 1e-3 ``H``."""
        return 1e-3 * self.depth_scale

    @property
    def shoreline_times(self):
        """Simulated times at which the runner records the shorelines (None: no trajectory)."""
        return None

    @property
    def error_times(self):
        """Simulated times at which the runner measures the errors during the run, for the
        space-time errors (None: a case judged at its end only, a steady one)."""
        return None

    def _sample_points(self):
        """The coordinates of a fine lattice over the domain (2001 points in 1D, 401^2 in 2D), on
        which the case's data are sampled for its scales."""
        if self.dim == 2:
            (x0, x1), (y0, y1) = self.domain
            x, y = np.meshgrid(np.linspace(x0, x1, 401), np.linspace(y0, y1, 401))
            return x.ravel(), y.ravel()
        return (np.linspace(*self.domain, 2001),)

    @property
    def depth_scale(self):
        """``H``: the largest depth in the case's data (its initial state; subclasses add
        boundary values)."""
        return float(np.max(self.initial(*self._sample_points())[0]))

    @property
    def bed_relief(self):
        """``dZ``: the height between the highest and the lowest bed of the domain."""
        z = self.topography(*self._sample_points())
        return float(np.max(z) - np.min(z))

    @property
    def speed_scale(self):
        """``U0``: the largest speed ``|q| / h`` of the initial state where it is wet (above
        ``wet_threshold``); subclasses add boundary values."""
        state = self.initial(*self._sample_points())
        h, length = state[0], np.sqrt(sum(np.square(component) for component in state[1:]))
        wet = h > self.wet_threshold
        return float(np.max(length[wet] / h[wet])) if np.any(wet) else 0.0

    @property
    def discharge_scale(self):
        """``sqrt(g H^3)``, the discharge of a critical flow of depth ``H``: the runner's steady
        residual is ``max|dq/dt| / max(max|q|, sqrt(g H^3))``, which means something where
        ``q`` is ~0 (a lake at rest) and is the usual relative residual in a flow."""
        return math.sqrt(self.g * self.depth_scale**3)

    @property
    def implausible_depth(self):
        """A depth no solution of the case can reach: 100 ``H``. A state beyond it has diverged."""
        return 100.0 * self.depth_scale

    @property
    def implausible_discharge(self):
        """``sqrt(g (100 H)^3)``, the critical discharge at the implausible depth."""
        return math.sqrt(self.g * self.implausible_depth**3)

    @property
    def implausible_speed(self):
        """``10 (U0 + sqrt(g (H + dZ)))``: a speed no solution of the case can reach where water
        stands deeper than ``wet_threshold``.

        Derivation (ours): over a flat bed ``u -+ 2 sqrt(g h)`` are the Riemann invariants, so a
        flow from states of depth at most ``H`` and speed at most ``U0`` stays below
        ``U0 + 2 sqrt(g H)`` (the fastest front, Ritter's, runs at ``2 sqrt(g h0)``); running down
        a bed of relief ``dZ`` adds at most ``sqrt(2 g dZ)`` (energy; a bore only dissipates it).
        By Cauchy-Schwarz ``2 sqrt(g H) + sqrt(2 g dZ) <= sqrt(6) sqrt(g (H + dZ))``, so every
        physical speed is below ``U0 + 2.45 sqrt(g (H + dZ))``; the factor 10 leaves a margin of 4
        for a scheme's overshoot at a front. A film a few ulps deep may carry any ``q / h`` (it
        holds no water to speak of: ``metrics.dry_films`` measures it), so the bound applies where
        the depth exceeds the case's wet threshold."""
        return 10.0 * (self.speed_scale + math.sqrt(self.g * (self.depth_scale + self.bed_relief)))

    def parameters(self):
        """Every overridable parameter, for listings and provenance."""
        return {k: v for k, v in params.as_dict(self).items() if k != "name"}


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


#: the potentials of the Euler cases: ``phi = g x`` and a non-linear one, ``phi = -g cos(2 pi x) /
#: (2 pi)`` (force ``-g sin(2 pi x)``: a well of depth ``g / pi`` at ``x = 0`` and ``1``)
POTENTIALS = ("linear", "cosine")


@dataclass(frozen=True)
class EulerSetting:
    """What an Euler solver needs of its case beyond the points: the domain, the potential and
    its derivative, the gas's ``gamma``, and the family of the case's hydrostatic equilibrium
    with its exponent (the reconstruction a well-balanced scheme is exact for)."""

    x0: float
    x1: float
    phi: object
    dphi: object
    gamma: float
    equilibrium: str
    gamma_poly: float


@dataclass(frozen=True, kw_only=True)
class EulerCase(Case):
    """Common fields of the cases of the 1D Euler equations with gravity (``swbench.reference.euler``):
    a gas between walls at ``x = 0`` and ``1`` in the potential ``phi`` (``POTENTIALS``), of
    strength ``g``; ``initial`` and ``exact`` give ``(rho, m, E)``."""

    g: float = field(default=1.0, metadata={"minimum": 0.0})
    gamma: float = field(default=euler.GAMMA, metadata={"exclusive_minimum": 1.0})
    potential: str = field(default="linear", metadata={"choices": POTENTIALS})

    system = EULER_GRAVITY
    domain = (0.0, 1.0)
    left = right = Wall()
    #: the family of the case's equilibrium: a well-balanced scheme's reconstruction
    equilibrium = "isothermal"
    gamma_poly = 1.4
    #: the exact solution is the committed fine-grid reference (``swbench.reference.euler_fine``)
    fine_reference = False

    def phi(self, x):
        x = np.asarray(x, dtype=float)
        if self.potential == "linear":
            return self.g * x
        return -self.g * np.cos(2.0 * np.pi * x) / (2.0 * np.pi)

    def dphi(self, x):
        x = np.asarray(x, dtype=float)
        if self.potential == "linear":
            return np.full_like(x, self.g)
        return self.g * np.sin(2.0 * np.pi * x)

    def background(self, x):
        return self.phi(x)

    def setting(self):
        return EulerSetting(self.domain[0], self.domain[1], self.phi, self.dphi, self.gamma, self.equilibrium,
                            self.gamma_poly)

    def _sampled(self):
        rho, m, energy = self.initial(np.linspace(*self.domain, 2001))
        pressure = (self.gamma - 1.0) * (energy - 0.5 * m * m / rho)
        return rho, m, pressure

    @property
    def density_scale(self):
        """The largest density of the initial state."""
        return float(np.max(self._sampled()[0]))

    @property
    def momentum_scale(self):
        """``max rho * max(|u| + a)`` of the initial state: the runner's steady residual is
        ``max|dm/dt| / max(max|m|, this)``, which means something where ``m`` is ~0 (an
        atmosphere at rest), as ``discharge_scale`` does for a lake."""
        rho, m, p = self._sampled()
        return float(np.max(rho) * np.max(np.abs(m / rho) + np.sqrt(self.gamma * p / rho)))

    @property
    def implausible_density(self):
        """A density no solution of the case reaches: 100 times the largest of its data."""
        return 100.0 * self.density_scale

    def exact(self, x, t):
        return self.initial(x)

    def check_resolution(self, n, what):
        """As ``Case.check_resolution``, and an InputError when the case is judged against a fine
        reference that is not committed for its parameters and the code installed now: a run
        would end without an error to show (``swbench.reference.euler_fine``)."""
        super().check_resolution(n, what)
        if self.fine_reference:
            euler_fine.reference(self.name, self.parameters())


@dataclass(frozen=True, kw_only=True)
class IsothermalAtmosphere(EulerCase):
    """The isothermal equilibrium ``rho = rho0 exp(-phi / (R T))``, ``p = R T rho``, ``u = 0``
    (``euler.isothermal``; Käppeli & Mishra 2014, §5.1), run long against the sound crossing time
    (``t_end`` 5: about six crossings at ``a ~ 1.2``); nothing may move. ``amplitude > 0`` adds the
    pressure pulse ``amplitude exp(-100 (x - 1/2)^2)`` (their §5.1.2), run to ``t_end``
    (0.25 there) against the fine reference."""

    rho0: float = field(default=1.0, metadata=_POSITIVE)
    p0: float = field(default=1.0, metadata=_POSITIVE)
    amplitude: float = field(default=0.0, metadata={"minimum": 0.0})
    t_end: float = field(default=5.0, metadata=_POSITIVE)

    def __post_init__(self):
        self._check_perturbation()

    def _check_perturbation(self):
        if self.fine_reference != (self.amplitude > 0):
            what = "a perturbation" if self.fine_reference else "an equilibrium"
            raise InputError(f"amplitude={self.amplitude!r}: {self.name} is {what} case "
                             f"({'amplitude > 0' if self.fine_reference else 'amplitude 0'})")

    @property
    def steady(self):
        return self.amplitude == 0

    @property
    def at_rest(self):
        return self.amplitude == 0

    def equilibrium_state(self, x):
        phi0 = self.phi(self.domain[0])
        return euler.isothermal(self.phi(x), self.rho0, self.p0, float(phi0))

    def initial(self, x):
        x = np.asarray(x, dtype=float)
        rho, p = self.equilibrium_state(x)
        p = p + self.amplitude * np.exp(-100.0 * (x - 0.5) ** 2)
        return euler.conserved(rho, np.zeros_like(x), p, self.gamma)

    def exact(self, x, t):
        if not self.fine_reference or t <= 0:
            return self.initial(x)
        return _fine_exact(self, x, t)


@dataclass(frozen=True, kw_only=True)
class IsothermalPerturbation(IsothermalAtmosphere):
    """A small pressure pulse on the isothermal atmosphere (Käppeli & Mishra 2014, §5.1.2):
    ``p = p_eq + amplitude exp(-100 (x - 1/2)^2)`` at rest, to ``t = 0.25``, against the fine
    reference. At 1e-4 an unbalanced scheme's equilibrium error drowns the pulse."""

    amplitude: float = field(default=1e-4, metadata=_POSITIVE)
    t_end: float = field(default=0.25, metadata=_POSITIVE)

    fine_reference = True


@dataclass(frozen=True, kw_only=True)
class PolytropicAtmosphere(EulerCase):
    """The polytropic equilibrium ``p = K rho^Gamma``, ``u = 0`` (``euler.polytropic``; Käppeli &
    Mishra 2014, §5.2), ``rho0`` at ``x = 0``, run to ``t_end`` 5 as the isothermal one; ``Gamma =
    1.2 < gamma``: a stably stratified gas."""

    rho0: float = field(default=1.0, metadata=_POSITIVE)
    kappa: float = field(default=1.0, metadata=_POSITIVE)
    t_end: float = field(default=5.0, metadata=_POSITIVE)

    steady = True
    at_rest = True
    equilibrium = "polytropic"
    gamma_poly = 1.2

    def initial(self, x):
        x = np.asarray(x, dtype=float)
        rho, p = euler.polytropic(self.phi(x), self.gamma_poly, self.kappa, self.rho0, float(self.phi(self.domain[0])))
        return euler.conserved(rho, np.zeros_like(x), p, self.gamma)


@dataclass(frozen=True, kw_only=True)
class ShockTube(EulerCase):
    """Sod's (1978) shock tube, ``(rho, u, p) = (1, 0, 1)`` left of ``x_0 = 1/2`` and ``(0.125, 0,
    0.1)`` right, to ``t = 0.2`` (the shock, the fastest wave at 1.75, stays 0.15 short of the
    wall). Without gravity (``g = 0``) the exact solution is Toro's (``euler.riemann``); in the
    potential ``g x`` (``g = 1``) it is the fine reference (the isothermal reconstruction)."""

    rho_left: float = field(default=1.0, metadata=_POSITIVE)
    p_left: float = field(default=1.0, metadata=_POSITIVE)
    rho_right: float = field(default=0.125, metadata=_POSITIVE)
    p_right: float = field(default=0.1, metadata=_POSITIVE)
    g: float = field(default=0.0, metadata={"minimum": 0.0})
    t_end: float = field(default=0.2, metadata=_POSITIVE)

    def __post_init__(self):
        if self.fine_reference != (self.g > 0):
            raise InputError(f"g={self.g!r}: {self.name} is judged against "
                             f"{'a fine reference (g > 0)' if self.fine_reference else 'the exact solution (g = 0)'}")
        if self.g == 0:
            left, right = (self.rho_left, 0.0, self.p_left), (self.rho_right, 0.0, self.p_right)
            star = euler.star_state(left, right, self.gamma)
            # the shock's speed (Toro 2009, eq. 4.59) must keep it inside the tube until t_end
            ratio = star[0] / self.p_right
            speed = euler.sound_speed(self.rho_right, self.p_right, self.gamma) * np.sqrt(
                (self.gamma + 1) / (2 * self.gamma) * ratio + (self.gamma - 1) / (2 * self.gamma))
            if speed * self.t_end >= 0.5:
                raise InputError(f"t_end={self.t_end!r}: Sod's shock (speed {speed:.3g}) reaches the wall before it")

    def initial(self, x):
        x = np.asarray(x, dtype=float)
        left = x < 0.5
        rho = np.where(left, self.rho_left, self.rho_right)
        return euler.conserved(rho, np.zeros_like(x), np.where(left, self.p_left, self.p_right), self.gamma)

    def exact(self, x, t):
        if t <= 0:
            return self.initial(x)
        if self.fine_reference:
            return _fine_exact(self, x, t)
        rho, u, p = euler.riemann(np.asarray(x, dtype=float), t, (self.rho_left, 0.0, self.p_left),
                                  (self.rho_right, 0.0, self.p_right), 0.5, self.gamma)
        return euler.conserved(rho, u, p, self.gamma)


@dataclass(frozen=True, kw_only=True)
class GravityShockTube(ShockTube):
    """Sod's data in the potential ``g x`` (Käppeli & Mishra 2014's shock tube in gravity) against
    the fine reference."""

    g: float = field(default=1.0, metadata=_POSITIVE)

    fine_reference = True


def _fine_exact(case, x, t):
    """The fine reference at the case's end time; NaN at any other (nothing is known there)."""
    if abs(t - case.duration) > 1e-12 * max(1.0, case.duration):
        nan = np.full(np.shape(x), np.nan)
        return nan, nan.copy(), nan.copy()
    centres, U = euler_fine.reference(case.name, case.parameters())
    return euler_fine.sample(centres, U, x)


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
        IsothermalAtmosphere(name="atmosphere-isothermal"),
        PolytropicAtmosphere(name="atmosphere-polytropic"),
        PolytropicAtmosphere(name="atmosphere-polytropic-cosine", potential="cosine"),
        IsothermalPerturbation(name="perturbation-isothermal-1e-4", amplitude=1e-4),
        IsothermalPerturbation(name="perturbation-isothermal-1e-2", amplitude=1e-2),
        ShockTube(name="sod"),
        GravityShockTube(name="sod-gravity"),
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
