"""``python -m dak.app [--port N]``: serve the app (what ``make app`` runs)."""

import sys

from dak.app.server import main

if __name__ == "__main__":
    sys.exit(main())
