"""omnicam evaluate experiment {representations,vfov,pchl,tvcc,cameras} (5.7) on a small synthetic offsets folder.

The folder (chapter5_data.py): 12 stations 0.5 m apart, a route and views
0.2 m left and 0.8 m right of it turned by up to +-20 deg, 96 x 96 images
of a Scaramuzza camera.  The table values are pinned: they were computed
by these commands and checked for plausibility (route vs 0.2 m: nearly every
view exact; 0.8 m: worse); a change in them is a change in a result.
"""
import csv
import os

import pytest

from omnicam import cli
from omnicam.evaluation import experiment

from chapter5_data import offsets_folder
from evaluation_data import smooth_panorama, write_memory

#: a subset of the 5.6 grid (both resolutions, every family but PCHL) that keeps the tests fast
MATCH = ["raw-sad@*", "N3@*", "Sobel-dx1-k3@*", "LBP-DEFAULT-P8-R1@*", "LBP-RIU2-P8-R1@*", "LBP-DEFAULT-P4-R2@*"]


@pytest.fixture(scope="module")
def sim(tmp_path_factory):
    return offsets_folder(tmp_path_factory.mktemp("offsets") / "sim")


@pytest.fixture(scope="module")
def representations(sim, tmp_path_factory):
    out = tmp_path_factory.mktemp("rep") / "rep"
    rc = cli.main(["evaluate", "experiment", "representations", "--offsets", sim, "-o", str(out), "-q"]
                  + [a for m in MATCH for a in ("--match", m)])
    assert rc == 0
    return out


def read_table(path):
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


def cell(rows, pair, config, variant=""):
    found = [r for r in rows if r["pair"] == pair and r["configuration"] == config and r["variant"] == variant]
    assert len(found) == 1, (pair, config, variant)
    return found[0]


def pinned(row, *keys):
    return tuple(float(row[k]) for k in keys)


def figures_of(out):
    html = (out / "report.html").read_text()
    figs = sorted(os.listdir(out / "figures"))
    for f in figs:
        if f.endswith(".png"):
            assert f"figures/{f}" in html, f
    return html, figs


KEYS = ("e_le_0", "e_le_1", "r_at_p1_e0", "r_at_p1_e1", "r_at_p1_e2")

# --- the pinned values: (|e| = 0, |e| <= 1, r@p1 at epsilon 0, 1, 2) as table.csv writes them --------------------
PINNED_REP = {
    ("right0.8", "raw-sad@5"): (0.416667, 0.75, 0.2, 0.777778, 0.777778),
    ("right0.8", "LBP-DEFAULT-P4-R2@5"): (0.833333, 0.916667, 0.2, 0.909091, 0.909091),
    ("right0.8", "Sobel-dx1-k3@5"): (0.416667, 0.5, 0.2, 1.0, 1.0),
    ("right0.8", "N3@2.5"): (0.416667, 0.75, 1.0, 0.666667, 0.666667),
    ("right0.8", "LBP-DEFAULT-P8-R1@2.5"): (0.416667, 0.75, 0.4, 0.333333, 0.333333),
}
PINNED_VFOV = {
    ("right0.8", "raw-sad@5", "full VFOV"): (0.416667, 0.75, 0.2, 0.777778, 0.777778),
    ("right0.8", "raw-sad@5-vfov", "VFOV -17..28 deg"): (0.5, 0.916667, 0.166667, 0.727273, 0.727273),
    ("right0.8", "LBP-DEFAULT-P8-R1@5", "full VFOV"): (0.583333, 0.833333, 0.428571, 0.5, 0.5),
    ("right0.8", "LBP-DEFAULT-P8-R1@5-vfov", "VFOV -17..28 deg"): (0.583333, 0.916667, 0.0, 1.0, 1.0),
}
PINNED_PCHL_CONFIGS = ["LBP-DEFAULT-P4-R2@5", "LBP-DEFAULT-P4-R2@2.5", "PCHL-n1-s1-LBP-DEFAULT-P4-R2@5",
                       "PCHL-n1-s3-LBP-DEFAULT-P4-R2@5", "PCHL-n1-s1-LBP-DEFAULT-P4-R2@2.5",
                       "PCHL-n1-s3-LBP-DEFAULT-P4-R2@2.5"]
