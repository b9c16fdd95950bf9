"""The command rows of the bad-input table: every CLI's arguments and every node's private parameters.

A CLI is run as the shell runs it, with bad arguments and bad files (a
clean refusal: status 2, one line on stderr naming the argument or file).
A node is run against a ROS master of the table's own (port
:data:`MASTER_PORT`) with one bad ``_param:=value`` (clean: status 2 and
one fatal line naming the parameter; still running after
:data:`NODE_ALIVE_S` means it took the value).
"""
import ast
import contextlib
import os
import re
import subprocess
import threading
import time

from . import bad_input_corpus
from .bad_input_corpus import SRC, fmt
from .bad_input_variants import file_variants, realize, write
from .bad_input_judge import Case, judge_process, process_case

PYTHON = "/usr/bin/python3"
MASTER_PORT = int(os.environ.get("ROSSTUHL_BAD_INPUTS_PORT", "11414"))
# A node still up this long after its start took the bad value.  8 s was too short on the 2 loaded
# cores (load 20): the navigation nodes' imports alone took longer, and a clean refusal counted as taken.
NODE_ALIVE_S = float(os.environ.get("ROSSTUHL_BAD_INPUTS_NODE_S", "30"))
CLI_ENV = dict(os.environ, ROS_MASTER_URI="http://127.0.0.1:9")   # a CLI mistake must not need a master
BIG = "x" * 100000           # the longest single argument Linux passes is 128 KiB

_master = {"proc": None, "lock": threading.Lock(), "log": None}


def _ensure_master():
    """Start ``roscore -p MASTER_PORT`` once (the node rows need it); returns the environment for nodes."""
    env = dict(os.environ, ROS_MASTER_URI=f"http://127.0.0.1:{MASTER_PORT}", ROS_HOSTNAME="127.0.0.1")
    with _master["lock"]:
        if _master["proc"] is None:
            log = open(os.path.join(_master["log"] or "/tmp", "roscore.log"), "w")
            _master["proc"] = subprocess.Popen(["roscore", "-p", str(MASTER_PORT)], stdout=log, stderr=log,
                                               env=env, start_new_session=True)
            deadline = time.monotonic() + 120         # minutes on a loaded machine
            while subprocess.run(["rosparam", "list"], env=env, capture_output=True).returncode != 0:
                if time.monotonic() > deadline:
                    raise RuntimeError(f"bad_inputs: no ROS master on port {MASTER_PORT} after 120 s")
                time.sleep(0.5)
    return env


@contextlib.contextmanager
def master(folder):
    _master["log"] = folder
    try:
        yield
    finally:
        proc = _master["proc"]
        if proc is not None:
            import signal
            os.killpg(proc.pid, signal.SIGINT)
            try:
                proc.wait(timeout=15)
            except subprocess.TimeoutExpired:
                os.killpg(proc.pid, signal.SIGKILL)
                proc.wait()
            _master["proc"] = None


def cli(package, name, kind="nodes"):
    return [PYTHON, os.path.join(SRC, package, kind, name)]


def _garbage_files(folder):
    """{label: path} of a few bad files every file argument is tried with."""
    files = {label: path for label, path, _ in file_variants(folder, "a: 1\n")
             if label in ("missing file", "a directory", "a FIFO (no writer)", "binary garbage",
                          "lists nested 50000 deep", "a 1 MB string", "empty file")}
    files["a PNG cut short"] = write(os.path.join(folder, "cut.png"), b"\x89PNG\r\n\x1a\n\x00\x00\x00\rIHDR")
    realize(*files.values())
    return files


