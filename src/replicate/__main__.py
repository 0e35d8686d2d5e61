"""``python -m replicate ...`` is the ``replicate`` command (:mod:`replicate.cli`)."""

import sys

from replicate.cli import main

sys.exit(main())
