"""``python3 -m xenocan dump URL [--log FILE]`` (see xenocan.dump)."""
import sys

from xenocan.dump import main

sys.exit(main())
