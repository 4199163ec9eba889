"""fuzzy_envs: Gymnasium/PyBullet environments for fuzzy, classical and learned manipulator control.

``import fuzzy_envs`` registers every environment; ``fuzzy_envs.ENV_IDS`` lists them.
"""

from __future__ import annotations

from fuzzy_envs.registration import ENV_IDS, register_envs

register_envs()

__version__ = "0.1.0"
__all__ = ["ENV_IDS", "__version__"]
