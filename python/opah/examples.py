"""Deprecated alias of :mod:`opah.paper.examples`: ``from opah.paper import paper``.

Kept so that ``from opah.examples import paper`` goes on working (``opah.examples.paper(1)``,
the attribute, does not warn): the module imported is :mod:`opah.paper.examples` itself.
Nothing inside the package imports this one.
"""

import sys
import warnings

from .paper import examples as _target

warnings.warn(
    "opah.examples is deprecated: import from opah.paper.examples", DeprecationWarning, stacklevel=2
)
# The import system hands on what sys.modules holds once this file has run: the real module.
sys.modules[__name__] = _target
