"""The 5.6 configuration grid (omnicam evaluate grid): every configuration builds and runs; the sweep's cells
(shared prefixes, reduced kernels, Dask) equal single-configuration runs."""
import os
import shutil

import cv2
import numpy as np
import pytest
import yaml

from omnicam import lbp, models, vca
from omnicam.evaluation import experiment, grid, stages
from omnicam.evaluation.results import Result
from omnicam.pipeline import Pipeline

from evaluation_data import write_memory


def test_grid_counts_and_builds(tmp_path):
    n = grid.write_grid(str(tmp_path / "g.yaml"))
    configs = yaml.safe_load((tmp_path / "g.yaml").read_text())
    assert n == len(configs) == 370 == 2 * (2 + 7 + 8 * 5 * 4 + 4 + 3 * 4)
    assert len({c["name"] for c in configs}) == n
    names = {c["name"] for c in configs}
    assert {"N4@2.5", "N9@5", "Sobel-dx1-k9@2.5", "LBP-RIU2-P9-R3@5", "PCHL-n1-s5-U2-P8-R1@2.5"} <= names
    for c in configs:
        Pipeline.from_list(c["pipeline"])


def test_every_kind_of_grid_entry_runs_on_an_image():
    """One configuration of each family on a real unwrap, at both resolutions, through the VCA."""
    model = models.NaiveModel(width=160, height=160, pole=(79.5, 79.5), radius=78.0, border_radius=79.5,
                              fov_rad=np.radians(214.0))
    img = np.random.default_rng(0).integers(0, 256, (160, 160, 3)).astype(np.uint8)
    seen = set()
    for c in grid.grid():
        family = c["name"].split("-")[0].rstrip("0123456789@.") + c["name"].split("@")[1]
        if family in seen and not c["name"].startswith(("Sobel-dx1-k9", "N4", "LBP-DEFAULT-P9-R3")):
            continue
        seen.add(family)
        out, _ = Pipeline.from_list(c["pipeline"]).apply(img, model)
        shift, d = vca.compare(out, np.roll(out, 3, axis=1), c["idf"])
        assert shift == 3 and d == 0, c["name"]


# --- the sweep: the grid's cells against single-configuration runs ------------------------------------

CALIB = os.path.join(os.path.dirname(__file__), "data", "synthetic_naive.yaml")


def camera_memory(folder, rng, n):
    """n smooth 96 x 96 colour camera images of the synthetic naive camera, with its camera.yaml."""
    images = []
    for _ in range(n):
        img = cv2.GaussianBlur(rng.integers(0, 256, (96, 96, 3)).astype(np.uint8), (0, 0), 2.0)
        images.append(cv2.normalize(img, None, 0, 255, cv2.NORM_MINMAX))
    write_memory(folder, images)
    shutil.copy(CALIB, os.path.join(str(folder), "camera.yaml"))


def sample_of_grid():
    """Every 23rd configuration, the PCHL ones at 5 deg/px and the LBP they continue, float and uint16 ones."""
    configs = grid.grid()
    names = {c["name"] for c in configs[::23]}
    names |= {c["name"] for c in configs if c["name"].startswith("PCHL") and c["name"].endswith("@5")}
    names |= {"LBP-DEFAULT-P8-R1@5", "LBP-RI-P8-R1@5", "N4@2.5", "Sobel-dx1-k9@5", "LBP-DEFAULT-P9-R2@5",
              "PCHL-n1-s3-DEFAULT-P8-R1@2.5"}
    return [c for c in configs if c["name"] in names]


def sweep_experiment(tmp_path, configs, pairs=1):
    rng = np.random.default_rng(7)
    for p in range(pairs):
        camera_memory(tmp_path / f"mem{p}", rng, 6)
        camera_memory(tmp_path / f"cur{p}", rng, 6)
    (tmp_path / "grid.yaml").write_text(yaml.safe_dump(configs))
    spec = dict(name="sweep", configurations="grid.yaml",
                pairs=[dict(name=f"p{p}", memory=f"mem{p}", current=f"cur{p}", ground_truth={"same_index": True})
                       for p in range(pairs)])
    path = tmp_path / "sweep.yaml"
    path.write_text(yaml.safe_dump(spec))
    return str(path)


