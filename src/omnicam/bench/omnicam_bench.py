#!/usr/bin/env python3
"""Benchmark of omnicam's kernels, printed side by side (see docs/performance.md).

    bench/omnicam_bench.py [--json] [--repeats N] [--quick]

Same as ``omnicam bench``; run it on an otherwise idle machine.
"""
import sys

from omnicam.cli import main

if __name__ == "__main__":
    sys.exit(main(["bench", *sys.argv[1:]]))
