"""One rule for every command-line tool of the workspace: a user mistake is one line on stderr and status 2.

Every executable in a package's ``nodes/`` or ``scripts/`` that is not a
node (``*_node``, docs/architecture.md's naming rule) is a CLI and must be
in ``MISTAKES`` below, so a new CLI cannot dodge the rule.  Each is run as
the shell runs it (its own process) with a usage mistake and, where it
takes files, a missing one; none of these gets as far as starting ROS or
sending traffic.  It checks every package, so it lives in the workspace's own
tests/ folder, above them all.
"""
import concurrent.futures
import os
import re
import subprocess
import sys

import pytest

SRC = os.path.abspath(os.path.join(os.path.dirname(__file__), "..", "src"))

# CLI (package/dir/name) -> [(argv, what stderr's one line must match)]
MISTAKES = {
    "omnicam/nodes/omnicam": [
        (["compare", "--bogus"], r"^omnicam compare: error: "),
        (["unwrap", "/nonexistent/in.png", "/nonexistent/out.png", "--calib", "/nonexistent/calib.yaml"],
         r"^omnicam unwrap: error: /nonexistent/calib.yaml: no such calibration file$"),
    ],
    "rosstuhl_nav/nodes/memory": [
        (["--bogus"], r"^memory: error: "),
        (["--storage", "/nonexistent/storage", "list"], r"^memory: /nonexistent/storage: no such storage root"),
        (["unpack", "/nonexistent/s.bag"], r"^memory: /nonexistent/s.bag: no such snapshots bag$"),
        (["--storage", "/", "pack", "--pipeline", "/nonexistent/p.yaml", "s"], r"^memory: /nonexistent/p.yaml: "),
    ],
    "rosstuhl_sim/nodes/sim_demo": [
        (["--law", "bogus"], r"^scripts/run: error: argument --law: invalid choice"),
        (["--rate-cap", "0"], r"^run: --rate-cap must be a number > 0 \(simulated s per wall s\), got 0.0$"),
        (["--experience", "{sky: mars}"], r"^run: --experience: sky: unknown sky 'mars'; known: "),
        (["--scenario", "/nonexistent/scenario.yaml"], r"/nonexistent/scenario.yaml: cannot read"),
        (["--scenario", "nowhere"], r"^run: --scenario nowhere: .*nowhere: cannot read \(no such file\) and no "
                                    r"shipped scenario of that name; shipped: (\w+, )*default, (\w+, )*remotes, short"
                                    r"(, \w+)*$"),
    ],
    "rosstuhl_gui/scripts/bench_udp_flood.py": [
        (["--bogus"], r"^bench_udp_flood.py: error: unrecognized arguments: --bogus$"),
        (["--flooders", "0"], r"^bench_udp_flood.py: error: argument --flooders: must be in 1..8, got 0$"),
    ],
    "rosstuhl_gui/nodes/remote": [
        (["follow"], r"^remote follow: .*required: places$"),
    ],
    "xenocan/scripts/xenocan": [
        (["dump"], r"^xenocan dump: error: .*required: url$"),
        (["replay", "/nonexistent/frames.log", "udp://127.0.0.1:0?peer=127.0.0.1:9"],
         r"^xenocan replay: .*/nonexistent/frames.log"),
    ],
    "xenocan/scripts/bench_answer_latency.py": [
        (["--bogus"], r"^bench_answer_latency.py: error: unrecognized arguments: --bogus$"),
    ],
    "rosstuhl_sim/nodes/sim_memory": [
        (["render", "--route", "0,0 x", "/nonexistent/out"], r"^sim_memory render: --route: expected"),
        (["offsets", "/nonexistent/out", "--calib", "/nonexistent/cam.yaml", "--length", "0"],
         r"^sim_memory offsets: --length 0"),
    ],
    "rosstuhl_bringup/nodes/profile": [
        (["check"], r"^profile check: error: the following arguments are required: profile$"),
        (["check", "/nonexistent/chair.yaml"], r"^profile: /nonexistent/chair.yaml: cannot read the profile"),
        (["launch", "/nonexistent/chair.yaml", "/nonexistent/out.launch"],
         r"^profile: /nonexistent/chair.yaml: cannot read the profile"),
    ],
    "rosstuhl_bringup/nodes/preflight": [
        (["window"], r"^preflight: 'window' is not NAME:=VALUE$"),
        (["window_s:=-1"], r"^preflight: window_s: -1.0 is not a number > 0$"),
        (["profile:=/nonexistent/chair.yaml"], r"^preflight: /nonexistent/chair.yaml: cannot read the profile"),
    ],
    "rosstuhl_base/nodes/tune": [
        (["space"], r"^tune: 'space' is not NAME:=VALUE$"),
        (["space:=-1"], r"^tune: space must be > 0, got -1.0$"),
        (["profile:=/nonexistent/chair.yaml"], r"^tune: /nonexistent/chair.yaml: cannot read the profile"),
    ],
    "rosstuhl_sim/scripts/bad_inputs": [
        (["--sample", "0"], r"^bad_inputs: error: argument --sample: must be in 1..1000, got 0$"),
        (["no such format"], r"^bad_inputs: error: unknown format 'no such format'; known: "),
    ],
    "rosstuhl_sim/nodes/suite": [
        (["/nonexistent/suite.yaml"], r"^suite: /nonexistent/suite.yaml: cannot read the suite \(.*No such file"),
    ],
    "rosstuhl_sim/scripts/latency_bench": [
        (["--bogus"], r"^latency_bench: error: unrecognized arguments: --bogus$"),
        (["--json", "/nonexistent/latency.json"], r"^latency_bench: error: --json /nonexistent/latency.json: "
                                                  r"no such folder$"),
    ],
    "rosstuhl_sim/scripts/route_network": [
        (["park", "/tmp/x.yaml"], r"^route_network: error: argument kind: invalid choice: 'park'"),
        (["campus", "/nonexistent/campus.yaml"], r"^route_network: /nonexistent/campus.yaml: cannot write "
                                                 r"\(No such file or directory\)$"),
    ],
    "rosstuhl_sim/scripts/safety_table": [
        (["--trials", "0"], r"^safety_table: error: argument --trials: must be in 1..1000, got 0$"),
        (["--stress", "65"], r"^safety_table: error: argument --stress: must be in 0..64, got 65$"),
    ],
}


