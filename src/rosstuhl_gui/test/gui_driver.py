#!/usr/bin/env python3
"""Runs the Kivy GUI with a fake Remote (or the real one) in this process and presses its buttons.

Kivy keeps global state, so test_gui.py starts one of these per app run,
under Xvfb.  Usage::

    gui_driver.py OUT_DIR [--ros | --serve | --scan]

It writes OUT_DIR/<section>.png screenshots (``export_to_png``) and
OUT_DIR/result.json: the fake Remote's calls and what the screens showed.
With ``--ros`` it drives a RosRemote on a running system instead (the
rostest): it teaches P -> Q, then repeats A -> C.  With ``--serve`` it
drives a RosRemote on commands from the test (sim_remotes.test, where the
test decides when the chair is at a place): one JSON object a line on
stdin, one reply a line on stdout, prefixed ``GUI> `` (see serve_steps).
With ``--scan`` the fake Remote's GUI runs in step-scan mode and is driven
by switch presses only (space as Window key events: scan_steps).
"""
import json
import os
import sys
import traceback

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
os.environ.setdefault("KIVY_NO_ARGS", "1")

out_dir = sys.argv[1]
serve = "--serve" in sys.argv
ros = "--ros" in sys.argv or serve
scan = "--scan" in sys.argv
os.makedirs(out_dir, exist_ok=True)

from rosstuhl_gui.kivy_setup import configure  # noqa: E402

configure(width=1024, height=600)

from rosstuhl_gui import gui  # noqa: E402
from rosstuhl_gui.gui_params import GuiNodeParams  # noqa: E402
from rosstuhl_gui.preflight_gate import preflight_from_statuses  # noqa: E402

from kivy.clock import Clock  # noqa: E402
from kivy.core.window import Window  # noqa: E402

CAMERA_FAILS = [("preflight: can", 0, "CAN up, 40 frames from the chair in 4 s", ""),
                ("preflight: camera", 2, "nothing on sensors/omnicamera/image_raw in 4 s (no frames)",
                 "start the node that publishes sensors/omnicamera/image_raw"),
                ("preflight: safe_to_drive", 2, "NOT safe to drive", "")]
ALL_OK = [("preflight: can", 0, "CAN up, 40 frames from the chair in 4 s", ""),
          ("preflight: camera", 0, "640 x 640 at 8.0 Hz, calibration matches", ""),
          ("preflight: safe_to_drive", 0, "safe to drive", "")]

checks = {}


def shot(app, name):
    app.root.export_to_png(os.path.join(out_dir, f"{name}.png"))


def press(button):
    assert not button.disabled, f"button {button.text!r} is disabled"
    button.dispatch("on_release")


def until(condition, limit=8.0):
    """Steps that wait until ``condition()`` (the app works on worker threads; a loaded machine is slow)."""
    waited = 0.0
    while not condition() and waited < limit:
        waited += 0.05
        yield 0.05