def test_grid_cells_equal_single_configuration_runs(tmp_path, monkeypatch):
    """A sample of the grid in one run (shared prefixes, reduced kernels) equals, exactly, each
    configuration run alone and the plain per-view VCA on the plain pipeline's images."""
    configs = sample_of_grid()
    path = sweep_experiment(tmp_path, configs)
    monkeypatch.setattr(experiment, "STAGES", stages.StageCache())
    experiment.run(path, str(tmp_path / "all.h5"), progress=False)
    shared = experiment.STAGES
    assert shared.hits >= len(configs) - 4   # every cell after the first of each resolution reuses a prefix
    # Grayscale and Unwrap ran once per image (2 stacks of 6), not once per configuration; LowResolution
    # once per image and resolution.
    assert shared.applied["Grayscale"] == shared.applied["Unwrap"] == 12
    assert shared.applied["LowResolution"] == 24
    exp = experiment.Experiment(path)
    with Result(str(tmp_path / "all.h5")) as res:
        for i, c in enumerate(exp.configurations):
            single = tmp_path / f"single{i}"
            single.mkdir()
            (single / "grid.yaml").write_text(yaml.safe_dump([configs[i]]))
            spec = yaml.safe_load(open(path))
            spec["pairs"][0].update(memory=str(tmp_path / "mem0"), current=str(tmp_path / "cur0"))
            (single / "one.yaml").write_text(yaml.safe_dump(spec))
            monkeypatch.setattr(experiment, "STAGES", stages.StageCache())
            experiment.run(str(single / "one.yaml"), str(single / "one.h5"), progress=False)
            with Result(str(single / "one.h5")) as one:
                np.testing.assert_array_equal(res.D(c.name, "p0"), one.D(c.name, "p0"), err_msg=c.name)
                np.testing.assert_array_equal(res.S(c.name, "p0"), one.S(c.name, "p0"), err_msg=c.name)
            if i % 3 and not c.name.startswith("PCHL"):
                continue
            # The reference: experiment.panoramas (no cache) and vca.localize view by view (no reduction).
            pair = exp.pairs[0]
            m = experiment.panoramas(pair.memory.files, c.pipeline_list, pair.calibration)
            cur = experiment.panoramas(pair.current.files, c.pipeline_list, pair.current_calibration)
            ref = [vca.localize(cur[j], m, c.idf) for j in range(len(cur))]
            np.testing.assert_array_equal(res.D(c.name, "p0"), np.stack([r[0] for r in ref], 1), err_msg=c.name)
            np.testing.assert_array_equal(res.S(c.name, "p0"), np.stack([r[1] for r in ref], 1), err_msg=c.name)


@pytest.mark.filterwarnings("ignore::DeprecationWarning")  # Debian 12's distributed 2022.12 and tornado
def test_local_cluster_sweep_equals_the_serial_one(tmp_path):
    """Two worker processes, a sample of the grid over two memory pairs: the same D and S as in-process."""
    distributed = pytest.importorskip("distributed", reason="python3-distributed is in scripts/apt-packages.txt")
    configs = sample_of_grid()[::3]
    path = sweep_experiment(tmp_path, configs, pairs=2)
    experiment.run(path, str(tmp_path / "serial.h5"), progress=False)
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True, host="127.0.0.1",
                                  dashboard_address=None, silence_logs=40) as cluster:
        r = experiment.run(path, str(tmp_path / "dask.h5"), scheduler=cluster.scheduler_address, progress=False)
    assert r["computed"] == 2 * len(configs)
    with Result(str(tmp_path / "serial.h5")) as a, Result(str(tmp_path / "dask.h5")) as b:
        assert a.configurations == b.configurations and a.pairs == b.pairs
        for c in a.configurations:
            for p in a.pairs:
                np.testing.assert_array_equal(a.D(c, p), b.D(c, p))
                np.testing.assert_array_equal(a.S(c, p), b.S(c, p))
        assert {b.cell_attrs(c, p)["host"] for c in b.configurations for p in b.pairs}


@pytest.mark.parametrize("idf,dtype", [("sad", np.float32), ("ssd", np.float32), ("sad", np.uint8),
                                       ("ssd", np.uint8), ("pld", np.uint8), ("pld", np.uint16)])
def test_localize_matrix_reduced_equals_view_by_view(idf, dtype):
    """Constant rows left out, whole-number floats and small uint16 labels as bytes: the same D and S."""
    rng = np.random.default_rng(3)
    hi = 20 if idf == "pld" else 200
    m = rng.integers(0, hi, (9, 10, 24)).astype(dtype)
    c = rng.integers(0, hi, (5, 10, 24)).astype(dtype)
    m[:, [0, 4, 5]] = 0
    c[:, [0, 4, 5]] = 0
    m[:, 7] = c[:, 7] = 3                                    # constant, not zero
    r_m, r_c, pixels = vca.exact_reduction(*(vca._as_kernel_array(a, idf, "x") for a in (m, c)), idf)
    assert r_m.shape[1] == 6 and pixels == 240
    assert r_m.dtype == (np.uint8 if idf != "pld" or dtype == np.uint16 else dtype) or dtype == np.uint8
    D, S = vca.localize_matrix(m, c, idf)
    for j in range(len(c)):
        d, s = vca.localize(c[j], m, idf)
        np.testing.assert_array_equal(D[:, j], d)
        np.testing.assert_array_equal(S[:, j], s)
    if dtype == np.float32:      # whole numbers spanning 0 .. 2000 take the uint16 kernel (SAD), SSD the float one
        wide = (m * 10 - 900, c * 10 - 900)
        assert vca.exact_reduction(*wide, idf)[0].dtype == (np.uint16 if idf == "sad" else np.float32)
        D2, S2 = vca.localize_matrix(*wide, idf)
        d2, s2 = vca.localize(wide[1][2], wide[0], idf)
        np.testing.assert_array_equal(D2[:, 2], d2)
        np.testing.assert_array_equal(S2[:, 2], s2)
    if dtype == np.float32:      # fractions keep the float kernel, and the answer
        D2, S2 = vca.localize_matrix(m + np.float32(0.25), c, idf)
        d2, s2 = vca.localize(c[0], m + np.float32(0.25), idf)
        np.testing.assert_array_equal(D2[:, 0], d2)
        np.testing.assert_array_equal(S2[:, 0], s2)


