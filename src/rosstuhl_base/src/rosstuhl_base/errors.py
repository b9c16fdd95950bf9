"""The base of the errors rosstuhl_base raises on purpose (e.g. a bad IMU profile).

Each also derives from the built-in type it always was (ValueError).
"""


class RosstuhlBaseError(Exception):
    """A mistake in rosstuhl_base's input; the message names the file and field."""
