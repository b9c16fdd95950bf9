"""Reading a small text or YAML file the user names, refusing anything else in one line.

Every loader of a user's file (calibrations, pipelines, tau files, chair
profiles, scenarios) reads it through :func:`read_text` or :func:`load_yaml`,
so a FIFO, a device, a directory, a binary file, a file far larger than any
such file, YAML nested deeper than the parser goes and a YAML syntax error
are each one line naming the file, never a hang, a traceback or a
many-line parser dump.  The file is opened with ``O_NONBLOCK`` and checked
through its descriptor before it is read: a FIFO with no writer would
otherwise block the open forever.
"""
import os
import re
import stat

MAX_TEXT = 200          # the longest piece of a user's input quoted in an error [characters]
# Flow collections ([...], {...}) nested deeper than this are refused before PyYAML sees them: it takes
# quadratic time in the depth (4 s at 1000 levels) before its own RecursionError at a few hundred.
MAX_FLOW_DEPTH = 100
_OPEN_CLOSE = str.maketrans({"[": "(", "{": "(", "]": ")", "}": ")"})


def short(value, limit=MAX_TEXT):
    """``repr(value)`` cut to ``limit`` characters: a 1 MB string in a file is quoted, not echoed whole."""
    text = repr(value)
    return text if len(text) <= limit else f"{text[:limit]}... ({len(text)} characters)"


def one_line(text, limit=MAX_TEXT):
    """``text`` with its whitespace runs (newlines too) made one space, cut to ``limit`` characters."""
    text = " ".join(str(text).split())
    return text if len(text) <= limit else text[:limit] + "..."


def _kind(mode):
    for test, name in ((stat.S_ISDIR, "a directory"), (stat.S_ISFIFO, "a FIFO"), (stat.S_ISCHR, "a device"),
                       (stat.S_ISBLK, "a device"), (stat.S_ISSOCK, "a socket")):
        if test(mode):
            return name
    return "not a regular file"


def read_text(path, max_bytes, error, what="file"):
    """The UTF-8 text of the regular file ``path``; ``error`` (an exception class) with one line otherwise."""
    try:
        fd = os.open(path, os.O_RDONLY | os.O_NONBLOCK)
    except OSError as exc:
        raise error(f"{path}: cannot read the {what} ({exc.strerror})") from None
    try:
        st = os.fstat(fd)
        if not stat.S_ISREG(st.st_mode):
            raise error(f"{path}: {_kind(st.st_mode)}, not a {what}")
        if st.st_size > max_bytes:
            raise error(f"{path}: {st.st_size} bytes: a {what} holds at most {max_bytes}")
        chunks, size = [], 0
        while size <= max_bytes:
            chunk = os.read(fd, max_bytes + 1 - size)
            if not chunk:
                break
            chunks.append(chunk)
            size += len(chunk)
    except OSError as exc:
        raise error(f"{path}: cannot read the {what} ({exc.strerror})") from None
    finally:
        os.close(fd)
    data = b"".join(chunks)
    if len(data) > max_bytes:
        raise error(f"{path}: more than {max_bytes} bytes: a {what} holds at most {max_bytes}")
    try:
        return data.decode("utf-8")
    except UnicodeDecodeError as exc:
        raise error(f"{path}: not a text file (byte {exc.start} is not UTF-8)") from None


def flow_depth(text, limit=MAX_FLOW_DEPTH):
    """The deepest nesting of brackets and braces in ``text``, counted up to ``limit`` + 1.

    Brackets in quoted strings count too: a conservative bound for :func:`load_yaml`'s check
    (no file of ours nests brackets a hundred deep, in strings or not).
    """
    depth = deepest = 0
    for c in re.sub(r"[^\[\]{}]", "", text).translate(_OPEN_CLOSE):
        depth = depth + 1 if c == "(" else max(depth - 1, 0)
        if depth > deepest:
            deepest = depth
            if deepest > limit:
                break
    return deepest


def load_yaml(path, max_bytes, error, what="file"):
    """The YAML document in ``path`` (see :func:`read_text`); a syntax error or deep nesting is ``error``."""
    import yaml
    text = read_text(path, max_bytes, error, what)
    if flow_depth(text) > MAX_FLOW_DEPTH:
        raise error(f"{path}: not valid YAML (lists or mappings nested more than {MAX_FLOW_DEPTH} deep: "
                    f"not a {what})")
    try:
        return yaml.safe_load(text)
    except yaml.YAMLError as exc:
        raise error(f"{path}: not valid YAML ({one_line(exc)})") from None
    except RecursionError:
        raise error(f"{path}: not valid YAML (nested too deeply to be a {what})") from None
