"""python -m tawex_pin: the tawex command line."""

import sys

from .cli.main import main

sys.exit(main())
