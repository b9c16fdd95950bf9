"""The teach-and-repeat demo on the simulated chair, without ROS: options, files and progress text.

``scripts/run`` (``rosrun rosstuhl_sim sim_demo``) starts ``sim_demo.launch``
(base system on the simulated chair + navigation + simulated camera) on a
master of its own, then

1. **teach**: a scripted driver (:mod:`rosstuhl_sim.demonstrator`) drives
   the chair along the scenario's route on ``cmd_vel`` while the real
   recorder records (start, mark_place at each place, stop);
   With ``--experience APPEARANCE`` (repeatable) the same route is then
   taught again under each appearance, each a memory of its own with the
   same places: the repeat's plan gets them as other experiences of its
   segments (docs/navigation.md, "Multi-experience memories");
2. **repeat**: puts the chair down beside the first place, yawed, changes
   the lighting and sends a FollowRoute goal through actionlib;
3. **report**: measures the repeat on the ground truth
   (:mod:`rosstuhl_sim.sim_report`) and writes ``result.json`` and
   ``result.png``.

A memory taught once is reused by later runs of the same scenario
(:meth:`Scenario.teach_key`) unless ``--reteach`` is given.  This module
holds the parts that need no ROS: the command line, where files go, the
record of a teaching (``teach.json``) and the progress lines; the node
``nodes/sim_demo`` does the driving.
"""
import json
import math
import os
import time
from dataclasses import asdict, dataclass, field
from typing import Dict, List

from omnicam.cli_args import OneLineParser, int_in
from omnicam.text_files import one_line, short

from rosstuhl_gui.remote import itinerary_reached

from .sim_scenario import MAX_START_OFFSET_M, MAX_START_YAW_DEG, Scenario, ScenarioError, check_appearance
from .errors import SimError

# --law NAME: navigation.launch arguments over rosstuhl_nav/config/navigation.yaml
# (docs/navigation.md, "Closed-loop steering").  "feedforward" is the file as it is.
STEERING_PRESETS = {
    "feedforward": {},
    "converging": {"law": "converging"},
    "dissertation": {"law": "heading", "subcolumn": "false", "off_route": "false", "snapshot_turn_deg": "inf",
                     "max_advance_per_m": "inf", "gate": "inf", "settle_count": "1"},
}


# Bumped when the recorder's snapshot rule changes, so that an older memory is taught again.
SNAPSHOT_RULE = "distance+turn+end+marks/3"


def memory_settings(law):
    """What a memory taught for a steering law depends on besides the scenario."""
    from rosstuhl_nav.recorder import RecorderNodeParams
    turn = STEERING_PRESETS[law].get("snapshot_turn_deg", str(RecorderNodeParams.snapshot_turn_deg))
    return {"snapshot_rule": SNAPSHOT_RULE, "snapshot_turn_deg": turn}


class DemoError(SimError):
    """Something the user can fix (bad option, scenario, missing memory); one line, exit status 2."""


def default_out_dir():
    home = os.environ.get("ROS_HOME") or os.path.join(os.path.expanduser("~"), ".ros")
    return os.path.join(home, "rosstuhl_demo")


