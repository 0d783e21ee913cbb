"""``python -m inkedu``: the same command line as the ``inkedu`` script.

See :mod:`inkedu.cli`.
"""

import sys

from .cli import main

if __name__ == "__main__":
    sys.exit(main())
