"""Repeats with an injected failure, judged from ground truth (the lost rostest and the suite's fault rows).

A repeat starts as usual; once the chair has driven ``at_m`` metres
(ground truth) the failure is injected (:mod:`rosstuhl_sim.sim_faults`:
a kidnap on ``sim/set_pose``, a camera fault on ``sim/camera_fault``).
The chair must come to a standstill and the goal must end without
success.  **Time to standstill** is measured on ``sim/ground_truth``
from the first row after the injection to the first row of the final
standstill: speed below 1 mm/s and the pose unchanged for ``hold``
seconds (a kidnap puts the chair down at rest, and the controller then
drives it on, so a speed of 0 just after the jump is no standstill).
"""
import math
import time
from dataclasses import dataclass

import numpy as np

from .sim_faults import kidnap_pose
STILL_SPEED = 1e-3    # [m/s]
STILL_MOVE = 1e-3     # [m] or [rad] between two rows


@dataclass(frozen=True)
class FaultResult:
    kind: str
    injected_m: float               # [m] driven (ground truth) when it was injected
    standstill_s: float             # [s] injection -> final standstill (inf: it never stood still)
    aborted: bool                   # the goal ended without success
    reason: str                     # the goal's reason
    moved_after_m: float            # [m] driven after the injection

    def line(self):
        still = f"{self.standstill_s:.2f} s" if math.isfinite(self.standstill_s) else "never"
        return (f"{self.kind} after {self.injected_m:.1f} m: standstill {still}, "
                f"{'aborted' if self.aborted else 'NOT aborted'} ({self.reason}), {self.moved_after_m:.2f} m after")


def standstill_time(rows, t0, hold=1.0):
    """Seconds from ``t0`` to the start of the final standstill of ``rows`` ((t, x, y, yaw, linear) ...).

    The final standstill is the last run of rows with |linear| < STILL_SPEED and
    pose steps below STILL_MOVE that reaches the end of ``rows``; it must
    last ``hold`` seconds.  inf when it does not (the chair still moves).
    """
    rows = [r for r in rows if r[0] >= t0]
    if not rows:
        return math.inf
    start = None
    for prev, row in zip([None] + rows[:-1], rows):
        still = abs(row[4]) < STILL_SPEED and (prev is None or (
            math.hypot(row[1] - prev[1], row[2] - prev[2]) < STILL_MOVE and
            abs(math.remainder(row[3] - prev[3], 2 * math.pi)) < STILL_MOVE))
        if not still:
            start = None
        elif start is None:
            start = row[0]
    if start is None or rows[-1][0] - start < hold:
        return math.inf
    return max(0.0, start - t0)


def path_length(rows):
    xy = np.asarray([(r[1], r[2]) for r in rows], dtype=float).reshape(-1, 2)
    return float(np.hypot(*np.diff(xy, axis=0).T).sum()) if len(xy) > 1 else 0.0


def inject(chair, kind, route_xy, distance, rng):
    """Inject ``kind`` now; a kidnap puts the chair ``distance`` m off ``route_xy``. Returns a line saying what."""
    if kind == "kidnap":
        _, x, y, _, _ = chair.truth
        kx, ky, kyaw = kidnap_pose(route_xy, x, y, distance, rng)
        chair.put_down(kx, ky, kyaw)
        return f"kidnapped from ({x:.1f}, {y:.1f}) to ({kx:.1f}, {ky:.1f}), yaw {math.degrees(kyaw):.0f} deg"
    from std_msgs.msg import String
    if not hasattr(chair, "fault_pub"):
        chair.fault_pub = chair.rospy.Publisher("sim/camera_fault", String, queue_size=1, latch=True)
        time.sleep(0.5)   # the camera connects to the new publisher
    chair.fault_pub.publish(String(kind))
    return f"camera fault {kind}"


def clear(chair):
    """Undo a camera fault (a kidnap needs no undoing: the next repeat puts the chair down)."""
    if hasattr(chair, "fault_pub"):
        from std_msgs.msg import String
        chair.fault_pub.publish(String("none"))


def wait_for_standstill(chair, mark, timeout, hold=1.0, alive=lambda: True, sleep=time.sleep):
    """Wait until the chair's track since row ``mark`` ends in a standstill, or ``timeout`` wall seconds.

    Returns (t0, end): the injection time on the track's own clock (``chair.clock()``: simulated
    seconds under /use_sim_time, where the rows' times are simulated too; a wall-clock t0 there
    measured nothing, 2026-12-24) and the wall-clock give-up time (a bound for a system that may not
    run at all).  Raises SystemDown when ``alive()`` turns false.
    """
    from .sim_chair_client import SystemDown
    t0, end = chair.clock(), time.monotonic() + timeout
    while time.monotonic() < end and math.isinf(standstill_time(chair.track[mark:], t0, hold)):
        if not alive():
            raise SystemDown("the system stopped during the fault repeat")
        sleep(0.05)
    return t0, end


def fault_repeat(chair, scenario, kind, at_m, alive, distance=5.0, seed=0, hold=1.0, timeout=30.0, log=print):
    """One repeat of ``scenario`` (taught) with ``kind`` injected after ``at_m`` metres; returns a FaultResult.

    ``chair``: a :class:`rosstuhl_sim.sim_chair_client.SimChairClient`.  Raises SystemDown when the
    system stops, the goal is not active or the chair does not reach ``at_m``.
    """
    import yaml
    from actionlib_msgs.msg import GoalStatus
    from std_msgs.msg import String

    from rosstuhl_nav.msg import FollowRouteGoal
    from .sim_chair_client import SystemDown
    chair.appearance_pub.publish(String(yaml.safe_dump(scenario.appearance, default_flow_style=True)))
    x, y, yaw = scenario.start_pose()
    chair.put_down(x, y, yaw)
    chair.wait_for("the chair at the start", lambda: math.hypot(chair.truth[1] - x, chair.truth[2] - y) < 0.05,
                   10, alive)
    time.sleep(1.5)
    with chair.lock:
        chair.track = []
    chair.client.send_goal(FollowRouteGoal(itinerary=list(scenario.itinerary)))
    active = (GoalStatus.PENDING, GoalStatus.ACTIVE)
    chair.wait_for(f"{at_m:.1f} m driven", lambda: path_length(chair.track) >= at_m or
                   chair.client.get_state() not in active, 3.0 * at_m / 0.2 + 30, alive)
    if chair.client.get_state() not in active:
        raise SystemDown(f"the goal ended before the failure was injected: {chair.client.get_result()}")
    with chair.lock:
        mark = len(chair.track)
    what = inject(chair, kind, scenario.route.points, distance, np.random.default_rng(seed))
    log(f"[{kind}] {what}")
    t0, end = wait_for_standstill(chair, mark, timeout, hold, alive)
    if not chair.client.wait_for_result(chair.rospy.Duration(max(1.0, end - time.monotonic()))):
        chair.client.cancel_goal()
    with chair.lock:
        rows, chair.track = chair.track[mark:], None
    clear(chair)
    result = chair.client.get_result()
    succeeded = chair.client.get_state() == GoalStatus.SUCCEEDED
    reason = result.reason if result else "no result"
    return FaultResult(kind, float(at_m), standstill_time(rows, t0, hold), not succeeded, reason,
                       path_length([r for r in rows if r[0] >= t0]))