def build_parser():
    p = OneLineParser(
        prog="scripts/run",
        description="Teach a route to the simulated chair and repeat it with visual route following; "
                    "prints the followed route's numbers and writes result.json and result.png.")
    p.add_argument("--scenario", default=None,
                   help="scenario: a YAML file (a relative path from here) or the name of a shipped one in "
                        "rosstuhl_sim/config/scenarios (default: default; docs/simulation.md)")
    p.add_argument("--out", default=None, help=f"output folder (default: {default_out_dir()})")
    p.add_argument("--reteach", action="store_true", help="teach again even if this scenario's memory exists")
    p.add_argument("--teach-only", action="store_true", help="teach (or reuse) and stop before the repeat")
    p.add_argument("--pipeline", default=None,
                   help="pipeline YAML (default: rosstuhl_nav/config/pipeline_lbp.yaml; e.g. pipeline_sobel.yaml)")
    p.add_argument("--law", choices=sorted(STEERING_PRESETS), default="feedforward",
                   help="steering: feedforward (default: converging plus the taught turn rate), converging or the "
                        "dissertation's heading-only law")
    p.add_argument("--offset", type=float, default=None, help="start offset [m] beside the route (+ = left)")
    p.add_argument("--yaw", type=float, default=None, help="start yaw [deg] relative to the route")
    p.add_argument("--appearance", default=None,
                   help="repeat appearance as a YAML mapping, e.g. '{sky: forest, gain: 0.7}'")
    p.add_argument("--teach-appearance", default=None, metavar="APPEARANCE",
                   help="the first teaching's appearance (default: the scenario's teach_appearance), a YAML mapping")
    p.add_argument("--experience", action="append", default=[], metavar="APPEARANCE",
                   help="after the first teaching, teach the route again under this appearance (a YAML mapping, "
                        "e.g. '{sky: sunset, gain: 0.6}'): another experience of the same route; repeatable")
    p.add_argument("--repeat-calibration", default=None, metavar="CALIBRATION",
                   help="repeat with another camera (knowledge transfer): a calibration file, or a name in "
                        "rosstuhl_sim/config or omnicam/config, e.g. lorenav_640x480.yaml")
    p.add_argument("--no-knowledge-transfer", action="store_true",
                   help="the image aligner compares another camera's snapshots as the pipeline gives them "
                        "(to see what --repeat-calibration does without knowledge transfer)")
    p.add_argument("--chair-seed", type=int_in(0, 2 ** 32 - 1), default=0,
                   help="seed of the simulated chair's wheel noise")
    p.add_argument("--timeout", type=float, default=None, help="give the repeat up after this many seconds")
    p.add_argument("--gui", action="store_true", help="also show the Kivy touchscreen GUI (needs a display)")
    p.add_argument("--rviz", action="store_true", help="also open rviz with the route views (needs a display)")
    p.add_argument("--quiet", action="store_true", help="no progress lines, only the summary")
    p.add_argument("--real-time", action="store_true",
                   help="run on the wall clock as the real chair does (default: lockstep simulated time, as fast "
                        "as the camera renders and the nodes answer; docs/simulation.md)")
    p.add_argument("--rate-cap", type=float, default=None, metavar="FACTOR",
                   help="lockstep: at most FACTOR simulated seconds per wall second (default: no cap)")
    add_fault_options(p)
    return p


def add_fault_options(p):
    """--fault, --fault-at, --kidnap-m: a repeat with an injected failure (rosstuhl_sim.fault_trials)."""
    from .sim_faults import KINDS
    p.add_argument("--fault", choices=KINDS, default=None,
                   help="inject a failure into the repeat: kidnap (the chair put down off the route), cover, "
                        "uniform or freeze (the camera); the run passes when the chair stands still within "
                        "2 s and the goal aborts")
    p.add_argument("--fault-at", type=float, default=None,
                   help="[m] driven before the failure is injected (default: 70 %% of the route)")
    p.add_argument("--kidnap-m", type=float, default=5.0, help="[m] how far off the route a kidnap puts the chair")


def parse_args(argv):
    args = build_parser().parse_args(argv)
    for name, bound in (("offset", MAX_START_OFFSET_M), ("yaw", MAX_START_YAW_DEG), ("timeout", math.inf)):
        value = getattr(args, name)
        if value is not None and not math.isfinite(value):
            raise DemoError(f"--{name} must be a finite number, got {value}")
        if value is not None and abs(value) > bound:
            raise DemoError(f"--{name} must be within +-{bound:g} (a scenario's limit), got {value:g}")
    if args.timeout is not None and args.timeout <= 0:
        raise DemoError(f"--timeout must be > 0 s, got {args.timeout}")
    if args.rate_cap is not None and not (math.isfinite(args.rate_cap) and args.rate_cap > 0):
        raise DemoError(f"--rate-cap must be a number > 0 (simulated s per wall s), got {args.rate_cap}")
    if args.rate_cap is not None and args.real_time:
        raise DemoError("--rate-cap is for lockstep simulated time; --real-time runs at 1x")
    for name in ("fault_at", "kidnap_m"):
        value = getattr(args, name)
        if value is not None and not (math.isfinite(value) and value > 0):
            raise DemoError(f"--{name.replace('_', '-')} must be a positive number of metres, got {value}")
    if (args.gui or args.rviz) and not os.environ.get("DISPLAY"):
        raise DemoError(f"--{'gui' if args.gui else 'rviz'} needs a display: DISPLAY is not set "
                        "(e.g. run under xvfb-run, or without the option)")
    return args


