"""sim_chair core: the simulated chair's loop without ROS (times passed in, I/O in the parts).

:class:`SimChair` steps the CAN-side controller (:class:`SimController`)
and the GPS/IMU lines (:class:`SimGpsImu`) together, applies the pose jumps
that scenarios ask for between two steps, presses the horn once at start
when asked to start autonomous, and says when the ground truth (the model's
pose, ``sim.model``) and the statistics (:meth:`SimChair.stats`) are due.
``sim_chair_node`` builds it from its params and turns those into messages.
"""
import math
from dataclasses import dataclass, field
from typing import List

from rosstuhl_base.node_params import ParamError, check_range, check_text, short

from .sim_gps_imu import Datum

# How long after a xeno interface took the joystick the start-up horn press comes [s].
HORN_DELAY = 0.5


class SimChair:
    """One simulated chair.

    sim : SimController (CAN side, encoders; owns the ChairModel).
    gps_imu : SimGpsImu on the same model.
    warn : called with one line for input that is ignored (a pose it cannot take).
    autonomous_at_start : press the horn once, HORN_DELAY s after a xeno interface took the joystick.
    truth_period, stats_period : how often [s] :meth:`step` says the ground truth and stats are due.
    """

    def __init__(self, sim, gps_imu, warn, autonomous_at_start=False, truth_period=0.02, stats_period=1.0):
        if not (truth_period > 0 and stats_period > 0):
            raise ValueError(f"sim_chair: periods must be > 0 s, got truth {truth_period!r}, stats {stats_period!r}")
        self.sim, self.gps_imu, self.warn = sim, gps_imu, warn
        self.horn_at_start = bool(autonomous_at_start)
        self.horn_at = None
        self.truth_period, self.stats_period = float(truth_period), float(stats_period)
        self.next_truth = self.next_stats = -math.inf
        self.pending_pose = None

    def set_pose(self, x, y, theta):
        """Put the chair down at (x, y, theta) at rest; any thread: applied by the next :meth:`step`."""
        self.pending_pose = (x, y, theta)

    def user_joystick(self, axes):
        """The chair's own joystick, axes [angular, linear] in [-1, 1]; returns False (and ignores it) if malformed."""
        if len(axes) < 2 or not all(math.isfinite(a) for a in axes[:2]):
            return False
        self.sim.set_user_joystick(axes[0], axes[1])
        return True

    def step(self, now):
        """One loop turn at time ``now`` [s, monotonic]; returns (truth_due, stats_due).

        Frames are received before (``sim.receive``); this presses the start-up
        horn when due, applies a pending pose, then ticks the controller and the
        GPS/IMU.
        """
        if self.horn_at_start and self.sim.joystick_id != self.sim.profile.joystick_active_id:
            self.horn_at_start, self.horn_at = False, now + HORN_DELAY
        if self.horn_at is not None and now >= self.horn_at:
            self.sim.press_horn(now)
            self.horn_at = None
        pose, self.pending_pose = self.pending_pose, None
        if pose is not None:
            try:
                self.sim.model.place(*pose)
            except ValueError as exc:
                self.warn(f"sim_chair: ignored sim/set_pose: {exc}")
        self.sim.tick(now)
        self.gps_imu.tick(now)
        truth_due, stats_due = now >= self.next_truth, now >= self.next_stats
        if truth_due:
            self.next_truth = now + self.truth_period
        if stats_due:
            self.next_stats = now + self.stats_period
        return truth_due, stats_due

    def stats(self, encoder_bytes_dropped=0):
        """The SimStats fields (frame counters, encoder noise), with the pty's dropped bytes passed in."""
        c = self.sim.counters
        return dict(frames_received=c.frames_received, frames_obeyed=c.frames_obeyed,
                    frames_ignored=c.frames_ignored, frames_malformed=c.frames_malformed,
                    frames_rejected=c.frames_rejected, frames_dropped=c.frames_dropped,
                    send_errors=c.send_errors, encoder_noise_bytes=self.sim.garbage_bytes_sent,
                    encoder_bytes_dropped=encoder_bytes_dropped)


@dataclass(frozen=True)
class SimChairNodeParams:
    """The sim_chair node's parameters (``~<field>``; the node's docstring says what each does).

    ``profile`` "" is xenocan's config/xeno.yaml; ``datum`` [] the default datum;
    ``motor_gain``, ``motor_time_constant`` and ``asymmetry`` are ChairDynamics' (it checks their ranges).
    """
    profile: str = ""
    can_url: str = "udp://127.0.0.1:0"
    candump_log: str = ""
    encoder_link: str = ""
    gps_imu_link: str = ""
    seed: int = 0
    gear: int = 1
    encoder_garbage_period: float = 0.0     # [s] 0: no line noise
    world_frame: str = "sim_world"
    datum: List[float] = field(default_factory=list)   # [lat, lon, alt_msl, geoid_separation] or []
    gps_sigma: float = 1.8                  # [m] per axis
    autonomous_at_start: bool = False
    ground_truth_rate: float = 50.0         # [Hz]
    motor_gain: float = 1.0
    motor_time_constant: float = 0.0        # [s]
    asymmetry: float = 0.0
    lockstep: bool = False                  # publish /clock (rosstuhl_sim.sim_lockstep_ros reads its own ~lockstep_*)

    def check(self):
        """Raise ParamError (one line naming the parameter) on a bad value; returns self."""
        for name in ("profile", "candump_log", "encoder_link", "gps_imu_link"):
            check_text(name, getattr(self, name), empty=True)
        check_text("can_url", self.can_url)
        check_text("world_frame", self.world_frame)
        check_range("seed", self.seed, 0, 2 ** 32 - 1)
        check_range("gear", self.gear, 1, 5)
        check_range("encoder_garbage_period", self.encoder_garbage_period, 0.0, 3600.0, unit="s")
        if len(self.datum) not in (0, 4) or not all(
                isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v) for v in self.datum):
            raise ParamError(f"~datum must be [] or [latitude, longitude, altitude_msl, geoid_separation], "
                             f"got {short(self.datum)}")
        try:
            Datum.from_list(self.datum)
        except ValueError as exc:
            raise ParamError(f"~datum: {str(exc)[:300]}") from None
        check_range("gps_sigma", self.gps_sigma, 0.0, 1000.0, unit="m")
        check_range("ground_truth_rate", self.ground_truth_rate, 1.0, 1000.0, unit="Hz")
        check_range("motor_gain", self.motor_gain, 0.05, 5.0)
        check_range("motor_time_constant", self.motor_time_constant, 0.0, 10.0, unit="s")
        check_range("asymmetry", self.asymmetry, -0.5, 0.5)
        return self
