"""``omnicam evaluate run | report | offroute | calibrate | cascade | transfer | grid | experiment``.

See docs/evaluation.md.  Added to ``omnicam``'s parser by :func:`add_parser`; errors are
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


def cmd_experiment(args):
    from omnicam.errors import UserError
    from omnicam.evaluation import chapter5, chapter5_inputs
    if (args.offsets is None) == (args.memory is None):
        raise UserError(f"evaluate experiment {args.kind}: give --offsets DIR (sim_memory offsets) or --memory M "
                        "--current C, not both")
    if args.offsets is not None:
        if args.current or args.ground_truth:
            raise UserError("--current and --ground-truth go with --memory, not --offsets")
        pairs = chapter5_inputs.offsets_pairs(args.offsets, args.pair)
    else:
        if not args.current:
            raise UserError("--memory needs --current (the repeat's memory folder)")
        if args.pair:
            raise UserError("--pair selects pairs of an --offsets folder")
        pairs = chapter5_inputs.memory_pair(args.memory, args.current, args.ground_truth or "ends")
    if args.from_result and args.kind not in ("pchl", "tvcc"):
        raise UserError(f"--from goes with the pchl and tvcc experiments, not {args.kind}")
    opts = chapter5.Options(
        resolutions=tuple(args.resolution or (5.0, 2.5)), match=tuple(args.match or ()),
        configurations=args.configurations, epsilons=tuple(args.epsilon or range(6)), threads=args.threads,
        progress=not args.quiet, vfov=tuple(args.vfov or (-17.0, 28.0)), top=args.top,
        pchl_n=tuple(args.pchl_n or (1,)), pchl_s=tuple(args.pchl_s or (1, 3, 5)),
        select_epsilon=args.select_epsilon, stages=args.stages, from_result=args.from_result)
    print(json.dumps(chapter5.run(args.kind, pairs, args.output, opts)))


def _experiment_parser(es):
    x = es.add_parser("experiment", help="the experiments of dissertation 5.7 on a sim_memory offsets folder or "
                      "one memory pair: table (CSV), HDF5 result and one HTML report with figures")
    x.add_argument("kind", choices=("representations", "vfov", "pchl", "tvcc", "cameras"),
                   help="5.7.1 representations, 5.7.2 reduced VFOV, 5.7.3 PCHL, 5.7.4 TVCC, 5.7.5 camera models")
    x.add_argument("--offsets", metavar="DIR", help="a folder of `rosrun rosstuhl_sim sim_memory offsets`: route/ "
                   "against every left<m>/, right<m>/, route-<sky>/ beside it")
    x.add_argument("--pair", action="append", metavar="NAME", help="with --offsets: only this memory (repeat)")
    x.add_argument("--memory", help="a memory folder (e.g. an imported real teach)")
    x.add_argument("--current", help="with --memory: the repeat's memory folder")
    x.add_argument("--ground-truth", metavar="G", help="with --memory: odometry, gps, same-index, ends (first and "
                   "last views correspond, interpolated between; the default) or a ground truth file")
    x.add_argument("-o", "--output", required=True, help="output folder (resumable: run again to continue)")
    x.add_argument("--resolution", type=finite_float, action="append", help="grid resolution deg/px, repeat "
                   "(default 5.0 and 2.5)")
    x.add_argument("--match", action="append", metavar="GLOB", help="only configurations whose name matches "
                   "(fnmatch, e.g. 'LBP-*-P8-*'), repeat")
    x.add_argument("--configurations", metavar="YAML", help="a configuration list instead of the 5.6 grid")
    x.add_argument("--epsilon", type=int_in(0, 100000), action="append", help="tolerances (default 0 .. 5)")
    x.add_argument("--vfov", type=finite_float, nargs=2, metavar=("MIN", "MAX"),
                   help="vfov: the reduced elevations [deg] (default -17 28)")
    x.add_argument("--top", type=int_in(1, 1000), default=3, help="pchl: LBP configurations per resolution (3)")
    x.add_argument("--pchl-n", type=int_in(1, 1000), action="append", help="pchl: n (default 1), repeat")
    x.add_argument("--pchl-s", type=int_in(1, 1000), action="append", help="pchl: s (default 1 3 5), repeat")
    x.add_argument("--select-epsilon", type=int_in(0, 100000), default=1,
                   help="pchl: epsilon of the LBP selection; the LBP maps' and resolution curves' epsilon (1)")
    x.add_argument("--stages", type=int_in(1, 1000), default=5, help="tvcc: the most stages (5)")
    x.add_argument("--from", dest="from_result", metavar="RESULT.h5", help="pchl, tvcc: reuse the cells of a "
                   "representations result on the same memories")
    x.add_argument("--threads", type=int_in(0, 1024), help="VCA threads (default: all cores)")
    x.add_argument("-q", "--quiet", action="store_true", help="no progress bar")
    x.set_defaults(func=cmd_experiment)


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
    _experiment_parser(es)
    e.set_defaults(func=lambda args: _need_sub(e))


def _need_sub(parser):
    parser.print_help(sys.stderr)
    raise SystemExit(2)
