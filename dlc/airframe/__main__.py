"""``python -m dlc.airframe``: regenerate the aircraft (same as ``python -m dlc.airframe.build``)."""

import sys

from dlc.airframe.build import main

sys.exit(main())
