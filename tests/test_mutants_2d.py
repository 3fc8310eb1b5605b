"""The 2D gates are proven: each defect of tests/mutants.py's MUTANTS_2D, planted in-process,
turns the quick-2d matrix's gate red (swbench/reference/gates-2d.toml), caught by the rule named
for it, and every rule of that file is turned red by at least one of them (as test_mutants.py
for 1D: the clean matrix compiled, the mutant's rows with the numpy backend)."""

from importlib.resources import files

import pytest
from mutants import MUTANTS_2D
from test_mutants import _mutant_records

from swbench import gates, matrix

# every test here runs a matrix (or installs a package): `pytest -m slow`, run by .ci/run
pytestmark = pytest.mark.slow

RULES_2D = files("swbench.reference") / "gates-2d.toml"
TRIPPED = {}


@pytest.fixture(scope="module")
def spec_2d():
    return matrix.load_spec("quick-2d")


@pytest.fixture(scope="module")
def clean_2d(spec_2d, tmp_path_factory):
    records, _, _ = matrix.execute(spec_2d, tmp_path_factory.mktemp("clean-2d"), jobs=2, fresh=True)
    return records


def _gate(spec, records):
    return gates.gate_dataset(matrix.dataset(records, spec), gates.load_rules(RULES_2D), None)


def test_the_clean_quick_2d_matrix_passes_every_2d_rule(spec_2d, clean_2d):
    verdicts = _gate(spec_2d, clean_2d)
    assert not [v.rule.name for v in verdicts if v.failed or v.skipped]


@pytest.mark.parametrize("mutant", MUTANTS_2D, ids=[m.name for m in MUTANTS_2D])
def test_every_planted_2d_defect_turns_the_gate_red(mutant, spec_2d, clean_2d, tmp_path):
    records = _mutant_records(mutant, spec_2d, clean_2d, tmp_path)
    assert any(r is not c for r, c in zip(records, clean_2d)), "the mutant's rows are not in the quick-2d matrix"
    failed = {v.rule.name for v in _gate(spec_2d, records) if v.failed}
    TRIPPED[mutant.name] = failed
    assert mutant.caught_by in failed, (mutant.name, sorted(failed))


def test_every_2d_rule_is_tripped_by_a_planted_defect():
    if set(TRIPPED) != {m.name for m in MUTANTS_2D}:
        pytest.skip("needs every 2D mutant of this module run first (run the whole file)")
    assert {rule.name for rule in gates.load_rules(RULES_2D)} - set().union(*TRIPPED.values()) == set()