PINNED_PCHL = {
    ("right0.8", "LBP-DEFAULT-P4-R2@5"): (0.833333, 0.916667, 0.2, 0.909091, 0.909091),
    ("right0.8", "LBP-DEFAULT-P4-R2@2.5"): (0.333333, 0.583333, 0.5, 0.571429, 0.75),
    ("right0.8", "PCHL-n1-s1-LBP-DEFAULT-P4-R2@5"): (0.25, 0.583333, 0.0, 0.571429, 0.888889),
    ("right0.8", "PCHL-n1-s3-LBP-DEFAULT-P4-R2@5"): (0.75, 0.916667, 0.555556, 0.636364, 1.0),
    ("right0.8", "PCHL-n1-s1-LBP-DEFAULT-P4-R2@2.5"): (0.25, 0.5, 0.333333, 0.333333, 0.875),
    ("right0.8", "PCHL-n1-s3-LBP-DEFAULT-P4-R2@2.5"): (0.333333, 0.583333, 0.25, 1.0, 0.875),
    # computed by the pchl experiment alone (test_pchl_computes_its_lbp_configurations)
    ("right0.8", "LBP-RIU2-P8-R1@5"): (0.583333, 0.916667, 0.428571, 0.545455, 0.545455),
    ("right0.8", "PCHL-n1-s3-LBP-RIU2-P8-R1@5"): (0.666667, 1.0, 0.25, 1.0, 1.0),
}
#: (pair, epsilon, stages): (best single r@p1, cascade r@p1, the stages)
PINNED_TVCC = {
    ("right0.8", 0, 1): (1.0, 1.0, "N3@2.5"),
    ("right0.8", 0, 3): (1.0, 1.0, "N3@2.5 LBP-DEFAULT-P4-R2@2.5 LBP-DEFAULT-P8-R1@5"),
    ("right0.8", 1, 2): (1.0, 1.0, "Sobel-dx1-k3@5 LBP-DEFAULT-P4-R2@5"),
    ("right0.8", 4, 3): (0.909091, 0.909091, "LBP-DEFAULT-P4-R2@5 raw-sad@2.5 Sobel-dx1-k3@5"),
}
PINNED_CAMERAS = {
    ("right0.8", "raw-sad@5", "calibrated model"): (0.416667, 0.75, 0.2, 0.777778, 0.777778),
    ("right0.8", "LBP-DEFAULT-P8-R1@5", "calibrated model"): (0.583333, 0.833333, 0.428571, 0.5, 0.5),
    ("right0.8", "raw-sad@5", "naive model"): (0.5, 0.75, 0.166667, 0.777778, 0.777778),
    ("right0.8", "LBP-DEFAULT-P8-R1@5", "naive model"): (0.416667, 0.666667, 0.2, 0.125, 0.111111),
}


def run_cli(capsys, *argv):
    capsys.readouterr()
    rc = cli.main(["evaluate", "experiment", *map(str, argv)])
    out = capsys.readouterr()
    return rc, out.out, out.err


def matching(patterns):
    return [a for m in patterns for a in ("--match", m)]


# --- 5.7.1 -------------------------------------------------------------------------------------------------------

