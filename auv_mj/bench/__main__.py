"""``python -m auv_mj.bench``: the same as ``auv-mj bench`` (one parser, in :mod:`auv_mj.cli`)."""

import sys

from auv_mj.cli import main

sys.exit(main(["bench", *sys.argv[1:]]))
