"""python -m tawex_pin: the tawex command line."""

import sys

from tawex_pin.cli import main

sys.exit(main())
