"""Deprecated alias of :mod:`opah.scene`: ``from opah.scene import Sphere, Scene, ...``.

Kept so that ``import opah.obstacles`` and ``from opah.obstacles import ...`` go on working: the
module imported is :mod:`opah.scene` itself. Nothing inside the package imports this one.
"""

import sys
import warnings

from . import scene as _target

warnings.warn(
    "opah.obstacles is deprecated: import from opah.scene", DeprecationWarning, stacklevel=2
)
# The import system hands on what sys.modules holds once this file has run: the real module.
sys.modules[__name__] = _target
