"""Built-in swbench solver plugins, registered through the ``swbench.solvers`` entry points.

One folder per solver family, each read top to bottom: ``operators`` (the numpy form, which is
the reference: the scheme, its derivation in the module docstring, the solver classes),
``compiled`` and ``compiled2d`` (its numba kernels, bit-identical to the numpy form):

- ``hydrostatic_upwind/``: first-order FV with hydrostatic upwinding (Berthon & Foucher 2012), 1D and 2D
- ``muscl_hydrostatic/``: MUSCL with hydrostatic reconstruction (Audusse et al. 2004), 1D
- ``sph/``: the seed's SPH family (naive, renormalised, well-balanced), 1D (``operators``) and
  2D (``operators2d``), and the smoothing kernels they share (``kernels``)
- ``peers/``: the codes practitioners use, run through swbench's cases (ANUGA, PyClaw and
  GeoClaw's Riemann solvers, PySPH's SWE-SPH); each an optional dependency

Shared by the families: ``fluxes`` (the numerical fluxes, numpy and compiled scalar forms) and
``layout`` (jittered point sets). The compile helpers are ``swbench.jit``. Their tests:
``tests/test_hydrostatic_upwind.py``, ``tests/test_muscl.py``, ``tests/test_sph.py``,
``tests/test_kernels.py``, ``tests/test_2d.py``, ``tests/test_backends.py`` (numba against
numpy) and the peers' ``tests/test_anuga.py``, ``tests/test_pyclaw.py``, ``tests/test_pysph.py``.
"""
