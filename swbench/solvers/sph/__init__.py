"""The seed's SPH family: naive, renormalised and well-balanced SPH (``sph-naive``,
``sph-renormalised``, ``sph-wb``). ``operators`` (1D) and ``operators2d`` (2D) are the numpy
forms, with the derivations in their docstrings; ``compiled`` and ``compiled2d`` their numba
kernels; ``kernels`` the smoothing kernels both use. Tests: ``tests/test_sph.py``,
``tests/test_kernels.py``, ``tests/test_backends.py``, ``tests/test_2d.py``."""
