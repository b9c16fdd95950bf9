"""The base of the errors xenocan's Python side raises (a bad profile, candump log or replay).

Each also derives from the built-in type it always was (ValueError,
RuntimeError).  The C++ core raises ValueError (std::invalid_argument: bad
URL, frame, profile field) and RuntimeError (a transport that cannot open).
"""


class XenocanError(Exception):
    """A mistake in xenocan's input; the message names the file and field."""
