"""The first-order hydrostatic upwind finite volumes (Berthon & Foucher 2012) in 1D and 2D:
``operators`` (the numpy form and the solver, ``hydrostatic-upwind``), ``compiled`` and
``compiled2d`` (its numba kernels). Tests: ``tests/test_hydrostatic_upwind.py``,
``tests/test_backends.py``, ``tests/test_2d.py``."""
