"""The CLI, run as users run it: python3 -m omnicam ... in a subprocess."""

import json
import os
import subprocess
import sys

import cv2
import numpy as np
import pytest

from rosstuhl_testdata import real_data

CONFIG = os.path.join(os.path.dirname(__file__), "..", "config")


def omnicam(*args):
    return subprocess.run([sys.executable, "-m", "omnicam", *args], capture_output=True, text=True, timeout=120)


@pytest.fixture(scope="module")
def real():
    return {"calib": real_data("fisheye_matsuren", "calib_results_0.txt"),
            "image": real_data("fisheye_matsuren", "img0.jpg")}


@pytest.fixture(scope="module")
def turned(real, tmp_path_factory):
    """The real image and a copy turned by 45 deg about the pole (camera turned right)."""
    from omnicam import models
    model = models.load_calibration(real["calib"])
    img = cv2.imread(real["image"])
    d = tmp_path_factory.mktemp("views")
    rot = cv2.getRotationMatrix2D(model.pole, -45.0, 1.0)
    path = str(d / "turned.png")
    cv2.imwrite(path, cv2.warpAffine(img, rot, (img.shape[1], img.shape[0])))
    return path


def test_unwrap(real, tmp_path):
    out = str(tmp_path / "pano.png")
    r = omnicam("unwrap", "--calib", real["calib"], real["image"], out, "--width", "720", "--min-fov", "-10",
                "--max-fov", "60")
    assert r.returncode == 0, r.stderr
    info = json.loads(r.stdout)
    pano = cv2.imread(out)
    assert pano.shape[:2] == (info["height"], 720) and info["max_fov_deg"] == 60


def test_compare_gives_the_heading(real, turned):
    r = omnicam("compare", "--pipeline", os.path.join(CONFIG, "raw_sad.yaml"), "--calib", real["calib"],
                turned, real["image"])
    assert r.returncode == 0, r.stderr
    out = json.loads(r.stdout)
    assert set(out) >= {"shift_px", "heading_deg", "idf"}
    assert out["heading_deg"] == pytest.approx(45.0, abs=2.5)  # one pixel is 2.5 deg


def test_localize_in_a_memory_folder(real, turned, tmp_path):
    img = cv2.imread(real["image"])
    mem = tmp_path / "memory"
    mem.mkdir()
    rng = np.random.default_rng(0)
    for i in range(3):  # decoys first, the place itself last
        cv2.imwrite(str(mem / f"{i:04d}.png"), rng.integers(0, 256, img.shape, dtype=np.uint8))
    cv2.imwrite(str(mem / "0003.png"), img)
    (mem / "odometry.csv").write_text("index,x,y\n0,0,0\n")
    r = omnicam("localize", "--pipeline", os.path.join(CONFIG, "raw_sad.yaml"), "--calib", real["calib"],
                "--memory", str(mem), turned)
    assert r.returncode == 0, r.stderr
    out = json.loads(r.stdout)
    assert out["index"] == 3 and out["heading_deg"] == pytest.approx(45.0, abs=2.5)


@pytest.mark.parametrize("args,message", [
    (["unwrap", "--calib", "/nonexistent.txt", "a.png", "b.png"], "no such calibration"),
    (["compare", "--pipeline", "/nonexistent.yaml", "a.png", "b.png"], "cannot read"),
    (["compare", "--pipeline", os.path.join(CONFIG, "raw_sad.yaml"), "a.png", "b.png"], "--calib is needed"),
    (["localize", "--pipeline", os.path.join(CONFIG, "raw_sad.yaml"), "--calib",
      os.path.join(CONFIG, "zhang_table_5_3.yaml"), "--memory", "/nonexistent", "q.png"], "no such memory"),
])
def test_user_mistakes_exit_2_without_traceback(args, message):
    r = omnicam(*args)
    assert r.returncode == 2
    assert message in r.stderr and "Traceback" not in r.stderr


def test_bad_yaml_pipeline(tmp_path):
    p = tmp_path / "p.yaml"
    p.write_text("- Unwrap: None\n- LBP: {points: 4, radius: -2.0}\n")
    r = omnicam("compare", "--pipeline", str(p), "--calib", os.path.join(CONFIG, "zhang_table_5_3.yaml"),
                "a.png", "b.png")
    assert r.returncode == 2 and "(LBP): parameter 'radius'" in r.stderr and "Traceback" not in r.stderr


