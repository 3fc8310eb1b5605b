"""Accuracy gates: a rules file (TOML) checked against a results Dataset, one verdict per rule.

A rule is a ``[[rule]]`` table with selectors, exactly one bound and a one-line ``why``:

- selectors: ``solver`` (label, wildcards as in ``fnmatch``), ``family`` (``"fv"``/``"sph"``),
  ``well_balanced`` (true/false: the solvers' claim), ``case`` (wildcards), ``n`` (an integer, a
  list, or ``"*"``), ``variable`` (``h``/``q``/``*``), ``norm`` (``L1``/``L2``/``Linf``/``*``);
- bounds:
  ``max``: the matched ``quantity`` (default ``error``; also ``well_balance``, ``mass_drift``,
  ``error_unweighted_l2``) is at most this everywhere;
  ``max_ratio`` / ``min_ratio``: our error over the seed's published value
  (``reference/published.toml``; L2 is compared in the seed's unweighted norm, at its n);
  ``min_order``: the observed order between the coarsest and finest resolution present,
  ``log(E_first / E_last) / log(n_last / n_first)``, is at least this;
  ``status``: every matched run has this status;
  ``max_growth``: regression against a baseline results file, ``E <= E_base (1 + max_growth) + atol``
  (``atol`` defaults to 1e-12, for errors at round-off) on the runs both files hold.

A rule that matches nothing in the results is an error (exit 2), not a pass.
"""

from __future__ import annotations

import fnmatch
import math
import tomllib
from dataclasses import dataclass, field
from importlib.resources import files
from pathlib import Path
from xml.sax.saxutils import escape, quoteattr

import numpy as np

from swbench import params, results
from swbench.errors import SpecError

SELECTORS = ("solver", "family", "well_balanced", "case", "n", "variable", "norm")
BOUNDS = ("max", "max_ratio", "min_ratio", "min_order", "status", "max_growth")
OTHER = ("name", "why", "quantity", "atol")
QUANTITIES = ("error", "error_unweighted_l2", "well_balance", "mass_drift")


@dataclass(frozen=True)
class Rule:
    name: str
    why: str
    kind: str
    bound: object
    selectors: dict = field(default_factory=dict)
    quantity: str = "error"
    atol: float = 1e-12


@dataclass(frozen=True)
class Verdict:
    rule: Rule
    passed: bool
    measured: str
    where: str
    skipped: bool = False


def _default_name(entry, kind):
    parts = [str(entry.get(k)) for k in ("solver", "family", "case", "variable", "norm") if k in entry]
    return f"{kind}:" + ":".join(parts)


def parse_rules(text, source="<rules>"):
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise SpecError(f"{source}: invalid TOML: {exc}") from None
    extra = sorted(set(data) - {"rule"})
    if extra:
        raise SpecError(f"{source}: unknown top-level key {extra[0]!r}; rules are [[rule]] tables")
    entries = data.get("rule")
    if not isinstance(entries, list) or not entries:
        raise SpecError(f"{source}: no [[rule]] tables")
    rules, names = [], set()
    for k, entry in enumerate(entries, start=1):
        known = SELECTORS + BOUNDS + OTHER
        for key in entry:
            if key not in known:
                raise SpecError(f"{source}: rule {k}: unknown key {key!r}{params.suggest(key, known)}")
        bounds = [b for b in BOUNDS if b in entry]
        if len(bounds) != 1:
            raise SpecError(f"{source}: rule {k} needs exactly one bound of {', '.join(BOUNDS)}, has {bounds or 'none'}")
        kind = bounds[0]
        bound = entry[kind]
        if kind == "status":
            if not isinstance(bound, str):
                raise SpecError(f"{source}: rule {k}: status must be a string, got {bound!r}")
        elif isinstance(bound, bool) or not isinstance(bound, (int, float)) or not math.isfinite(bound):
            raise SpecError(f"{source}: rule {k}: {kind} must be a number, got {bound!r}")
        quantity = entry.get("quantity", "error")
        if quantity not in QUANTITIES:
            raise SpecError(f"{source}: rule {k}: quantity {quantity!r} is not valid{params.suggest(quantity, QUANTITIES, 'valid')}")
        name = entry.get("name") or _default_name(entry, kind)
        if name in names:
            raise SpecError(f"{source}: rule name {name!r} appears twice")
        names.add(name)
        why = entry.get("why", "")
        selectors = {s: entry[s] for s in SELECTORS if s in entry}
        rules.append(Rule(name, why, kind, bound, selectors, quantity, float(entry.get("atol", 1e-12))))
    return rules


def default_rules_path():
    return files("reference").joinpath("gates.toml")


def load_rules(path=None):
    path = Path(path) if path else default_rules_path()
    try:
        text = path.read_text()
    except (OSError, UnicodeDecodeError) as exc:
        raise SpecError(f"cannot read rules file {str(path)!r}: {exc}") from None
    return parse_rules(text, str(path))


