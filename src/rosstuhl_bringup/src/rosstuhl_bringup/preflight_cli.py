"""``preflight``: check the running chair for a few seconds, one line per check, exit 0 only when safe to drive.

    rosrun rosstuhl_bringup preflight [chair:=NAME | profile:=FILE] [overrides:="SECTION.KEY=VALUE ..."]
                                      [PARAM:=VALUE ...]

Without ``chair:=``/``profile:=`` it checks against the profile the running
stack was started with (the param ``bringup/profile``).  PARAM is a field of
:class:`rosstuhl_bringup.preflight.PreflightParams` (``window_s:=6``,
``record_minutes:=30``, ...).  Each line is ``LEVEL NAME: message -> what
to do`` (docs/bringup.md); the last is ``preflight: safe to drive`` (exit 0)
or ``preflight: NOT safe to drive: N failed`` (exit 1).  A bad argument,
profile or parameter: one line, exit 2; no master: one line, exit 3.
"""
import shlex
import sys
from dataclasses import fields

import yaml

from omnicam.cli_args import cut_message
from rosstuhl_bringup.preflight import PreflightError, PreflightParams, run_checks, safe_to_drive
from rosstuhl_bringup.profile import ProfileError, load_profile
from rosstuhl_bringup.profile_cli import find_package, profile_path

PARAMS = {f.name: f.type for f in fields(PreflightParams)}


def number(text, kind):
    """``text`` as a ``kind`` (float or int; ``1e9`` too, which YAML 1.1 reads as a string), else as YAML
    (for PreflightParams.check to refuse with its one line)."""
    try:
        return (float if kind in (float, "float") else int)(text)
    except ValueError:
        return yaml.safe_load(text)


def parse_args(argv):
    """``(profile name or file or None, overrides, PreflightParams)`` from ``NAME:=VALUE`` arguments."""
    source, overrides, values = None, [], {}
    for arg in argv:
        key, sep, value = arg.partition(":=")
        if not sep:
            raise PreflightError(f"preflight: {arg!r} is not NAME:=VALUE")
        if key in ("chair", "profile"):
            source = value
        elif key == "overrides":
            overrides = shlex.split(value)
        elif key in PARAMS:
            values[key] = number(value, PARAMS[key])
        else:
            raise PreflightError(f"preflight: {key}: unknown argument (chair, profile, overrides, "
                                 f"{', '.join(sorted(PARAMS))})")
    try:
        params = PreflightParams(**values)
    except TypeError as exc:
        raise PreflightError(f"preflight: {exc}") from None
    return source, overrides, params.check()


def report(checks, out=sys.stdout):
    """Print one line per check and the verdict; the exit status (0 safe, 1 not)."""
    for check in checks:
        print(check.line(), file=out)
    failed = sum(c.level == "fail" for c in checks)
    if safe_to_drive(checks):
        print("preflight: safe to drive", file=out)
        return 0
    print(f"preflight: NOT safe to drive: {failed} failed", file=out)
    return 1


def main(argv=None):
    argv = sys.argv[1:] if argv is None else argv
    try:
        source, overrides, params = parse_args([a for a in argv if not a.startswith("__")])
        profile = None if source is None else load_profile(profile_path(source), find_package, overrides)
    except (PreflightError, ProfileError) as exc:
        print(cut_message(f"preflight: {exc}" if isinstance(exc, ProfileError) else str(exc)), file=sys.stderr)
        return 2
    import rosgraph
    import rospy
    from rosstuhl_bringup import preflight_ros
    if not rosgraph.is_master_online():
        print(f"preflight: no ROS master at {rosgraph.get_master_uri()}: start the chair first", file=sys.stderr)
        return 3
    rospy.init_node("preflight", anonymous=True, disable_signals=True)
    if profile is None:
        try:
            profile = preflight_ros.running_profile()
        except (KeyError, ProfileError) as exc:
            print(f"preflight: no running profile ({exc}): give chair:=NAME", file=sys.stderr)
            return 2
    collector = preflight_ros.PreflightCollector()
    rospy.sleep(params.window_s)
    samples = collector.take(preflight_ros.storage_folder(profile), profile)
    return report(run_checks(samples, profile, params))
