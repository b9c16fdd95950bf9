"""``omnicam evaluate run | report | offroute | calibrate | cascade | transfer | grid`` (docs/evaluation.md).

Added to ``omnicam``'s parser by :func:`add_parser`; errors are
:class:`omnicam.errors.UserError` (one line on stderr, exit status 2).
"""

import json
import os
import sys

from omnicam.cli_args import finite_float, int_in

__all__ = ["add_parser"]


def cmd_run(args):
    from omnicam.evaluation import experiment
    out = args.output or os.path.splitext(args.experiment)[0] + ".h5"
    r = experiment.run(args.experiment, out, scheduler=args.scheduler, threads=args.threads,
                       progress=not args.quiet)
    print(json.dumps(r))


def cmd_report(args):
    from omnicam.errors import UserError
    from omnicam.evaluation import report
    if (args.result is None) == (args.distance_matrix is None):
        raise UserError("evaluate report: give a result file RESULT.h5 or --distance-matrix D (with "
                        "--ground-truth G), not both")
    if args.result is not None:
        extra = [f for f, v in (("--ground-truth", args.ground_truth), ("--transpose", args.transpose),
                                ("--epsilon", args.epsilon), ("--tvcc-epsilon", args.tvcc_epsilon),
                                ("--tvcc-stages", args.tvcc_stages)) if v]
        if extra:
            raise UserError(f"evaluate report {args.result}: {extra[0]} goes with --distance-matrix only "
                            "(a result file holds its own)")
        out = args.output or os.path.splitext(args.result)[0] + "-report"
        md, ht = report.write_report(args.result, out)
    else:
        from omnicam.evaluation.matrix_input import DEFAULT_EPSILONS, MatrixResult
        if not args.ground_truth:
            raise UserError("evaluate report --distance-matrix: --ground-truth G.csv is needed")
        res = MatrixResult(args.distance_matrix, args.ground_truth, args.transpose,
                           args.epsilon or DEFAULT_EPSILONS, args.tvcc_epsilon or 0, args.tvcc_stages or 5)
        out = args.output or os.path.splitext(args.distance_matrix[0])[0] + "-report"
        md, ht = report.write_report_of(res, out)
    print(json.dumps({"markdown": md, "html": ht}))


def cmd_offroute(args):
    from omnicam.evaluation import offroute_eval
    r = offroute_eval.run_cli(args)
    print(json.dumps(r))


def cmd_calibrate(args):
    from omnicam.evaluation import calibrate
    r = calibrate.run_cli(args)
    print(json.dumps(r))


def cmd_cascade(args):
    from omnicam.evaluation import calibrate
    print(json.dumps(calibrate.run_cascade_cli(args)))


def _positive_resolutions(values):
    from omnicam.errors import UserError
    for v in values or ():
        if not 0 < v <= 90:
            raise UserError(f"--resolution must be in (0, 90] deg/px, got {v}")


def cmd_transfer(args):
    _positive_resolutions([args.resolution] if args.resolution is not None else [])
    from omnicam import models
    from omnicam.evaluation import transfer
    from omnicam.evaluation.memories import Memory
    mem, cur = Memory(args.memory), Memory(args.current)
    ca, cb = args.memory_calib or mem.calibration, args.current_calib or cur.calibration
    if not ca or not cb:
        from omnicam.errors import UserError
        raise UserError("both memories need a calibration (camera.yaml in the folder, or --memory-calib / "
                        "--current-calib)")
    if len(mem) != len(cur):
        from omnicam.errors import UserError
        raise UserError(f"{args.current}: {len(cur)} views but the memory has {len(mem)} (same stations needed)")
    table = transfer.transfer_table([mem.image(i) for i in range(len(mem))], models.load_calibration(ca),
                                    [cur.image(i) for i in range(len(cur))], models.load_calibration(cb),
                                    epsilon=args.epsilon, idf=args.idf, resolution_deg=args.resolution)
    print(json.dumps({f"{'equalized' if eq else 'own-vfov'}/{un}": r for (eq, un), r in table.items()}))


def cmd_grid(args):
    _positive_resolutions(args.resolution)
    from omnicam.evaluation import grid
    n = grid.write_grid(args.output, resolutions=args.resolution)
    print(json.dumps({"output": args.output, "configurations": n}))


