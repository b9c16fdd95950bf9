"""Scenario suites: many closed-loop demo runs from one YAML, one table and one figure (docs/simulation.md).

A suite file::

    name: families                    # names the output's table and figure
    scenarios: [tight_s_bend, loop]   # shipped names (config/scenarios) or paths, relative to the file
    seeds: [0, 1, 2]                  # the simulated chair's wheel-noise seeds (--chair-seed)
    laws: [feedforward]               # steering laws (--law; default: the demo's, feedforward)
    appearances: [{}, {sky: night}]   # repeat appearances ({}: the scenario's own)
    pipelines: [pipeline_lbp.yaml]    # optional (rosstuhl_nav/config names or paths)
    faults: [none, kidnap, cover]     # optional: injected failures (sim_demo --fault; none: a good repeat)
    timeout: 600                      # [s] wall time of one run before it is given up

expands into the product scenarios x appearances x faults x laws x
pipelines x seeds.  A fault run passes (``completed``) when the chair
stood still within 2 s of the injection and the goal aborted; a good run
whose goal ended with a localization failure is a false abort.
port), and all runs of one scenario share one output root, so the route is
taught once and repeated by every run; runs of one scenario go one after
the other (a task), tasks of different scenarios in parallel (``jobs``
threads here, or one task per worker of a Dask cluster, each with its own
``ROS_HOME``).  A run whose row is already in ``OUT/rows/`` is not run
again: an interrupted suite goes on where it stopped.

No ROS here: the runs are subprocesses; this module expands, schedules,
collects and writes.
"""
import csv
import hashlib
import itertools
import json
import math
import os
import re
import signal
import subprocess
import sys
import time
from concurrent.futures import ThreadPoolExecutor
from dataclasses import asdict, dataclass

from .errors import SimError

MAX_RUNS = 10000
KEYS = {"name", "scenarios", "seeds", "laws", "appearances", "pipelines", "faults", "timeout"}
COLUMNS = ("run", "scenario", "law", "appearance", "pipeline", "seed", "fault", "exit", "completed", "places",
           "cross_track_mean_m", "cross_track_p95_m", "cross_track_max_m", "final_distance_m", "aborted",
           "standstill_s", "asked_m", "driven_m", "reason", "wall_s")


class SuiteError(SimError):
    """A suite file or run that cannot be used; names the file and key."""


@dataclass(frozen=True)
class SuiteRun:
    """One closed-loop run of a suite (the demo's command-line options)."""
    scenario: str         # path of the scenario YAML
    seed: int
    law: str
    appearance: str       # YAML mapping text for --appearance, "" = the scenario's own
    pipeline: str         # "" = the demo's default
    fault: str = ""       # sim_demo --fault; "" = none (a good repeat)

    @property
    def id(self):
        """A file-name-safe id, unique within a suite (the options' digest; without a fault, as before faults)."""
        stem = os.path.splitext(os.path.basename(self.scenario))[0]
        options = asdict(self)
        if not self.fault:
            del options["fault"]
        digest = hashlib.sha256(json.dumps(options, sort_keys=True).encode()).hexdigest()[:8]
        return f"{stem}_{self.law}_s{self.seed}_{digest}"

    def argv(self, out):
        args = ["--scenario", self.scenario, "--law", self.law, "--chair-seed", str(self.seed), "--out", out,
                "--quiet"]
        if self.appearance:
            args += ["--appearance", self.appearance]
        if self.pipeline:
            args += ["--pipeline", self.pipeline]
        if self.fault:
            args += ["--fault", self.fault]
        return args


@dataclass(frozen=True)
class Suite:
    name: str
    runs: tuple           # SuiteRun, grouped by scenario in file order
    timeout: float
    source: str


def _list(data, key, default, kind, path):
    value = data.get(key, default)
    if not isinstance(value, list) or not value:
        raise SuiteError(f"{path}: {key} must be a non-empty list")
    for item in value:
        if not isinstance(item, kind) or isinstance(item, bool) and kind is not bool:
            raise SuiteError(f"{path}: {key}: {str(item)[:80]!r} is not a {getattr(kind, '__name__', kind)}")
    return value


