"""First-order finite volumes for the 1D Euler equations with gravity, well balanced by a
hydrostatic reconstruction (Käppeli & Mishra 2014) or not: ``operators``. Tests:
``tests/test_euler_fv.py``. (Branch work for issue #34: not yet a solver of the harness.)"""
