"""Deprecated alias of :mod:`opah.scene`: ``from opah.scene import Sphere, Scene, ...``.

Kept so that ``import opah.obstacles`` and ``from opah.obstacles import ...`` go on working: every
name is the one of :mod:`opah.scene`. Nothing inside the package imports this one.
"""

import warnings

from .scene import *  # noqa: F403
from .scene import __all__  # noqa: F401

warnings.warn(
    "opah.obstacles is deprecated: import from opah.scene", DeprecationWarning, stacklevel=2
)