def find_scenario(name, base, shipped):
    """Path of scenario ``name``: a file (relative to ``base``) or a shipped name (with or without .yaml)."""
    for candidate in (name if os.path.isabs(name) else os.path.join(base, name),
                      os.path.join(shipped, name), os.path.join(shipped, name + ".yaml")):
        if os.path.isfile(candidate):
            return os.path.abspath(candidate)
    return None


def load_suite(path, shipped_scenarios, laws=None):
    """The Suite of a YAML file; SuiteError naming the file and key for anything wrong.

    ``shipped_scenarios``: the folder of the shipped scenarios (names are looked up there).
    Every scenario is loaded and checked here, before any run starts.
    """
    import yaml
    from .sim_demo import STEERING_PRESETS
    from .sim_scenario import ScenarioError, load_scenario
    laws = tuple(sorted(STEERING_PRESETS)) if laws is None else laws   # the demo's --law choices
    try:
        with open(path) as f:
            data = yaml.safe_load(f.read(1 << 20))
    except (OSError, UnicodeDecodeError, yaml.YAMLError) as exc:
        raise SuiteError(f"{path}: cannot read the suite ({str(exc).splitlines()[0][:200]})") from None
    if not isinstance(data, dict):
        raise SuiteError(f"{path}: a suite is a mapping with {', '.join(sorted(KEYS))}")
    unknown = sorted(set(data) - KEYS)
    if unknown:
        raise SuiteError(f"{path}: unknown key {str(unknown[0])[:80]!r}; known: {', '.join(sorted(KEYS))}")
    base = os.path.dirname(os.path.abspath(path))
    scenarios = []
    for name in _list(data, "scenarios", None, str, path):
        found = find_scenario(name, base, shipped_scenarios)
        if found is None:
            shipped = sorted(os.path.splitext(f)[0] for f in os.listdir(shipped_scenarios)
                             if f.endswith(".yaml") and not f.endswith("_camera.yaml"))   # sim_camera's params
            raise SuiteError(f"{path}: scenarios: {name[:80]!r} is neither a file nor a shipped scenario "
                             f"({', '.join(shipped)})")
        try:
            load_scenario(found)
        except ScenarioError as exc:
            raise SuiteError(f"{path}: scenarios: {exc}") from None
        scenarios.append(found)
    seeds = _list(data, "seeds", [0], int, path)
    chosen_laws = _list(data, "laws", ["feedforward"], str, path)   # the demo's default
    for law in chosen_laws:
        if law not in laws:
            raise SuiteError(f"{path}: laws: unknown law {law[:80]!r} ({', '.join(laws)})")
    appearances = [_appearance(a, path) for a in _list(data, "appearances", [{}], dict, path)]
    pipelines = _list(data, "pipelines", [""], str, path)
    faults = _faults(data, path)
    timeout = data.get("timeout", 900)
    if not isinstance(timeout, (int, float)) or isinstance(timeout, bool) or not 0 < timeout < math.inf:
        raise SuiteError(f"{path}: timeout must be a positive number of seconds, got {str(timeout)[:80]!r}")
    name = data.get("name", os.path.splitext(os.path.basename(path))[0])
    if not isinstance(name, str) or not re.fullmatch(r"[A-Za-z0-9_.-]{1,64}", name):
        raise SuiteError(f"{path}: name must be 1-64 letters, digits, '_', '.', '-'")
    count = len(scenarios) * len(seeds) * len(chosen_laws) * len(appearances) * len(pipelines) * len(faults)
    if count > MAX_RUNS:
        raise SuiteError(f"{path}: {count} runs, more than {MAX_RUNS}")
    runs = tuple(SuiteRun(s, int(seed), law, look, pipe, fault)
                 for s, look, fault, law, pipe, seed in itertools.product(scenarios, appearances, faults, chosen_laws,
                                                                          pipelines, seeds))
    return Suite(name, runs, float(timeout), os.path.abspath(path))


def _faults(data, path):
    """The suite's faults ("" for none) of its ``faults`` list (default: none only)."""
    from .sim_faults import KINDS
    faults = _list(data, "faults", ["none"], str, path)
    for fault in faults:
        if fault != "none" and fault not in KINDS:
            raise SuiteError(f"{path}: faults: unknown fault {fault[:80]!r} (none, {', '.join(KINDS)})")
    return ["" if f == "none" else f for f in faults]


