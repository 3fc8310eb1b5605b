"""Realistic defects, planted one at a time in-process, for the mutation suite (test_mutants.py).

Each mutant is a function of a ``pytest.MonkeyPatch`` that plants the defect, plus the runs it
changes: the (solver label, case) rows of the quick matrix to recompute under it, and the shipped
rule that must catch it. The rows are recomputed with the numpy backend (bit-identical to the
compiled one), the only one a monkeypatch of an operator reaches; a defect outside the compiled
code (an exact solution, a case's data, the kernel normalisation the kernels are given as
weights) is recomputed with the compiled backend, which it reaches as well (the mutation test
checks that the rows changed). A row's every resolution is recomputed, so each verdict on such a
row is the one the whole quick matrix run under the mutant would give.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass

import numpy as np

from swbench import boundary, cases
from swbench.reference import bump, dambreak, thacker
from swbench.solvers import fluxes
from swbench.solvers.muscl_hydrostatic import operators as muscl_hydrostatic
from swbench.solvers.hydrostatic_upwind.operators import HydrostaticUpwindOperator
from swbench.solvers.sph.operators import NaiveOperator, RenormalisedOperator, SPHNaive, WellBalancedOperator


@dataclass(frozen=True)
class Mutant:
    name: str
    what: str
    plant: object  # function(monkeypatch)
    rows: tuple  # (solver label, case) of the quick matrix that the defect changes
    caught_by: str  # the shipped rule expected to turn red
    backend: str = "numpy"  # "numba" where the compiled code reaches the defect (module docstring)


# --- sph-wb --------------------------------------------------------------------------------
def _xbar_is_x(mp):
    mp.setattr(WellBalancedOperator, "_x_bar", lambda self, x_pair, x_i: x_i)


def _wb_rhs_without_correction(self, h, q, z):
    geo, inner, g = self.geometry, self.geometry.inner, self.g
    big_h, fraction, f_mass, f_mom, x_pair, h_pair = self._pairs(h, q, z)
    x_i, h_i = fraction[inner], big_h[inner]
    x_bar = self._x_bar(x_pair, x_i)
    dry_pair = 1.0 - x_pair
    source = g * geo.pair_sum(x_pair * h_pair * h_pair * dry_pair) - 2.0 * g * x_bar * h_i * geo.pair_sum(h_pair * dry_pair)
    dh = -2.0 * geo.pair_sum(x_pair * f_mass)
    dq = -2.0 * geo.pair_sum(x_pair * f_mom) + source
    scale = self._scale()
    return dh * scale, dq * scale


def _correction_dropped(mp):
    mp.setattr(WellBalancedOperator, "rhs", _wb_rhs_without_correction)


def _sph_wet_side_ignored(mp):
    pairs = WellBalancedOperator._pairs

    def as_written(self, h, q, z):
        # the defect: the shoreline parameter is read but never acts
        chosen = self.params
        self.params = dataclasses.replace(chosen, shoreline="as-written")
        try:
            return pairs(self, h, q, z)
        finally:
            self.params = chosen

    mp.setattr(WellBalancedOperator, "_pairs", as_written)


# --- sph-naive and sph-renormalised --------------------------------------------------------
def _renormalisation_removed(mp):
    mp.setattr(RenormalisedOperator, "_scale", lambda self: 1.0)  # the division by B_i forgotten


def _naive_rhs(bed_sign, pair_factor):
    def rhs(self, h, q, z):
        geo, inner = self.geometry, self.geometry.inner
        u = fluxes.velocity(h, q)
        f_mass, f_mom = self.flux(h[geo.a], u[geo.a], h[geo.b], u[geo.b], self.g)
        dz = geo.pair_sum(z[geo.b] - z[geo.a], symmetric=False)
        dh = -pair_factor * geo.pair_sum(f_mass)
        dq = -pair_factor * geo.pair_sum(f_mom) - bed_sign * self.g * h[inner] * dz
        scale = self._scale()
        return dh * scale, dq * scale

    return rhs


def _naive_wired_to_wb(mp):
    mp.setattr(SPHNaive, "operator", WellBalancedOperator)


def _sph_bed_sign_flipped(mp):
    mp.setattr(NaiveOperator, "rhs", _naive_rhs(bed_sign=-1.0, pair_factor=2.0))


def _sph_bed_source_twice(mp):
    mp.setattr(NaiveOperator, "rhs", _naive_rhs(bed_sign=2.0, pair_factor=2.0))


def _sph_pair_factor_dropped(mp):
    mp.setattr(NaiveOperator, "rhs", _naive_rhs(bed_sign=1.0, pair_factor=1.0))


# --- hydrostatic-upwind, shared fluxes and boundaries --------------------------------------
def _hll_speeds_halved(h_l, u_l, h_r, u_r, g):
    c_l, c_r = 0.5 * np.sqrt(g * h_l), 0.5 * np.sqrt(g * h_r)  # the defect: half the sound speed
    s_l = np.minimum(u_l - c_l, u_r - c_r)
    s_r = np.maximum(u_l + c_l, u_r + c_r)
    dry_l, dry_r = h_l <= 0, h_r <= 0
    s_l = np.where(dry_l, u_r - 2.0 * c_r, s_l)
    s_r = np.where(dry_r, u_l + 2.0 * c_l, s_r)
    f1_l, f2_l = fluxes.physical_flux(h_l, u_l, g)
    f1_r, f2_r = fluxes.physical_flux(h_r, u_r, g)
    width = s_r - s_l
    safe = np.where(width > 0, width, 1.0)
    star1 = (s_r * f1_l - s_l * f1_r + s_l * s_r * (h_r - h_l)) / safe
    star2 = (s_r * f2_l - s_l * f2_r + s_l * s_r * (h_r * u_r - h_l * u_l)) / safe
    f1 = np.where(s_l >= 0, f1_l, np.where(s_r <= 0, f1_r, star1))
    f2 = np.where(s_l >= 0, f2_l, np.where(s_r <= 0, f2_r, star2))
    both_dry = dry_l & dry_r
    return np.where(both_dry, 0.0, f1), np.where(both_dry, 0.0, f2)


def _wave_speed_halved(mp):
    mp.setitem(fluxes.FLUXES, "hll", _hll_speeds_halved)


def _fv_rhs_source_flipped(self, h, q, z):
    big_h, fraction, _, f_mass, f_mom, x_face, h_face = self._interfaces(h, q, z)
    mass, mom = x_face * f_mass, x_face * f_mom
    inner_h, inner_x = big_h[1:-1], fraction[1:-1]
    source = 0.5 * self.g * inner_h * (h_face[1:] * (x_face[1:] - inner_x) - h_face[:-1] * (x_face[:-1] - inner_x))
    return -(mass[1:] - mass[:-1]) / self.w, (-source - (mom[1:] - mom[:-1])) / self.w


def _fv_source_sign_flipped(mp):
    mp.setattr(HydrostaticUpwindOperator, "rhs", _fv_rhs_source_flipped)


def _wet_side_ignored(mp):
    interfaces = HydrostaticUpwindOperator._interfaces

    def as_written(self, h, q, z):
        # the defect: the shoreline parameter is read but never acts
        chosen = self.params
        self.params = dataclasses.replace(chosen, shoreline="as-written")
        try:
            return interfaces(self, h, q, z)
        finally:
            self.params = chosen

    mp.setattr(HydrostaticUpwindOperator, "_interfaces", as_written)


def _outlet_height_off(mp):
    fill = boundary.OutletHeight.fill

    def off(self, h, q, z, ng, side, g):
        # the defect: the imposed outlet depth 2 % too high
        return fill(boundary.OutletHeight(1.02 * self.height), h, q, z, ng, side, g)

    mp.setattr(boundary.OutletHeight, "fill", off)


def _wall_fill_leaky(self, h, q, z, ng, side, g):
    ghost, mirror, _ = boundary._slices(ng, side, h.size)
    # the defect: the mirror depth loses 0.1 %, so the HLL mass flux through the wall is not 0
    h[ghost], q[ghost], z[ghost] = (1.0 - 1e-3) * h[mirror], -q[mirror], z[mirror]


def _wall_leaks_mass(mp):
    mp.setattr(boundary.Wall, "fill", _wall_fill_leaky)


# --- MUSCL ------------------------------------------------------------------------------------
def _muscl_slopes_zero(mp):
    mp.setitem(muscl_hydrostatic.LIMITERS, "minmod", lambda a, b: np.zeros_like(a))


def _muscl_velocity_singular(mp):
    # the defect: q / h with a dry threshold instead of the desingularised velocity
    mp.setattr(muscl_hydrostatic, "desingularised_velocity", fluxes.velocity)


# --- shoreline metrics --------------------------------------------------------------------------
def _wet_threshold_too_high(mp):
    # the defect: the wet region starts at 10 % of the depth scale instead of 0.1 %
    mp.setattr(cases.Case, "wet_threshold", property(lambda self: 0.1 * self.depth_scale))


# --- references -------------------------------------------------------------------------------
def _stoker_middle_off(mp):
    exact = dambreak.stoker_middle_state

    def off(h_left, h_right, g=9.81):
        h_m, u_m, s = exact(h_left, h_right, g)
        return 1.01 * h_m, u_m, s

    mp.setattr(dambreak, "stoker_middle_state", off)


def _ritter_fan_off(mp):
    exact = dambreak.ritter

    def off(x, t, h_left, x_dam, g=9.81):
        # the defect: the rarefaction fan's depth (2 c_0 - xi)^2 / (9 g) 1 % too deep
        h, q = exact(x, t, h_left, x_dam, g)
        xi = (np.asarray(x, float) - x_dam) / t
        c_0 = np.sqrt(g * h_left)
        fan = (xi >= -c_0) & (xi <= 2.0 * c_0)
        return np.where(fan, 1.01 * h, h), np.where(fan, 1.01 * q, q)

    mp.setattr(dambreak, "ritter", off)


def _thacker_frequency_off(mp):
    frequency = thacker.frequency
    # the defect: omega = sqrt(2 g h0) / a 1 % too high (so is the case's period, and its end time)
    mp.setattr(thacker, "frequency", lambda *args, **kwargs: 1.01 * frequency(*args, **kwargs))


def _jump_shifted(mp):
    exact = bump.hydraulic_jump

    def shifted(*args, **kwargs):
        jump = exact(*args, **kwargs)
        return None if jump is None else type(jump)(jump.x + 0.25, jump.h_upstream, jump.h_downstream)

    mp.setattr(bump, "hydraulic_jump", shifted)


MUTANTS = (
    Mutant("xbar-is-x", "sph-wb: the balancing average Xbar_i replaced by X_i", _xbar_is_x,
           (("sph-wb", "lake-at-rest"),), "well-balanced-lake-at-rest"),
    Mutant("wb-correction-dropped", "sph-wb: the source's C_i correction term 2 g H_i^2 Xbar_i (1 - X_i) C_i dropped",
           _correction_dropped, (("sph-wb-jitter", "lake-at-rest"),), "sph-wb-jittered-stays-bounded"),
    Mutant("sph-wet-side-ignored", "sph-wb: the wet-side shoreline option read but never applied",
           _sph_wet_side_ignored, (("sph-wb-wet-side", "lake-at-rest-emerged"),), "sph-wb-wet-side-shoreline-at-rest"),
    Mutant("renormalisation-removed", "sph-renormalised: the division by B_i removed (it becomes sph-naive)",
           _renormalisation_removed, (("sph-renormalised", "dam-break-wet"),), "renormalised-sph-consistent-on-stoker"),
    Mutant("sph-bed-source-sign", "sph-naive: the bed-slope source -g h dZ/dx with its sign flipped",
           _sph_bed_sign_flipped, (("sph-naive", "lake-at-rest"),), "naive-sph-lake-surface-bounded"),
    Mutant("naive-wired-to-wb", "sph-naive: its class bound to the well-balanced operator (a wiring slip)",
           _naive_wired_to_wb, (("sph-naive", "lake-at-rest"),), "not-well-balanced-shows-it"),
    Mutant("sph-bed-source-twice", "sph-naive: the bed-slope source counted twice",
           _sph_bed_source_twice, (("sph-naive", "lake-at-rest"),), "naive-sph-currents-bounded"),
    Mutant("sph-pair-factor", "sph-naive: the factor 2 of the hybrid flux sum sum_j 2 w_j F_ij W'_ij dropped",
           _sph_pair_factor_dropped, (("sph-naive", "dam-break-wet"),), "sph-naive-dam-break-error"),
    Mutant("hll-wave-speed-halved", "HLL: the sound speed in the wave-speed estimates halved",
           _wave_speed_halved, (("hydrostatic-upwind", "dam-break-wet"),), "fv-dam-break-error"),
    Mutant("fv-bed-source-sign", "hydrostatic-upwind: the hydrostatic source term with its sign flipped",
           _fv_source_sign_flipped, (("hydrostatic-upwind", "lake-at-rest"),), "well-balanced-lake-at-rest"),
    Mutant("wet-side-ignored", "hydrostatic-upwind: the wet-side shoreline option read but never applied",
           _wet_side_ignored, (("hydrostatic-upwind-wet-side", "lake-at-rest-emerged"),), "wet-side-shoreline-at-rest"),
    Mutant("outlet-height-off", "boundaries: the imposed outlet depth 2 % too high",
           _outlet_height_off, (("hydrostatic-upwind", "bump-sf"),), "fv-bump-height-error"),
    Mutant("wall-leaks-mass", "walls: the ghost depth 0.1 % below its mirror, so mass crosses the wall",
           _wall_leaks_mass, (("hydrostatic-upwind", "lake-at-rest"),), "mass-conserved-on-closed-domains"),
    Mutant("muscl-slopes-zero", "MUSCL: every limited slope set to zero (first order)",
           _muscl_slopes_zero, (("muscl-hydrostatic", "dam-break-wet"),), "muscl-dam-break-error"),
    Mutant("stoker-middle-state", "reference: Stoker's middle depth h_m off by 1 %",
           _stoker_middle_off, (("hydrostatic-upwind", "dam-break-wet"), ("muscl-hydrostatic", "dam-break-wet")),
           "muscl-dam-break-error", backend="numba"),
    Mutant("ritter-fan-depth", "reference: Ritter's rarefaction fan 1 % too deep",
           _ritter_fan_off, (("hydrostatic-upwind", "dam-break-dry"), ("muscl-hydrostatic", "dam-break-dry")),
           "muscl-ritter-depth-linf", backend="numba"),
    Mutant("muscl-velocity-singular", "MUSCL: q / h with a dry threshold instead of the desingularised velocity",
           _muscl_velocity_singular, (("muscl-hydrostatic", "thacker"),), "no-run-fails"),
    Mutant("wet-threshold-too-high", "shorelines: the wet region starts at 10 % of the depth scale, not 0.1 %",
           _wet_threshold_too_high, (("hydrostatic-upwind", "thacker"),), "thacker-fv-shorelines-followed", backend="numba"),
    Mutant("thacker-frequency", "reference: Thacker's frequency sqrt(2 g h0) / a 1 % too high",
           _thacker_frequency_off, (("hydrostatic-upwind", "thacker"),), "thacker-fv-depth-error", backend="numba"),
    Mutant("hydraulic-jump-position", "reference: the TFS hydraulic jump 0.25 m downstream of its place",
           _jump_shifted, (("hydrostatic-upwind", "bump-tfs"),), "fv-jump-height-error", backend="numba"),
)


# --- two dimensions (the quick-2d matrix, swbench/reference/gates-2d.toml) -------------------
def _xbar_one_component(mp):
    from swbench.solvers.sph.operators2d import WellBalanced2D

    x_bar = WellBalanced2D.x_bar

    def scalar(self, x_pair, x_i):
        # the defect: one scalar average, the x component's, for both momentum components
        return np.broadcast_to(x_bar(self, x_pair, x_i)[0], (2, x_i.size))

    mp.setattr(WellBalanced2D, "x_bar", scalar)


def _fv_2d_rhs(y_source_sign=1.0, wet_side=None):
    from swbench.solvers.hydrostatic_upwind.operators import HydrostaticUpwind2DOperator

    rhs = HydrostaticUpwind2DOperator.rhs

    def mutated(self, h, q, z):
        chosen = self.params
        if wet_side is not None:
            self.params = dataclasses.replace(chosen, shoreline=wet_side)
        try:
            dh, dq = rhs(self, h, q, z)
            if y_source_sign != 1.0:
                # the defect: the y-direction hydrostatic source with its sign flipped, i.e.
                # dq_y gets -2 (S^y / dy) added to it (S^y recomputed as the operator does)
                big_h, fraction, _, v = self._fields(h, q, z)
                *_, x_fy, h_fy = self._faces(big_h, fraction, v, self._fields(h, q, z)[2], axis=0)
                inner_h, inner_x = big_h[1:-1, 1:-1], fraction[1:-1, 1:-1]
                source_y = 0.5 * self.g * inner_h * (h_fy[1:] * (x_fy[1:] - inner_x) - h_fy[:-1] * (x_fy[:-1] - inner_x))
                dq = dq.copy()
                dq[1] += (y_source_sign - 1.0) * source_y.ravel() / self.dy
            return dh, dq
        finally:
            self.params = chosen

    return mutated


def _fv_2d_y_source_sign(mp):
    from swbench.solvers.hydrostatic_upwind.operators import HydrostaticUpwind2DOperator

    mp.setattr(HydrostaticUpwind2DOperator, "rhs", _fv_2d_rhs(y_source_sign=-1.0))


def _fv_2d_wet_side_ignored(mp):
    from swbench.solvers.hydrostatic_upwind.operators import HydrostaticUpwind2DOperator

    mp.setattr(HydrostaticUpwind2DOperator, "rhs", _fv_2d_rhs(wet_side="as-written"))


def _fv_2d_wet_side_always(mp):
    from swbench.solvers.hydrostatic_upwind.operators import HydrostaticUpwind2DOperator

    mp.setattr(HydrostaticUpwind2DOperator, "rhs", _fv_2d_rhs(wet_side="wet-side"))


def _naive_2d_stub(mp):
    from swbench.solvers.sph.operators2d import Naive2D

    # the defect: a stub operator wired in, whose rates are zero
    mp.setattr(Naive2D, "rhs", lambda self, h, q, z: (np.zeros(self.geometry.inner.size),
                                                      np.zeros((2, self.geometry.inner.size))))


def _wall_2d_wrong_component(mp):
    from swbench import runner

    def swapped(h, q, z, grid):
        # the defect: each discharge component reversed across the other direction's walls
        ghost, source = grid.ghost, grid.source
        h[ghost], z[ghost] = h[source], z[source]
        q[0, ghost] = np.where(grid.flip_y, -q[0, source], q[0, source])
        q[1, ghost] = np.where(grid.flip_x, -q[1, source], q[1, source])

    mp.setattr(runner, "fill_wall_ghosts_2d", swapped)


def _kernel_2d_1d_normalisation(mp):
    from swbench.solvers.sph import kernels

    # the defect: the 2D kernels keep their 1D normalisation (the planar factor forgotten)
    for name in kernels.PLANAR_FACTOR:
        mp.setitem(kernels.PLANAR_FACTOR, name, 1.0)


def _sph_2d_pair_factor(mp):
    from swbench.solvers.sph.operators2d import Naive2D

    rhs = Naive2D.rhs

    def halved(self, h, q, z):
        # the defect: sum_j w_j G_ij |grad W| instead of sum_j 2 w_j G_ij |grad W| in the flux term
        geo, inner = self.geometry, self.geometry.inner
        dh, dq = rhs(self, h, q, z)
        bed = -self.g * h[inner] * geo.vector_sum(z[geo.b] - z[geo.a], symmetric=False)
        return 0.5 * dh, 0.5 * (dq - bed) + bed

    mp.setattr(Naive2D, "rhs", halved)


def _dam_break_2d_transposed(mp):
    exact = cases.DamBreak2D.exact
    # the defect: the exact solution evaluated along y (an axis mix-up)
    mp.setattr(cases.DamBreak2D, "exact", lambda self, x, y, t: exact(self, y, x, t))


def _shoreline_radius_without_pi(mp):
    from swbench import metrics

    circle = metrics.shoreline_circle

    def without_pi(x, y, w, h, threshold):
        # the defect: the radius of the wet area taken as sqrt(area), not sqrt(area / pi)
        x_c, y_c, r = circle(x, y, w, h, threshold)
        return x_c, y_c, r * np.sqrt(np.pi)

    mp.setattr(metrics, "shoreline_circle", without_pi)


def _planar_centre_frozen(mp):
    from swbench.reference import thacker2d

    shoreline = thacker2d.planar_shoreline

    def frozen(t, length=thacker2d.LENGTH, width=thacker2d.WIDTH, *args, **kwargs):
        # the defect: the exact shoreline's centre left at the bowl's centre (the circling forgotten)
        return 0.5 * length, 0.5 * width, shoreline(t, length, width, *args, **kwargs)[2]

    mp.setattr(thacker2d, "planar_shoreline", frozen)


def _rotated_window_dropped(mp):
    # the defect: the rotated dam break judged everywhere, the walls' disturbance included
    mp.setattr(cases.DamBreakRotated2D, "window_radius", lambda self, t: 0.0)


def _ties_carry_water(mp):
    from swbench.solvers.sph.operators2d import WellBalanced2D

    # the defect: a round-off mass flux (a tie, centred X_ij) carries water, as in 1D
    mp.setattr(WellBalanced2D, "_carried", staticmethod(lambda f_mass, tie: f_mass))


def _renormalisation_2d_removed(mp):
    from swbench.solvers.sph.operators2d import Renormalised2D

    # the defect: the correction B_i^-T left out (identities): the difference form of naive SPH
    mp.setattr(Renormalised2D, "_corrections", lambda self: np.broadcast_to(np.eye(2), (self.geometry.inner.size, 2, 2)))


def _naive_2d_renormalised(mp):
    from swbench.solvers.sph.operators2d import Naive2D

    rhs = Naive2D.rhs

    def divided(self, h, q, z):
        # the defect: naive SPH's rates divided by B_i (its x-x entry: the lattice's B is isotropic),
        # a renormalisation applied where none belongs; the scheme becomes consistent
        dh, dq = rhs(self, h, q, z)
        b = self.geometry.B[0, 0]
        return dh / b, dq / b

    mp.setattr(Naive2D, "rhs", divided)


def _thacker_2d_flow_reversed(mp):
    exact = cases.Thacker2D.exact

    def reversed_flow(self, x, y, t):
        # the defect: the radial lake's exact discharge with its sign flipped (zero at a whole
        # period, so the end state is unchanged: only the errors during the run see it)
        h, qx, qy = exact(self, x, y, t)
        return h, -qx, -qy

    mp.setattr(cases.Thacker2D, "exact", reversed_flow)


MUTANTS_2D = (
    Mutant("xbar-2d-one-component", "sph-wb 2D: one scalar Xbar_i (the x component's) for both momentum components",
           _xbar_one_component, (("sph-wb", "lake-at-rest-2d"),), "well-balanced-2d-lake-at-rest"),
    Mutant("fv-2d-y-source-sign", "hydrostatic-upwind 2D: the y direction's hydrostatic source with its sign flipped",
           _fv_2d_y_source_sign, (("hydrostatic-upwind", "lake-at-rest-2d"),), "well-balanced-2d-lake-at-rest"),
    Mutant("fv-2d-wet-side-ignored", "hydrostatic-upwind 2D: the wet-side option read but never applied",
           _fv_2d_wet_side_ignored, (("hydrostatic-upwind-wet-side", "lake-at-rest-2d-emerged"),),
           "wet-side-2d-emerged-lake-at-rest"),
    Mutant("fv-2d-wet-side-always", "hydrostatic-upwind 2D: the wet-side option applied whatever the parameter",
           _fv_2d_wet_side_always, (("hydrostatic-upwind", "lake-at-rest-2d-emerged"),), "as-written-2d-shoreline-moves"),
    Mutant("naive-2d-stub", "sph-naive 2D: a stub operator (zero rates) wired in", _naive_2d_stub,
           (("sph-naive", "lake-at-rest-2d"),), "not-well-balanced-2d-shows-it"),
    Mutant("wall-2d-wrong-component", "2D walls: each discharge component reversed across the wrong walls",
           _wall_2d_wrong_component, (("sph-naive", "lake-at-rest-2d"),), "mass-conserved-2d"),
    Mutant("kernel-2d-1d-normalisation", "2D kernels: the 1D normalisation kept (the planar factor forgotten)",
           _kernel_2d_1d_normalisation, (("sph-naive", "thacker-2d"), ("sph-wb", "thacker-planar-2d"),
                                          ("sph-naive", "thacker-planar-2d")),
           "thacker-2d-depth-error", backend="numba"),
    Mutant("renormalisation-2d-removed", "sph-renormalised 2D: the correction B_i^-T left out",
           _renormalisation_2d_removed, (("sph-renormalised", "thacker-planar-2d"),),
           "consistent-schemes-converge-on-planar-thacker"),
    Mutant("naive-2d-renormalised", "sph-naive 2D: its rates divided by B_i (a renormalisation where none belongs)",
           _naive_2d_renormalised, (("sph-naive", "thacker-planar-2d"),), "inconsistent-naive-sph-stalls-on-planar-thacker"),
    Mutant("sph-2d-pair-factor", "sph-naive 2D: the factor 2 of the hybrid flux sum dropped", _sph_2d_pair_factor,
           (("sph-naive", "thacker-2d"),), "consistent-sph-2d-converges-on-thacker"),
    Mutant("dam-break-2d-transposed", "reference: the 2D dam break's exact solution evaluated along y",
           _dam_break_2d_transposed, (("hydrostatic-upwind", "dam-break-wet-2d"),), "dam-break-2d-depth-error", backend="numba"),
    Mutant("shoreline-radius-without-pi", "2D shorelines: the wet area's radius taken as sqrt(area), pi forgotten",
           _shoreline_radius_without_pi, (("hydrostatic-upwind", "thacker-2d"),), "thacker-2d-shorelines-followed",
           backend="numba"),
    Mutant("planar-centre-frozen", "reference: the planar surface's exact shoreline centre kept at the bowl's centre",
           _planar_centre_frozen, (("sph-naive", "thacker-planar-2d"),), "planar-2d-shorelines-followed",
           backend="numba"),
    Mutant("rotated-window-dropped", "reference: the rotated dam break's exact solution taken as known near the walls too",
           _rotated_window_dropped, (("hydrostatic-upwind", "dam-break-wet-2d-rotated"),), "dam-break-2d-rotated-depth-error",
           backend="numba"),
    Mutant("thacker-2d-flow-reversed", "reference: the radial Thacker lake's exact discharge with its sign flipped",
           _thacker_2d_flow_reversed, (("hydrostatic-upwind", "thacker-2d"),), "thacker-2d-discharge-over-the-run",
           backend="numba"),
    Mutant("ties-carry-water", "sph-wb 2D: a round-off mass flux with the centred X_ij carries water", _ties_carry_water,
           (("sph-wb", "thacker-2d"), ("sph-wb", "lake-at-rest-2d-emerged"), ("sph-wb-wet-side", "thacker-2d")),
           "no-2d-run-fails"),
)