def _cli_cases(folder):
    """(cli argv, label, args, names) of every command-line tool's bad arguments."""
    g = _garbage_files(folder)
    calib = os.path.join(SRC, "rosstuhl_sim", "config", "sim_fisheye.yaml")
    pipeline = os.path.join(SRC, "rosstuhl_nav", "config", "pipeline_lbp.yaml")
    out = os.path.join(folder, "out")
    storage = os.path.join(folder, "storage")
    os.makedirs(storage, exist_ok=True)
    cases = []

    def add(argv, label, args, names=(), probe=False):
        # An option may be named as the user wrote it or as its parameter (--cube-size, cube_size).
        names = tuple((n, n.lstrip("-").replace("-", "_")) if n.startswith("--") else n for n in names)
        cases.append((argv, label, args, names, probe))

    om, mem, demo, simmem = (cli("omnicam", "omnicam"), cli("rosstuhl_nav", "memory"),
                             cli("rosstuhl_sim", "sim_demo"), cli("rosstuhl_sim", "sim_memory"))
    prof, pre = cli("rosstuhl_bringup", "profile"), cli("rosstuhl_bringup", "preflight")
    xeno = cli("xenocan", "xenocan", "scripts")
    for label, path in g.items():
        add(om, f"unwrap --calib {label}", ["unwrap", calib, out + ".png", "--calib", path], (path,))
        add(om, f"unwrap input {label}", ["unwrap", path, out + ".png", "--calib", calib], (path,))
        add(om, f"compare --pipeline {label}", ["compare", calib, calib, "--pipeline", path], (path,))
        add(om, f"calibrate-naive image {label}", ["calibrate-naive", path], (path,))
        add(mem, f"unpack {label}", ["--storage", storage, "unpack", path], (path,))
        add(mem, f"calibrate --pipeline {label}", ["--storage", storage, "calibrate", "s", "--pipeline", path], (path,))
        add(demo, f"--scenario {label}", ["--scenario", path, "--out", out + "_demo"], (path,))
        add(demo, f"--pipeline {label}", ["--pipeline", path, "--out", out + "_demo"], (path,))
        add(simmem, f"render --calib {label}", ["render", out, "--route", "0,0 5,0", "--calib", path], (path,))
        # An empty chair profile is all defaults, an empty candump log replays nothing: valid (probes).
        empty = label == "empty file"
        add(prof, f"check {label}", ["check", path], (path,), probe=empty)
        add(pre, f"profile:={label}", [f"profile:={path}"], (path,), probe=empty)
        add(xeno, f"replay {label}", ["replay", path, "udp://127.0.0.1:0?peer=127.0.0.1:9"], (path,), probe=empty)
    for flag in ("--width", "--height"):
        for value in ("abc", "0", "-5", "1e9", "nan"):
            add(om, f"unwrap {flag} {value}", ["unwrap", calib, out + ".png", "--calib", calib, flag, value], (flag,))
    for flag, value in (("--min-fov", "nan"), ("--max-fov", "inf"), ("--min-fov", BIG)):
        add(om, f"unwrap {flag} {value[:10]}", ["unwrap", calib, out + ".png", "--calib", calib, flag, value], (flag,))
    for value in ("nan", "0", "-1", "1e9", "abc"):
        add(om, f"calibrate-naive --fov {value}", ["calibrate-naive", calib, "--fov", value], ("--fov",))
    add(om, "localize --threads -1",
        ["localize", "--pipeline", pipeline, "--memory", storage, "--threads", "-1", calib], ("--threads",))
    add(om, "bench --repeats 0", ["bench", "--repeats", "0"], ("--repeats",))
    add(om, "a 100 KB subcommand", [BIG], ())
    add(mem, "calibrate --margin nan", ["--storage", storage, "calibrate", "s", "--pipeline", pipeline,
                                        "--margin", "nan"], ("--margin",))
    add(mem, "export a 100 KB session name", ["--storage", storage, "export", BIG, out], ())
    add(mem, "import a missing folder", ["--storage", storage, "import", "/nonexistent/folder", "s"],
        ("/nonexistent/folder",))
    add(mem, "--storage a file", ["--storage", calib, "list"], (calib,))
    for flag, value in (("--offset", "nan"), ("--yaw", "inf"), ("--timeout", "-1"), ("--timeout", "nan"),
                        ("--timeout", "0"), ("--chair-seed", "-1"), ("--offset", "1e300"), ("--law", BIG),
                        ("--appearance", "{sky: nite}"), ("--appearance", "{gain: nan}"), ("--appearance", BIG)):
        add(demo, f"{flag} {value[:14]}", [flag, value, "--out", out + "_demo"], (flag,))
    for flag, value in (("--step", "0"), ("--step", "nan"), ("--step", "-1"), ("--gain", "nan"), ("--gamma", "-1"),
                        ("--noise", "inf"), ("--moved", "2"), ("--cube-size", "0"), ("--cube-size", "100000"),
                        ("--sky", "nite"), ("--camera-height", "nan"), ("--places", BIG), ("--route", "0,0"),
                        ("--route", "nan,0 1,1"), ("--route", "0,0 1e9,0")):
        args = ["render", out, "--route", "0,0 5,0", flag, value] if flag != "--route" else ["render", out, flag, value]
        add(simmem, f"render {flag} {value[:14]}", args, (flag,))
    add(simmem, "offsets --length nan", ["offsets", out, "--calib", calib, "--length", "nan"], ("--length",))
    for arg, names in (("window_s:=nan", ("window_s",)), ("window_s:=abc", ("window_s",)),
                       ("bogus:=1", ("bogus",)), (BIG, ()), ("window_s:=" + BIG, ("window_s",))):
        add(pre, arg[:24], [arg], names)
    add(pre, "window_s:=1e300", ["window_s:=1e300"], ("window_s",), probe=True)
    add(prof, "launch to a folder that does not exist",
        ["launch", os.path.join(SRC, "rosstuhl_bringup", "config", "profiles", "sim.yaml"), "/nonexistent/d/x.launch"],
        ("/nonexistent/d/x.launch",))
    add(prof, "check an unknown profile name", ["check", BIG[:300]], ())
    for url in ("bogus://x", "udp://127.0.0.1:99999", "udp://" + "x" * 5000, "socketcan://"):
        add(xeno, f"dump {url[:20]}", ["dump", url], ())
    tools = [(cli("rosstuhl_sim", "safety_table", "scripts"), "--trials", ("abc", "0", "-1", "1e9", "nan")),
             (cli("rosstuhl_gui", "bench_udp_flood.py", "scripts"), "--flooders", ("abc", "0", "99", "nan")),
             (cli("xenocan", "bench_answer_latency.py", "scripts"), "--frames", ("abc", "0", "-1")),
             (cli("rosstuhl_sim", "bad_inputs", "scripts"), "--sample", ("abc", "0", "-1", "1e9"))]
    for argv, flag, values in tools:
        for value in values:
            add(argv, f"{flag} {value}", [flag, value], (flag,))
        add(argv, "an unknown option", ["--bogus"], ("--bogus",))
    net = cli("rosstuhl_sim", "route_network", "scripts")
    add(net, "an unknown network", ["park", out + ".yaml"], ("park",))
    add(net, "into a folder that does not exist", ["campus", "/nonexistent/d/campus.yaml"], ("/nonexistent/d",))
    add(net, "a 100 KB file name", ["junctions", BIG], ())
    add(cli("rosstuhl_gui", "remote"), "follow with no places", ["follow"], ())
    add(cli("rosstuhl_gui", "remote"), "an unknown command", ["bogus"], ())
    return cases


