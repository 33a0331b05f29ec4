"""``python -m dlc`` = the ``dlc`` command line (:mod:`dlc.cli`)."""

import sys

from dlc.cli import main

sys.exit(main())