def appearance_option(text, option):
    """The mapping of an appearance option (``--appearance``, ``--teach-appearance``, ``--experience``).

    Raises DemoError naming ``option``: longer than 1000 characters, not YAML, not a mapping, or not an
    appearance (:func:`rosstuhl_sim.sim_scenario.check_appearance`).
    """
    import yaml
    if len(text) > 1000:
        raise DemoError(f"{option}: {len(text)} characters; a mapping of at most 1000")
    try:
        look = yaml.safe_load(text)
    except (yaml.YAMLError, RecursionError) as exc:
        raise DemoError(f"{option} is not YAML: {one_line(exc)}") from None
    if not isinstance(look, dict):
        raise DemoError(f"{option} must be a mapping, e.g. '{{gain: 0.7}}', got {short(text)}")
    try:
        check_appearance(look, option)
    except ScenarioError as exc:
        raise DemoError(str(exc)) from None
    return look


def apply_overrides(scenario: Scenario, args):
    """The scenario with the command line's --offset, --yaw, --appearance, --teach-appearance, --timeout and
    --repeat-calibration applied.

    Also checks ``args.experience`` and puts their mappings in ``args.experiences``.
    """
    if args.offset is not None:
        scenario.start_offset = args.offset
    if args.yaw is not None:
        scenario.start_yaw_deg = args.yaw
    if args.timeout is not None:
        scenario.timeout = args.timeout
    if args.appearance is not None:
        scenario.appearance = appearance_option(args.appearance, "--appearance")
    if getattr(args, "teach_appearance", None) is not None:
        scenario.teach_appearance = appearance_option(args.teach_appearance, "--teach-appearance")
    if getattr(args, "repeat_calibration", None) is not None:
        scenario.repeat_calibration = args.repeat_calibration
    args.experiences = [appearance_option(text, "--experience") for text in getattr(args, "experience", [])]
    # Another experience teaches the scenario's own route again, a fault is placed on it: of a network they
    # would cover one route of several.
    for option, used in (("--experience", args.experiences), ("--fault", getattr(args, "fault", None))):
        if used and scenario.routes:
            raise DemoError(f"{option} takes a single-route scenario; {scenario.source} has "
                            f"{len(scenario.routes) + 1} routes (routes:)")
    return scenario


def full_appearance(look):
    """Every Appearance field of the mapping ``look`` (the others at their defaults): what sim/appearance
    needs to switch to ``look`` whatever was shown before (it applies a mapping over the current one)."""
    return asdict(check_appearance(look, "appearance"))


def _is_xy(p):
    return isinstance(p, list) and len(p) == 2 and all(
        isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v) for v in p)