def fake_steps(app, remote):
    """Generator of steps; each yields the seconds to wait before the next."""
    yield from until(lambda: app.repeat.place_buttons and app.status_bar.can.text != "CAN ?" and
                     app.repeat.badge.level is not None)
    checks["places"] = sorted(app.repeat.place_buttons)
    checks["status_bar"] = [app.status_bar.battery.text, app.status_bar.mode.text, app.status_bar.can.text]
    checks["no_preflight"] = [app.repeat.badge.text.text, app.repeat.badge.level]
    for p in ("door", "bench", "pond"):
        press(app.repeat.place_buttons[p])
    yield from until(lambda: not app.repeat.start.disabled)
    checks["route"] = app.repeat.route.text
    checks["plan"] = app.repeat.plan.text
    # A failing preflight check: the badge says so and the Remote refuses the repeat.
    remote.preflight_ = preflight_from_statuses(CAMERA_FAILS)
    yield from until(lambda: app.repeat.badge.level == "fail")
    press(app.repeat.start)
    yield from until(lambda: app.message.text.text.startswith("follow:") and not app.repeat.start.disabled)
    checks["refused"] = [app.repeat.badge.text.text, app.message.text.text, app.screens.current]
    shot(app, "preflight_fail")
    remote.preflight_ = preflight_from_statuses(ALL_OK)
    yield from until(lambda: app.repeat.badge.level == "ok")
    checks["preflight_ok"] = app.repeat.badge.text.text
    app.info("")
    yield 0.3                                   # a frame redraws the message bar
    shot(app, "repeat")
    press(app.repeat.start)
    yield from until(lambda: app.screens.current == "following")
    checks["after_start"] = app.screens.current
    for _ in range(4):
        remote.step()
    yield from until(lambda: app.following.count.text.startswith("2 of"))
    yield 0.3                                   # a picture refresh
    checks["following"] = [app.following.count.text, app.following.target.text, app.following.detail.text]
    shot(app, "following")
    press(app.following.stop)
    yield from until(lambda: app.screens.current == "repeat")
    checks["after_stop"] = [app.screens.current, app.message.text.text]
    # Teach: a typed name and a known one.
    press(app.tab_teach)
    app.teach.entry.text = "gate"
    press(app.teach.add)
    press(app.teach.known_buttons["pond"])
    press(app.teach.start)
    yield from until(lambda: app.teach.recording)
    checks["teach_reached"] = app.teach.reached.text
    press(app.teach.reached)
    yield from until(lambda: app.teach.next == 1)
    checks["teach_after_mark"] = app.teach.reached.text
    shot(app, "teach")
    # The last place: held for teach_undo_s, Undo takes it back; the second tap ends teaching by itself.
    press(app.teach.reached)
    yield 0.3
    checks["teach_hold"] = [app.teach.reached.text, app.teach.undo.text, app.teach.reached.disabled]
    shot(app, "teach_undo")
    press(app.teach.undo)
    yield 1.5                                   # longer than the hold: nothing may be marked
    checks["teach_undone"] = [app.teach.reached.text, app.message.text.text, app.teach.recording,
                              ["mark", "pond"] in [list(c) if isinstance(c, tuple) else c for c in remote.calls]]
    press(app.teach.reached)
    yield from until(lambda: not app.teach.recording)
    yield from until(lambda: "gate" in app.repeat.place_buttons)      # places reloaded after the teach
    checks["teach_done"] = app.message.text.text
    checks["places_after_teach"] = sorted(app.repeat.place_buttons)
    # Errors: a planner message, then a follow the server refuses; then a chair without status.
    press(app.tab_repeat)
    app.repeat.set_itinerary([])
    remote.fail["plan"] = "unknown place(s): 'Atlantis'"
    press(app.repeat.place_buttons["door"])
    press(app.repeat.place_buttons["pond"])
    yield from until(lambda: app.repeat.plan.text.startswith("plan:"))
    checks["plan_error"] = [app.repeat.plan.text, app.repeat.start.disabled]
    del remote.fail["plan"]
    app.repeat.set_itinerary(["door", "pond"])
    yield from until(lambda: not app.repeat.start.disabled)
    remote.fail["follow"] = "action server /visual_navigation/follow_route is not available"
    remote.fail["status"] = "no /xeno/status within 1.0 s"
    press(app.repeat.start)
    yield from until(lambda: app.message.text.text.startswith("follow:") and
                     app.status_bar.mode.text == "no chair status")
    checks["follow_error"] = [app.screens.current, app.message.text.text]
    checks["status_lost"] = app.status_bar.mode.text
    shot(app, "error")
    # A route started elsewhere (another remote, a script) appears, and STOP cancels it.
    remote.fail.clear()
    from rosstuhl_gui.remote import Progress
    remote.foreign = Progress(("door", "bench", "pond"), ("door",), 5, 0.2, 4.0)
    yield from until(lambda: app.following.count.text.startswith("1 of"))
    checks["observed"] = [app.screens.current, app.following.count.text, app.message.text.text]
    press(app.following.stop)
    yield from until(lambda: app.screens.current == "repeat")
    checks["observed_stop"] = [app.screens.current, app.message.text.text, remote.foreign is None]
    remote.notices.append("the driver took over: user mode")
    yield from until(lambda: app.message.text.text.startswith("the driver"))
    checks["notice"] = app.message.text.text


def switch_press(seconds):
    """The space bar held ``seconds``, as Kivy's Window reports a key (down, up)."""
    Window.dispatch("on_key_down", 32, 44, " ", [])
    yield seconds
    Window.dispatch("on_key_up", 32, 44)
    yield 0.1


def scan_to(app, widget, limit=30):
    """Short presses until the highlight is on ``widget``."""
    for _ in range(limit):
        if app.scan.target is widget:
            return
        yield from switch_press(0.1)
    raise AssertionError(f"the highlight never reached {widget.text!r}")


