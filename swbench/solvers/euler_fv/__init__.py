"""First-order finite volumes for the 1D Euler equations with gravity, well balanced by a
hydrostatic reconstruction (Käppeli & Mishra 2014: ``euler-fv-wb``) or with the pointwise source
(``euler-fv``): ``operators``. Tests: ``tests/test_euler_fv.py``; the fine references of the
Euler cases are this scheme's (``swbench.reference.euler_fine``)."""
