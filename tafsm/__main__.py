"""``python -m tafsm``: the same as the ``tafsm`` command."""

from .cli import main

raise SystemExit(main())