def scan_steps(app, remote):
    """Step-scan: choose door -> pond, START and STOP with the one switch only."""
    remote.preflight_ = preflight_from_statuses(ALL_OK)
    yield from until(lambda: app.repeat.place_buttons and app.repeat.badge.level == "ok")
    order = []
    for _ in range(len(app.scan.targets())):
        order.append(app.scan.target.text)
        yield from switch_press(0.1)
    checks["scan_order"] = order
    long = app.params.long_press + 0.4
    for place in ("door", "pond"):
        yield from scan_to(app, app.repeat.place_buttons[place])
        yield from switch_press(long)
    yield from until(lambda: not app.repeat.start.disabled)
    checks["scan_route"] = app.repeat.route.text
    yield from scan_to(app, app.repeat.start)
    shot(app, "scan")
    yield 0.2               # Kivy times the next step from this frame's start, before the slow screenshot
    yield from switch_press(long)
    yield from until(lambda: app.screens.current == "following")
    checks["scan_started"] = app.screens.current
    yield from switch_press(0.1)                # any press while driving: STOP
    yield from until(lambda: app.screens.current == "repeat")
    checks["scan_stopped"] = [app.screens.current, app.message.text.text]
    # The keyboard switch is a key like any other while the rider types a place name.
    yield from scan_to(app, app.tab_teach)
    yield from switch_press(long)
    yield from until(lambda: app.screens.current == "teach")
    app.teach.entry.focus = True
    yield 0.2
    before = app.scan.target
    yield from switch_press(0.1)
    checks["scan_typing"] = app.scan.target is before
    app.teach.entry.focus = False


def ros_steps(app, remote):
    """On the real nodes: teach P -> Q while the test drives the camera, then repeat A -> C."""
    yield 1.0
    press(app.tab_teach)
    for name in ("P", "Q"):
        app.teach.entry.text = name
        press(app.teach.add)
    press(app.teach.start)
    deadline = 20.0
    while not app.teach.recording and deadline > 0:
        deadline -= 0.1
        yield 0.1
    press(app.teach.reached)                  # at P: the start of the drive
    yield 2.5
    press(app.teach.reached)                  # at Q, 2.5 s of driving later: the last place ends teaching
    deadline += 60.0                          # the recorder filters the session
    while app.teach.recording and deadline > 0:
        deadline -= 0.2
        yield 0.2
    checks["teach_done"] = app.message.text.text
    press(app.tab_repeat)
    while "P" not in app.repeat.place_buttons and deadline > 0:
        deadline -= 0.2
        yield 0.2
    checks["places"] = sorted(app.repeat.place_buttons)
    for p in ("A", "C"):
        press(app.repeat.place_buttons[p])
    while app.repeat.start.disabled and deadline > 0:
        deadline -= 0.2
        yield 0.2
    checks["plan"] = app.repeat.plan.text
    press(app.repeat.start)
    while app.screens.current != "following" and deadline > 0:
        deadline -= 0.2
        yield 0.2
    checks["after_start"] = app.screens.current
    seen = 0
    while app.screens.current == "following" and seen < 600:
        seen += 1
        if seen == 8:
            shot(app, "following_ros")
        yield 0.1
    checks["end"] = [app.screens.current, app.message.text.text]


