"""``python -m auv_mj.bench``: the benchmark's command line (:func:`auv_mj.bench.main`)."""

import sys

from auv_mj.bench import main

sys.exit(main())
