"""``python -m nem``: the ``nem`` command."""

import sys

from nem.cli import main

sys.exit(main())