@fmt("command-line arguments (every CLI)")
def _clis(folder):
    cases = []
    for k, (argv, label, args, names, probe) in enumerate(_cli_cases(folder)):
        tool = os.path.basename(argv[-1])
        # Each demo case its own output folder: what a demo that took its value started is found by it.
        args = [a.replace("out_demo", f"out_demo{k}") for a in args]
        cases.append(process_case("command-line arguments (every CLI)", f"{tool} {label}", argv + args, names,
                                  probe=probe, timeout=60, env=CLI_ENV, alive_ok_s=60,
                                  marker=next((a + "/" for a in args if a.endswith(f"out_demo{k}")), None)))
    return cases


_PARAM = re.compile(r"""get_param\(\s*["']~([a-z_]+)["']\s*,\s*([^()\n]*?)\)""")


def node_params():
    """(node path, parameter, default) of every ``rospy.get_param("~name", literal)`` in a node's source."""
    found = []
    for package in sorted(os.listdir(SRC)):
        folder = os.path.join(SRC, package, "nodes")
        if not os.path.isdir(folder):
            continue
        for name in sorted(os.listdir(folder)):
            if not name.endswith("_node"):
                continue
            path = os.path.join(folder, name)
            with open(path) as f:
                source = f.read()
            seen = set()
            for param, default in _PARAM.findall(source):
                try:
                    value = ast.literal_eval(default.strip())
                except (ValueError, SyntaxError):
                    value = None              # a name (a module constant): a number in every node that does it
                if param not in seen:
                    seen.add(param)
                    found.append((path, param, value))
            if "read_params_or_exit(" in source:
                found.append((path, None, None))
    return found


def _node_values(default):
    if isinstance(default, bool):
        return [("a word", "maybe")]
    if isinstance(default, str):
        return [("a list", "[1, 2]")]
    if isinstance(default, list):
        return [("a word", "abc")]
    return [("a word", "abc"), ("NaN", ".nan")]


@fmt("node private parameters (every node)")
def _nodes(folder):
    cases = []
    for k, (path, param, default) in enumerate(node_params()):
        node = os.path.basename(path)
        if param is None:
            name, value = _first_dataclass_param(path)
            values = [("its parameters read through the dataclass: a wrong type", value)]
        else:
            name, values = param, _node_values(default)
        for j, (label, value) in enumerate(values):
            if name is None:
                continue
            argv = [PYTHON, path, f"__name:=bad_input_{k}_{j}", f"_{name}:={value}"]
            if node == "gui_node":       # it needs a display before anything else (docs/gui.md)
                argv = ["xvfb-run", "-a"] + argv
            cases.append(_node_case(f"{node} ~{name} = {label}", argv, name))
    return cases


def _first_dataclass_param(path):
    """(parameter, a wrong value) for the one end-to-end case of a node reading its NodeParams dataclass:
    its first float or int parameter and a word, else its first string parameter and a list; (None, None)."""
    node = os.path.basename(path)[:-len("_node")]
    from rosstuhl_base.node_params import defaults
    for name, cls in bad_input_corpus._param_classes():
        if name == node:
            params = defaults(cls).items()
            for param, default in params:
                if isinstance(default, (int, float)) and not isinstance(default, bool):
                    return param, "abc"
            for param, default in params:
                if isinstance(default, str):
                    return param, "[1, 2]"
    return None, None


def _node_case(label, argv, name):
    def judge():
        return judge_process(argv, (name,), False, NODE_ALIVE_S, _ensure_master(), True, NODE_ALIVE_S)
    return Case("node private parameters (every node)", label, judge, process=True, timeout=NODE_ALIVE_S + 10)
