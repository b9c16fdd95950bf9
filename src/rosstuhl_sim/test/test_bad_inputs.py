"""The bad-input table (rosstuhl_sim.bad_inputs): its judge, and a bounded sample of its corpus.

The full table (every case, the node rows against a master of its own) is
``rosrun rosstuhl_sim bad_inputs``, printed in docs/bad_inputs.md; here a
sample of every file and parameter row (every SAMPLE-th case) and of the
command-line row must end cleanly: no traceback, hang, blow-up or silent
accept beyond the known ones listed in bad_input_corpus.KNOWN.
"""
import json
import os
import subprocess
import sys

import pytest

from rosstuhl_sim import bad_input_corpus, bad_inputs
from rosstuhl_sim.bad_input_judge import judge_process, loader_case

PY = sys.executable


class _Refused(Exception):
    pass


def _raise(exc):
    raise exc


@pytest.mark.parametrize("call, kind", [
    (lambda: _raise(_Refused("f.yaml: speed: must be > 0")), "clean"),
    (lambda: _raise(_Refused("f.yaml: speed:\n must be > 0")), "unclear"),
    (lambda: _raise(_Refused("f.yaml: speed " + "x" * 1000)), "unclear"),
    (lambda: _raise(_Refused("f.yaml: must be > 0")), "unclear"),           # the key is not named
    (lambda: _raise(KeyError("speed")), "traceback"),
    (lambda: 42, "accepted"),
])
def test_the_judge_of_a_loader_tells_each_ending_apart(call, kind):
    assert loader_case("f", "c", call, _Refused, names=("f.yaml", "speed")).judge()[0] == kind


def test_a_probe_may_be_accepted_but_still_not_crash():
    assert loader_case("f", "c", lambda: 42, _Refused, probe=True).judge()[0] == "valid"
    assert loader_case("f", "c", lambda: [][1], _Refused, probe=True).judge()[0] == "traceback"


@pytest.mark.parametrize("code, kind", [
    ("import sys; print('x: bad value', file=sys.stderr); sys.exit(2)", "clean"),
    ("import sys; print('x: bad\\nvalue', file=sys.stderr); sys.exit(2)", "unclear"),
    ("import sys; sys.exit(1)", "unclear"),
    ("raise KeyError('x')", "traceback"),
    ("pass", "accepted"),
    ("import time; time.sleep(30)", "hang"),
])
def test_the_judge_of_a_command_tells_each_ending_apart(code, kind):
    assert judge_process([PY, "-c", code], names=("x",), timeout=3)[0] == kind


def test_a_node_still_running_took_the_value():
    assert judge_process([PY, "-c", "import time; time.sleep(30)"], alive_ok_s=2, node=True)[0] == "accepted"


def test_the_worker_survives_hangs_blow_ups_and_crashes(tmp_path):
    """A case that hangs, blocks, eats memory or kills the worker costs that case only: the next is judged."""
    env = dict(os.environ, ROSSTUHL_BAD_INPUTS_SELFTEST="1")
    code = ("import json, sys; from rosstuhl_sim import bad_inputs as b; "
            "r = b.run(['self-test'], folder=sys.argv[1]); print(json.dumps([[x.name, x.kind] for x in r]))")
    out = subprocess.run([PY, "-c", code, str(tmp_path)], env=env, capture_output=True, text=True, timeout=120)
    assert json.loads(out.stdout.splitlines()[-1]) == [
        ["sleeps", "hang"], ["blocks on a FIFO", "hang"], ["16 GiB", "memory"], ["aborts", "crash"],
        ["refuses", "clean"]]


def test_every_known_failure_is_a_case_of_the_corpus(tmp_path):
    names = {}
    for fmt, case in bad_input_corpus.KNOWN:
        if fmt not in names:
            names[fmt] = {c.name for c in bad_input_corpus.build(fmt, str(tmp_path))}
        assert case in names[fmt], f"{fmt} / {case}: no such case (fixed or renamed: drop it from KNOWN)"


# Every SAMPLE-th case of each file and parameter row, every CLI_SAMPLE-th command-line case (each is a
# process of its own), few of the slow ones: about 300 cases in about a minute on two cores.  The node
# rows need a master and 8 s a case: the full table only.
SAMPLE = 7
CLI_SAMPLE = 30
SLOW_FACTOR = 6      # a 512 KB string takes PyYAML 1-3 s: a few of them only


def test_a_sample_of_the_corpus_ends_cleanly(tmp_path):
    formats = [f for f in bad_input_corpus.FORMATS if f != "node private parameters (every node)"]
    results = bad_inputs.run(formats, sample=SAMPLE, folder=str(tmp_path), slow_factor=SLOW_FACTOR,
                             sample_for={"command-line arguments (every CLI)": CLI_SAMPLE})
    assert len(results) >= 250
    assert {r.fmt for r in results} == set(formats)
    bad = [f"{r.fmt} / {r.name}: {r.kind}: {r.detail}" for r in bad_inputs.failures(results)
           if (r.fmt, r.name) not in bad_input_corpus.KNOWN]
    assert not bad, "\n".join(bad)
    assert sum(r.kind == "clean" for r in results) >= len(results) // 2


# Command-line cases that the table's full run of 2026-12-23 failed (a 100 KB argument echoed whole, libpng's
# own line, an absurd value that started work, YAML nested 50 000 deep that ran past 60 s), one of each kind
# of fix: each must now be a clean refusal.
ONCE_FAILED_CLI = ["omnicam a 100 KB subcommand", "omnicam unwrap input a PNG cut short", "sim_demo --offset 1e300",
                   "sim_demo --law xxxxxxxxxxxxxx", "sim_memory render --cube-size 0",
                   "sim_memory render --route 0,0 1e9,0", "sim_memory render --camera-height nan",
                   "profile check lists nested 50000 deep", "xenocan dump udp://xxxxxxxxxxxxxx",
                   "bench_answer_latency.py --frames 0", "memory export a 100 KB session name",
                   "preflight window_s:=xxxxxxxxxxxxxx"]


def test_command_line_cases_that_once_failed_are_clean_refusals(tmp_path):
    from concurrent.futures import ThreadPoolExecutor
    cases = {c.name: c for c in bad_input_corpus.build("command-line arguments (every CLI)", str(tmp_path))}
    with ThreadPoolExecutor(4) as pool:
        got = dict(zip(ONCE_FAILED_CLI, pool.map(lambda name: cases[name].judge(), ONCE_FAILED_CLI)))
    assert {name: kind for name, (kind, _) in got.items() if kind != "clean"} == {}, got
