"""The paper's worked examples under their short public name: ``opah.examples.paper(1)``.

They live in :mod:`opah.paper.examples` with everything else about the paper.
"""

from .paper.examples import paper, polygon, tables

__all__ = ["paper", "polygon", "tables"]
