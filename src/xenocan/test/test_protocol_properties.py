"""Properties of the protocol engine over arbitrary traffic (hypothesis)."""
from hypothesis import given, settings, strategies as st

import xenocan

C = xenocan.Codec()
ZERO = "081#0000006400030000"

frames = st.one_of(
    # anything at all on the 11-bit ids, extended ids too
    st.builds(lambda i, d: xenocan.Frame(i, d), st.integers(0, 0x7FF), st.binary(max_size=8)),
    st.builds(lambda i, d: xenocan.Frame(i, d, extended=True), st.integers(0, 0x1FFFFFFF), st.binary(max_size=8)),
    # and frames on the ids that matter, with any payload
    st.builds(lambda i, d: xenocan.Frame(i, d), st.sampled_from([0x000, 0x081, 0x084, 0x092, 0x662, 0x7A0]),
              st.binary(max_size=8)),
)
steps = st.lists(st.tuples(frames, st.floats(0.0, 0.3)), max_size=60)


@settings(max_examples=150, deadline=None, database=None)  # tests write nothing outside build/
@given(steps, st.booleans())
def test_any_traffic_is_counted_and_only_084_frames_are_answered_with_motion(traffic, stop):
    protocol = xenocan.XenoProtocol()
    protocol.set_stop(stop)
    now = 10.0
    protocol.on_transport_open(True, now)
    for frame, dt in traffic:
        now += dt
        protocol.on_tick(now)
        out = [str(f) for f in protocol.on_frame(frame, now)]
        motion = [f for f in out if f.startswith("081#")]
        decoded = C.decode(frame)
        if decoded.kind == xenocan.Kind.joystick_redirected:
            assert len(motion) == 1
            if stop:
                assert motion == [ZERO]
            status = protocol.status(now)
            if status.autonomous_mode_enabled:
                assert motion == [ZERO]  # no command was ever given: never any motion
        else:
            assert motion == []
    s = protocol.status(now)
    assert s.frames_received + s.frames_malformed + s.frames_unknown == len(traffic)
