"""`python -m mjbound.cli` (the same as `mjbound`)."""

import sys

from . import main

sys.exit(main())
