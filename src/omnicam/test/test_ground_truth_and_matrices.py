"""Ground truth files (one index per line, two columns query,memory) and `evaluate report --distance-matrix`
for difference matrices computed elsewhere (docs/evaluation.md)."""
import numpy as np
import pytest
import yaml

from omnicam.errors import UserError
from omnicam.evaluation import analysis, experiment
from omnicam.evaluation.ground_truth_file import read_ground_truth
from omnicam.evaluation.matrix_input import MatrixResult, load_matrix
from omnicam.evaluation.results import Result

from test_evaluation_experiment import data, run_cli  # noqa: F401 (the fixture)


@pytest.mark.parametrize("text, want", [
    ("2\n0\n1\n", [2, 0, 1]),
    ("g\n2\n0\n1\n\n\n", [2, 0, 1]),                       # header, trailing blank lines
    ("\ufeffmemory\r\n2\r\n0\r\n1\r\n", [2, 0, 1]),         # BOM and CRLF (a spreadsheet's export)
    ("0,2\n1,0\n2,1\n", [2, 0, 1]),
    ("query,memory\n2,1\n0,2\n\n1,0\n", [2, 0, 1]),         # header, any order, blank lines
    ("# from the other toolbox\nquery\tmemory\n0\t2\n1 0\n2  1\n", [2, 0, 1]),  # comment, tabs, spaces
    (" 0 , 2\n1,+0\n2,1\n", [2, 0, 1]),
])
def test_the_forms_that_are_read(tmp_path, text, want):
    path = tmp_path / "g.csv"
    path.write_text(text, encoding="utf-8", newline="")
    g = read_ground_truth(str(path), 3, 3)
    assert g.dtype == np.int64 and g.tolist() == want


@pytest.mark.parametrize("text, message", [
    ("0,2\n1,x\n2,1\n", "line 2: memory index 'x' is not an integer"),
    ("0\n1.5\n2\n", "line 2: memory index '1.5' is not an integer"),
    ("q,m\n0,2\n-1,0\n2,1\n", "line 3: query index -1 is negative"),
    ("0,2\n1,-4\n2,1\n", "line 2: memory index -4 is negative"),
    ("0,2\n3,0\n2,1\n", "line 2: query index 3 is out of range 0 .. 2 (3 queries (current views))"),
    ("0,2\n1,3\n2,1\n", "line 2: memory index 3 is out of range 0 .. 2 (3 memory snapshots)"),
    ("0\n1\n7\n", "line 3: memory index 7 is out of range 0 .. 2"),
    ("0,2\n1,0\n0,1\n", "line 3: query 0 is listed again (first on line 1)"),
    ("0,2\n2,1\n", "no row for query 1; every query 0 .. 2 needs one"),
    ("0,2\n", "no row for query 1 and 1 more"),
    ("0,2\n1\n2,1\n", "line 2: 1 field(s), but the first row has 2"),
    ("0,1,2\n", "line 1: 3 fields; expected one memory index per line or two columns query,memory"),
    ("2\n\n0\n1\n", "line 2: blank line between the indices (a missing value?)"),
    ("2\n0\n", "2 memory indices for 3 queries"),
    ("query,memory\n", "no ground truth rows"),
    ("", "no ground truth rows"),
])
def test_bad_rows_are_one_line_naming_file_and_line(tmp_path, text, message):
    path = tmp_path / "g.csv"
    path.write_text(text)
    with pytest.raises(UserError) as e:
        read_ground_truth(str(path), 3, 3)
    assert str(e.value).startswith(f"{path}: ") and message in str(e.value) and "\n" not in str(e.value)


def test_unreadable_ground_truth_files(tmp_path):
    with pytest.raises(UserError, match="cannot read the ground truth"):
        read_ground_truth(str(tmp_path / "none.csv"), 3, 3)
    (tmp_path / "b.csv").write_bytes(b"\x89PNG\r\n\x1a\n\xff\xfe")
    with pytest.raises(UserError, match="not a text file"):
        read_ground_truth(str(tmp_path / "b.csv"), 3, 3)


def test_an_experiment_reads_a_two_column_csv(data):  # noqa: F811 (the imported fixture)
    tmp, spec, path = data
    (tmp / "g.csv").write_text("query,memory\n" + "".join(f"{j},{j}\n" for j in reversed(range(10))))
    spec["pairs"][1]["ground_truth"] = {"file": "g.csv"}
    path.write_text(yaml.safe_dump(spec))
    assert experiment.Experiment(str(path)).pairs[1].g.tolist() == list(range(10))
    (tmp / "g.csv").write_text("0,0\n1,11\n")
    with pytest.raises(UserError, match=r"g.csv: line 2: memory index 11 is out of range 0 \.\. 9"):
        experiment.Experiment(str(path))