def executables():
    """package/dir/name of every executable file in src/*/nodes and src/*/scripts."""
    found = []
    for package in sorted(os.listdir(SRC)):
        for folder in ("nodes", "scripts"):
            path = os.path.join(SRC, package, folder)
            if not os.path.isdir(path):
                continue
            for name in sorted(os.listdir(path)):
                full = os.path.join(path, name)
                if os.path.isfile(full) and os.access(full, os.X_OK):
                    found.append(f"{package}/{folder}/{name}")
    return found


def test_every_cli_is_checked_and_every_other_executable_is_a_node():
    found = executables()
    assert "rosstuhl_base/nodes/stop_multiplexer_node" in found        # the scan sees the nodes
    clis = [e for e in found if not e.endswith("_node")]
    assert sorted(clis) == sorted(MISTAKES), "a CLI without a checked mistake here (or a node not named *_node)"


def run_mistake(cli, argv, pattern, env, timeout=60):
    """One CLI mistake: None when it gave one matching line on stderr and status 2, else what went wrong."""
    try:
        proc = subprocess.run([sys.executable, os.path.join(SRC, cli), *argv], stdin=subprocess.DEVNULL,
                              capture_output=True, text=True, env=env, timeout=timeout)
    except subprocess.TimeoutExpired:
        return f"{cli} {argv}: still running after {timeout} s"
    lines = proc.stderr.splitlines()
    if proc.returncode != 2 or len(lines) != 1 or not re.search(pattern, lines[0]):
        return f"{cli} {argv}: status {proc.returncode}, stderr {proc.stderr!r}"
    return None


def test_a_user_mistake_is_one_line_on_stderr_and_status_2():
    env = dict(os.environ, ROS_MASTER_URI="http://127.0.0.1:9")   # nothing must reach a master
    # Four at a time, each timed from its own start: all of them at once (about 60 interpreters importing
    # numpy and rospy) took over 60 s for the last ones on a loaded 2-core machine (CI, 2026-12-24).
    cases = [(cli, argv, pattern) for cli, cases in MISTAKES.items() for argv, pattern in cases]
    with concurrent.futures.ThreadPoolExecutor(max_workers=4) as pool:
        failures = [f for f in pool.map(lambda c: run_mistake(*c, env), cases) if f]
    assert not failures, "\n".join(failures)


@pytest.mark.parametrize("package, base", [("omnicam", "OmnicamError"), ("xenocan", "XenocanError"),
                                           ("rosstuhl_base", "RosstuhlBaseError"), ("rosstuhl_gui", "RosstuhlGuiError"),
                                           ("rosstuhl_nav", "NavError"), ("rosstuhl_sim", "SimError"),
                                           ("rosstuhl_bringup", "RosstuhlBringupError")])
def test_one_error_base_per_package(package, base):
    """Every exception class in a package's modules derives from the package's base (PACKAGE.errors).

    Read from the source (no imports: the GUI's modules load Kivy): a class is an
    exception when a base is a built-in exception or another exception class of the package.
    """
    import ast
    import builtins
    classes = {}
    for folder, _, files in os.walk(os.path.join(SRC, package, "src", package)):
        for name in files:
            if name.endswith(".py"):
                path = os.path.join(folder, name)
                for node in ast.walk(ast.parse(open(path).read(), path)):
                    if isinstance(node, ast.ClassDef):
                        bases = [b.id if isinstance(b, ast.Name) else getattr(b, "attr", "") for b in node.bases]
                        classes[node.name] = (bases, os.path.relpath(path, SRC))
    builtin = {n for n, v in vars(builtins).items() if isinstance(v, type) and issubclass(v, BaseException)}

    def is_exception(name, seen=()):
        return name in builtin or (name in classes and name not in seen
                                   and any(is_exception(b, seen + (name,)) for b in classes[name][0]))

    def reaches_base(name, seen=()):
        return name == base or (name in classes and name not in seen
                                and any(reaches_base(b, seen + (name,)) for b in classes[name][0]))

    own = [n for n in classes if n != base and is_exception(n)]
    assert base in classes and own, f"{package}: no {base} or no exception classes"
    assert [f"{classes[n][1]}: {n}" for n in own if not reaches_base(n)] == []
