"""The simulated chair's controller on the CAN side (the Curtis enAble50 as docs/xenocan.md describes it).

It plays three parts of the real chair on one frame transport:

* the **joystick module**: sends the physical joystick's reading at a steady
  rhythm on its transmit id (0x081 at power-on); an SDO on 0x702 moves it to
  another id (0x084 when the navigation computer redirects it, 0x081 back);
* the **controller**: the gear (0x091 press -> next gear, reported on 0x092),
  the horn button (0x662 frames while "pressed"), battery (0x7A0) and
  indicators (0x0A2) once a second, the NMT switch-on frame at start;
* the **power module**: obeys only frames on the active joystick id (its own
  joystick's while not redirected, the injected ones otherwise) and brakes
  to a stop when none came for ``drive_timeout``.

:attr:`link_up` false cuts the CAN link (a cable pulled between the
navigation computer and the chair's bus): nothing the sim sends leaves,
everything that arrives is read and thrown away unseen, as if never sent.

The frames are built and parsed with xenocan's codec from the same chair
profile as the xeno interface uses.  Motion is :class:`ChairModel`'s; the
encoder ticks leave through a callback (the node writes them to a pty) in
the encoder firmware's frames (``rosstuhl_base.encoder_frames``: sequence
number, tick counts since power-on, CRC-16; the first one flagged
"restarted"), as ``firmware/encoders/encoders.ino`` sends them.
Time is passed in (seconds), I/O is the injected transport.
"""
import math
import random
import time
from dataclasses import dataclass
from typing import Callable, Optional

import can
import xenocan
from xenocan.candump import message_from_frame

from rosstuhl_base.encoder_frames import FLAG_RESTART, encode_frame
from rosstuhl_sim.sim_kinematics import ChairModel


class CandumpLog:
    """A ``frame_log`` that writes the sim's traffic to a ``candump -L`` file (python-can's writer).

    Frames the sim received are marked rx, frames it sent tx; timestamps are wall-clock.
    """

    def __init__(self, path, channel="sim"):
        self.channel = channel
        self.writer = can.CanutilsLogWriter(str(path), channel=channel)

    def __call__(self, frame, received):
        self.writer.on_message_received(message_from_frame(
            frame, timestamp=time.time(), channel=self.channel, is_rx=received))

    def close(self):
        self.writer.stop()


@dataclass
class SimCounters:
    frames_received: int = 0
    frames_obeyed: int = 0         # joystick frames the power module drove by
    frames_ignored: int = 0        # well-formed frames the controller has no use for
    frames_malformed: int = 0      # bad datagrams and frames of known ids with bad payloads
    frames_rejected: int = 0       # datagrams from a sender that is not the peer (not obeyed)
    frames_dropped: int = 0        # read beyond the per-call budget of :meth:`receive`, unhandled
    send_errors: int = 0


