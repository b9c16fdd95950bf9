"""The offline toolbox CLI: ``omnicam unwrap | compare | localize | calibrate-naive | bench | evaluate``.

Run as ``python3 -m omnicam ...`` or ``rosrun omnicam omnicam ...``; see
docs/omnicam.md.  User mistakes (missing file, bad YAML, bad calibration,
images of the wrong size) print one line to stderr and exit with status 2;
no traceback.
"""

import argparse
import json
import math
import os
import sys

import numpy as np

from omnicam import models, vca
from omnicam.cli_args import OneLineParser, finite_float, int_in
from omnicam.errors import OmnicamError, UserError
from omnicam.image_files import read_image, write_image
from omnicam.memory_folder import snapshot_files
from omnicam.models import CalibrationError
from omnicam.process_files import load_pipeline, process_file
from omnicam.unwrap import MAX_PANORAMA_SIDE

__all__ = ["main", "build_parser"]


def cmd_unwrap(args):
    model = models.load_calibration(args.calib)
    if (args.min_fov is None) != (args.max_fov is None):
        raise UserError("give both --min-fov and --max-fov, or neither")
    if args.min_fov is not None:
        model = model.with_vfov(args.min_fov, args.max_fov)
    from omnicam.unwrap import unwrap
    img = read_image(args.input)
    try:
        pano, pm = unwrap(img, model, args.width, args.height)
    except (ValueError, CalibrationError) as e:
        raise UserError(f"{args.input}: {e}") from None
    write_image(args.output, pano)
    print(json.dumps({"width": pm.width, "height": pm.height, "min_fov_deg": pm.min_fov_deg,
                      "max_fov_deg": pm.max_fov_deg}))


def cmd_compare(args):
    pipeline, model = load_pipeline(args.pipeline, args.calib)
    a = process_file(pipeline, model, args.a)
    b = process_file(pipeline, model, args.b)
    if a.shape != b.shape:
        raise UserError(f"the processed images differ in size: {a.shape} and {b.shape}")
    idf = args.idf or pipeline.default_idf
    try:
        shift, d = vca.compare(a, b, idf)
    except ValueError as e:   # e.g. --idf pld on a float pipeline's output
        raise UserError(f"--idf {idf}: {e}") from None
    heading = math.degrees(vca.heading_from_shift(shift, a.shape[1]))
    print(json.dumps({"shift_px": shift, "heading_deg": round(heading, 6), "idf": d, "idf_name": idf}))


def cmd_localize(args):
    pipeline, model = load_pipeline(args.pipeline, args.calib)
    files = snapshot_files(args.memory)
    memory = [process_file(pipeline, model, f) for f in files]
    shapes = {m.shape for m in memory}
    if len(shapes) != 1:
        raise UserError(f"{args.memory}: the snapshots give images of different sizes {sorted(shapes)}")
    query = process_file(pipeline, model, args.query)
    if query.shape != memory[0].shape:
        raise UserError(f"{args.query}: processed query is {query.shape}, the memory's images {memory[0].shape}")
    idf = args.idf or pipeline.default_idf
    try:
        D, S = vca.localize(query, np.stack(memory), idf, threads=args.threads)
    except ValueError as e:   # e.g. --idf pld on a float pipeline's output
        raise UserError(f"--idf {idf}: {e}") from None
    i = int(np.argmin(D))
    print(json.dumps({"index": i, "file": os.path.basename(files[i]), "idf": float(D[i]), "idf_name": idf,
                      "heading_deg": round(math.degrees(vca.heading_from_shift(int(S[i]), query.shape[1])), 6)}))


