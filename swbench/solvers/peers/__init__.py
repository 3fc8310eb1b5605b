"""The peers: codes practitioners use, each run through swbench's cases as a solver plugin and
each an optional dependency (its version in the run key): ``anuga_de`` (ANUGA's DE0/DE1),
``pyclaw_fwave`` (PyClaw's f-wave and GeoClaw's augmented Riemann solvers), ``pysph_swe``
(PySPH's SWE-SPH). Tests: ``tests/test_anuga.py``, ``tests/test_pyclaw.py``, ``tests/test_pysph.py``."""
