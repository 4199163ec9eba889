"""Per-paper reproduction modules; see ``scripts/reproduce.py``."""