def _appearance(look, path):
    from .sim_scenario import ScenarioError, check_appearance
    try:
        check_appearance(look, f"{path}: appearances")
    except ScenarioError as exc:
        raise SuiteError(str(exc)) from None
    return json.dumps(look, sort_keys=True) if look else ""


def tasks(suite):
    """The runs grouped by scenario: each group runs in order (one taught memory), groups in parallel."""
    groups = {}
    for run in suite.runs:
        groups.setdefault(run.scenario, []).append(run)
    return list(groups.values())


def row_of(run, status, result, wall_s):
    """One table row of a run: the demo's exit status and its result.json (None: no result)."""
    r = result or {}

    def number(key):
        value = r.get(key)
        return round(float(value), 3) if isinstance(value, (int, float)) and math.isfinite(value) else None
    return {"run": run.id, "scenario": os.path.splitext(os.path.basename(run.scenario))[0], "law": run.law,
            "appearance": run.appearance or "{}", "pipeline": os.path.basename(run.pipeline) or "default",
            "seed": run.seed, "fault": run.fault or "none", "exit": status,
            "completed": bool(r.get("completed", False)),
            "places": f"{len(r.get('places_reached', []))}/{len(r.get('itinerary', []))}" if r else "",
            "cross_track_mean_m": number("cross_track_mean_m"), "cross_track_p95_m": number("cross_track_p95_m"),
            "cross_track_max_m": number("cross_track_max_m"), "final_distance_m": number("final_distance_m"),
            "aborted": _aborted(run, r), "standstill_s": number("standstill_s"), **_distances(run, r),
            "reason": str(r.get("reason", "no result"))[:200], "wall_s": round(wall_s, 1)}


def _distances(run, r):
    """asked_m and driven_m of a good run (None for a fault run): the itinerary's length and how much of it
    the chair drove before the goal ended (result.json, ground truth); a run without them (no result, it
    crashed or timed out) asked for the scenario's itinerary and drove nothing known."""
    if run.fault:
        return {"asked_m": None, "driven_m": None}
    asked, driven = r.get("asked_m"), r.get("driven_m")
    ok = all(isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v) for v in (asked, driven))
    if not ok:
        from .sim_scenario import load_scenario
        asked, driven = load_scenario(run.scenario).itinerary_length(), 0.0
    return {"asked_m": round(float(asked), 2), "driven_m": round(float(driven), 2)}


def _aborted(run, r):
    """Whether the goal ended by a localization failure (a fault run: without success); None: no result."""
    if not r:
        return None
    if run.fault:
        return bool(r.get("aborted", False))
    return "localization failure" in str(r.get("reason", ""))


OUTPUT_LINE = re.compile(r"^run: output in (\S+)")


def run_demo(run, root, timeout, command=("rosrun", "rosstuhl_sim", "sim_demo"), env=None):
    """Run one demo process; its row (exit status 124: timed out, the process group stopped)."""
    started = time.monotonic()
    text, status = _run_group(list(command) + run.argv(root), timeout, env)
    result = None
    for line in text.splitlines():
        m = OUTPUT_LINE.match(line)
        if m and os.path.isfile(os.path.join(m.group(1), "result.json")):
            with open(os.path.join(m.group(1), "result.json")) as f:
                result = json.load(f)
    row = row_of(run, status, result, time.monotonic() - started)
    if result is None:
        row["reason"] = (text.strip().splitlines() or ["no output"])[-1][:200]
    return row


def _run_group(argv, timeout, env):
    """(stdout + stderr, exit status) of ``argv`` in a session of its own.

    On timeout the whole group gets SIGINT (the demo stops its launch), then
    SIGKILL after 30 s: a run given up leaves no master or node behind.
    """
    proc = subprocess.Popen(argv, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True, env=env,
                            start_new_session=True)
    try:
        text, _ = proc.communicate(timeout=timeout)
        return text, proc.returncode
    except subprocess.TimeoutExpired:
        for sig, wait in ((signal.SIGINT, 30), (signal.SIGKILL, 10)):
            try:
                os.killpg(proc.pid, sig)
            except ProcessLookupError:
                break
            try:
                text, _ = proc.communicate(timeout=wait)
                break
            except subprocess.TimeoutExpired:
                text = ""
        return (text or "") + f"\nsuite: given up after {timeout:.0f} s", 124


