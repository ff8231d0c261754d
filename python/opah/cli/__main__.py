"""``python -m opah.cli`` is the ``opah`` command."""

import sys

from . import main

sys.exit(main())
