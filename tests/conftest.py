"""Shared test configuration: headless matplotlib, quiet gymnasium warnings about unbounded boxes."""

from __future__ import annotations

import os

os.environ.setdefault("MPLBACKEND", "Agg")
