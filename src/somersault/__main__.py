"""Command line (the top layer): ``python -m somersault``, the ``somersault`` command."""

import sys

from .cli import main

sys.exit(main())
