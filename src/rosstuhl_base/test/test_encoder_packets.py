"""Unit tests of the encoder packet codec and stream resynchronisation."""
import random

import pytest

from rosstuhl_base.encoder_packets import PACKET_SIZE, PacketStream, decode_packet, encode_packet


@pytest.mark.parametrize("left, right, raw5, raw6", [
    (0, 0, 0x00, 0x00), (1, -1, 0x01, 0xFF), (127, -128, 0x7F, 0x80), (-95, 33, 0xA1, 0x21)])
def test_layout(left, right, raw5, raw6):
    packet = encode_packet(left, right, sequence=7)
    assert len(packet) == PACKET_SIZE and packet[0] == 0xA1 and packet[1] == 7
    assert packet[5] == raw5 and packet[6] == raw6
    assert decode_packet(packet) == (left, right)


def test_decode_of_a_packet_recorded_byte_by_byte():
    raw = bytes.fromhex("a1 00 00 00 00 05 fb 00 00 00 00 00 00 00 00 00")
    assert decode_packet(raw) == (5, -5)


@pytest.mark.parametrize("bad", [b"", bytes(16), bytes.fromhex("a1") + bytes(14)])
def test_decode_refuses_non_packets(bad):
    with pytest.raises(ValueError):
        decode_packet(bad)


def test_encode_refuses_out_of_range():
    with pytest.raises(ValueError):
        encode_packet(128, 0)


def test_stream_in_pieces():
    data = b"".join(encode_packet(i, -i, i) for i in range(1, 21))
    stream = PacketStream()
    out = []
    for i in range(0, len(data), 5):
        out += stream.feed(data[i:i + 5])
    # Each packet waits for the next one's header: the last is still pending.
    assert out == [(i, -i) for i in range(1, 20)]
    assert stream.garbage_bytes == 0 and stream.resyncs == 0 and stream.packets == 19
    assert stream.feed(encode_packet(0, 0)) == [(20, -20)]


def test_stream_starting_mid_packet_and_with_noise():
    rng = random.Random(4)
    packets = [encode_packet(rng.randint(-30, 30), rng.randint(-30, 30), i) for i in range(200)]
    expected = [decode_packet(p) for p in packets]
    noise_at = {20: bytes([0x13, 0xA1, 0x00, 0xA1]), 77: bytes(rng.randrange(256) for _ in range(40)),
                150: bytes([0xA1]) * 3 + b"\x00", 180: b"\xa1\x00\x13garbage\xa1\xa1\xff"}
    data = bytearray(packets[0][7:])   # the line opens mid-packet
    for i, p in enumerate(packets[1:], start=1):
        data += noise_at.get(i, b"") + p
    stream = PacketStream()
    out = []
    for i in range(0, len(data), 13):
        out += stream.feed(bytes(data[i:i + 13]))
    assert stream.resyncs == 4
    assert stream.garbage_bytes >= 4 + 40 + 4 + 13
    # Every packet arrives, in order, but the last (pending) and at most one per burst;
    # nothing else (no noise taken for a packet).
    assert 199 - 1 - 4 <= len(out) <= 198
    it = iter(expected[1:])
    assert all(any(e == o for e in it) for o in out)


def test_pure_noise_never_raises():
    rng = random.Random(9)
    stream = PacketStream()
    for _ in range(200):
        stream.feed(bytes(rng.randrange(256) for _ in range(rng.randrange(1, 64))))
    assert stream.garbage_bytes > 0
    assert len(stream.buffer) <= PACKET_SIZE + 1
