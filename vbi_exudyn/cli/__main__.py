"""``python -m vbi_exudyn.cli``: the ``vbi`` command."""
import sys

from vbi_exudyn.cli.main import main

sys.exit(main())
