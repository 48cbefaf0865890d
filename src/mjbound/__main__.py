"""`python -m mjbound` (and `mjpython -m mjbound view` on macOS)."""

import sys

from .cli import main

sys.exit(main())
