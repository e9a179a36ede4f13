"""``python -m dak``: the command-line interface."""

import sys

from dak.cli import main

sys.exit(main())
