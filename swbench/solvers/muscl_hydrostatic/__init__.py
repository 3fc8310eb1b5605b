"""Second-order MUSCL finite volumes with hydrostatic reconstruction (Audusse et al. 2004):
``operators`` (the numpy form and the solver, ``muscl-hydrostatic``), ``compiled`` (its numba
kernel). Tests: ``tests/test_muscl.py``, ``tests/test_backends.py``."""