def run_task(runs, out, timeout, command=("rosrun", "rosstuhl_sim", "sim_demo")):
    """One scenario's runs in order, each skipped when its row exists; returns their rows.

    Each task has its own ``ROS_HOME`` (``OUT/homes/<scenario>``) and output root
    (``OUT/demo``), so tasks on one machine or on workers of a cluster never share
    a master, a log folder or a taught memory in progress.
    """
    rows = []
    for run in runs:
        path = os.path.join(out, "rows", run.id + ".json")
        if os.path.isfile(path):
            with open(path) as f:
                rows.append(json.load(f))
            continue
        stem = os.path.splitext(os.path.basename(run.scenario))[0]
        env = dict(os.environ, ROS_HOME=os.path.join(out, "homes", stem))
        os.makedirs(env["ROS_HOME"], exist_ok=True)
        row = run_demo(run, os.path.join(out, "demo"), timeout, command, env)
        os.makedirs(os.path.dirname(path), exist_ok=True)
        with open(path + ".part", "w") as f:
            json.dump(row, f)
        os.replace(path + ".part", path)
        rows.append(row)
    return rows


def run_suite(suite, out, jobs=1, scheduler=None, progress=print, command=("rosrun", "rosstuhl_sim", "sim_demo")):
    """Every run of ``suite`` (resumable); the rows in the suite's order.

    ``scheduler``: a Dask scheduler address (``distributed.Client``), else
    ``jobs`` threads here.  ``progress`` gets one line per finished run.
    """
    groups = tasks(suite)
    done = [0]

    def report(rows):
        for row in rows:
            done[0] += 1
            verdict = "completed" if row["completed"] else f"NOT completed ({row['reason']})"
            progress(f"suite: {done[0]}/{len(suite.runs)} {row['run']}: {verdict}, cross-track p95 "
                     f"{row['cross_track_p95_m']} m, final {row['final_distance_m']} m, {row['wall_s']} s")
    if scheduler:
        from distributed import Client, as_completed
        client = Client(scheduler, timeout="10s")
        try:
            futures = [client.submit(run_task, g, out, suite.timeout, command, pure=False) for g in groups]
            for future in as_completed(futures):
                report(future.result())
        finally:
            client.close()
    else:
        with ThreadPoolExecutor(max(1, int(jobs))) as pool:
            for rows in pool.map(lambda g: run_task(g, out, suite.timeout, command), groups):
                report(rows)
    by_id = {}
    for run in suite.runs:
        with open(os.path.join(out, "rows", run.id + ".json")) as f:
            by_id[run.id] = json.load(f)
    return [by_id[run.id] for run in suite.runs]


