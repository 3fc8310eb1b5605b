"""Compute the fine-grid references of the Euler cases (``swbench.reference.euler_fine``), to commit.

    python scripts/euler_references.py

Run it after a change of the scheme (``swbench/solvers/euler_fv``: its operators, kernels or
``fine``): the committed references then no longer match the code (their key holds its hash)
and the cases that need them refuse to run. Prints each reference's distances (its own
convergence).
"""

from swbench import cases
from swbench.solvers.euler_fv import fine

for case in cases.CATALOGUE.values():
    if getattr(case, "fine_reference", False):
        near = fine.regenerate(case)
        print(f"{case.name}: d(n/4, n) = {near[0]:.3e}, d(n/2, n) = {near[1]:.3e}, ratio {near[0] / near[1]:.3f}")
