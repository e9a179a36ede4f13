"""``python -m dak.teaching handout DIR``: the exercise notebooks without their solutions."""

import sys

from dak.teaching.handout import main

if __name__ == "__main__":
    sys.exit(main())
