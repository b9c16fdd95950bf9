"""sim_camera core: which pose is rendered when, and appearance parsing (fake renderer)."""
import dataclasses

import numpy as np
import pytest

from rosstuhl_sim.sim_camera import SimCamera, SimCameraError, parse_appearance


class FakeRenderer:
    def __init__(self):
        self.poses, self.times = [], []

    def __call__(self, x, y, yaw, t):
        self.poses.append((x, y, yaw))
        self.times.append(t)
        return np.full((4, 4, 3), len(self.poses), np.uint8)


def test_frames_at_the_rate_with_the_newest_pose_and_its_stamp():
    r = FakeRenderer()
    cam = SimCamera(r, rate=8.0, max_pose_age=0.5)
    assert cam.next_frame(0.0) is None                       # no pose yet: no image
    cam.on_pose(1_000, 1.0, 2.0, 0.5, now=0.0)
    cam.on_pose(2_000, 1.1, 2.0, 0.5, now=0.01)
    stamp, image = cam.next_frame(0.02)
    assert stamp == 2_000 and r.poses == [(1.1, 2.0, 0.5)]
    assert r.times == [2e-6]                                 # the world's people are drawn at the stamp
    assert cam.next_frame(0.1) is None                       # not due before 1/8 s
    cam.on_pose(3_000, 1.2, 2.0, 0.5, now=0.14)
    assert cam.next_frame(0.15)[0] == 3_000
    assert cam.frames == 2


def test_a_stale_pose_gives_no_image_and_a_slow_render_does_not_pile_up_frames():
    r = FakeRenderer()
    cam = SimCamera(r, rate=10.0, max_pose_age=0.5)
    cam.on_pose(1, 0.0, 0.0, 0.0, now=0.0)
    assert cam.next_frame(0.6) is None                       # the chair's simulation stalled
    cam.on_pose(2, 0.0, 0.0, 0.0, now=0.7)
    assert cam.next_frame(0.7) is not None
    cam.on_pose(3, 0.0, 0.0, 0.0, now=1.05)
    assert cam.next_frame(1.1) is not None                   # 0.4 s late (a slow render) ...
    assert cam.next_frame(1.11) is None                      # ... gives one frame, not four
    assert cam.late == 1


def test_bad_settings_are_refused():
    for bad in (0.0, -1.0, float("nan"), "8"):
        with pytest.raises(SimCameraError, match="rate"):
            SimCamera(FakeRenderer(), rate=bad)


@dataclasses.dataclass
class Look:
    sky: str = "city"
    gain: float = 1.0


def test_parse_appearance_over_a_base_and_errors_name_the_field():
    assert parse_appearance("gain: 0.8", Look) == Look(gain=0.8)
    assert parse_appearance("{sky: forest}", Look, base=Look(gain=0.5)) == Look("forest", 0.5)
    assert parse_appearance("", Look) == Look()
    with pytest.raises(SimCameraError, match=r"sim/appearance: unknown field\(s\) colour; known: gain, sky"):
        parse_appearance("colour: red", Look, source="sim/appearance")
    with pytest.raises(SimCameraError, match="must be a mapping"):
        parse_appearance("[1, 2]", Look)
    with pytest.raises(SimCameraError, match="not YAML"):
        parse_appearance("{a: [", Look)