def save_matrix(path, D):
    if path.suffix == ".npy":
        np.save(path, D)
    elif path.suffix == ".npz":
        np.savez(path, D=D, other=np.zeros(2))
    else:
        np.savetxt(path, D, delimiter=",", fmt="%.17g")
    return str(path)


def test_a_saved_toolbox_matrix_gives_the_identical_report(data, capsys):  # noqa: F811
    """D computed by `evaluate run`, saved (.npy / .npz / .csv) and read back as "computed elsewhere"."""
    tmp, spec, path = data
    experiment.run(str(path), str(tmp / "r.h5"), progress=False)
    rc, out, err = run_cli(capsys, "evaluate", "report", str(tmp / "r.h5"), "-o", str(tmp / "rep"))
    assert rc == 0, err
    ext = tmp / "ext"
    ext.mkdir()
    with Result(str(tmp / "r.h5")) as res:
        want = analysis.analyze(res)
        files = [save_matrix(ext / f"{c}{s}", res.D(c, "odo"))
                 for c, s in zip(res.configurations, (".npy", ".npz", ".csv"))]
        (ext / "odo.csv").write_text("query,memory\n" + "".join(f"{j},{m}\n" for j, m in enumerate(res.g("odo"))))
        got = analysis.analyze(MatrixResult(files, str(ext / "odo.csv"), tvcc_epsilon=0, tvcc_stages=2))
    for c in want.configurations:
        a, b = want.cells[(c, "odo")], got.cells[(c, "odo")]
        for field in ("n_memory", "n_current", "r_at_p1", "auc", "recall_at_k"):
            assert getattr(a, field) == getattr(b, field), (c, field)
        np.testing.assert_array_equal(a.error_curve, b.error_curve)
    rc, out, err = run_cli(capsys, "evaluate", "report", "--distance-matrix", files[0], "--distance-matrix",
                           files[1], "--distance-matrix", files[2], "--ground-truth", str(ext / "odo.csv"),
                           "--tvcc-stages", "2", "-o", str(tmp / "rep-ext"))
    assert rc == 0, err

    def rows(md_path, pair):
        """The r@p1 and cases rows of one pair, without the IDF, size and VCA-seconds columns."""
        text = md_path.read_text()
        start = text.index(f"## Pair {pair}:")
        end = text.find("\n## ", start + 1)
        out = []
        for line in text[start:end if end >= 0 else len(text)].splitlines():
            cells = [c.strip() for c in line.strip().strip("|").split("|")]
            if cells[0] in ("raw-sad", "raw-ssd", "grey-sad"):
                out.append(cells if len(cells) == 6 else cells[:1] + cells[3:-1])
        return out
    want_rows, got_rows = rows(tmp / "rep" / "report.md", "odo"), rows(tmp / "rep-ext" / "report.md", "odo")
    assert len(want_rows) == 6 and want_rows == got_rows
    md = (tmp / "rep-ext" / "report.md").read_text()
    assert "computed elsewhere" in md and "TVCC" in md and "| raw-sad | - | - |" in md


def test_a_transposed_matrix(tmp_path):
    D = np.arange(12.0).reshape(3, 4)             # 3 snapshots, 4 queries
    (tmp_path / "g.csv").write_text("0\n1\n2\n2\n")
    a = MatrixResult([save_matrix(tmp_path / "a.npy", D)], str(tmp_path / "g.csv"))
    b = MatrixResult([save_matrix(tmp_path / "b.npy", D.T)], str(tmp_path / "g.csv"), transpose=True)
    np.testing.assert_array_equal(a.D("a", a.pair), b.D("b", b.pair))
    with pytest.raises(UserError, match="4 memory indices for 3 queries"):
        MatrixResult([str(tmp_path / "b.npy")], str(tmp_path / "g.csv"))