def test_pchl_counts_take_the_byte_kernel_with_the_float_answer():
    """PCHL's float32 histograms: reduced to the labels that occur, as bytes; D equals the float kernel's."""
    rng = np.random.default_rng(4)
    labels = [lbp.lbp(cv2.GaussianBlur(rng.integers(0, 256, (36, 144)).astype(np.uint8), (0, 0), 1.5), 8, 1.0, "ri")
              for _ in range(8)]
    hist = np.stack([Pipeline.from_list([{"LBP": {"points": 8, "radius": 1.0, "type": "RI"}},
                                         {"PCHL": {"n": 1, "s": 3}}], "panorama").elements[1].apply(x, None)[0]
                     for x in labels])
    assert hist.dtype == np.float32 and hist.shape[1] == 256
    r_m, _, pixels = vca.exact_reduction(hist, hist[:3], "sad")
    assert r_m.dtype == np.uint8 and r_m.shape[1] <= 36 and pixels == 256 * 144
    D, S = vca.localize_matrix(hist, hist[:3], "sad")
    for j in range(3):
        d, s = vca.localize(hist[j], hist, "sad")
        np.testing.assert_array_equal(D[:, j], d)
        np.testing.assert_array_equal(S[:, j], s)


def test_uint16_sad_kernel_every_path_and_its_limit():
    """The uint16 SAD kernel (whole-number float images after exact_reduction): every SIMD path equals the float
    kernel on the same numbers; a value above 32767 is refused, not wrapped."""
    from omnicam import _native
    rng = np.random.default_rng(5)
    m = rng.integers(0, 32768, (9, 10, 40)).astype(np.uint16)
    q = rng.integers(0, 32768, (10, 40)).astype(np.uint16)
    ref_d, ref_s = vca.localize(q.astype(np.float32), m.astype(np.float32), "sad")
    start = vca.simd_level()
    try:
        for level in vca.simd_levels():
            vca.set_simd_level(level)
            d, s = _native.localize(q, m, "sad", 1, False)
            np.testing.assert_array_equal(d, ref_d, err_msg=level)
            np.testing.assert_array_equal(s, ref_s, err_msg=level)
    finally:
        vca.set_simd_level(start)
    m[3, 2, 1] = 40000
    with pytest.raises(ValueError, match="below 32768"):
        _native.localize(q, m, "sad", 1, False)


@pytest.mark.parametrize("idf", ["sad", "ssd"])
def test_screened_float_kernel_keeps_exact_ties_and_near_ties(idf):
    """The float32 screening (then exact float64 sums) against the exact kernels: periodic images (exact ties
    among 4 shifts: the first wins) and shifts apart by one part in 10^7, bit for bit on every path."""
    rng = np.random.default_rng(6)
    tile = rng.normal(0, 40, (12, 16)).astype(np.float32)
    q = np.tile(tile, (1, 4))                                  # period 16 in a width of 64
    m = np.stack([np.roll(q, k, axis=1) for k in (0, 5, 9, 13)] +
                 [np.roll(q, 3, axis=1) + np.float32(1e-5) * rng.normal(size=q.shape).astype(np.float32)
                  for _ in range(4)] + [rng.normal(0, 40, q.shape).astype(np.float32)])
    start = vca.simd_level()
    try:
        vca.set_simd_level("scalar")
        ref = vca.localize(q, m, idf)
        for level in vca.simd_levels():
            vca.set_simd_level(level)
            for threads in (1, 2):
                d, s = vca.localize(q, m, idf, threads=threads)
                np.testing.assert_array_equal(d, ref[0], err_msg=level)
                np.testing.assert_array_equal(s, ref[1], err_msg=level)
    finally:
        vca.set_simd_level(start)
    assert list(ref[1][:4]) == [0, 5, 9, 13]                    # the first of the four tied shifts
