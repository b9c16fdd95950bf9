"""The wheel-encoder serial packets of the real chair, both ways.

The encoder microcontroller sends 16-byte packets at 115200 baud: byte 0 is
the header 0xA1, byte 5 the left and byte 6 the right wheel's tick delta
since the previous packet (int8); the other bytes are not understood and
are ignored (no checksum is known).  The serial line can start mid-packet
or carry noise, so :class:`PacketStream` resynchronises: a packet is
accepted only when it starts with 0xA1 *and* the byte 16 further on is
0xA1 too (the next packet's header).  That rejects the 0xA1 values inside
packets and noise at the price of one packet of latency (the newest packet
waits for the next one; the encoders send continuously, also at rest).
Every byte dropped while searching is counted in ``garbage_bytes``, every
loss of alignment in ``resyncs``.  A noise burst costs at most the packet
just before it (when the burst does not start with 0xA1).
"""
from typing import List, Tuple

HEADER = 0xA1
PACKET_SIZE = 16
LEFT_BYTE = 5
RIGHT_BYTE = 6


def _int8(byte: int) -> int:
    return byte - 256 if byte > 127 else byte


def encode_packet(left: int, right: int, sequence: int = 0) -> bytes:
    """One packet with tick deltas ``left`` and ``right`` (int8).

    ``sequence`` goes into byte 1 (the sim's counter; the real meaning of
    bytes 1..4 and 7..15 is unknown).
    """
    if not (-128 <= left <= 127 and -128 <= right <= 127):
        raise ValueError(f"tick deltas must fit int8, got {left}, {right}")
    packet = bytearray(PACKET_SIZE)
    packet[0] = HEADER
    packet[1] = sequence & 0x7F   # below 0xA1, so it can never pass for a header
    packet[LEFT_BYTE] = left & 0xFF
    packet[RIGHT_BYTE] = right & 0xFF
    return bytes(packet)


def decode_packet(packet: bytes) -> Tuple[int, int]:
    """(left, right) tick deltas of one complete packet; ValueError if it is not one."""
    if len(packet) != PACKET_SIZE or packet[0] != HEADER:
        raise ValueError(f"not an encoder packet: {bytes(packet[:PACKET_SIZE]).hex()}")
    return _int8(packet[LEFT_BYTE]), _int8(packet[RIGHT_BYTE])


class PacketStream:
    """Cut a byte stream into encoder packets, resynchronising after garbage."""

    def __init__(self):
        self.buffer = bytearray()
        self.in_sync = False
        self.packets = 0
        self.garbage_bytes = 0
        self.resyncs = 0

    def feed(self, data: bytes) -> List[Tuple[int, int]]:
        """Append ``data``; return the (left, right) deltas of every packet confirmed."""
        self.buffer += data
        out = []
        while True:
            start = self.buffer.find(HEADER)
            if start < 0:
                self._drop(len(self.buffer))
                break
            self._drop(start)
            if len(self.buffer) < PACKET_SIZE + 1:
                break  # wait for the confirming header
            if self.buffer[PACKET_SIZE] == HEADER:
                self.in_sync = True
                out.append(self._take())
            else:
                self._drop(1)
        return out

    def _take(self):
        packet = bytes(self.buffer[:PACKET_SIZE])
        del self.buffer[:PACKET_SIZE]
        self.packets += 1
        return decode_packet(packet)

    def _drop(self, count):
        if count:
            del self.buffer[:count]
            self.garbage_bytes += count
            if self.in_sync:
                self.in_sync = False
                self.resyncs += 1
