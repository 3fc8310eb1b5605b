"""SPH for the 1D Euler equations with gravity: naive (Vila's hybrid form with the body force),
renormalised, and well balanced by a hydrostatic reconstruction in the pairs (ours):
``operators``. Tests: ``tests/test_euler_sph.py``. (Branch work for issue #34: not yet a solver
of the harness.)"""
