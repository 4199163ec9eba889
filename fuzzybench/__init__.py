"""The experiments as a library: the policy registry, the benchmark, the ID-data collection and the
paper reproductions, importable from the installed project (``import fuzzybench.benchmark``).

Layering: ``fuzzybench`` may import ``fuzzy_envs``, ``agents`` and ``baselines``; none of those ever
imports ``fuzzybench``. The command line (``scripts/*.py`` and the ``fuzzy-envs`` console script,
:mod:`fuzzybench.cli`) only parses arguments, calls into this package and writes.
"""
