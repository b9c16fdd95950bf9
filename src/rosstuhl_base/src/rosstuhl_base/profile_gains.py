"""Write tuned velocity-controller gains into a chair profile's ``base:`` section, keeping the rest of the file.

A chair profile (rosstuhl_bringup, docs/bringup.md) is YAML written and
commented by hand, so the gains are set in its text, not by dumping a
re-read mapping: a key already in ``base:`` keeps its line, indentation and
comment and gets the new value; a missing key is added at the end of the
section; a missing section is added at the end of the file.  The result is
read back and compared (the new values in ``base:``, every other section as
before) before anything is written; the old file is kept as ``NAME.bak``.
Validating the whole profile is rosstuhl_bringup's (``rosrun
rosstuhl_bringup profile check FILE``); here the values stay within the
bounds they are given (the controller's dynamic_reconfigure bounds).
"""
import math
import os
import re
import shutil

import yaml

from .errors import RosstuhlBaseError


class ProfileGainsError(RosstuhlBaseError, ValueError):
    """A profile the gains cannot be written into; one line naming the file."""


SECTION = re.compile(r"^base:\s*(#.*)?$")
TOP_LEVEL = re.compile(r"^[^\s#]")


def yaml_float(value):
    """``value`` as a YAML float with 4 decimals (always with a point: ``1e-05`` would read as a string)."""
    if not math.isfinite(value):
        raise ProfileGainsError(f"gain {value!r} is not finite")
    text = f"{value:.4f}".rstrip("0")
    return text + "0" if text.endswith(".") else text


def read_profile_text(path):
    """The text of the profile at ``path`` and its parsed mapping; ProfileGainsError if it is not one."""
    try:
        with open(path) as f:
            text = f.read()
        data = yaml.safe_load(text)
    except OSError as exc:
        raise ProfileGainsError(f"{path}: cannot read the profile ({exc.strerror})") from None
    except yaml.YAMLError as exc:
        raise ProfileGainsError(f"{path}: not YAML ({' '.join(str(exc).split())})") from None
    data = {} if data is None else data
    if not isinstance(data, dict) or not isinstance(data.get("base", {}) or {}, dict):
        raise ProfileGainsError(f"{path}: not a chair profile (a mapping of sections, base: a mapping)")
    return text, data


def _section_span(lines):
    """(first, end) line indices of the ``base:`` section's body, or None."""
    for i, line in enumerate(lines):
        if SECTION.match(line.rstrip("\n")):
            end = i + 1
            while end < len(lines) and not TOP_LEVEL.match(lines[end]):
                end += 1
            while end > i + 1 and (not lines[end - 1].strip() or lines[end - 1].startswith("#")):
                end -= 1      # trailing blank lines and column-0 comments belong to what follows
            return i + 1, end
    return None


NOTE_PREFIX = "# gains tuned by rosstuhl_base tune"


def set_base_gains(text, gains, path="profile", note=""):
    """``text`` with ``base.<name>: value`` for each of ``gains`` ({name: float}); comments kept.

    ``note``: one line said as a comment ``NOTE_PREFIX note`` first in the section (an older such
    line is replaced, so tuning twice leaves one).  ProfileGainsError (naming ``path``) when
    ``base:`` is there but not as a block (``base: {...}``)."""
    lines = text.splitlines(keepends=True)
    if lines and not lines[-1].endswith("\n"):
        lines[-1] += "\n"
    span = _section_span(lines)
    if span is None:
        if any(re.match(r"^base\s*:", ln) for ln in lines):
            raise ProfileGainsError(f"{path}: the base section could not be edited in place (not a block of "
                                    f"KEY: VALUE lines): set {', '.join(sorted(gains))} by hand")
        lines += ["base:\n"]
        span = (len(lines), len(lines))
    first, end = span
    indent = next((re.match(r"^(\s+)\S", ln).group(1) for ln in lines[first:end]
                   if re.match(r"^\s+[^\s#]", ln)), "  ")
    added = []
    for name, value in gains.items():
        pattern = re.compile(rf"^(\s+{re.escape(name)}:\s*)([^#\n]*?)(\s*#.*)?$")
        for i in range(first, end):
            match = pattern.match(lines[i].rstrip("\n"))
            if match:
                lines[i] = match.group(1) + yaml_float(value) + (match.group(3) or "") + "\n"
                break
        else:
            added.append(f"{indent}{name}: {yaml_float(value)}\n")
    lines[end:end] = added
    if note:
        line = f"{indent}{NOTE_PREFIX} {note}\n"
        if first < len(lines) and lines[first].strip().startswith(NOTE_PREFIX):
            lines[first] = line
        else:
            lines.insert(first, line)
    return "".join(lines)


def check_written(path, old, new_text, gains):
    """ProfileGainsError unless ``new_text`` reads as ``old`` (a mapping) with ``gains`` in ``base:``."""
    new = yaml.safe_load(new_text)
    expected = dict(old)
    expected["base"] = dict(old.get("base") or {}, **{k: float(yaml_float(v)) for k, v in gains.items()})
    if new != expected:
        raise ProfileGainsError(f"{path}: the base section could not be edited in place (unusual layout?): "
                                f"set {', '.join(sorted(gains))} by hand")


def write_gains(path, gains, out=None, note=""):
    """Write ``gains`` (and the comment ``note``) into the profile ``path`` (or into ``out``, a copy with them);
    returns (written, backup).

    In place, the old file is first copied to ``path + ".bak"`` (backup None when ``out`` is given).
    The new text goes to a temporary file that replaces the target, so a crash leaves one of the two.
    """
    text, old = read_profile_text(path)
    new_text = set_base_gains(text, gains, path, note)
    check_written(path, old, new_text, gains)
    target, backup = out or path, None
    if out is None:
        backup = path + ".bak"
        shutil.copy2(path, backup)
    tmp = target + ".tmp"
    try:
        with open(tmp, "w") as f:
            f.write(new_text)
        os.replace(tmp, target)
    except OSError as exc:
        raise ProfileGainsError(f"{target}: cannot write the profile ({exc.strerror})") from None
    return target, backup
