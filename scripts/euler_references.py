"""Compute and commit the fine-grid references of the Euler cases (``swbench.reference.euler_fine``).

    python scripts/euler_references.py

Run it after a change of ``swbench/reference/euler_fine.py`` or ``swbench/solvers/euler_fv``:
the committed references then no longer match the code (their key holds its hash) and every
run would compute them again. Prints each reference's distances (its own convergence).
"""

from swbench import cases
from swbench.reference import euler_fine

for case in cases.CATALOGUE.values():
    if getattr(case, "fine_reference", False):
        near = euler_fine.regenerate(case)
        print(f"{case.name}: d(n/4, n) = {near[0]:.3e}, d(n/2, n) = {near[1]:.3e}, ratio {near[0] / near[1]:.3f}")
