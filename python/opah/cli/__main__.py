"""``python -m opah.cli`` is the ``opah`` command."""

import sys

from . import main

if __name__ == "__main__":
    sys.exit(main())
