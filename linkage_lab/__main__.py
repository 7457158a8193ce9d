"""``python -m linkage_lab``: the command line of :mod:`linkage_lab.cli` (``linkage-lab solve``, ``linkage-lab export``)."""

import sys

from .cli import main

sys.exit(main())
