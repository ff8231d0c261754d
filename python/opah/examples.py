"""Deprecated alias of :mod:`opah.paper.examples`: ``from opah.paper import paper``.

Kept so that ``from opah.examples import paper`` goes on working (``opah.examples.paper(1)``,
the attribute, does not warn): every name is the one of :mod:`opah.paper.examples`.
Nothing inside the package imports this one.
"""

import warnings

from .paper.examples import *  # noqa: F403
from .paper.examples import __all__  # noqa: F401

warnings.warn(
    "opah.examples is deprecated: import from opah.paper.examples", DeprecationWarning, stacklevel=2
)
