"""``python -m gesto.cli``: the ``gesto`` command."""

import sys

from gesto.cli.main import main

sys.exit(main())
