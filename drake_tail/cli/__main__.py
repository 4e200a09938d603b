"""``python -m drake_tail.cli``: the ``drake-tail`` command line."""

import sys

from drake_tail.cli import main

sys.exit(main())
