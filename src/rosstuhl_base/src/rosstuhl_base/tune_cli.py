"""``tune``'s arguments and its printed report (the node is ``nodes/tune``; docs/base.md, "Tuning").

    rosrun rosstuhl_base tune [chair:=NAME | profile:=FILE] [out:=FILE] [write:=false]
                              [require:=SOURCE,...] [stale_s:=0.5] [PARAM:=VALUE ...]

PARAM is a field of :class:`rosstuhl_base.tune.TuneParams` (``space:=6``,
``hold:=3``, ``linear_levels:=[0.2,0.3]``, ...) or of its
:class:`~rosstuhl_base.tune.Targets` (``rise_s:=0.8``).  ``chair:=NAME`` is
rosstuhl_bringup's ``config/profiles/NAME.yaml``; the tuned gains are written
into the profile (the old one kept as ``.bak``) or into ``out:=FILE``, and
only when every tuned step meets the targets.  A profile with an emergency
button (``serial.emergency_button``) makes ``stop/emergency_button`` a
required live source.  Exit status: 0 tuned (and
written), 1 tuned gains miss a target (nothing written), 2 a bad argument or
profile, 3 refused (the chain is not fit to drive), 4 aborted while driving.
"""
import math
from dataclasses import dataclass, fields, replace

import yaml

from .profile_gains import ProfileGainsError, read_profile_text
from .tune import GAIN_NAMES, Targets, TuneError, TuneParams

TUNE_FIELDS = {f.name for f in fields(TuneParams)} - {"targets", "neighbours"}
TARGET_FIELDS = {f.name for f in fields(Targets)}
OWN = ("chair", "profile", "out", "write", "require", "stale_s")


@dataclass(frozen=True)
class TuneArgs:
    profile: str = ""        # the profile file the gains go into ("": none, report only)
    out: str = ""            # write a copy there instead of the profile itself
    write: bool = True
    require: tuple = ()      # stop sources that must be live besides those heard
    stale_s: float = 0.5
    params: TuneParams = TuneParams()


LISTS = ("linear_levels", "angular_levels", "tau_c")
TEXTS = ("chair", "profile", "out", "require")


def _number(value):
    if isinstance(value, str):
        try:
            return float(value)      # 1e-3: YAML 1.1 reads it as a string
        except ValueError:
            return None
    return float(value) if isinstance(value, (int, float)) and not isinstance(value, bool) else None


def _value(key, text):
    """The argument ``key:=text`` as its type; TuneError naming it if it is not."""
    if key in TEXTS:
        return text
    value = yaml.safe_load(text) if text else None
    if key == "write":
        if not isinstance(value, bool):
            raise TuneError(f"tune: write: {text!r} is not true or false")
        return value
    if key in LISTS:
        numbers = [_number(v) for v in value] if isinstance(value, list) else [None]
        if not numbers or None in numbers:
            raise TuneError(f"tune: {key}: {text!r} is not a list of numbers ([0.2, 0.4])")
        return tuple(numbers)
    number = _number(value if value is not None else text)
    if number is None or not math.isfinite(number):
        raise TuneError(f"tune: {key}: {text!r} is not a number")
    return number


def parse_args(argv, find_profile):
    """TuneArgs from ``NAME:=VALUE`` arguments; ``find_profile(name)`` -> the file of ``chair:=name``.

    TuneError (one line) on a mistake; the profile is read (not yet validated) so that a missing or
    broken file is refused before anything starts."""
    groups = {"own": {}, "tune": {}, "targets": {}}
    for arg in argv:
        key, sep, text = arg.partition(":=")
        if not sep:
            raise TuneError(f"tune: {arg!r} is not NAME:=VALUE")
        group = "own" if key in OWN else "tune" if key in TUNE_FIELDS else "targets" if key in TARGET_FIELDS else None
        if group is None:
            raise TuneError(f"tune: {key}: unknown argument (known: {', '.join(OWN)}, "
                            f"{', '.join(sorted(TUNE_FIELDS | TARGET_FIELDS))})")
        groups[group][key] = _value(key, text)
    own = groups["own"]
    params = replace(TuneParams(**groups["tune"]), targets=Targets(**groups["targets"])).check()
    if not all(v > 0 for v in vars(params.targets).values()):
        raise TuneError(f"tune: targets must be > 0, got {vars(params.targets)}")
    if own.get("stale_s", 0.5) <= 0:
        raise TuneError(f"tune: stale_s: {own['stale_s']} is not > 0")
    profile = find_profile(own["chair"]) if own.get("chair") else own.get("profile", "")
    require = tuple(s for s in own.get("require", "").split(",") if s)
    if profile:
        try:
            _, data = read_profile_text(profile)
        except ProfileGainsError as exc:
            raise TuneError(f"tune: {exc}") from None
        serial = data.get("serial") if isinstance(data.get("serial"), dict) else {}
        if serial.get("emergency_button") and "emergency_button" not in require:
            require += ("emergency_button",)     # a chair with a button: it must be live
    return TuneArgs(profile=profile, out=own.get("out", ""), write=own.get("write", True), require=require,
                    stale_s=own.get("stale_s", 0.5), params=params)


def _fmt(value, unit=""):
    return "never" if math.isinf(value) else f"{value:.2f}{unit}"


def report_lines(result, targets):
    """The before/after table of a TuneResult: one line per segment, the models and the gains."""
    lines = [f"{'segment':<22} {'gains':<8} {'rise':>7} {'overshoot':>10} {'ss error':>9} {'ramp rms':>9}  verdict"]
    for before, after in zip(result.before, result.after):
        seg = before.segment
        name = f"{seg.kind} {seg.axis} {seg.level:g}"
        for label, track in (("shipped", before), ("tuned", after)):
            m = track.metrics
            if m is None:
                lines.append(f"{name:<22} {label:<8} {'':>7} {'':>10} {'':>9} {track.rms:>9.3f}")
                continue
            verdict = "meets" if m.meets(targets, seg.axis) else "misses"
            lines.append(f"{name:<22} {label:<8} {_fmt(m.rise_s, ' s'):>7} {m.overshoot_pct:>9.1f}% "
                         f"{m.ss_error:>9.3f} {'':>9}  {verdict}")
    lines.append(f"targets: rise <= {targets.rise_s:g} s, overshoot <= {targets.overshoot_pct:g} %, "
                 f"ss error <= {targets.ss_linear:g} m/s, {targets.ss_angular:g} rad/s")
    for axis, m in result.models.items():
        lines.append(f"model {axis}: gain {m.gain:.3f} per deflection, tau {m.tau:.2f} s, delay {m.delay:.2f} s")
    lines.append("gains: " + ", ".join(f"{n} {result.shipped[n]:.3f} -> {result.gains[n]:.3f}" for n in GAIN_NAMES))
    return lines
