"""``python -m fuzzybench`` = ``fuzzy-envs``."""

from fuzzybench.cli import main

raise SystemExit(main())
