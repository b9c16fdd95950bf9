"""``python3 -m omnicam ...``: the toolbox CLI (omnicam.cli)."""
import sys

from omnicam.cli import main

sys.exit(main())