def _check_teaching(t, path):
    """DemoError naming the file and field of a teach.json value of the wrong type."""
    kinds = dict(key=str, session=str, created=str, snapshots=int, duration_s=float)
    for name, kind in kinds.items():
        value = getattr(t, name)
        ok = isinstance(value, (int, float)) and math.isfinite(value) if kind is float else isinstance(value, kind)
        if isinstance(value, bool) or not ok:
            raise DemoError(f"{path}: {name}: must be a {kind.__name__}, got {short(value)}")
    if not isinstance(t.taught_xy, list) or not all(_is_xy(p) for p in t.taught_xy):
        raise DemoError(f"{path}: taught_xy: must be a list of [x, y] in m")
    if not isinstance(t.places_xy, dict):
        raise DemoError(f"{path}: places_xy: must map place names to [x, y] in m, got {short(t.places_xy)}")
    bad = next((name for name, p in t.places_xy.items() if not _is_xy(p)), None)
    if bad is not None:
        raise DemoError(f"{path}: places_xy.{short(bad)}: must be [x, y] in m, got {short(t.places_xy[bad])}")
    if not isinstance(t.experiences, list) or not all(
            isinstance(e, dict) and isinstance(e.get("session"), str) and isinstance(e.get("appearance"), dict)
            for e in t.experiences):
        raise DemoError(f"{path}: experiences: must be a list of {{session: name, appearance: mapping, ...}}")
    if not isinstance(t.routes, list):
        raise DemoError(f"{path}: routes: must be a list of {{name, session, snapshots, taught_xy, places_xy}}")
    for k, r in enumerate(t.routes):
        ok = isinstance(r, dict) and isinstance(r.get("name"), str) and isinstance(r.get("session"), str) \
            and isinstance(r.get("taught_xy"), list) and len(r["taught_xy"]) >= 2 \
            and all(_is_xy(p) for p in r["taught_xy"]) and isinstance(r.get("places_xy"), dict) \
            and all(_is_xy(p) for p in r["places_xy"].values())
        if not ok:
            raise DemoError(f"{path}: routes[{k}]: must be {{name, session, snapshots, taught_xy: [[x, y], ...], "
                            f"places_xy: {{place: [x, y]}}}}, got {short(r)}")


@dataclass
class Teaching:
    """What a teaching left (``<out>/<scenario>-<key>/teach.json``)."""
    key: str
    session: str
    snapshots: int
    taught_xy: List[List[float]]                  # ground truth path while recording [m]
    places_xy: Dict[str, List[float]]             # ground truth where each place was marked [m]
    duration_s: float = 0.0
    created: str = ""
    # Other experiences of the route (--experience): {session, snapshots, appearance} each, in teaching order
    experiences: List[dict] = field(default_factory=list)
    # A network's further routes (the scenario's ``routes:``), each a memory of its own, in teaching order:
    # {name, session, snapshots, taught_xy, places_xy} each
    routes: List[dict] = field(default_factory=list)

    def others(self):
        """The further routes' taught paths as the report takes them: [(Polyline, places_xy)]."""
        import numpy as np
        from .route_geometry import Polyline
        return [(Polyline(np.asarray(r["taught_xy"], dtype=float)), {k: tuple(v) for k, v in r["places_xy"].items()})
                for r in self.routes]

    def save(self, path):
        tmp = path + ".part"
        with open(tmp, "w") as f:
            json.dump(asdict(self), f)
        os.replace(tmp, path)

    @classmethod
    def load(cls, path):
        """The record in ``path``; DemoError naming the file for one that is unreadable or not a record."""
        if os.path.exists(path) and not os.path.isfile(path):     # a FIFO would block the open
            raise DemoError(f"{path}: not a regular file")
        try:
            with open(path) as f:
                teaching = cls(**json.load(f))
        except (OSError, ValueError, TypeError, RecursionError) as exc:
            raise DemoError(f"{path}: not a teaching record ({one_line(exc)})") from None
        _check_teaching(teaching, path)
        return teaching


@dataclass
class Layout:
    """Where one scenario's files live."""
    root: str

    @property
    def storage(self):
        return os.path.join(self.root, "storage")

    @property
    def teaching(self):
        return os.path.join(self.root, "teach.json")

    @property
    def camera_params(self):
        return os.path.join(self.root, "sim_camera.yaml")

    def run_folder(self, law):
        stamp = time.strftime("%Y-%m-%d-%H-%M-%S", time.gmtime())
        return os.path.join(self.root, "runs", f"{stamp}_{law}")


def teach_settings(law, experiences=()):
    """What a scenario's taught memories depend on besides the scenario: the recorder's settings for ``law``
    and the appearances of the other experiences (none: the key of a single teaching, as before)."""
    settings = memory_settings(law)
    if experiences:
        settings["experiences"] = list(experiences)
    return settings


def layout_for(out_dir, scenario: Scenario, law="feedforward", experiences=()):
    key = scenario.teach_key(teach_settings(law, experiences))
    return Layout(os.path.join(out_dir, f"{scenario.name}-{key}"))