def add_parser(sub):
    """Add ``evaluate`` and its subcommands to omnicam's subparsers `sub`."""
    e = sub.add_parser("evaluate", help="offline evaluation toolbox (experiments, r@p1, TVCC, off-route, tau)")
    es = e.add_subparsers(dest="evaluate_command", required=True)

    r = es.add_parser("run", help="compute an experiment's D and S matrices into HDF5 (resumable)")
    r.add_argument("experiment", help="experiment YAML")
    r.add_argument("-o", "--output", help="result file (default: EXPERIMENT.h5)")
    r.add_argument("--scheduler", help="Dask scheduler address tcp://HOST:PORT (default: in this process)")
    r.add_argument("--threads", type=int_in(0, 1024), help="VCA threads per cell (default: all cores in-process, "
                   "cores / worker threads on Dask)")
    r.add_argument("-q", "--quiet", action="store_true", help="no progress bar")
    r.set_defaults(func=cmd_run)

    p = es.add_parser("report", help="Markdown + HTML report with figures of a result file, or of difference "
                      "matrices computed elsewhere")
    p.add_argument("result", nargs="?", help="result .h5 of `evaluate run`")
    p.add_argument("-o", "--output", help="report folder (default: RESULT-report/ or D-report/)")
    p.add_argument("--distance-matrix", action="append", metavar="D",
                   help="instead of a result: a difference matrix (|M|, |C|) computed elsewhere, .npy, .npz or "
                   ".csv; repeat for several configurations on one pair")
    p.add_argument("--ground-truth", metavar="G", help="with --distance-matrix: ground truth file (one memory index "
                   "per line, or two columns query,memory)")
    p.add_argument("--transpose", action="store_true", help="the matrices are (|C|, |M|): one row per query")
    p.add_argument("--epsilon", type=int_in(0, 100000), action="append",
                   help="with --distance-matrix: a tolerance for r@p1, repeat (default: 0 .. 5)")
    p.add_argument("--tvcc-epsilon", type=int_in(0, 100000), help="with --distance-matrix: the cascade's (0)")
    p.add_argument("--tvcc-stages", type=int_in(1, 1000), help="with --distance-matrix: the cascade's (5)")
    p.set_defaults(func=cmd_report)

    o = es.add_parser("offroute", help="Algorithm 1 on memories recorded beside a route: fraction of correct signs")
    o.add_argument("--route", required=True, help="memory folder on the route")
    o.add_argument("--beside", action="append", required=True, metavar="OFFSET=FOLDER",
                   help="a memory OFFSET metres beside the route (> 0 left, < 0 right, REP 103), same stations; "
                   "repeat for each offset")
    o.add_argument("--pipeline", required=True, help="pipeline YAML")
    o.add_argument("--calib", help="calibration (default: the route folder's camera.yaml)")
    o.add_argument("--idf", choices=("ssd", "sad", "pld"))
    o.add_argument("--half-width", type=finite_float, help="sub-image half width [deg]")
    o.add_argument("--ratio", type=finite_float, help="ratio-test threshold in (0, 1]")
    o.add_argument("--search", type=int_in(0, 100000), default=0,
                   help="also search +-N snapshots for the best match instead of the same station")
    o.add_argument("-o", "--output", help="write a JSON and a figure (PNG + SVG) with this stem")
    o.set_defaults(func=cmd_offroute)

    def calibration_args(c, what):
        c.add_argument("--memory", required=True,
                       help="the taught memory: a memory folder (a snapshots bag: `memory unpack BAG` first)")
        c.add_argument("--current",
                       help="a repeat of the route (a memory folder); default: the taught views themselves")
        c.add_argument("--calib", help="calibration (default: the memory's camera.yaml)")
        c.add_argument("--epsilon", type=int_in(0, 100000), default=2,
                       help="largest localization error counted as correct")
        c.add_argument("--exclude", type=int_in(0, 100000), default=0,
                       help="taught views only: also leave out this many snapshots either side of the view's own")
        c.add_argument("--ground-truth", choices=("odometry", "gps", "index"), default="odometry",
                       help="with --current: nearest position, or interpolated between first and last view")
        c.add_argument("--margin", type=finite_float, default=1.0,
                       help="tau = margin * threshold found (<= 1 is stricter)")
        c.add_argument("-o", "--output", help=f"output file (default: {what})")
        c.add_argument("--threads", type=int_in(0, 1024), default=0)

    c = es.add_parser("calibrate", help="failure threshold tau for a taught memory (writes a tau file)")
    c.add_argument("--pipeline", required=True, help="pipeline YAML (as navigation uses it)")
    c.add_argument("--idf", choices=("ssd", "sad", "pld"))
    calibration_args(c, "MEMORY/tau.yaml")
    c.set_defaults(func=cmd_calibrate)

    c = es.add_parser("cascade", help="a runtime cascade (TVCC, 4.2): one tau per stage, written as one tau file "
                      "with stages (the localizer's ~cascade_file)")
    c.add_argument("--stage", action="append", required=True,
                   help="pipeline YAML with pipeline and idf, best first; the first must be navigation's pipeline")
    calibration_args(c, "MEMORY/cascade.yaml")
    c.set_defaults(func=cmd_cascade)

    t = es.add_parser("transfer", help="knowledge transfer: r@p1 of a memory of one camera against views of "
                      "another, with / without VFOV and resolution equalization, naive / calibrated unwrapping")
    t.add_argument("--memory", required=True, help="memory folder of camera A")
    t.add_argument("--current", required=True, help="views of camera B at the same stations")
    t.add_argument("--memory-calib", help="default: MEMORY/camera.yaml")
    t.add_argument("--current-calib", help="default: CURRENT/camera.yaml")
    t.add_argument("--resolution", type=finite_float, help="common resolution [deg/px] (default: the coarser camera's)")
    t.add_argument("--idf", choices=("ssd", "sad"), default="sad")
    t.add_argument("--epsilon", type=int_in(0, 100000), default=0)
    t.set_defaults(func=cmd_transfer)

    g = es.add_parser("grid", help="write the configuration grid of dissertation 5.6 as a YAML list")
    g.add_argument("output")
    g.add_argument("--resolution", type=finite_float, action="append", help="deg/px (default: 5.0 and 2.5)")
    g.set_defaults(func=cmd_grid)
    e.set_defaults(func=lambda args: _need_sub(e))


def _need_sub(parser):
    parser.print_help(sys.stderr)
    raise SystemExit(2)
