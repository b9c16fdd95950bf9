"""argparse pieces for the project's CLIs: one-line usage errors (status 2), checked numbers.

Light on purpose (argparse and math only), so any CLI can use them without
loading OpenCV.
"""
import argparse
import math

__all__ = ["OneLineParser", "int_in", "float_in", "finite_float", "cut_message"]

MAX_MESSAGE = 400       # [characters] of a usage error; argparse quotes the user's argument whole


def cut_message(message, limit=MAX_MESSAGE):
    """``message`` on one line, its middle cut when it is longer than ``limit`` (a 100 KB argument)."""
    message = " ".join(str(message).split())
    if len(message) <= limit:
        return message
    return f"{message[:limit // 2]}... ({len(message)} characters) ...{message[-limit // 4:]}"


class OneLineParser(argparse.ArgumentParser):
    """argparse, but a usage mistake is one line (``prog: error: ...``, at most ~MAX_MESSAGE characters)
    and status 2."""

    def error(self, message):
        self.exit(2, f"{self.prog}: error: {cut_message(message)}\n")


def int_in(lower, upper):
    """An argparse type: an integer in [lower, upper]."""
    def parse(text):
        try:
            value = int(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"not an integer: {text!r}") from None
        if not lower <= value <= upper:
            raise argparse.ArgumentTypeError(f"must be in {lower}..{upper}, got {value}")
        return value
    return parse


def finite_float(text):
    """An argparse type: a finite number (NaN and infinities are refused)."""
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"not a number: {text!r}") from None
    if not math.isfinite(value):
        raise argparse.ArgumentTypeError(f"must be a finite number, got {text!r}")
    return value


def float_in(lower, upper):
    """An argparse type: a finite number in [lower, upper]."""
    def parse(text):
        value = finite_float(text)
        if not lower <= value <= upper:
            raise argparse.ArgumentTypeError(f"must be in {lower:g}..{upper:g}, got {value:g}")
        return value
    return parse
