"""The gates are proven: each realistic defect of tests/mutants.py, planted in-process, turns the
quick matrix's gate red (shipped rules, committed baseline), caught by the rule named for it.

The clean quick matrix is run once (compiled kernels) and must pass every rule; for each mutant
the (solver, case) rows it changes are run again under it, at every resolution, with the backend
that reaches the defect (tests/mutants.py), and spliced into the clean records. Every verdict on
those rows is then the verdict the whole quick matrix, run under the mutant, would give; the
other rows are not touched by the defect.
"""

import numpy as np
import pytest
from mutants import MUTANTS

from swbench import gates, matrix, results
from swbench.matrix import RunSpec

from test_gates import ALTERATIONS, COMMITTED, needs_committed

# every test here runs a matrix (or installs a package): `pytest -m slow`, run by .ci/run
pytestmark = pytest.mark.slow

#: mutant name -> the rules its gate failed (filled by test_every_planted_defect_turns_the_gate_red)
TRIPPED = {}


@pytest.fixture(scope="module")
def quick_spec():
    return matrix.load_spec("quick")


@pytest.fixture(scope="module")
def clean_records(quick_spec, tmp_path_factory):
    records, _, _ = matrix.execute(quick_spec, tmp_path_factory.mktemp("clean"), jobs=2, fresh=True)
    return records


@pytest.fixture(scope="module")
def baseline():
    with results.read_dataset(COMMITTED) as ds:
        return ds.load()


def _gate(spec, records, baseline):
    return gates.gate_dataset(matrix.dataset(records, spec), gates.load_rules(), baseline)


def _mutant_records(mutant, spec, clean, tmp_path):
    entries = {e.label: e for e in spec.solvers}
    todo = []
    for label, case in mutant.rows:
        entry = entries[label]
        for n in spec.resolutions:
            settings = {**spec.run, **entry.run}
            todo.append(RunSpec(label, entry.name, {**entry.params, "backend": mutant.backend}, case, n, settings))
    with pytest.MonkeyPatch.context() as mp:
        mutant.plant(mp)
        fresh = [matrix.execute_run(run)[0] for run in todo]
    replaced = {(r["label"], r["case"], r["n"]): r for r in fresh}
    records = [replaced.get((r["label"], r["case"], r["n"]), r) for r in clean]
    # the defect reached the runs: some row's numbers differ from the clean ones
    assert any(_numbers(r) != _numbers(c) for r, c in zip(records, clean) if r is not c), \
        f"{mutant.name}: the {mutant.backend} backend does not reach the defect"
    return records


def _numbers(record):
    """A record's results (wall time aside), NaN equal to NaN."""
    return tuple(repr(v) for k, v in sorted(record.items()) if k not in ("wall_time", "setup_time") and isinstance(v, (int, float, str)))


@needs_committed
def test_the_clean_quick_matrix_passes_every_shipped_rule(quick_spec, clean_records, baseline):
    verdicts = _gate(quick_spec, clean_records, baseline)
    assert not [v.rule.name for v in verdicts if v.failed]
    assert not [v.rule.name for v in verdicts if v.skipped]  # with a baseline every rule is checked


@needs_committed
@pytest.mark.parametrize("mutant", MUTANTS, ids=[m.name for m in MUTANTS])
def test_every_planted_defect_turns_the_gate_red(mutant, quick_spec, clean_records, baseline, tmp_path):
    records = _mutant_records(mutant, quick_spec, clean_records, tmp_path)
    changed = [r for r, c in zip(records, clean_records) if r is not c]
    assert changed, "the mutant's rows are not in the quick matrix"
    verdicts = _gate(quick_spec, records, baseline)
    failed = {v.rule.name for v in verdicts if v.failed}
    TRIPPED[mutant.name] = failed
    assert mutant.caught_by in failed, (mutant.name, sorted(failed))


def test_the_mutants_cover_every_built_in_solver_and_the_references():
    labels = {label for m in MUTANTS for label, _ in m.rows}
    solvers = {"hydrostatic-upwind", "sph-naive", "sph-renormalised", "sph-wb", "muscl-hydrostatic"}
    assert solvers <= {label.removesuffix("-jitter") for label in labels}
    assert len(MUTANTS) >= 8 and len({m.name for m in MUTANTS}) == len(MUTANTS)
    assert sum(m.name in ("stoker-middle-state", "ritter-fan-depth", "hydraulic-jump-position", "thacker-frequency")
               for m in MUTANTS) == 4


def test_a_mutant_leaves_the_code_as_it_was(quick_spec, clean_records, tmp_path):
    # the monkeypatch is undone: the same rows run again clean give the clean numbers
    mutant = MUTANTS[0]
    entries = {e.label: e for e in quick_spec.solvers}
    label, case = mutant.rows[0]
    entry = entries[label]
    run = RunSpec(label, entry.name, {**entry.params, "backend": "numpy"}, case, quick_spec.resolutions[0],
                  {**quick_spec.run, **entry.run})
    with pytest.MonkeyPatch.context() as mp:
        mutant.plant(mp)
    again, _ = matrix.execute_run(run)
    clean = next(r for r in clean_records if (r["label"], r["case"], r["n"]) == (label, case, run.n))
    assert again["status"] == clean["status"] and again["steps"] == clean["steps"]
    assert np.isclose(again["well_balance"], clean["well_balance"], rtol=0, atol=1e-15)


@needs_committed
def test_every_shipped_rule_is_tripped_by_a_planted_defect():
    # "a rule that no planted defect has ever tripped is not yet a rule": the mutants above (real
    # defects in code) and test_gates.py's alterations of the results (each asserted there to
    # fail exactly its rules) together turn every shipped rule red at least once
    if set(TRIPPED) != {m.name for m in MUTANTS}:
        pytest.skip("needs every mutant of this module run first (run the whole file)")
    tripped = set().union(*TRIPPED.values(), *(expected for _, expected in ALTERATIONS.values()))
    assert {rule.name for rule in gates.load_rules()} - tripped == set()
