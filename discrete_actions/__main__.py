"""``python -m discrete_actions``: see ``discrete_actions.cli``."""

import sys

from .cli import main

sys.exit(main())
