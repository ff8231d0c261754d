"""``python -m opah`` is the ``opah`` command."""

import sys

from .cli import main

if __name__ == "__main__":
    sys.exit(main())
