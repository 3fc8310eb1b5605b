"""The results on disk: the in-memory Datasets encoded as CF-1.8 netCDF, and decoded back.

In memory the results are xarray-friendly: string labels as index coordinates (``solver``,
``case``, ``variable``, ``norm``), statuses as strings, counts as floats (NaN where a run is
missing). On disk (``encode``):

- every string variable and coordinate is a char array (``dtype S1``, its length dimension
  ``string<N>``): netCDF-4 vlen strings are not CF, and the checker stops on them;
- ``status`` and ``stop_reason`` are ``int8`` codes with ``flag_values`` and ``flag_meanings``
  (``STATUS_MEANINGS``, ``STOP_MEANINGS``; the empty stop reason of a missing run is ``none``);
- 0/1 indicators (``well_balanced``, ``closed_domain``, ``at_rest``, ``moving_shoreline``) are
  ``int8`` with ``flag_values = [0, 1]`` and their two meanings;
- counts (``steps``, ``stages``) are ``int32`` with ``_FillValue = -1`` where a run is missing;
- every variable has a ``long_name``, and a ``units`` wherever one unit holds for all its
  values; the error norms, whose units depend on the variable and the norm (L1 of h in m2,
  Linf of q in m2 s-1, ...), name instead of a ``units`` attribute the variable that holds
  them (``units_variable``: ``error_units`` on ``variable, norm``; ``error_unweighted_l2_units``
  on ``variable``), a data variable since CF allows a char label one dimension only.

``decode`` undoes the flags, so ``swbench.results.read_dataset`` gives back the in-memory
form; a file written before this layout (vlen strings) decodes unchanged.
"""

from __future__ import annotations

import numpy as np

#: codes are positions: a status added later goes at the end, so older files keep their meaning
STATUS_MEANINGS = ("ok", "unconverged", "diverged", "timeout", "error", "missing", "skipped", "incomplete")
STOP_MEANINGS = ("none", "t_end", "steady", "stalled", "max_steps", "wall", "non-finite", "negative-depth",
                 "implausible", "exception")
FLAGS = {"status": STATUS_MEANINGS, "stop_reason": STOP_MEANINGS}
INDICATORS = {
    "well_balanced": "not_well_balanced well_balanced",
    "closed_domain": "open closed",
    "at_rest": "flowing at_rest",
    "moving_shoreline": "no_moving_shoreline moving_shoreline",
}
COUNTS = ("steps", "stages")
#: long names of the coordinates that carry labels or indices
COORDINATE_NAMES = {
    "solver": "solver label", "case": "case name", "n": "number of cells or particles (per side in 2D)",
    "variable": "h: depth (m), q: discharge (m2 s-1)", "norm": "error norm: L1, L2 or Linf",
    "solver_name": "registry name of the solver", "family": "solver family: fv or sph",
    "point": "index of the cell or particle", "sample": "index of the recorded time",
}


def encode(ds):
    """(Dataset, encoding) to write: the CF form described in the module docstring."""
    ds = ds.copy()
    for variable in ds.variables.values():
        variable.encoding = {}  # a Dataset read from a file carries that file's encoding (its coordinates attribute)
    encoding = {}
    for name, meanings in FLAGS.items():
        if name in ds.variables and ds[name].dtype.kind in "OUS":
            lookup = {("" if m == "none" else m): k for k, m in enumerate(meanings)}
            values = np.vectorize(lambda s: lookup[str(s)], otypes=[np.int8])(ds[name].values)
            attrs = dict(ds[name].attrs)
            attrs.pop("units", None)
            attrs.update(flag_values=np.arange(len(meanings), dtype=np.int8), flag_meanings=" ".join(meanings))
            ds[name] = (ds[name].dims, values, attrs)
    for name, meanings in INDICATORS.items():
        if name in ds.variables:
            attrs = dict(ds[name].attrs)
            attrs.update(flag_values=np.array([0, 1], dtype=np.int8), flag_meanings=meanings)
            attrs.pop("units", None)
            ds[name] = ds[name].astype(np.int8).assign_attrs(attrs)
    for name in COUNTS:
        if name in ds.variables:
            encoding[name] = {"dtype": "int32", "_FillValue": np.int32(-1)}
    for name, long_name in COORDINATE_NAMES.items():
        if name in ds.variables:
            ds[name].attrs.setdefault("long_name", long_name)
    for name in list(ds.variables):
        variable = ds[name]
        if variable.dtype.kind in "OU":
            # xarray writes str as UTF-8 chars with _Encoding = "utf-8" and reads them back as
            # str; its length dimension is xarray's string<N>
            encoding[name] = {"dtype": "S1"}
        elif variable.dtype.kind == "f" and name not in encoding:
            encoding[name] = {"_FillValue": np.nan}
            if "point" in variable.dims:
                # the profiles: NaN-padded to the largest run (2D runs have n^2 points), which
                # zlib shrinks to what the runs hold
                encoding[name].update(zlib=True, complevel=4)
    return ds, encoding


def decode(ds):
    """The in-memory form of a file ``encode`` wrote (flags back to strings); other files as they
    are. A flag whose value is not one of its ``flag_values`` (or a file whose ``flag_values``
    and ``flag_meanings`` do not pair up) is a bad file: ``ValueError`` naming the variable and
    the value (a negative code had indexed the meanings from their end)."""
    for name, meanings in FLAGS.items():
        if name in ds.variables and "flag_meanings" in ds[name].attrs and ds[name].dtype.kind in "iu":
            words = ds[name].attrs["flag_meanings"].split()
            codes = np.asarray(ds[name].attrs.get("flag_values", np.arange(len(words)))).ravel()
            if codes.size != len(words):
                raise ValueError(f"{name} has {codes.size} flag_values for {len(words)} flag_meanings")
            lookup = {int(code): ("" if w == "none" else w) for code, w in zip(codes, words)}
            values = ds[name].values
            stray = [v for v in np.unique(values) if int(v) not in lookup]
            if stray:
                raise ValueError(f"{name} holds {int(stray[0])}, which is not one of its flag_values "
                                 f"{sorted(lookup)}")
            attrs = {k: v for k, v in ds[name].attrs.items() if k not in ("flag_values", "flag_meanings")}
            decoded = np.vectorize(lookup.__getitem__, otypes=[object])(values.astype(int)) if values.size else \
                np.array(values, dtype=object)
            ds[name] = (ds[name].dims, decoded.astype(str), attrs)
    return ds