def _world_path(route, spacing):
    """A route's points about ``spacing`` [m] apart, its last point included, rounded to mm."""
    pts = route.points
    step = max(1, int(round(spacing / max(route.length / max(len(pts) - 1, 1), 1e-9))))
    path = [[round(float(x), 3), round(float(y), 3)] for x, y in pts[::step]]
    if path[-1] != [round(float(pts[-1][0]), 3), round(float(pts[-1][1]), 3)]:
        path.append([round(float(pts[-1][0]), 3), round(float(pts[-1][1]), 3)])
    return path


def camera_params(scenario: Scenario, appearance=None, spacing=0.25):
    """sim_camera's params for a scenario: world seed, every route as one of the world's paths (the world
    is generated around all of them), camera rate/height."""
    paths = [_world_path(r.route, spacing) for r in scenario.all_routes()]
    return {"world_seed": scenario.world_seed, "paths": paths, "rate": scenario.camera_rate,
            "camera_height": scenario.camera_height,
            "appearance": dict(scenario.teach_appearance if appearance is None else appearance)}


@dataclass
class DemoProgress:
    """One progress line a second at most (``print`` is passed in)."""
    out: object = print
    period: float = 1.0
    quiet: bool = False
    _last: float = field(default=-math.inf)

    def __call__(self, now, text, force=False):
        if self.quiet:
            return
        if force or now - self._last >= self.period:
            self._last = now
            self.out(text)


def teach_line(phase, travelled, length, places, snapshots=None):
    text = f"[{phase}] {travelled:5.1f} / {length:.1f} m, places marked: {' '.join(places) or '-'}"
    if snapshots is not None:
        text += f", {snapshots} snapshots"
    return text


def report_lines(res):
    """The report's console lines of a :class:`rosstuhl_sim.sim_report.RepeatResult` (besides its summary):
    what the route server said, each itinerary place reached or MISSED (ground truth), each target ok or
    MISSED."""
    server = itinerary_reached(res.server_places_reached, res.itinerary)
    lines = [f"the route server said {'success' if res.success else 'failure'} ({res.reason}); it passed "
             f"{len(server)}/{len(res.itinerary)} of the itinerary's places"]
    for p in res.places:
        where = ("never came to it" if p["t_s"] is None else
                 f"at {p['t_s']:.0f} s, {p['distance_m']:.2f} m from the place")
        lines.append(f"  {'reached' if p['reached'] else 'MISSED '} {p['place']} ({p['order']}/{len(res.places)}) "
                     f"{where}" + (", turned round there" if p["turn_round"] else ""))
    lines += [f"  {'ok    ' if ok else 'MISSED'} {name}" for name, ok in res.targets.items()]
    return lines


def driving_heading(heading, reverse):
    """The hypothesis' heading [rad] in the driving direction: on a leg driven against the taught direction
    the snapshot looks backwards (``reverse``), so its raw heading is about +-pi; returned in [-pi, pi)."""
    return math.remainder(heading + (math.pi if reverse else 0.0), 2 * math.pi)


def repeat_line(elapsed, travelled, reached, itinerary, index, idf, heading, cross, reverse=False):
    """The console line of the repeat; ``reached``: the itinerary's places reached so far (ground truth, in
    order), ``heading`` [rad] the hypothesis' (printed in the driving direction), ``cross`` [m] to the leg
    being driven."""
    return (f"[repeat] {elapsed:5.0f} s, {travelled:5.1f} m driven, places {len(reached)}/{len(itinerary)}"
            f" ({' '.join(reached) or '-'}), snapshot {index}, IDF {idf:.3g},"
            f" heading {math.degrees(driving_heading(heading, reverse)):+5.1f} deg, cross-track {cross:+.2f} m")


def event_line(event, places, t0, reach_m=0.5):
    """The console line of a :class:`rosstuhl_sim.leg_tracking.PlaceEvent` (``places``: the itinerary's
    length, ``t0`` [s]: when the goal was sent)."""
    at = f"({event.order}/{places}) at {event.t - t0:.0f} s, {event.distance:.2f} m from the place"
    if event.kind == "start":
        return f"[repeat] start at {event.place} ({event.order}/{places}), {event.distance:.2f} m from the place"
    if event.kind == "reached":
        return f"[repeat] reached {event.place} {at}"
    if event.kind == "missed":
        return f"[repeat] MISSED {event.place} {at} (more than {reach_m} m)"
    return f"[repeat] turning round at {event.place}"


