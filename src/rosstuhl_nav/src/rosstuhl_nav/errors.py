"""The one error base of rosstuhl_nav.

Every error rosstuhl_nav raises on purpose derives from :class:`NavError`,
so a caller (a CLI, a node, another package) can catch them all in one
clause; those that are also bad values derive from ValueError as well.
The representation pipeline's errors are omnicam's
(:class:`omnicam.pipeline.PipelineError`), not a namesake of ours.
"""


class NavError(Exception):
    """Base of rosstuhl_nav's errors; the message says what is wrong, for the user."""


class ServiceUnavailable(NavError):
    """A service a runner needs (planner, aligner) did not answer; the message says which and why."""