def test_representations_table_report_and_result(representations, sim):
    rows = read_table(representations / "table.csv")
    assert len(rows) == 2 * 12 and {r["pair"] for r in rows} == {"right0.8", "left0.2"}
    assert [r["pair"] for r in rows[::12]] == ["right0.8", "left0.2"]      # right (negative offset) first
    r = cell(rows, "right0.8", "LBP-DEFAULT-P4-R2@5")
    assert (r["family"], r["parameters"], r["resolution"], r["idf"], r["height"], r["width"]) == \
        ("LBP", "P4 R2 DEFAULT", "5", "pld", "20", "72")
    assert pinned(r, *KEYS) == PINNED_REP["right0.8", "LBP-DEFAULT-P4-R2@5"]
    for key, values in PINNED_REP.items():
        assert pinned(cell(rows, *key), *KEYS) == values, key
    # 0.2 m beside the route every configuration localizes every view exactly (5.7.1: "perform perfectly")
    assert all(float(r["e_le_0"]) == 1 and float(r["r_at_p1_e0"]) == 1 for r in rows if r["pair"] == "left0.2")
    html, figs = figures_of(representations)
    assert {f"{p}-{k}.png" for p in ("right0.8", "left0.2") for k in ("summary", "eps", "resolution", "lbp")} \
        == set(figs)
    assert "Summary per family" in html and "textons (LBP)" in html
    from omnicam.evaluation.results import Result
    with Result(str(representations / "representations.h5")) as res:
        assert len(res.configurations) == 12 and res.pairs == ["right0.8", "left0.2"]


def test_a_finished_experiment_is_not_computed_again(representations, sim, monkeypatch, capsys):
    def boom(task):
        raise AssertionError("recomputed a finished cell")
    monkeypatch.setattr(experiment, "compute_cell", boom)
    before = (representations / "table.csv").read_text()
    rc, out, err = run_cli(capsys, "representations", "--offsets", sim, "-o", representations, "-q", *matching(MATCH))
    assert rc == 0, err
    assert (representations / "table.csv").read_text() == before


# --- 5.7.2 -------------------------------------------------------------------------------------------------------

def test_vfov(sim, tmp_path, capsys):
    rc, out, err = run_cli(capsys, "vfov", "--offsets", sim, "-o", tmp_path / "v", "-q",
                           *matching(["raw-sad@5", "LBP-DEFAULT-P8-R1@5"]))
    assert rc == 0, err
    rows = read_table(tmp_path / "v" / "table.csv")
    assert {(r["configuration"], r["variant"]) for r in rows} == {
        ("raw-sad@5", "full VFOV"), ("LBP-DEFAULT-P8-R1@5", "full VFOV"),
        ("raw-sad@5-vfov", "VFOV -17..28 deg"), ("LBP-DEFAULT-P8-R1@5-vfov", "VFOV -17..28 deg")}
    for (pair, config, variant), values in PINNED_VFOV.items():
        assert pinned(cell(rows, pair, config, variant), *KEYS) == values, (pair, config)
    r = cell(rows, "right0.8", "raw-sad@5-vfov", "VFOV -17..28 deg")
    assert int(r["height"]) < int(cell(rows, "right0.8", "raw-sad@5", "full VFOV")["height"])
    html, figs = figures_of(tmp_path / "v")
    assert {"right0.8-full-summary.png", "right0.8-VFOV-summary.png", "left0.2-eps.png"} <= set(figs)


# --- 5.7.3 -------------------------------------------------------------------------------------------------------

def test_pchl_from_representations(representations, sim, tmp_path, capsys):
    rc, out, err = run_cli(capsys, "pchl", "--offsets", sim, "-o", tmp_path / "p", "-q", "--top", 1,
                           "--pchl-s", 1, "--pchl-s", 3, "--from", representations / "representations.h5")
    assert rc == 0, err
    rows = read_table(tmp_path / "p" / "table.csv")
    configs = list(dict.fromkeys(r["configuration"] for r in rows))
    assert configs == PINNED_PCHL_CONFIGS
    for r in rows:
        if r["pair"] == "right0.8":
            assert pinned(r, *KEYS) == PINNED_PCHL["right0.8", r["configuration"]], r["configuration"]
    html, figs = figures_of(tmp_path / "p")
    assert set(figs) == {f"{p}-{k}.png" for p in ("right0.8", "left0.2") for k in ("pchl-eps", "summary")}
    assert "Selected LBP configurations" in html