#: A tau whose r@p1 threshold accepts fewer of the taught views' own correct matches than this (its recall)
#: lies under many correct matches: a good repeat under another light is slowed down (above tau alone only
#: slows the chair, docs/navigation.md "When the chair is lost").
MIN_TAU_RECALL = 0.5


def tau_lines(tau, path, note):
    """The console lines about failure detection: "failure detection on: tau X ..." and, where tau is
    suspicious (not a positive number, or a recall on the taught views under ``MIN_TAU_RECALL``), a warning."""
    import yaml
    try:
        with open(path) as f:
            recall = (yaml.safe_load(f) or {}).get("recall")
    except (OSError, yaml.YAMLError, AttributeError):
        recall = None
    recall = recall if isinstance(recall, (int, float)) and not isinstance(recall, bool) else None
    lines = [f"failure detection on: tau {tau:.4g} of the taught memory"
             + (f" (recall {recall:.2f} on its taught views)" if recall is not None else "") + f" ({path}, {note})"]
    if not (math.isfinite(tau) and tau > 0):
        lines.append(f"WARNING: tau {tau:.4g} is not a positive number: every view counts as lost "
                     "(calibrate the memory again: memory calibrate SESSION)")
    elif recall is not None and recall < MIN_TAU_RECALL:
        lines.append(f"WARNING: tau {tau:.4g} is suspicious: at the taught views' own threshold only {recall:.0%} "
                     "of their correct matches pass, so a good repeat under other light is slowed down")
    return lines


def ensure_tau(storage_root, session, pipeline_file):
    """The taught memory's own tau (failure detection on): the recorder's tau file, calibrated now if missing.

    A memory taught before the recorder calibrated (or with ``calibrate_tau``
    off) gets its tau file here.  Returns (tau, path, note) for the report.
    """
    from rosstuhl_nav import memory_tau
    from rosstuhl_nav.storage import Storage
    from omnicam.cascade import load_tau_file
    from omnicam.cascade import TauFileError
    storage = Storage(storage_root)
    try:
        spec, idf = memory_tau.read_pipeline_file(pipeline_file)
        path = memory_tau.tau_path(storage, session)
        note = "calibrated by the recorder"
        if not os.path.exists(path):
            path, _ = memory_tau.calibrate_session(storage, session, spec, idf)
            note = "calibrated now (the memory had no tau file)"
        return load_tau_file(path, spec, idf), path, note
    except (memory_tau.MemoryTauError, TauFileError, ValueError) as exc:
        raise DemoError(f"failure detection: {exc}") from None


def idf_summary(hypotheses, tau):
    """Max and 95th percentile of the hypotheses' IDF and the largest IDF / tau ratio (detection's headroom)."""
    import numpy as np
    idf = np.array([row[3] for row in hypotheses or []], dtype=float)
    idf = idf[np.isfinite(idf)]
    if idf.size == 0:
        return {}
    ratio = float(idf.max()) / tau if tau is not None and math.isfinite(tau) and tau > 0 else None
    return {"tau": round(float(tau), 4) if tau is not None and math.isfinite(tau) else None,
            "idf_max": round(float(idf.max()), 4), "idf_p95": round(float(np.percentile(idf, 95)), 4),
            "idf_max_over_tau": None if ratio is None else round(ratio, 3)}


@dataclass
class PlanTeachings:
    """Which teaching (memory) and tau each (snapshot index, experience number) of a loaded plan stands for.

    From the aligner's layout: ``segment_starts``, the memory and tau of each segment (experience 0 is the
    plan's own memory of the segment the index lies in: a plan may take each segment from another memory)
    and the memory and tau of each other experience (number k at ``k - 1``).  Unknown taus are NaN.
    """
    segment_starts: List[int] = field(default_factory=list)
    segment_memories: List[str] = field(default_factory=list)
    segment_taus: List[float] = field(default_factory=list)
    experience_memories: List[str] = field(default_factory=list)
    experience_taus: List[float] = field(default_factory=list)

    def of(self, index, number):
        """(memory, tau) of snapshot ``index`` compared in experience ``number``; ("?", NaN) where unknown."""
        import bisect
        nan = float("nan")
        if number > 0:
            k = number - 1
            if k >= len(self.experience_memories):
                return "?", nan
            tau = self.experience_taus[k] if k < len(self.experience_taus) else nan
            return self.experience_memories[k], tau
        k = max(0, bisect.bisect_right(self.segment_starts, index) - 1)
        if k >= len(self.segment_memories):
            return "?", nan
        return self.segment_memories[k], (self.segment_taus[k] if k < len(self.segment_taus) else nan)


