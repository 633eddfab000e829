"""``python -m delta_bt``: the ``delta-bt`` command line."""

import sys

from delta_bt.cli import main

sys.exit(main())