def test_pchl_computes_its_lbp_configurations(sim, tmp_path, capsys):
    rc, out, err = run_cli(capsys, "pchl", "--offsets", sim, "--pair", "right0.8", "-o", tmp_path / "p", "-q",
                           "--top", 1, "--pchl-s", 3, *matching(["LBP-DEFAULT-P8-R1@5", "LBP-RIU2-P8-R1@5"]))
    assert rc == 0, err
    assert (tmp_path / "p" / "lbp.h5").is_file() and (tmp_path / "p" / "pchl.h5").is_file()
    rows = read_table(tmp_path / "p" / "table.csv")
    assert [r["configuration"] for r in rows] == ["LBP-RIU2-P8-R1@5", "PCHL-n1-s3-LBP-RIU2-P8-R1@5"]
    # the same cells as computed from the representations result
    for r in rows:
        assert pinned(r, *KEYS) == PINNED_PCHL["right0.8", r["configuration"]]


# --- 5.7.4 -------------------------------------------------------------------------------------------------------

def test_tvcc_from_representations(representations, sim, tmp_path, capsys):
    rc, out, err = run_cli(capsys, "tvcc", "--offsets", sim, "-o", tmp_path / "t", "-q", "--stages", 3,
                           "--from", representations / "representations.h5")
    assert rc == 0, err
    rows = read_table(tmp_path / "t" / "tvcc.csv")
    assert len(rows) == 2 * 6 * 3
    got = {(r["pair"], int(r["epsilon"]), int(r["stages"])):
           (float(r["best_single"]), float(r["cascade"]), r["stage_names"]) for r in rows}
    for key, values in PINNED_TVCC.items():
        assert got[key] == values, key
    assert all(float(r["cascade"]) >= float(r["best_single"]) or float(r["precision"]) < 1 for r in rows)
    html, figs = figures_of(tmp_path / "t")
    assert figs == ["tvcc.png"] and "Cascades" in html


# --- 5.7.5 -------------------------------------------------------------------------------------------------------

def test_cameras(sim, tmp_path, capsys):
    rc, out, err = run_cli(capsys, "cameras", "--offsets", sim, "-o", tmp_path / "c", "-q",
                           *matching(["raw-sad@5", "LBP-DEFAULT-P8-R1@5"]))
    assert rc == 0, err
    rows = read_table(tmp_path / "c" / "table.csv")
    assert {r["variant"] for r in rows} == {"calibrated model", "naive model"}
    for (pair, config, variant), values in PINNED_CAMERAS.items():
        assert pinned(cell(rows, pair, config, variant), *KEYS) == values, (pair, config, variant)
    naive = os.listdir(tmp_path / "c" / "naive")
    assert len(naive) == 1
    from omnicam import models
    assert isinstance(models.load_calibration(str(tmp_path / "c" / "naive" / naive[0])), models.NaiveModel)
    html, figs = figures_of(tmp_path / "c")
    assert {"right0.8-calibrated-summary.png", "right0.8-naive-summary.png", "right0.8-eps.png"} <= set(figs)


# --- an imported pair of panoramas ---------------------------------------------------------------------------------

def test_an_imported_panorama_pair_with_a_ground_truth_file(tmp_path, capsys):
    import numpy as np
    rng = np.random.default_rng(5)
    views = [smooth_panorama(rng, 36, 144) for _ in range(8)]
    write_memory(tmp_path / "teach", views)
    write_memory(tmp_path / "repeat", [np.roll(v, 11 * i, axis=1) for i, v in enumerate(views[::-1])])
    (tmp_path / "gt.csv").write_text("query,memory\n" + "".join(f"{i},{7 - i}\n" for i in range(8)))
    rc, out, err = run_cli(capsys, "representations", "--memory", tmp_path / "teach", "--current",
                           tmp_path / "repeat", "--ground-truth", tmp_path / "gt.csv", "-o", tmp_path / "r", "-q",
                           *matching(["raw-sad@5", "LBP-DEFAULT-P8-R1@5"]))
    assert rc == 0, err
    rows = read_table(tmp_path / "r" / "table.csv")
    assert [r["pair"] for r in rows] == ["repeat", "repeat"]
    assert all(float(r["e_le_0"]) == 1 and float(r["r_at_p1_e0"]) == 1 for r in rows)
    spec = (tmp_path / "r" / "representations.yaml").read_text()
    assert "Unwrap" not in spec and "LowResolution" in spec


# --- bad input -----------------------------------------------------------------------------------------------------

