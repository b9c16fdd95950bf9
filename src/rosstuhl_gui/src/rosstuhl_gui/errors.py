"""The base of the errors rosstuhl_gui raises on purpose (remote calls, CLI usage, UDP keys and datagrams)."""


class RosstuhlGuiError(Exception):
    """A remote call, command line, key file or datagram that cannot be served; the message says why."""