class SimController:
    """Simulated controller + joystick + power module of the Xeno.

    Parameters
    ----------
    transport : xenocan.Transport
        The CAN side (the xeno interface is on its other end).
    profile : xenocan.Profile
    model : ChairModel
    encoder_sink : callable(bytes) or None
        Receives each encoder frame (10 bytes) every ``encoder_period``.
    gear : int
        Gear at power-on (1..max_gear).
    frame_log : callable(frame, received: bool) or None
        Sees every frame the sim sends (False) and receives (True), e.g. a
        candump log writer.
    encoder_garbage_period : float
        If > 0, a burst of random bytes goes down the encoder line this often
        [s] (line noise, to exercise the reader's resynchronisation).
    clock : callable () -> s
        The time frames received by :meth:`receive` are handled at: the
        monotonic clock in real time, the simulated clock in lockstep mode
        (the same clock :meth:`tick` is given).
    """

    joystick_period = 0.02      # the joystick module's rhythm [s]
    drive_timeout = 0.1         # the power module brakes without a fresh joystick frame [s]
    report_period = 1.0         # battery and indicators [s]
    encoder_period = 0.02       # encoder packets [s]
    horn_frame_period = 0.02    # pressed-horn frames while the button is held [s]

    def __init__(self, transport, profile=None, model=None, encoder_sink: Optional[Callable] = None,
                 gear=1, battery_percent=87, battery_voltage=25.4, encoder_garbage_period=0.0,
                 frame_log: Optional[Callable] = None, clock: Callable[[], float] = xenocan.XenoInterface.now):
        self.transport = transport
        self.clock = clock
        self.joystick_frames_sent = 0        # joystick module frames (each redirected one is answered)
        self.profile = profile or xenocan.Profile()
        self.codec = xenocan.Codec(self.profile)
        self.model = model or ChairModel()
        self.encoder_sink = encoder_sink
        self.gear = gear
        self.battery = (battery_percent, battery_voltage)
        self.joystick_id = self.profile.joystick_active_id
        self.user_joystick = (0, 0)          # the physical joystick (angular, linear) in percent
        self.drive = None                    # last obeyed joystick reading
        self.drive_time = -math.inf
        self.horn_until = -math.inf
        self.counters = SimCounters()
        self.sequence = 0                    # encoder frames sent
        self.encoder_counts = [0, 0]         # the firmware's tick counters (wrap in the frame)
        self.last_time = None
        self.next = {}                       # name -> time of the next periodic action
        self.encoder_garbage_period = encoder_garbage_period
        self.garbage_rng = random.Random(1234)
        self.garbage_bytes_sent = 0
        self.noise_pending = 0               # bytes of inject_encoder_noise() still to send
        self.noise_per_packet = 256
        self.frame_log = frame_log
        self.link_up = True                  # False: the CAN link is cut (see the module docstring)

    # --- inputs from the simulation's users -------------------------------------------------
    def press_horn(self, now, duration=0.2):
        """Hold the horn button for ``duration`` s from ``now`` (toggles the xeno's mode)."""
        self.horn_until = now + duration

    def press_gear_button(self, now):
        """The panel's mode/gear button: its 0x091 goes on the bus and the controller steps the gear."""
        self._send(self.codec.gear_button())
        self.gear = self.gear % self.profile.max_gear + 1
        self._send(self.codec.gear_report(self.gear))

    def press_light_button(self, now):
        """The panel's light button: one 0x161 frame (the xeno interface toggles the lights)."""
        self._send(self.codec.light_button())

    def set_user_joystick(self, angular, linear):
        """The physical joystick's deflection in [-1, 1] per axis."""
        self.user_joystick = tuple(int(round(max(-1.0, min(1.0, v)) * 100)) for v in (angular, linear))

    # --- the loop ---------------------------------------------------------------------------
    def start(self, now):
        """Power-on: the NMT switch-on frame and the first gear report."""
        self._send(self.codec.nmt_start())
        self._send(self.codec.gear_report(self.gear))
        self.last_time = now

    def _send(self, frame):
        if not self.link_up:
            return
        if not self.transport.send(frame):
            self.counters.send_errors += 1
        elif self.frame_log is not None:
            self.frame_log(frame, False)

    def _due(self, name, now, period):
        """Whether the periodic action ``name`` is due; keeps its rhythm, never catches up a backlog."""
        due = self.next.get(name)
        if due is not None and now < due:
            return False
        self.next[name] = now + period if due is None or now - due > period else due + period
        return True

    def handle(self, frame, now):
        """React to one frame from the bus."""
        self.counters.frames_received += 1
        if self.frame_log is not None:
            self.frame_log(frame, True)
        d = self.codec.decode(frame)
        kind = d.kind
        if kind == xenocan.Kind.malformed:
            self.counters.frames_malformed += 1
        elif kind == xenocan.Kind.sdo and d.redirect:
            self.joystick_id = d.new_id
        elif kind == xenocan.Kind.gear_button:
            self.gear = self.gear % self.profile.max_gear + 1
            self._send(self.codec.gear_report(self.gear))
        elif kind in (xenocan.Kind.joystick_active, xenocan.Kind.joystick_redirected) \
                and frame.can_id == self.profile.joystick_active_id:
            self._obey((d.angular, d.linear), now)
        else:
            self.counters.frames_ignored += 1

    def _obey(self, joystick, now):
        self.drive, self.drive_time = joystick, now
        self.counters.frames_obeyed += 1

    # Work per receive() call is bounded, so a flood on the port cannot starve the
    # simulation: a real xeno interface sends ~100 frames/s, the loop runs every few ms.
    max_frames_per_receive = 64     # datagrams handled per call
    max_drops_per_receive = 256     # then datagrams read and dropped (counted) per call
    _ARRIVALS = (xenocan.ReceiveStatus.frame, xenocan.ReceiveStatus.malformed, xenocan.ReceiveStatus.rejected)

    def receive(self, timeout):
        """Handle what arrives within ``timeout`` s (at least one wait); return when idle.

        At most :attr:`max_frames_per_receive` datagrams are handled per call;
        beyond that up to :attr:`max_drops_per_receive` more are read and
        dropped unhandled (``frames_dropped``), the rest waits in the socket.
        """
        received = self.transport.receive(timeout)
        if not self.link_up:          # a cut link: what was sent never arrives
            for _ in range(self.max_frames_per_receive + self.max_drops_per_receive):
                if received.status not in self._ARRIVALS:
                    return
                received = self.transport.receive(0.0)
            return
        for _ in range(self.max_frames_per_receive):
            if not self._count_or_handle(received):
                return
            received = self.transport.receive(0.0)
        for _ in range(self.max_drops_per_receive):
            if received.status not in self._ARRIVALS:
                return
            self.counters.frames_dropped += 1
            received = self.transport.receive(0.0)

    def _count_or_handle(self, received):
        """Handle or count one receive result; False when nothing came."""
        if received.status == xenocan.ReceiveStatus.frame:
            self.handle(received.frame, self.clock())
        elif received.status == xenocan.ReceiveStatus.malformed:
            self.counters.frames_malformed += 1
        elif received.status == xenocan.ReceiveStatus.rejected:
            self.counters.frames_rejected += 1
        else:
            return False
        return True

    def inject_encoder_noise(self, count, per_packet=256):
        """Put ``count`` random bytes on the encoder line, at most ``per_packet`` after each packet."""
        self.noise_pending += max(0, int(count))
        self.noise_per_packet = max(1, int(per_packet))

    def tick(self, now):
        """Emit what is due at ``now`` and advance the chair to ``now``."""
        if self.last_time is None:
            self.start(now)
        if self._due("joystick", now, self.joystick_period):
            frame = self.codec.joystick(self.joystick_id, *self.user_joystick)
            self._send(frame)
            self.joystick_frames_sent += 1
            if self.joystick_id == self.profile.joystick_active_id:
                self._obey(self.user_joystick, now)   # the power module hears its own bus
        if now < self.horn_until and self._due("horn", now, self.horn_frame_period):
            self._send(self.codec.horn(True))
        if self._due("report", now, self.report_period):
            self._send(self.codec.battery(self.battery[0], self.battery[1], False))
            self._send(self.codec.indicators(False, False, False))
        dt = now - self.last_time
        if dt > 0.0:
            fresh = now - self.drive_time <= self.drive_timeout
            self.model.step(min(dt, 0.05), self.drive if fresh else None, self.gear)
            self.last_time = now
        if self.encoder_sink is not None and self._due("encoder", now, self.encoder_period):
            left, right = self.model.take_ticks()
            self.encoder_counts = [self.encoder_counts[0] + left, self.encoder_counts[1] + right]
            self.encoder_sink(encode_frame(self.sequence, *self.encoder_counts,
                                           FLAG_RESTART if self.sequence == 0 else 0))
            self.sequence += 1
            if self.encoder_garbage_period > 0.0 and self._due("garbage", now, self.encoder_garbage_period):
                burst = bytes(self.garbage_rng.randrange(256) for _ in range(self.garbage_rng.randint(1, 24)))
                self.encoder_sink(burst)
                self.garbage_bytes_sent += len(burst)
            if self.noise_pending > 0:
                size = min(self.noise_pending, self.noise_per_packet)
                self.encoder_sink(self.garbage_rng.randbytes(size))
                self.noise_pending -= size
                self.garbage_bytes_sent += size