def cmd_calibrate_naive(args):
    from omnicam import image_circle
    img = read_image(args.image)
    h, w = img.shape[:2]
    if args.radius is not None and args.border is not None and args.radius > args.border:
        raise UserError(f"--radius {args.radius:g} is beyond --border {args.border:g} (the image circle's edge); "
                        "a blind centre is --inner")
    circle = image_circle.find_image_circle(img, pole=args.pole, border_radius=args.border, radius=args.radius,
                                            inner_radius=args.inner)
    model = image_circle.naive_calibration(circle, w, h, args.fov, orientation=args.orientation,
                                           optics=args.optics, model=args.model, version=args.version)
    text = image_circle.calibration_yaml(model, circle, os.path.basename(args.image))
    if args.overlay:
        write_image(args.overlay, image_circle.draw_overlay(img, circle))
    if args.output is None:
        sys.stdout.write(text)
        return
    if os.path.isdir(args.output):
        raise UserError(f"{args.output}: is a folder, give a YAML file name")
    try:
        with open(args.output, "w") as f:
            f.write(text)
    except OSError as e:
        raise UserError(f"{args.output}: cannot write the calibration ({e.strerror})") from None
    print(json.dumps({"pole": [round(v, 3) for v in circle.pole], "border_radius": round(circle.border_radius, 3),
                      "radius": round(circle.radius, 3), "inner_radius": round(circle.inner_radius, 3),
                      "support": round(circle.support, 3), "rms_px": round(circle.rms_px, 3)}))


def positive_float(text):
    """An argparse type: a finite number > 0."""
    value = finite_float(text)
    if value <= 0:
        raise argparse.ArgumentTypeError(f"must be > 0, got {text!r}")
    return value


def non_negative_float(text):
    value = finite_float(text)
    if value < 0:
        raise argparse.ArgumentTypeError(f"must be >= 0, got {text!r}")
    return value


def fov_deg(text):
    value = finite_float(text)
    if not 0 < value <= 360:
        raise argparse.ArgumentTypeError(f"must be in (0, 360] deg, got {text!r}")
    return value


def _add_calibrate_naive(sub):
    c = sub.add_parser("calibrate-naive", help="find the image circle of a frame, write a naive calibration")
    c.add_argument("image", help="one frame of the camera (fisheye or catadioptric)")
    c.add_argument("-o", "--output", help="calibration YAML to write (default: print it)")
    c.add_argument("--overlay", help="PNG with the circles drawn on the frame, to check them by eye")
    c.add_argument("--pole", nargs=2, type=finite_float, metavar=("X", "Y"),
                   help="take this centre [px, x = column, y = row]; only the radii are found")
    c.add_argument("--border", type=positive_float, metavar="R",
                   help="take this image-circle edge (border_radius, where fov / 2 is reached) [px]")
    c.add_argument("--radius", type=positive_float, metavar="R", help="take this valid-data radius [px]")
    c.add_argument("--inner", type=non_negative_float, metavar="R",
                   help="take this blind-centre radius [px] (0: none)")
    c.add_argument("--fov", type=fov_deg, default=180.0,
                   help="full field of view [deg] from the datasheet (default 180; SP360 214, LoReNav 210)")
    c.add_argument("--orientation", choices=models.ORIENTATIONS, default="upward",
                   help="upward (a fisheye looking up) or downward (a mirror, or looking down)")
    c.add_argument("--optics", default="fisheye", help="fisheye, hyperbolic, ...")
    c.add_argument("--model", default="", help="the camera's name")
    c.add_argument("--version", default="", help="the setup's identifier (e.g. the date)")
    c.set_defaults(func=cmd_calibrate_naive)


def cmd_bench(args):
    if args.what == "relocalize":
        from omnicam import relocalize_bench
        if not (args.memory and args.queries):
            raise UserError("bench relocalize needs --memory and --queries (folders rendered by "
                            "'rosrun rosstuhl_sim sim_memory render', docs/performance.md)")
        relocalize_bench.main(args)
        return
    from omnicam import benchmark
    benchmark.main(as_json=args.json, repeats=args.repeats, quick=args.quick)