# --- selection ------------------------------------------------------------------------------
def _match(pattern, value):
    return fnmatch.fnmatchcase(str(value), str(pattern))


def _select(ds, rule):
    """Index labels (solvers, cases, ns, variables, norms) the rule's selectors pick."""
    sel = rule.selectors
    solvers = []
    for label in ds.solver.values:
        if "solver" in sel and not _match(sel["solver"], label):
            continue
        if "family" in sel and str(ds.family.sel(solver=label).values) != sel["family"]:
            continue
        if "well_balanced" in sel and bool(ds.well_balanced.sel(solver=label).item()) != bool(sel["well_balanced"]):
            continue
        solvers.append(str(label))
    case_names = [str(c) for c in ds.case.values if _match(sel.get("case", "*"), c)]
    wanted_n = sel.get("n", "*")
    if wanted_n == "*":
        ns = [int(n) for n in ds.n.values]
    else:
        wanted = wanted_n if isinstance(wanted_n, list) else [wanted_n]
        ns = [int(n) for n in ds.n.values if int(n) in wanted]
    variables = [str(v) for v in ds.variable.values if _match(sel.get("variable", "*"), v)]
    norms = [str(v) for v in ds.norm.values if _match(sel.get("norm", "*"), v)]
    return solvers, case_names, ns, variables, norms


def _values(ds, rule, picked):
    """(value, where) for every matched cell of the rule's quantity."""
    solvers, case_names, ns, variables, norms = picked
    out = []
    for s in solvers:
        for c in case_names:
            for n in ns:
                if rule.quantity in ("well_balance", "mass_drift"):
                    value = float(ds[rule.quantity].sel(solver=s, case=c, n=n))
                    if rule.quantity == "mass_drift" and math.isnan(value) and str(ds.status.sel(solver=s, case=c, n=n).values) == "ok":
                        continue  # open domain: no drift to gate
                    if rule.quantity == "well_balance" and math.isnan(value) and str(ds.status.sel(solver=s, case=c, n=n).values) == "ok":
                        continue  # not a lake case
                    out.append((value, f"{s}/{c}/n={n}"))
                    continue
                for v in variables:
                    if rule.quantity == "error_unweighted_l2":
                        out.append((float(ds.error_unweighted_l2.sel(solver=s, case=c, n=n, variable=v)), f"{s}/{c}/n={n}/{v}"))
                        continue
                    for m in norms:
                        out.append((float(ds.error.sel(solver=s, case=c, n=n, variable=v, norm=m)), f"{s}/{c}/n={n}/{v}/{m}"))
    return out


def _fmt(value):
    return "nan" if value is None or (isinstance(value, float) and math.isnan(value)) else f"{value:.3g}"


def _worst(pairs, larger_is_worse=True):
    def badness(pair):
        value = pair[0]
        if math.isnan(value):
            return math.inf
        return value if larger_is_worse else -value

    return max(pairs, key=badness)


def _nothing(rule):
    raise SpecError(f"rule {rule.name!r} matches nothing in the results ({rule.selectors})")


def _check_max(ds, rule, picked):
    pairs = _values(ds, rule, picked)
    if not pairs:
        _nothing(rule)
    value, where = _worst(pairs)
    return Verdict(rule, not math.isnan(value) and value <= rule.bound, _fmt(value), where)


def _check_status(ds, rule, picked):
    solvers, case_names, ns, _, _ = picked
    cells = [(str(ds.status.sel(solver=s, case=c, n=n).values), f"{s}/{c}/n={n}") for s in solvers for c in case_names for n in ns]
    if not cells:
        _nothing(rule)
    bad = [(status, where) for status, where in cells if status != rule.bound]
    if bad:
        return Verdict(rule, False, f"{len(bad)} of {len(cells)} not {rule.bound}: {bad[0][0]}", bad[0][1])
    return Verdict(rule, True, f"all {len(cells)} {rule.bound}", "")


def _check_ratio(ds, rule, picked):
    from swbench.tables import published_entries

    source, published = published_entries()
    solvers, case_names, _, variables, norms = picked
    n = int(source["n"])
    if n not in ds.n.values:
        _nothing(rule)
    pairs = []
    for s in solvers:
        name = str(ds.solver_name.sel(solver=s).values)
        for c in case_names:
            for v in variables:
                for m in norms:
                    entry = published.get((name, c))
                    if entry is None or v != "q" or m not in ("L2", "Linf"):
                        continue
                    ours = (ds.error_unweighted_l2.sel(solver=s, case=c, n=n, variable=v) if m == "L2"
                            else ds.error.sel(solver=s, case=c, n=n, variable=v, norm=m))
                    pairs.append((float(ours) / entry[m], f"{s}/{c}/n={n}/{v}/{m}"))
    if not pairs:
        _nothing(rule)
    upper = rule.kind == "max_ratio"
    value, where = _worst(pairs, larger_is_worse=upper)
    ok = not math.isnan(value) and (value <= rule.bound if upper else value >= rule.bound)
    return Verdict(rule, ok, _fmt(value), where)