def write_table(rows, out, name):
    """``OUT/NAME.csv`` and ``OUT/NAME.md`` (a Markdown table with a summary line); returns their paths."""
    csv_path, md_path = os.path.join(out, name + ".csv"), os.path.join(out, name + ".md")
    with open(csv_path, "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=COLUMNS)
        w.writeheader()
        w.writerows(rows)
    shown = [c for c in COLUMNS if c not in ("run", "exit")]
    lines = ["| " + " | ".join(shown) + " |", "|" + "---|" * len(shown)]
    lines += ["| " + " | ".join("" if r[c] is None else str(r[c]) for c in shown) + " |" for r in rows]
    lines += ["", summary_line(rows)]
    with open(md_path, "w") as f:
        f.write("\n".join(lines) + "\n")
    return csv_path, md_path


def summary_line(rows):
    good = [r for r in rows if r.get("fault", "none") == "none"]
    faults = [r for r in rows if r.get("fault", "none") != "none"]
    completed = sum(r["completed"] for r in good)
    worst = max((r["cross_track_p95_m"] for r in good if r["cross_track_p95_m"] is not None), default=None)
    line = f"{completed}/{len(good)} runs completed; worst cross-track p95 {worst} m"
    if any(r.get("aborted") is not None for r in good):
        line += f"; false aborts {sum(bool(r.get('aborted')) for r in good)}/{len(good)}"
    asked = sum(r.get("asked_m") or 0.0 for r in good)
    if asked > 0:
        driven = sum(r.get("driven_m") or 0.0 for r in good)
        line += f"; autonomy rate {autonomy_percent(driven, asked)} % ({driven:.1f} of {asked:.1f} m)"
    if faults:
        stops = [r["standstill_s"] for r in faults if r.get("standstill_s") is not None]
        line += (f"; failures stopped within 2 s and aborted {sum(r['completed'] for r in faults)}/{len(faults)}"
                 f" (slowest standstill {max(stops) if stops else None} s)")
    return line


def autonomy_percent(driven, asked):
    """VT&R's autonomy rate, distance driven without an abort / distance asked for, in percent: two decimals,
    rounded down (99.996 % is 99.99, never 100.00 while a metre is missing)."""
    return f"{math.floor(10000.0 * min(driven, asked) / asked) / 100:.2f}"


def write_figure(rows, out, name):
    """``OUT/NAME.png``: per run the cross-track mean / p95 / max and the final distance, not completed in red."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    labels = [f"{r['scenario']} {r['law'][:4]} s{r['seed']}" + ("" if r["appearance"] == "{}" else " *")
              for r in rows]
    fig, ax = plt.subplots(figsize=(max(6.0, 0.45 * len(rows) + 2), 4.5))
    x = list(range(len(rows)))
    for key, marker, text in (("cross_track_mean_m", "o", "cross-track mean"), ("cross_track_p95_m", "s", "p95"),
                              ("cross_track_max_m", "^", "max"), ("final_distance_m", "x", "final distance")):
        ax.scatter(x, [math.nan if r[key] is None else r[key] for r in rows], marker=marker, label=text)
    for i, r in enumerate(rows):
        if not r["completed"]:
            ax.axvspan(i - 0.5, i + 0.5, color="red", alpha=0.15, lw=0)
    from .sim_report import TARGETS          # the demo's own targets, so figure and verdict agree
    for level, text in ((TARGETS.cross_track_mean_m, "mean target"), (TARGETS.cross_track_p95_m, "p95 target"),
                        (TARGETS.final_distance_m, "final target"), (TARGETS.cross_track_max_m, "max target")):
        ax.axhline(level, color="grey", lw=0.6, ls=":")
        ax.text(len(rows) - 0.4, level, text, fontsize=7, va="bottom", ha="right", color="grey")
    ax.set_xticks(x)
    ax.set_xticklabels(labels, rotation=60, ha="right", fontsize=7)
    ax.set_ylabel("[m]")
    ax.set_title(f"suite {name}: {summary_line(rows)} (red: not completed; *: another appearance)", fontsize=9,
                 wrap=True)
    ax.legend(fontsize=7, loc="upper left")
    fig.tight_layout()
    path = os.path.join(out, name + ".png")
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def main(argv=None, shipped_scenarios=None, out=print):
    """``suite SUITE.yaml [--out DIR] [--jobs N | --scheduler ADDRESS]``: exit 0 when every run completed."""
    from omnicam.cli_args import OneLineParser
    p = OneLineParser(prog="rosrun rosstuhl_sim suite",
                      description="Run a scenario suite of closed-loop demo runs; one table and one figure.")
    p.add_argument("suite", help="suite YAML (docs/simulation.md)")
    p.add_argument("--out", default=None, help="output folder (default: ./suite_NAME); reused: finished runs skip")
    p.add_argument("--jobs", type=int, default=1, help="scenarios run at once on this machine (default 1)")
    p.add_argument("--scheduler", default=None, help="a Dask scheduler address: one task per scenario on its workers")
    args = p.parse_args(argv)
    try:
        suite = load_suite(args.suite, shipped_scenarios)
        if args.jobs < 1:
            raise SuiteError(f"--jobs must be >= 1, got {args.jobs}")
    except SuiteError as exc:
        print(f"suite: {exc}", file=sys.stderr)
        return 2
    folder = os.path.abspath(args.out or f"suite_{suite.name}")
    os.makedirs(folder, exist_ok=True)
    out(f"suite: {suite.name}: {len(suite.runs)} runs of {len(tasks(suite))} scenarios -> {folder}")
    rows = run_suite(suite, folder, args.jobs, args.scheduler, out)
    csv_path, md_path = write_table(rows, folder, suite.name)
    png = write_figure(rows, folder, suite.name)
    out(f"suite: wrote {csv_path}, {md_path} and {png}")
    out("suite: " + summary_line(rows))
    return 0 if all(r["completed"] for r in rows) else 1
