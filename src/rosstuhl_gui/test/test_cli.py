"""The command-line remote against a fake Remote: one-shot commands, the shell, Ctrl-C, exit codes."""
import io
import json
import os
import queue
import re
import signal
import subprocess
import sys
import threading
import time

HERE = os.path.dirname(os.path.abspath(__file__))

sys.path.insert(0, HERE)
from fake_remote import FakeRemote  # noqa: E402

from rosstuhl_gui import cli  # noqa: E402
from rosstuhl_gui.remote import RemoteError  # noqa: E402


def run(argv, remote=None, inputs=(), stdin=None):
    remote = remote or FakeRemote(auto_step=0.001)
    out, err = io.StringIO(), io.StringIO()
    answers = iter(inputs)

    def input_fn(prompt):
        out.write(prompt)
        try:
            return next(answers)
        except StopIteration:
            raise EOFError from None

    code = cli.main(argv, lambda timeout: remote, out=out, err=err, input_fn=input_fn, stdin=stdin)
    return code, out.getvalue(), err.getvalue(), remote


def test_status_line():
    code, out, err, _ = run(["status"])
    assert code == 0 and err == ""
    assert out.strip() == "battery 87 %, gear 2, autonomous mode, CAN connected (status 0.1 s old)"


def test_places_sorted_and_memories_verbose():
    code, out, _, _ = run(["places", "-v"])
    assert code == 0
    assert out.splitlines() == ["bench", "door", "pond", "memory garden: 21 snapshots, places door bench pond"]


def test_plan_preview_names_reversed_legs():
    code, out, _, _ = run(["plan", "pond", "door"])
    assert code == 0
    assert "route pond -> door: 1 leg(s), 7 snapshots, about 3.0 m" in out
    assert "pond -> door: garden, 7 snapshots (reversed)" in out


def test_plan_error_is_one_line_exit_1():
    code, out, err, _ = run(["plan", "door", "Atlantis"])
    assert code == 1
    assert err == "remote: plan: unknown place(s): 'Atlantis'\n"


def test_usage_error_exit_2_one_line():
    code, _, err, _ = run(["plan"])
    assert code == 2 and len(err.strip().splitlines()) == 1 and "remote plan" in err
    code, _, err, _ = run(["--timeout", "-1", "status"])
    assert code == 2 and "--timeout" in err


def test_follow_reports_places_and_succeeds():
    code, out, err, remote = run(["follow", "door", "bench", "pond"])
    assert code == 0, err
    assert ("follow", ("door", "bench", "pond")) in remote.calls
    assert "reached door" in out and "(3/3)" in out and "done: reached pond" in out


class PassingRemote(FakeRemote):
    """Its plans pass every place of the memory between two of the itinerary's (door -> pond passes bench),
    and a loop passes door twice, as the real planner's do."""

    def plan(self, itinerary, timeout=None):
        from rosstuhl_gui.remote import plan_preview
        preview = super().plan(itinerary, timeout)
        places = ("door", "bench", "pond", "door", "bench", "pond") if tuple(itinerary) == ("door", "pond") else \
            preview.places
        return plan_preview(itinerary, places, preview.legs)


def test_follow_counts_the_itinerary_places_only():
    code, out, err, remote = run(["follow", "door", "pond"], PassingRemote(auto_step=0.001))
    assert code == 0, err
    assert "(2/2)" in out and "done: reached pond" in out
    assert not re.search(r"\(\d/[^2]\)|\([3-9]/", out), out      # never "6/2" nor "3/2"
    assert "bench" not in re.sub(r"plan.*\n", "", out.split("reached", 1)[1])


class ResultOnlyRemote(FakeRemote):
    """Ends the goal on its last place without a feedback naming it, as the server may (CI, 2026-12-24:
    "reached cli1 (1/2)" then "done: reached cli3" with no line for cli3)."""

    def step(self):
        on_progress = self.on_progress
        with self.lock:
            last = self.box is not None and self.index + 1 == self.per_place * (len(self.preview.places) - 1)
        if last:
            self.on_progress = None
        try:
            super().step()
        finally:
            self.on_progress = on_progress


def test_follow_prints_the_last_place_when_only_the_result_names_it():
    # A step slower than the CLI's poll (0.1 s), so that each feedback gets its own line.
    code, out, err, _ = run(["follow", "door", "pond"], ResultOnlyRemote(auto_step=0.15))
    assert code == 0, err
    lines = [ln for ln in out.splitlines() if ln.startswith("reached ")]
    assert lines == ["reached door (1/2)", "reached pond (2/2)"], out
    assert out.index("reached pond (2/2)") < out.index("done: reached pond")


def test_follow_refused_while_a_preflight_check_fails():
    from rosstuhl_gui.preflight_gate import preflight_from_statuses
    remote = FakeRemote(auto_step=0.001)
    remote.preflight_ = preflight_from_statuses([("preflight: can", 2, "CAN link down", "check the CAN adapter")])
    code, _, err, _ = run(["follow", "door", "pond"], remote)
    assert code == 1
    assert err == ("remote: follow: repeat refused: preflight check can fails: can: CAN link down -> "
                   "check the CAN adapter\n")
    assert not [c for c in remote.calls if c[0] == "follow"]


