"""The recorder node's runner (services, status, records) on a real Recorder with a fake clock and publisher."""
import os

import genpy
import pytest
from nav_msgs.msg import Odometry

from rosstuhl_nav import storage as st
from rosstuhl_nav.recorder import Recorder, RecorderRunner, parse_topics
from rosstuhl_nav.storage import Storage


@pytest.mark.parametrize("entries, pairs, problems", [
    ([["odom", "nav_msgs/Odometry"]], [("odom", "nav_msgs/Odometry")], []),
    ([["odom", "nav_msgs/Odometry"], "gps/fix", ["a", "b", "c"], [1, "x/Y"]], [("odom", "nav_msgs/Odometry")],
     ["~topics entry 'gps/fix' is not a [topic, type] pair: ignored",
      "~topics entry ['a', 'b', 'c'] is not a [topic, type] pair: ignored",
      "~topics entry [1, 'x/Y'] is not a [topic, type] pair: ignored"]),
    ([["cam", "no_pkg/Nothing"]], [], ["unknown message type no_pkg/Nothing for topic cam: not recorded"]),
])
def test_parse_topics(entries, pairs, problems):
    known = {"nav_msgs/Odometry": "nav_msgs/Odometry"}   # the class, as a name here
    assert parse_topics(entries, known.get) == (pairs, problems)


def make(tmp_path, **kw):
    out = {"status": [], "log": []}
    clock = iter(genpy.Time(100 + k) for k in range(10**6))
    runner = RecorderRunner(Recorder(Storage(str(tmp_path)), flush_period=0.0, **kw), clock=lambda: next(clock),
                            publish_status=out["status"].append,
                            log=lambda level, text: out["log"].append((level, text)))
    return runner, out


def test_start_mark_stop_answer_and_publish_the_status(tmp_path):
    runner, out = make(tmp_path, min_free_bytes=0)
    ok, message, session = runner.start("demo")
    assert ok and message == "" and session.startswith("demo")
    s = out["status"][-1]
    assert s.recording and s.session == session and s.write_errors == 0 and s.error == "" and s.free_bytes > 0
    again = runner.start("x")
    assert not again[0] and "already recording" in again[1] and again[2] == ""
    assert runner.mark("A") == (True, "")
    for k in range(3):
        odom = Odometry()
        odom.pose.pose.position.x = 0.3 * k
        runner.record("odom", odom)
    assert runner.mark("   ")[0] is False
    ok, message, stopped, count = runner.stop()
    assert (ok, message, stopped) == (True, "", session) and count == 0    # no images: no snapshots
    s = out["status"][-1]
    assert not s.recording and s.session == session                        # the last session after a stop
    assert ("info", f"recording session {session}") in out["log"]
    assert ("info", f"session {session} stopped, 0 snapshots") in out["log"]
    assert os.path.exists(runner.recorder.storage.bag_path(st.PLACES, session))
    runner.publish_status()
    assert out["status"][-1].header.stamp > s.header.stamp                 # stamped by the clock


def test_requests_out_of_order_and_a_start_below_the_free_space_are_answered(tmp_path):
    runner, out = make(tmp_path, min_free_bytes=2 ** 62)
    ok, message, session = runner.start("")
    assert not ok and "MiB needed to start recording" in message and session == ""
    assert runner.mark("A") == (False, "not recording: start a session first")
    ok, message, _, _ = runner.stop()
    assert not ok and "not recording" in message


class FailingRecorder:
    """A recorder whose writes fail (a full disk): record() answers False and counts."""
    write_errors, write_error = 0, ""

    def record(self, topic, msg, t):
        self.write_errors += 1
        self.write_error = "[Errno 28] No space left on device"
        return False


