"""``python -m lera_flow`` runs the ``lera-flow`` command."""

from lera_flow.cli import main

raise SystemExit(main())