@pytest.mark.parametrize("content, message", [
    (np.array([[0.0, np.nan], [1.0, 2.0]]), r"1 value\(s\) not finite, the first at row 0, column 1 \(nan\)"),
    (np.array([[0.0, 1.0], [np.inf, 2.0]]), "the first at row 1, column 0"),
    (np.arange(4.0), r"shape \(4,\); a difference matrix is 2-D"),
    (np.zeros((0, 3)), r"shape \(0, 3\)"),
    (np.array([["a", "b"]]), "holds <U1 values"),
    (np.array([[True, False]]), "holds bool values"),
])
def test_bad_matrices_are_one_line(tmp_path, content, message):
    path = tmp_path / "D.npy"
    np.save(path, content)
    with pytest.raises(UserError, match=message):
        load_matrix(str(path))


def test_bad_matrix_files(tmp_path):
    with pytest.raises(UserError, match="a difference matrix is .npy, .npz, .csv, .txt, not .h5"):
        load_matrix(str(tmp_path / "D.h5"))
    with pytest.raises(UserError, match="no such difference matrix file"):
        load_matrix(str(tmp_path / "D.npy"))
    (tmp_path / "D.npy").write_bytes(b"junk")
    with pytest.raises(UserError, match="D.npy: not a readable npy difference matrix"):
        load_matrix(str(tmp_path / "D.npy"))
    np.save(tmp_path / "O.npy", np.array([{"a": 1}], dtype=object), allow_pickle=True)
    with pytest.raises(UserError, match="O.npy: not a readable npy difference matrix"):
        load_matrix(str(tmp_path / "O.npy"))
    np.savez(tmp_path / "Z.npz", a=np.zeros((2, 2)), b=np.ones((2, 2)))
    with pytest.raises(UserError, match="holds a, b; expected one array or one named D"):
        load_matrix(str(tmp_path / "Z.npz"))
    (tmp_path / "D.csv").write_text("1,2\n3,x\n")
    with pytest.raises(UserError, match="D.csv: not a readable csv difference matrix"):
        load_matrix(str(tmp_path / "D.csv"))
    (tmp_path / "R.csv").write_text("1,2\n3\n")
    with pytest.raises(UserError, match="R.csv: not a readable csv"):
        load_matrix(str(tmp_path / "R.csv"))
    (tmp_path / "W.txt").write_text("# D\n1 2 3\n4 5 6\n")
    assert load_matrix(str(tmp_path / "W.txt")).shape == (2, 3)


def test_matrices_of_different_shapes_or_names(tmp_path):
    (tmp_path / "g.csv").write_text("0\n1\n")
    a = save_matrix(tmp_path / "a.npy", np.zeros((2, 2)))
    b = save_matrix(tmp_path / "b.npy", np.zeros((3, 2)))
    (tmp_path / "sub").mkdir()
    a2 = save_matrix(tmp_path / "sub" / "a.npy", np.zeros((2, 2)))
    with pytest.raises(UserError, match=r"b.npy: shape \(3, 2\), but .*a.npy has \(2, 2\)"):
        MatrixResult([a, b], str(tmp_path / "g.csv"))
    with pytest.raises(UserError, match="a second matrix named 'a'"):
        MatrixResult([a, a2], str(tmp_path / "g.csv"))


@pytest.mark.parametrize("argv, message", [
    (["evaluate", "report"], "give a result file RESULT.h5 or --distance-matrix D"),
    (["evaluate", "report", "{tmp}/r.h5", "--distance-matrix", "{tmp}/a.npy"], "not both"),
    (["evaluate", "report", "--distance-matrix", "{tmp}/a.npy"], "--ground-truth G.csv is needed"),
    (["evaluate", "report", "{tmp}/r.h5", "--ground-truth", "{tmp}/g.csv"],
     "--ground-truth goes with --distance-matrix only"),
    (["evaluate", "report", "{tmp}/r.h5", "--epsilon", "2"], "--epsilon goes with --distance-matrix only"),
    (["evaluate", "report", "--distance-matrix", "{tmp}/a.npy", "--ground-truth", "{tmp}/bad.csv"],
     "bad.csv: line 2: memory index 'x' is not an integer"),
    (["evaluate", "report", "--distance-matrix", "{tmp}/a.npy", "--ground-truth", "{tmp}/g.csv",
      "--epsilon", "-1"], "--epsilon"),
])
def test_cli_errors_are_one_line(tmp_path, capsys, argv, message):
    np.save(tmp_path / "a.npy", np.zeros((2, 2)))
    (tmp_path / "g.csv").write_text("0\n1\n")
    (tmp_path / "bad.csv").write_text("0\nx\n")
    rc, out, err = run_cli(capsys, *[a.format(tmp=tmp_path) for a in argv])
    assert rc == 2 and err.count("\n") == 1 and message in err, err