def experience_summary(hypotheses, teachings: PlanTeachings):
    """Which teaching steered the repeat and its IDF headroom: ``hypotheses`` rows (t, index, heading, idf,
    reverse, experience); ``teachings`` maps each row to its memory and that memory's tau.

    Returns {"steered_by": {memory: share of the hypotheses}, "idf_over_own_tau_p95", "..._max"}: each
    hypothesis' IDF over the tau of the teaching it came from (the localizer's own test); {} without rows.
    """
    import numpy as np
    rows = [r for r in hypotheses or [] if len(r) >= 6 and math.isfinite(r[3])]
    if not rows:
        return {}
    count, ratios = {}, []
    for r in rows:
        name, tau = teachings.of(int(r[1]), int(r[5]))
        count[name] = count.get(name, 0) + 1
        if math.isfinite(tau) and tau > 0:
            ratios.append(r[3] / tau)
    out = {"steered_by": {n: round(c / len(rows), 3) for n, c in sorted(count.items())}}
    if ratios:
        out["idf_over_own_tau_p95"] = round(float(np.percentile(ratios, 95)), 3)
        out["idf_over_own_tau_max"] = round(float(np.max(ratios)), 3)
    return out


def calibration_path(name, what, load=False):
    """The path of camera calibration ``name``: as given when absolute, else in rosstuhl_sim/config, else in
    omnicam/config (the real cameras' shipped calibrations, e.g. lorenav_640x480.yaml).

    DemoError naming ``what`` when there is no such file, or (``load``) when it is no calibration.
    """
    import rospkg
    path = name
    if not os.path.isabs(name):
        packs = rospkg.RosPack()
        found = [p for p in (os.path.join(packs.get_path(k), "config", name) for k in ("rosstuhl_sim", "omnicam"))
                 if os.path.isfile(p)]
        path = found[0] if found else name
    if not os.path.isfile(path):
        raise DemoError(f"{what} {name}: no such file (nor in rosstuhl_sim/config or omnicam/config)")
    if load:
        from omnicam.models import CalibrationError, load_calibration
        try:
            load_calibration(path)
        except CalibrationError as exc:
            raise DemoError(f"{what}: {exc}") from None
    return path


def shipped_scenarios(folder):
    """Names of the scenarios in ``folder`` (``NAME.yaml``; ``*_camera.yaml`` are sim_camera's parameters)."""
    try:
        names = os.listdir(folder)
    except OSError:
        return []
    return sorted(n[:-5] for n in names if n.endswith(".yaml") and not n.endswith("_camera.yaml"))


def find_scenario(name, shipped_folder, cwd=None):
    """The scenario file ``--scenario NAME`` means: a file (a relative path from ``cwd``, default the
    process's current directory), else a shipped scenario (``NAME`` or ``NAME.yaml`` in ``shipped_folder``).

    Raises DemoError (one line listing the shipped names) when it is neither.
    """
    path = name if os.path.isabs(name) else os.path.join(cwd or os.getcwd(), name)
    if os.path.isfile(path):
        return os.path.abspath(path)
    base = name[:-5] if name.endswith(".yaml") else name
    shipped = shipped_scenarios(shipped_folder)
    if os.sep not in name and base in shipped:
        return os.path.join(shipped_folder, base + ".yaml")
    raise DemoError(f"--scenario {name}: {os.path.abspath(path)}: cannot read (no such file) and no shipped "
                    f"scenario of that name; shipped: {', '.join(shipped) or 'none'}")