def _add_bench(sub):
    from omnicam.relocalize_bench import DEFAULT_PIPELINE
    b = sub.add_parser("bench", help="benchmark the kernels (default) or relocalization side by side")
    b.add_argument("what", nargs="?", choices=("kernels", "relocalize"), default="kernels")
    b.add_argument("--json", action="store_true", help="print one JSON object")
    b.add_argument("--repeats", type=int_in(1, 1000), default=5, help="kernels: repeats per figure")
    b.add_argument("--quick", action="store_true", help="kernels: 144 snapshots instead of 1444")
    b.add_argument("--snapshots", type=int_in(1, 10 ** 8), nargs="+", default=[1444, 10000, 100000],
                   help="relocalize: memory sizes N (%(default)s)")
    b.add_argument("--memory", help="relocalize: memory folder of the rendered network")
    b.add_argument("--queries", help="relocalize: folder of views rendered off the snapshots' poses")
    b.add_argument("--pipeline", default=DEFAULT_PIPELINE, help="relocalize: pipeline YAML (144 x 36 grey, SAD)")
    b.add_argument("--idf", choices=vca.IDFS, help="relocalize: default the pipeline's")
    b.add_argument("--k", type=int_in(1, 10 ** 6), default=256, help="relocalize: candidates for the exact VCA")
    b.add_argument("--threads", type=int_in(0, 1024), default=2, help="relocalize: VCA threads (0: all cores)")
    b.add_argument("--seed", type=int, default=0, help="relocalize: seed of the derived snapshots")
    b.add_argument("--max-queries", type=int_in(0, 10 ** 6), default=0, help="relocalize: the first Q queries only "
                   "(0: all)")
    b.set_defaults(func=cmd_bench)


def build_parser():
    p = OneLineParser(prog="omnicam", description="Omnidirectional images and the Visual Compass.")
    sub = p.add_subparsers(dest="command", required=True)

    u = sub.add_parser("unwrap", help="unwrap an omnidirectional image into a panorama")
    u.add_argument("--calib", required=True, help="OCamCalib calib_results.txt or YAML calibration")
    u.add_argument("input")
    u.add_argument("output")
    u.add_argument("--width", type=int_in(1, MAX_PANORAMA_SIDE))
    u.add_argument("--height", type=int_in(1, MAX_PANORAMA_SIDE))
    u.add_argument("--min-fov", type=finite_float, help="lowest elevation kept [deg]")
    u.add_argument("--max-fov", type=finite_float, help="highest elevation kept [deg]")
    u.set_defaults(func=cmd_unwrap)

    for name, func, helptext in (("compare", cmd_compare, "align two images with the VCA"),
                                 ("localize", cmd_localize, "find a query's snapshot in a visual memory")):
        c = sub.add_parser(name, help=helptext)
        c.add_argument("--pipeline", required=True, help="YAML pipeline (list of one-key mappings)")
        c.add_argument("--calib", help="calibration, needed when the pipeline unwraps")
        c.add_argument("--idf", choices=vca.IDFS, help="default: pld after LBP, else sad")
        if name == "compare":
            c.add_argument("a", help="current view")
            c.add_argument("b", help="snapshot")
        else:
            c.add_argument("--memory", required=True, help="folder of snapshots (sorted by name)")
            c.add_argument("--threads", type=int_in(0, 1024), default=0, help="0: all cores")
            c.add_argument("query")
        c.set_defaults(func=func)

    _add_calibrate_naive(sub)

    _add_bench(sub)

    from omnicam.evaluation import cli as evaluation_cli
    evaluation_cli.add_parser(sub)
    return p


def main(argv=None):
    args = build_parser().parse_args(argv)
    try:
        args.func(args)
    except OmnicamError as e:     # UserError, CalibrationError, PipelineError, SourceError, TauFileError, ...
        print(f"omnicam {args.command}: error: {e}", file=sys.stderr)
        return 2
    return 0
