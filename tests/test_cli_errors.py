"""Every CLI user error is one line on stderr naming the problem, and exit status 2.

One row per mistake the safety review found (issue 10, section 6), each run as
the user runs it: a subprocess of ``python3 -m omnicam | xenocan | rosstuhl_nav``.
"""
import subprocess
import sys

import pytest

CALIB = """projection: naive
width: 96
height: 96
pole: [47.5, 47.5]
radius: 45.0
border_radius: 47.0
fov: 3.4906585
"""


@pytest.fixture(scope="module")
def files(tmp_path_factory):
    """Inputs for the table: a calibration, an image of its size, bad files of each kind."""
    np = pytest.importorskip("numpy")
    cv2 = pytest.importorskip("cv2")
    d = tmp_path_factory.mktemp("cli_errors")
    (d / "calib.yaml").write_text(CALIB)
    (d / "calib_bool.yaml").write_text(CALIB.replace("width: 96", "width: true"))
    (d / "calib_nan.yaml").write_text(CALIB.replace("radius: 45.0", "radius: .nan"))
    cv2.imwrite(str(d / "omni.png"), (np.arange(96 * 96) % 251).astype(np.uint8).reshape(96, 96))
    (d / "huge_unwrap.yaml").write_text("- Unwrap: {width: 1000000, height: 1000000}\n")
    (d / "tiny_pixels.yaml").write_text("- Unwrap:\n- LowResolution: {azimuth_resolution: 1.0e-6, "
                                        "elevation_resolution: 1.0e-6}\n")
    (d / "binary.yaml").write_bytes(bytes(range(256)) * 4)
    (d / "nested.yaml").write_text("[" * 5000 + "]" * 5000 + "\n")
    (d / "memory").mkdir()
    cv2.imwrite(str(d / "memory" / "0.png"), (np.arange(96 * 96) % 7).astype(np.uint8).reshape(96, 96))
    (d / "pano.yaml").write_text("- Grayscale:\n")
    (d / "frames.log").write_text("(1.000000) can0 081#0000\n(1.020000) can0 081#00zz\n")
    (d / "good.log").write_text("(1.000000) can0 081#0000\n")
    return d


def case(tool, *args):
    return (tool, args)


# (id, command, text the one line must contain); {d} is the fixture folder.
CASES = [
    ("unwrap-unknown-extension", case("omnicam", "unwrap", "--calib", "{d}/calib.yaml", "{d}/omni.png",
                                      "{d}/out.xyz"), "cannot write"),
    ("unwrap-to-a-folder", case("omnicam", "unwrap", "--calib", "{d}/calib.yaml", "{d}/omni.png", "{d}"),
     "is a folder"),
    ("unwrap-width-1e8", case("omnicam", "unwrap", "--calib", "{d}/calib.yaml", "{d}/omni.png",
                              "{d}/o.png", "--width", "1e8"), "--width"),
    ("unwrap-height-100000000", case("omnicam", "unwrap", "--calib", "{d}/calib.yaml", "{d}/omni.png",
                                     "{d}/o.png", "--height", "100000000"), "1..16384"),
    ("unwrap-min-fov-nan", case("omnicam", "unwrap", "--calib", "{d}/calib.yaml", "{d}/omni.png",
                                "{d}/o.png", "--min-fov", "nan", "--max-fov", "60"), "finite"),
    ("pipeline-unwrap-10^6", case("omnicam", "compare", "--pipeline", "{d}/huge_unwrap.yaml", "--calib",
                                  "{d}/calib.yaml", "{d}/omni.png", "{d}/omni.png"), "width"),
    ("pipeline-lowres-1e-6", case("omnicam", "compare", "--pipeline", "{d}/tiny_pixels.yaml", "--calib",
                                  "{d}/calib.yaml", "{d}/omni.png", "{d}/omni.png"), "azimuth_resolution"),
    ("pipeline-binary", case("omnicam", "compare", "--pipeline", "{d}/binary.yaml", "{d}/omni.png",
                             "{d}/omni.png"), "not a text file"),
    ("pipeline-nested", case("omnicam", "compare", "--pipeline", "{d}/nested.yaml", "{d}/omni.png",
                             "{d}/omni.png"), "nested more than 100 deep"),
    ("bench-repeats-0", case("omnicam", "bench", "--repeats", "0"), "--repeats"),
    ("localize-threads-minus-3", case("omnicam", "localize", "--pipeline", "{d}/pano.yaml", "--memory",
                                      "{d}/memory", "--threads", "-3", "{d}/omni.png"), "--threads"),
    ("calibration-width-true", case("omnicam", "unwrap", "--calib", "{d}/calib_bool.yaml", "{d}/omni.png",
                                    "{d}/o.png"), "'width' must be an integer"),
    ("calibration-radius-nan", case("omnicam", "unwrap", "--calib", "{d}/calib_nan.yaml", "{d}/omni.png",
                                    "{d}/o.png"), "'radius' must be a finite number"),
    ("replay-without-peer", case("xenocan", "replay", "{d}/good.log", "udp://127.0.0.1:0"), "peer="),
    ("replay-bad-line", case("xenocan", "replay", "{d}/frames.log", "udp://127.0.0.1:0?peer=127.0.0.1:9"),
     "frames.log:2:"),
    ("replay-speed-negative", case("xenocan", "replay", "--speed", "-1", "{d}/good.log",
                                   "udp://127.0.0.1:0?peer=127.0.0.1:9"), "--speed"),
    ("replay-speed-nan", case("xenocan", "replay", "--speed", "nan", "{d}/good.log",
                              "udp://127.0.0.1:0?peer=127.0.0.1:9"), "--speed"),
    ("dump-count-negative", case("xenocan", "dump", "--count", "-5", "udp://127.0.0.1:0"), "--count"),
    ("dump-duration-nan", case("xenocan", "dump", "--duration", "nan", "udp://127.0.0.1:0"), "--duration"),
    ("memory-list-missing-root", case("rosstuhl_nav", "--storage", "{d}/no_such_root", "list"),
     "no such storage root"),
]


@pytest.mark.parametrize("command, expected", [c[1:] for c in CASES], ids=[c[0] for c in CASES])
def test_user_error_is_one_line_and_status_2(files, command, expected):
    tool, args = command
    argv = [sys.executable, "-m", tool, *(a.format(d=files) for a in args)]
    proc = subprocess.run(argv, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, timeout=60)
    lines = proc.stderr.strip().splitlines()
    assert proc.returncode == 2, (proc.returncode, proc.stderr)
    assert len(lines) == 1 and "Traceback" not in proc.stderr, proc.stderr
    assert expected in lines[0], lines[0]