def test_failed_writes_are_logged_as_write_errors_for_the_node_to_throttle():
    logs = []
    runner = RecorderRunner(FailingRecorder(), clock=lambda: genpy.Time(1), publish_status=None,
                            log=lambda level, text: logs.append((level, text)))
    runner.record("odom", Odometry())
    runner.record("odom", Odometry())
    assert logs == [("write_error", "[Errno 28] No space left on device (1 writes failed so far)"),
                    ("write_error", "[Errno 28] No space left on device (2 writes failed so far)")]


def test_after_a_complete_stop_the_new_memory_gets_its_tau(tmp_path):
    """The node's after_stop is memory_tau.after_demonstration: its answer is stop's message, never an error."""
    from rosstuhl_nav import memory_tau
    logs = []
    storage = Storage(str(tmp_path))
    runner = RecorderRunner(Recorder(storage, flush_period=0.0, min_free_bytes=0), clock=lambda: genpy.Time(100),
                            publish_status=lambda s: None,
                            after_stop=memory_tau.after_demonstration(storage, [], "sad",
                                                                      log=lambda *a: logs.append(a)))
    runner.start("demo")
    ok, message, session, count = runner.stop()     # no images: no snapshots, so no tau, and the stop still succeeds
    assert ok and count == 0 and message.startswith(f"no tau calibrated: session '{session}': 0 snapshots")
    assert logs and logs[0][0] == "warn"


class Subscriptions:
    """What the node's rospy.Subscriber calls would leave live: (topic, connect) per handle."""

    def __init__(self):
        self.live = []

    def __call__(self, topic, cls, connect):
        sub = Subscriptions.Handle(self, (topic, connect))
        self.live.append(sub.key)
        return sub

    class Handle:
        def __init__(self, owner, key):
            self.owner, self.key = owner, key

        def unregister(self):
            self.owner.live.remove(self.key)


def switch_topics():
    import roslib.message
    from sensor_msgs.msg import CompressedImage, Image
    from rosstuhl_nav.recorder import DEFAULT_TOPICS
    topics, problems = parse_topics([list(t) for t in DEFAULT_TOPICS] + [["cam/compressed",
                                                                          "sensor_msgs/CompressedImage"]],
                                    roslib.message.get_message_class)
    assert problems == [] and any(c is Image for _, c in topics) and any(c is CompressedImage for _, c in topics)
    return topics


def test_an_idle_recorder_subscribes_to_no_images_and_a_session_to_all_topics(tmp_path):
    from rosstuhl_nav.recorder import TopicSwitch
    subs, topics = Subscriptions(), switch_topics()
    runner, out = make(tmp_path, min_free_bytes=0)
    runner.switch = TopicSwitch(topics, subs)
    idle = sorted(t for t, _ in subs.live)
    assert "sensors/omnicamera/image_raw" not in idle and "cam/compressed" not in idle
    assert "odom" in idle and "sensors/omnicamera/omni_info" in idle and len(idle) == len(topics) - 2
    ok, _, session = runner.start("demo")
    assert ok and sorted(t for t, _ in subs.live) == sorted(t for t, _ in topics)
    assert ("sensors/omnicamera/image_raw", True) in subs.live        # the images wait for their connection
    assert runner.start("again")[0] is False and len(subs.live) == len(topics)   # refused: nothing doubled
    assert runner.stop()[0] is True
    assert sorted(t for t, _ in subs.live) == idle                    # stopped: images dropped again
    runner.switch.close()
    assert subs.live == []


def test_a_refused_start_leaves_the_images_unsubscribed(tmp_path):
    from rosstuhl_nav.recorder import TopicSwitch
    subs, topics = Subscriptions(), switch_topics()
    runner, out = make(tmp_path, min_free_bytes=2 ** 62)              # too little free space: refused
    runner.switch = TopicSwitch(topics, subs)
    assert runner.start("demo")[0] is False
    assert all(t != "sensors/omnicamera/image_raw" for t, _ in subs.live)
    assert runner.stop()[0] is False and len(subs.live) == len(topics) - 2
