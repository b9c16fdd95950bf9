"""omnicam.packing: snapshots in as few bits as their values need, restored bit for bit."""
import cv2
import numpy as np
import pytest
from hypothesis import given, settings, strategies as st
from hypothesis.extra.numpy import arrays

from omnicam import lbp, packing, vca
from omnicam.pipeline import Pipeline


def panoramas(n=6, h=36, w=144, seed=0):
    rng = np.random.default_rng(seed)
    return cv2.GaussianBlur(rng.integers(0, 256, (n * h, w), dtype=np.uint8), (5, 5), 0).reshape(n, h, w)


def same_bits(a, b):
    return a.dtype == b.dtype and a.shape == b.shape and a.tobytes() == b.tobytes()


@pytest.mark.parametrize("points,kind,bits", [(7, "default", 7), (8, "riu2", 4), (8, "u2", 6), (8, "ri", 6),
                                              (9, "default", 9), (4, "riu2", 3)])
def test_lbp_labels_take_their_bits_and_come_back_whole(points, kind, bits):
    """At most the bits of the kind's label count (u2 P = 8: 59 labels, ri P = 8: 36), fewer where fewer occur."""
    labels = np.stack([lbp.lbp(p, points, 2.5 if points < 9 else 2.0, kind) for p in panoramas()])
    codec = packing.choose(labels)
    assert codec.encoding in ("planes", "table") and codec.bits <= bits
    assert codec.bits >= max(1, (len(np.unique(labels)) - 1).bit_length())
    assert codec.bytes_per_snapshot == codec.bits * (36 * 144 // 8)
    back = codec.decode(codec.encode(labels))
    assert same_bits(back, labels)
    # The IDF of the restored snapshots is the IDF of the originals, every value of every curve.
    q = labels[2]
    assert np.array_equal(vca.rotational_idfs(q, back, "pld"), vca.rotational_idfs(q, labels, "pld"))


def test_uniform_lbp_p8_is_half_a_byte_and_pchl_at_most_a_quarter_of_its_floats():
    pipe = Pipeline([{"LBP": {"points": 8, "radius": 1.0, "type": "RIU2"}}, {"PCHL": {"n": 2, "s": 3}}],
                    source="panorama")
    labels = np.stack([lbp.lbp(p, 8, 1.0, "riu2") for p in panoramas()])
    assert packing.choose(labels).bytes_per_snapshot * 2 == labels[0].nbytes
    pchl = np.stack([pipe.apply(p, None)[0] for p in panoramas()])
    assert pchl.dtype == np.float32
    codec = packing.choose(pchl)
    assert codec.encoding == "planes" and codec.bytes_per_snapshot * 4 <= pchl[0].nbytes
    back = codec.decode(codec.encode(pchl))
    assert same_bits(back, pchl)
    assert np.array_equal(vca.rotational_idfs(pchl[1], back, "sad"), vca.rotational_idfs(pchl[1], pchl, "sad"))


@pytest.mark.parametrize("stack", [
    np.linspace(-1, 1, 2 * 4 * 5, dtype=np.float32).reshape(2, 4, 5),    # features: not whole numbers
    np.zeros((2, 4, 5), np.float32) * -1.0,                              # -0.0: whole, but its sign bit counts
    (np.arange(2 * 16 * 16) % 256).astype(np.uint8).reshape(2, 16, 16),  # grey levels: all 256 of them
    np.full((1, 3, 3), 70000.0, np.float64),                             # beyond 16 planes
])
def test_what_planes_cannot_hold_is_stored_raw(stack):
    codec = packing.choose(stack)
    assert codec.encoding == "raw" and codec.bytes_per_snapshot == stack[0].nbytes
    assert same_bits(codec.decode(codec.encode(stack)), stack)


@settings(max_examples=40, deadline=None)
@given(a=arrays(st.sampled_from([np.uint8, np.uint16, np.int16, np.float32]),
                st.tuples(st.integers(1, 3), st.integers(1, 7), st.integers(1, 13)),
                elements=st.integers(0, 255)))
def test_any_stack_comes_back_bit_for_bit(a):
    codec = packing.choose(a)
    payload = codec.encode(a)
    assert payload.shape == (a.shape[0], codec.bytes_per_snapshot) and payload.dtype == np.uint8
    assert same_bits(codec.decode(payload), a)
    assert packing.Codec.from_dict(codec.to_dict()) == codec


def test_bad_codecs_and_payloads_are_refused_with_a_reason():
    with pytest.raises(packing.CodecError, match="unknown encoding"):
        packing.Codec("zip", "uint8", (2, 2))
    with pytest.raises(packing.CodecError, match="bits"):
        packing.Codec("planes", "uint8", (2, 2), 17)
    with pytest.raises(packing.CodecError, match="dtype"):
        packing.Codec("raw", "complex64", (2, 2))
    with pytest.raises(packing.CodecError, match="codec is a mapping"):
        packing.Codec.from_dict({"encoding": "raw"})
    with pytest.raises(packing.CodecError, match="shape"):
        packing.Codec.from_dict({"encoding": "raw", "dtype": "uint8", "shape": [2, "2"], "bits": 0})
    codec = packing.Codec("planes", "uint8", (2, 4), 2)
    with pytest.raises(packing.CodecError, match="0 .. 3"):
        codec.encode(np.full((1, 2, 4), 4, np.uint8))
    with pytest.raises(packing.CodecError, match=r"\(N, 2, 4\) uint8"):
        codec.encode(np.zeros((1, 4, 2), np.uint8))
    with pytest.raises(packing.CodecError, match=r"\(N, 2\) uint8 payloads"):
        codec.decode(np.zeros((1, 3), np.uint8))
    with pytest.raises(packing.CodecError, match="table: must be"):
        packing.Codec("table", "uint8", (2, 2), 1, (3, 2))
    table = packing.Codec("table", "uint8", (1, 3), 1, (5, 9))
    assert same_bits(table.decode(table.encode(np.array([[[9, 5, 9]]], np.uint8))), np.array([[[9, 5, 9]]], np.uint8))
    with pytest.raises(packing.CodecError, match="not in the table"):
        table.encode(np.array([[[9, 6, 9]]], np.uint8))
    with pytest.raises(packing.CodecError, match="beyond the table"):
        packing.Codec("table", "uint8", (1, 3), 2, (5, 9)).decode(np.array([[0b1, 0b1]], np.uint8))
    with pytest.raises(packing.CodecError, match="non-empty"):
        packing.choose(np.zeros((0, 2, 2), np.uint8))
