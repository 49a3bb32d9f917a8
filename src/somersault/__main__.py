"""``python -m somersault``: the same as the ``somersault`` command."""

import sys

from .cli import main

sys.exit(main())
