"""A node's parameters, read once from the parameter server into its ``*Params`` dataclass.

One default per parameter: the dataclass field's default.  A node calls
:func:`read_params` with its dataclass and ``rospy.get_param``; every field
is one private parameter ``~<field name>``, with the field's default where
the server has none.  Each package's ``config/<node>.yaml`` lists the same
parameters with the same values (the launch files load it with
``<rosparam>``, the navigation stack's way, and a user copies and edits it);
a test pins the file to the dataclass and to the docs table.

Values are checked here before the dataclass sees them: a parameter of a
``float`` field takes an int or a float (``.inf`` is "off" wherever a bound
can be off, the one convention), an ``int`` field an int, a ``bool`` field
a bool, a ``str`` field a string; anything else, and a NaN, is a
:class:`ParamError` naming the node's parameter, never a traceback from
deep inside the node.  The dataclass's own ``check()`` then checks ranges.
"""
import dataclasses
import math
import typing

from .errors import RosstuhlBaseError

__all__ = ["ParamError", "read_params", "read_params_or_exit", "param_names", "defaults", "check_range",
           "check_text", "check_texts", "short"]

MAX_ECHO = 200          # characters of a bad value quoted in an error
MAX_TEXT = 4096         # characters of a string parameter (a port, a topic, a frame id, a path)


class ParamError(RosstuhlBaseError, ValueError):
    """A parameter of the wrong type or value; the message names it (``~name: ...``)."""


def _fields(cls):
    if not dataclasses.is_dataclass(cls):
        raise TypeError(f"{cls!r} is not a dataclass")
    hints = typing.get_type_hints(cls)
    return [(f, hints[f.name]) for f in dataclasses.fields(cls) if f.init]


def _default(f):
    if f.default is not dataclasses.MISSING:
        return f.default
    if f.default_factory is not dataclasses.MISSING:
        return f.default_factory()
    raise TypeError(f"field {f.name} has no default: every node parameter needs one")


def param_names(cls):
    """The parameter names of ``cls`` (its init fields), in declaration order."""
    return [f.name for f, _ in _fields(cls)]


def defaults(cls):
    """{name: default} of ``cls``: what config/<node>.yaml must say."""
    return {f.name: _default(f) for f, _ in _fields(cls)}


def short(value, limit=MAX_ECHO):
    """``repr(value)``, cut to ``limit`` characters (a 1 MB bad value is not echoed whole)."""
    try:
        text = repr(value)
    except RecursionError:            # lists nested deeper than repr goes
        return f"a {type(value).__name__} nested too deep to show"
    return text if len(text) <= limit else f"{text[:limit]}... ({len(text)} characters)"


def check_range(name, value, low=-math.inf, high=math.inf, low_open=False, high_open=False, unit=""):
    """Raise ParamError (``~name must be ...``) unless ``low <= value <= high`` (``<`` where open).

    ``value`` is a float or int already (read_params coerced it); an infinite bound is no bound,
    an infinite value passes only an infinite bound (``.inf`` meaning "off").
    """
    below = value <= low if low_open else value < low
    above = value >= high if high_open else value > high
    if below or above:
        parts = []
        if low > -math.inf:
            parts.append(f"{'>' if low_open else '>='} {low:g}")
        if high < math.inf:
            parts.append(f"{'<' if high_open else '<='} {high:g}")
        span = " and ".join(parts) + (f" [{unit}]" if unit else "")
        raise ParamError(f"~{name} must be {span}, got {short(value)}")
    return value


def check_text(name, value, empty=False, limit=MAX_TEXT):
    """Raise ParamError unless ``value`` is a string of at most ``limit`` characters without control
    characters (NUL, newline, ...; no port, path, topic or frame has them) and not empty unless ``empty``."""
    if not isinstance(value, str):
        raise ParamError(f"~{name}: expected a string, got {short(value)}")
    if not value and not empty:
        raise ParamError(f"~{name} must not be empty")
    if len(value) > limit or any(ord(c) < 32 or c == "\x7f" for c in value):
        raise ParamError(f"~{name} must be at most {limit} characters without control characters, "
                         f"got {short(value)}")
    return value


def check_texts(name, values, limit=64):
    """Raise ParamError unless ``values`` is a list of at most ``limit`` non-empty strings (check_text each)."""
    if not isinstance(values, (list, tuple)) or len(values) > limit:
        raise ParamError(f"~{name} must be a list of at most {limit} strings, got {short(values)}")
    for value in values:
        check_text(name, value, limit=200)
    return values


def _coerce(name, kind, value):
    origin = typing.get_origin(kind)
    if kind is bool:
        if isinstance(value, bool):
            return value
        raise ParamError(f"~{name}: expected true or false, got {short(value)}")
    if kind is int:
        if isinstance(value, int) and not isinstance(value, bool):
            return value
        raise ParamError(f"~{name}: expected an integer, got {short(value)}")
    if kind is float:
        if isinstance(value, (int, float)) and not isinstance(value, bool):
            if math.isnan(value):
                raise ParamError(f"~{name}: NaN is not a value (use .inf for 'off' where a bound can be off)")
            return float(value)
        raise ParamError(f"~{name}: expected a number, got {short(value)}")
    if kind is str:
        if isinstance(value, str):
            return value
        raise ParamError(f"~{name}: expected a string, got {short(value)}")
    if kind in (list, tuple) or origin in (list, tuple):
        if isinstance(value, (list, tuple)):
            return list(value)
        raise ParamError(f"~{name}: expected a list, got {short(value)}")
    if origin is typing.Union or kind is typing.Any:
        return value    # structured values (lists of topics, ...): the dataclass's check() judges them
    raise TypeError(f"field {name}: unsupported parameter type {kind!r}")


def read_params(cls, get_param, prefix="~"):
    """``cls(**values).check()`` (or ``cls(**values)`` without a check) from ``get_param(prefix + name, default)``.

    Raises :class:`ParamError` naming the parameter for a value of the wrong type,
    and whatever ``check()`` raises (a ValueError naming it) for one out of range.
    """
    values = {}
    for f, kind in _fields(cls):
        values[f.name] = _coerce(f.name, kind, get_param(prefix + f.name, _default(f)))
    params = cls(**values)
    check = getattr(params, "check", None)
    if callable(check):
        checked = check()
        return params if checked is None else checked
    return params


def read_params_or_exit(cls, node, get_param, logfatal, prefix="~"):
    """:func:`read_params` for a node: a bad parameter is one fatal line naming node and parameter, exit status 2."""
    try:
        return read_params(cls, get_param, prefix)
    except ValueError as exc:
        logfatal(f"{node}: {exc}")
        raise SystemExit(2) from None