def test_bad_input_is_one_line_naming_the_file(sim, representations, tmp_path, capsys):
    naive = tmp_path / "naive"
    import shutil
    for n in ("route", "left0.2"):
        shutil.copytree(os.path.join(sim, n), naive / n)
        shutil.copy(os.path.join(os.path.dirname(__file__), "data", "synthetic_naive.yaml"), naive / n / "camera.yaml")
    (tmp_path / "empty").mkdir()
    (tmp_path / "noroute" / "left0.2").mkdir(parents=True)
    pano = tmp_path / "pano"
    import numpy as np
    write_memory(pano / "a", [smooth_panorama(np.random.default_rng(1), 36, 144)] * 3)
    write_memory(pano / "b", [smooth_panorama(np.random.default_rng(2), 36, 144)] * 2)
    out = tmp_path / "o"
    cases = [
        (["representations", "--offsets", tmp_path / "missing", "-o", out], f"{tmp_path / 'missing'}: no such folder"),
        (["representations", "--offsets", tmp_path / "noroute", "-o", out], f"{tmp_path / 'noroute'}: no route/"),
        (["representations", "--offsets", sim, "--pair", "left0.4", "-o", out], f"{sim}: no memory 'left0.4'"),
        (["representations", "--offsets", naive / "route", "-o", out], f"{naive / 'route'}: no route/"),
        (["representations", "--memory", tmp_path / "empty", "--current", pano / "b", "-o", out],
         f"{tmp_path / 'empty'}: no PNG"),
        (["representations", "--memory", pano / "a", "--current", pano / "b", "--ground-truth", "same-index",
          "-o", out], f"{pano / 'b'}: 2 views but the memory"),
        (["representations", "--memory", pano / "a", "--current", pano / "b", "--ground-truth", tmp_path / "g.csv",
          "-o", out], f"{tmp_path / 'g.csv'}: no such ground truth file"),
        (["vfov", "--memory", pano / "a", "--current", pano / "b", "-o", out], f"{pano / 'a'}: no camera.yaml"),
        (["cameras", "--offsets", naive, "-o", out], f"{naive / 'route' / 'camera.yaml'}: already the naive model"),
        (["tvcc", "--offsets", naive, "--from", representations / "representations.h5", "-o", out],
         f"{representations / 'representations.h5'}: pair 'left0.2' was computed on other memory views"),
        (["tvcc", "--offsets", sim, "--from", tmp_path / "none.h5", "-o", out], f"{tmp_path / 'none.h5'}: no such"),
        (["representations", "--offsets", sim, "--from", representations / "representations.h5", "-o", out],
         "--from goes with the pchl and tvcc experiments"),
        (["representations", "--offsets", sim, "--match", "nothing*", "-o", out], "no configuration matches nothing*"),
    ]
    for argv, message in cases:
        rc, o, err = run_cli(capsys, *argv)
        assert rc == 2 and o == "", (argv, err)
        assert err.count("\n") == 1 and message in err, (message, err)
    assert not out.exists() or not any(f.endswith(".h5") for f in os.listdir(out))


def test_every_grid_configuration_is_grouped_by_its_pipeline():
    from omnicam.evaluation import grid
    from omnicam.evaluation.families import describe
    prefix = {"raw": "raw", "N": "N_k", "Sobel": "Sobel", "LBP": "LBP", "PCHL": "PCHL"}
    for c in grid.grid():
        d = describe(c["pipeline"])
        head = c["name"].split("-")[0].rstrip("0123456789@.").split("@")[0]
        assert d.family == prefix[head], c["name"]
        assert d.resolution == float(c["name"].split("@")[1]) and d.vfov is None
        if d.family in ("LBP", "PCHL"):
            kind, p, r = d.lbp
            assert f"{kind}-P{p}-R{r:g}@" in c["name"]
    d = describe([{"Grayscale": None}, {"ReducedVerticalFOV": {"min_fov": -17, "max_fov": 28}}, {"Unwrap": None},
                  {"ZeroMean": None}])
    assert (d.family, d.resolution, d.vfov) == ("N", None, (-17.0, 28.0))
