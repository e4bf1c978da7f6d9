"""``python -m motioncore`` runs the command line."""

import sys

from motioncore.cli import main

sys.exit(main())
