"""SPH for the 1D Euler equations with gravity: naive (Vila's hybrid form with the body force,
``euler-sph-naive``), renormalised (``euler-sph-renormalised``), and well balanced by a
hydrostatic reconstruction in the pairs (ours, ``euler-sph-wb``): ``operators``. Tests:
``tests/test_euler_sph.py``."""