def _check_order(ds, rule, picked):
    solvers, case_names, ns, variables, norms = picked
    if len(ns) < 2:
        raise SpecError(f"rule {rule.name!r} needs at least two resolutions, the results hold {ns}")
    first, last = min(ns), max(ns)
    pairs = []
    for s in solvers:
        for c in case_names:
            for v in variables:
                for m in norms:
                    e_first = float(ds.error.sel(solver=s, case=c, n=first, variable=v, norm=m))
                    e_last = float(ds.error.sel(solver=s, case=c, n=last, variable=v, norm=m))
                    with np.errstate(divide="ignore", invalid="ignore"):
                        order = math.log(e_first / e_last) / math.log(last / first) if e_first > 0 and e_last > 0 else float("nan")
                    pairs.append((order, f"{s}/{c}/n={first}..{last}/{v}/{m}"))
    if not pairs:
        _nothing(rule)
    value, where = _worst(pairs, larger_is_worse=False)
    return Verdict(rule, not math.isnan(value) and value >= rule.bound, _fmt(value), where)


def _check_growth(ds, rule, picked, baseline):
    if baseline is None:
        return Verdict(rule, True, "no baseline given", "", skipped=True)
    solvers, case_names, ns, variables, norms = picked
    pairs = []
    for s in solvers:
        for c in case_names:
            for n in ns:
                if s not in baseline.solver.values or c not in baseline.case.values or n not in baseline.n.values:
                    continue
                for v in variables:
                    for m in norms:
                        ours = float(ds.error.sel(solver=s, case=c, n=n, variable=v, norm=m))
                        base = float(baseline.error.sel(solver=s, case=c, n=n, variable=v, norm=m))
                        excess = ours - (base * (1.0 + rule.bound) + rule.atol)
                        pairs.append((excess, f"{s}/{c}/n={n}/{v}/{m}: {ours:.3g} vs {base:.3g}"))
    if not pairs:
        raise SpecError(f"rule {rule.name!r} matches no run that the baseline also holds")
    value, where = _worst(pairs)
    return Verdict(rule, not math.isnan(value) and value <= 0, f"excess {_fmt(value)}", where)


def gate_dataset(ds, rules, baseline=None):
    verdicts = []
    for rule in rules:
        picked = _select(ds, rule)
        if rule.kind in ("max", "status", "min_order", "max_growth") and not all(picked[:3]):
            _nothing(rule)
        if rule.kind == "max":
            verdicts.append(_check_max(ds, rule, picked))
        elif rule.kind == "status":
            verdicts.append(_check_status(ds, rule, picked))
        elif rule.kind in ("max_ratio", "min_ratio"):
            verdicts.append(_check_ratio(ds, rule, picked))
        elif rule.kind == "min_order":
            verdicts.append(_check_order(ds, rule, picked))
        else:
            verdicts.append(_check_growth(ds, rule, picked, baseline))
    return verdicts


def gate_file(results_path, rules_path=None, baseline_path=None):
    ds = results.read_dataset(results_path)
    rules = load_rules(rules_path)
    baseline = results.read_dataset(baseline_path) if baseline_path else None
    return gate_dataset(ds, rules, baseline)


def _bound_text(rule):
    symbol = {"max": "<=", "max_ratio": "ratio <=", "min_ratio": "ratio >=", "min_order": "order >=",
              "status": "status ==", "max_growth": "growth <="}[rule.kind]
    return f"{symbol} {rule.bound}"


def verdict_table(verdicts):
    lines = ["| rule | measured | bound | where (worst) | verdict |", "|---|---|---|---|---|"]
    for v in verdicts:
        word = "skipped" if v.skipped else ("pass" if v.passed else "**FAIL**")
        lines.append(f"| {v.rule.name} | {v.measured} | {_bound_text(v.rule)} | {v.where} | {word} |")
    failed = sum(not v.passed for v in verdicts)
    lines.append("")
    lines.append(f"{len(verdicts) - failed} of {len(verdicts)} rules passed")
    return "\n".join(lines) + "\n"


def junit_xml(verdicts):
    failures = sum(not v.passed for v in verdicts)
    skipped = sum(v.skipped for v in verdicts)
    cases = []
    for v in verdicts:
        body = ""
        if v.skipped:
            body = f"<skipped message={quoteattr(v.measured)}/>"
        elif not v.passed:
            message = f"measured {v.measured}, bound {_bound_text(v.rule)} at {v.where}"
            body = f"<failure message={quoteattr(message)}>{escape(v.rule.why)}</failure>"
        cases.append(f'  <testcase classname="swbench.gates" name={quoteattr(v.rule.name)}>{body}</testcase>')
    return (
        '<?xml version="1.0" encoding="utf-8"?>\n'
        f'<testsuite name="swbench-gates" tests="{len(verdicts)}" failures="{failures}" skipped="{skipped}">\n'
        + "\n".join(cases) + "\n</testsuite>\n"
    )


def write_junit(verdicts, path):
    results.write_text(path, junit_xml(verdicts))