@pytest.mark.parametrize("command", ["compare", "localize"])
def test_pld_after_a_float_pipeline_is_one_line(real, tmp_path, command):
    """pld compares labels: after a float pipeline (ZeroMean) it is a user error, not a traceback."""
    p = tmp_path / "zero_mean.yaml"
    p.write_text((open(os.path.join(CONFIG, "raw_sad.yaml")).read()) + "- ZeroMean: None\n")
    mem = tmp_path / "memory"
    mem.mkdir()
    cv2.imwrite(str(mem / "0000.png"), cv2.imread(real["image"]))
    where = [real["image"], real["image"]] if command == "compare" else ["--memory", str(mem), real["image"]]
    r = omnicam(command, "--pipeline", str(p), "--calib", real["calib"], "--idf", "pld", *where)
    assert r.returncode == 2, r.stderr
    lines = r.stderr.strip().splitlines()
    assert len(lines) == 1 and "Traceback" not in r.stderr, r.stderr
    assert "--idf pld" in lines[0] and "float" in lines[0]


@pytest.mark.parametrize("command", [["unwrap", "--calib", os.path.join(CONFIG, "zhang_table_5_3.yaml"), "{img}",
                                      "out.png"], ["calibrate-naive", "{img}"]])
@pytest.mark.parametrize("kind, data", [("PNG", b"\x89PNG\r\n\x1a\n\x00\x00\x00\rIHDR"),
                                        ("JPEG", b"\xff\xd8\xff\xe0\x00\x10JFIF\x00" + bytes(200))])
def test_an_image_cut_short_is_one_line_without_the_decoders_own(tmp_path, command, kind, data):
    """libpng printed its own 'Read Error' line before our error; a cut JPEG decoded halfway."""
    img = tmp_path / "cut.img"
    img.write_bytes(data)
    r = omnicam(*[a.replace("{img}", str(img)) for a in command])
    assert r.returncode == 2 and r.stderr.count("\n") == 1, r.stderr
    assert f"{img}: a {kind} file cut short" in r.stderr


def test_a_100_kb_argument_is_quoted_cut(tmp_path):
    r = omnicam("x" * 100000)
    assert r.returncode == 2 and r.stderr.count("\n") == 1 and len(r.stderr) < 600, r.stderr[:300]
    assert "invalid choice" in r.stderr and "(100" in r.stderr


def test_nesting_beyond_any_file_is_refused_before_the_parser(tmp_path):
    from omnicam.text_files import flow_depth, load_yaml
    assert flow_depth("a: [[1, 2], {b: [3]}]\nc: '[x'") == 3 and flow_depth("[" * 500) == 101
    deep = tmp_path / "deep.yaml"
    deep.write_text("[" * 50000 + "]" * 50000)
    with pytest.raises(ValueError, match=r"deep.yaml: not valid YAML \(lists or mappings nested more than 100"):
        load_yaml(str(deep), 1 << 20, ValueError, "pipeline")
    fine = tmp_path / "fine.yaml"
    fine.write_text("a: " + "[" * 100 + "]" * 100)
    assert load_yaml(str(fine), 1 << 20, ValueError)["a"] is not None


def test_wrong_size_image(tmp_path):
    img = str(tmp_path / "small.png")
    cv2.imwrite(img, np.zeros((10, 10), np.uint8))
    r = omnicam("compare", "--pipeline", os.path.join(CONFIG, "raw_sad.yaml"), "--calib",
                os.path.join(CONFIG, "zhang_table_5_3.yaml"), img, img)
    assert r.returncode == 2 and "does not match the calibration" in r.stderr


def test_bench_json_quick():
    r = omnicam("bench", "--json", "--quick", "--repeats", "1")
    assert r.returncode == 0, r.stderr
    fig = json.loads(r.stdout)
    assert fig["localize_sad"]["omnicam_1_thread_ms"] > 0 and "lbp" in fig and "unwrap_1024" in fig
