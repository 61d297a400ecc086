"""``python -m certify`` is the ``certify`` command."""

from .cli import main

raise SystemExit(main())