def serve_steps(app, remote):
    """Commands from stdin, each pressing the buttons a person would, replies on stdout.

    ``{"op": "ready"}``: once the status bar shows the chair;
    ``{"op": "teach", "places": [...]}``: Teach tab, type each name + Add, Start;
    ``{"op": "reach"}``: press the "Reached <place>" button, until the mark is confirmed (the last
    chosen place: until teaching has ended by itself);
    ``{"op": "finish"}``: Finish, until the snapshot count is shown (at once when it has ended);
    ``{"op": "repeat", "places": [...]}``: Repeat tab, tap the places, START, until Following shows;
    ``{"op": "await_end", "limit": s}``: until Following is left; ``{"op": "stop"}``: press STOP;
    ``{"op": "quit"}``.  Every reply carries what the screens show; the test judges it.
    """
    import queue
    import threading
    commands = queue.Queue()

    def read():
        for line in sys.stdin:
            if line.strip():
                commands.put(json.loads(line))
        commands.put({"op": "quit"})

    threading.Thread(target=read, daemon=True).start()

    def state(**extra):
        return dict(screen=app.screens.current, message=app.message.text.text, recording=app.teach.recording,
                    next=app.teach.next, reached=app.teach.reached.text, **extra)

    def idle():                      # a route another remote followed is shown until it has ended
        yield from until(lambda: app.screens.current != "following", 30)

    def teach(cmd):
        yield from idle()
        press(app.tab_teach)
        for name in cmd["places"]:
            app.teach.entry.text = name
            press(app.teach.add)
        press(app.teach.start)
        yield from until(lambda: app.teach.recording, 30)
        return state(places=list(app.teach.places))

    def reach(cmd):
        before, pressed, last = app.teach.next, app.teach.reached.text, app.teach.next_is_last
        press(app.teach.reached)
        yield from until(lambda: (not app.teach.recording if last else app.teach.next > before) or
                         app.message.text.text.startswith("mark place"), 120 if last else 30)
        return state(pressed=pressed)

    def finish(cmd):
        if not app.teach.recording:             # the last place ended it already
            return state()
        press(app.teach.finish)
        yield from until(lambda: not app.teach.recording or not app.message.text.text.startswith("finishing"), 90)
        return state()

    def repeat(cmd):
        yield from idle()
        press(app.tab_repeat)
        yield from until(lambda: all(p in app.repeat.place_buttons for p in cmd["places"]), 30)
        app.repeat.set_itinerary([])
        for p in cmd["places"]:
            press(app.repeat.place_buttons[p])
        yield from until(lambda: not app.repeat.start.disabled, 30)
        plan = app.repeat.plan.text
        press(app.repeat.start)
        yield from until(lambda: app.screens.current == "following" or app.message.text.text.startswith("follow"),
                         30)
        return state(plan=plan, known=sorted(app.repeat.place_buttons))

    def await_end(cmd):
        waited, shot_taken, pictured = 0.0, False, 0
        while app.screens.current == "following" and waited < cmd.get("limit", 60):
            if waited >= 3.0 and not shot_taken:
                shot(app, "following_sim")            # the live picture on the rendered camera
                shot_taken = True
            pictured += app.following.picture.showing_snapshot()
            waited += 0.1
            yield 0.1
        return state(pictured=pictured, polls=round(waited / 0.1))

    def stop(cmd):
        press(app.following.stop)
        yield from until(lambda: app.screens.current != "following", 30)
        return state()

    def ready(cmd):
        yield from until(lambda: app.status_bar.can.text != "CAN ?", 60)
        return state(can=app.status_bar.can.text)

    ops = {"teach": teach, "reach": reach, "finish": finish, "repeat": repeat, "await_end": await_end,
           "stop": stop, "ready": ready}
    while True:
        while commands.empty():
            yield 0.05
        cmd = commands.get()
        if cmd["op"] == "quit":
            return
        try:
            reply = yield from ops[cmd["op"]](cmd)
            reply = {"ok": True, **reply}
        except Exception:
            reply = {"ok": False, "error": traceback.format_exc(), **state()}
        print("GUI> " + json.dumps(reply, default=str), flush=True)


def main():
    if ros:
        import rospy
        from rosstuhl_gui.ros_remote import RosRemote
        rospy.init_node("gui_driver", disable_signals=True)
        remote = RosRemote(timeout=10.0, live_views=True)
        steps_fn = serve_steps if serve else ros_steps
        params = GuiNodeParams(teach_undo_s=0.0)    # the test says when the chair is at a place
    else:
        from fake_remote import FakeRemote
        remote = FakeRemote()
        steps_fn = scan_steps if scan else fake_steps
        params = GuiNodeParams(scanning="step", long_press=1.5) if scan else GuiNodeParams(teach_undo_s=1.0)
    app = gui.RosstuhlApp(remote, status_period=0.2, picture_period=0.1, params=params)
    steps = None
    failure = []

    def advance(dt):
        nonlocal steps
        if steps is None:
            steps = steps_fn(app, remote)
        try:
            wait = next(steps)
        except StopIteration:
            app.stop()
            return
        except Exception:
            failure.append(traceback.format_exc())
            app.stop()
            return
        Clock.schedule_once(advance, wait)

    Clock.schedule_once(advance, 0.5)
    app.run()
    result = {"checks": checks, "failure": failure,
              "calls": [list(c) if isinstance(c, tuple) else c for c in getattr(remote, "calls", [])]}
    with open(os.path.join(out_dir, "result.json"), "w") as f:
        json.dump(result, f, indent=1, default=str)
    remote.close()
    return 1 if failure else 0


if __name__ == "__main__":
    sys.exit(main())