def test_follow_abort_exit_1():
    remote = FakeRemote()
    t = threading.Timer(0.2, remote.abort, args=("localization failure: best IDF 30 > tau 12",))
    t.start()
    code, out, err, _ = run(["follow", "door", "pond"], remote)
    assert code == 1
    assert err.strip() == "remote: follow: localization failure: best IDF 30 > tau 12"


def _read_lines(stream, lines):
    for line in stream:
        lines.put(line)
    lines.put(None)


def test_ctrl_c_during_follow_cancels_and_waits():
    """SIGINT to the CLI's own process (never to pytest's) while it follows: cancel, wait, exit 1."""
    proc = subprocess.Popen([sys.executable, "-u", os.path.join(HERE, "fake_remote_cli.py"), "follow", "door", "pond"],
                            stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    lines = queue.Queue()          # the child's output, line by line; None at its end
    reader = threading.Thread(target=_read_lines, args=(proc.stdout, lines), daemon=True)
    reader.start()
    out = []
    try:
        deadline = time.monotonic() + 30.0
        while not out or out[-1] != "fake_remote_cli: waiting\n":  # the route runs, the CLI waits for it
            line = lines.get(timeout=max(0.0, deadline - time.monotonic()))
            assert line is not None, f"the CLI ended before following (exit {proc.wait()}):\n{''.join(out)}"
            out.append(line)
        proc.send_signal(signal.SIGINT)
        code = proc.wait(timeout=30.0)
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.wait()
    reader.join(timeout=10.0)
    while (line := lines.get(timeout=1.0)) is not None:
        out.append(line)
    out = "".join(out)
    assert code == 1, out
    assert "cancelling ...\nstopped: cancelled\n" in out
    calls = json.loads(re.search(r"^fake_remote_cli: calls (.*)$", out, re.M)[1])
    assert calls[-1] == "cancel" and ["follow", ["door", "pond"]] in calls, out
    assert "fake_remote_cli: following false" in out


def test_cancel_without_goal():
    code, out, _, remote = run(["cancel"])
    assert code == 0 and out.strip() == "cancel sent" and "cancel" in remote.calls


def test_teach_prompts_at_each_place_and_counts_snapshots():
    code, out, _, remote = run(["teach", "--prefix", "yard", "--places", "gate", "shed"], inputs=["", ""])
    assert code == 0
    assert [c for c in remote.calls if isinstance(c, tuple)] == [("mark", "gate"), ("mark", "shed")]
    assert "drive to 'gate'" in out and "drive to 'shed'" in out
    assert "session yard_2026-12-16-06-00-00: 8 snapshots, places gate shed" in out


def test_teach_quit_early_still_stops_the_session():
    code, out, _, remote = run(["teach", "--places", "gate", "shed"], inputs=["", "q"])
    assert code == 0
    assert remote.calls[-1] == "stop_teach" and remote.recording is None
    assert "places gate\n" in out


def test_teach_refused_by_recorder():
    remote = FakeRemote()
    remote.fail["start_teach"] = "already recording"
    code, _, err, _ = run(["teach", "--places", "a"], remote)
    assert code == 1 and err == "remote: start_teach: already recording\n"


def test_make_remote_failure_is_one_line():
    def make(timeout):
        raise RemoteError("connect", "no ROS master at http://localhost:1")
    err = io.StringIO()
    assert cli.main(["status"], make, out=io.StringIO(), err=err) == 1
    assert err.getvalue() == "remote: connect: no ROS master at http://localhost:1\n"


def test_shell_runs_commands_and_reports_errors():
    stdin = io.StringIO("status\nplan door Atlantis\nplan door pond\nbogus\nfollow door pond\nquit\n")
    code, out, err, remote = run([], stdin=stdin)
    assert code == 0
    assert "battery 87 %" in out and "route door -> pond" in out and "done: reached pond" in out
    assert "remote: plan: unknown place(s): 'Atlantis'" in err
    assert "unknown command 'bogus'" in err


def test_shell_completes_place_names_and_commands():
    shell = cli.Shell(cli.Commands(FakeRemote()), cli.build_parser(), stdin=io.StringIO(""), stdout=io.StringIO())
    assert shell.complete_follow("b", "follow door b", 12, 13) == ["bench"]
    assert shell.complete_plan("", "plan ", 5, 5) == ["bench", "door", "pond"]
    assert "follow" in shell.completenames("fo")


def test_progress_bar_on_a_tty(monkeypatch):
    class Tty(io.StringIO):
        def isatty(self):
            return True
    out = Tty()
    code = cli.main(["follow", "door", "bench"], lambda t: FakeRemote(auto_step=0.001), out=out,
                    err=io.StringIO())
    assert code == 0
    assert "places" in out.getvalue() and "2/2" in out.getvalue()
