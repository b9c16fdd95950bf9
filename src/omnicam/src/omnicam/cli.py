"""The offline toolbox CLI: ``omnicam unwrap | compare | localize | bench | evaluate``.

Run as ``python3 -m omnicam ...`` or ``rosrun omnicam omnicam ...``; see
docs/omnicam.md.  User mistakes (missing file, bad YAML, bad calibration,
images of the wrong size) print one line to stderr and exit with status 2;
no traceback.
"""

import json
import math
import os
import sys

import cv2
import numpy as np

from omnicam import models, vca
from omnicam.models import CalibrationError, PanoramaModel
from omnicam.cli_args import OneLineParser, finite_float, int_in
from omnicam.errors import OmnicamError
from omnicam.pipeline import Pipeline
from omnicam.unwrap import MAX_PANORAMA_SIDE

__all__ = ["main", "UserError"]


class UserError(OmnicamError):
    """A mistake of the user's: reported in one line, exit status 2."""


def read_image(path):
    if not os.path.isfile(path):
        raise UserError(f"{path}: no such image file")
    img = cv2.imread(path, cv2.IMREAD_UNCHANGED)
    if img is None:
        raise UserError(f"{path}: not an image OpenCV can read")
    return img


def _load_pipeline(args):
    pipeline = Pipeline.from_yaml(args.pipeline)
    model = models.load_calibration(args.calib) if args.calib else None
    if pipeline.unwraps and model is None:
        raise UserError(f"{args.pipeline}: the pipeline unwraps, so --calib is needed")
    return pipeline, model


def _process(pipeline, model, path):
    img = read_image(path)
    m = model
    if m is None:
        # Already a panorama: assume square pixels with the horizon at the bottom.
        h, w = img.shape[:2]
        m = PanoramaModel(w, h, 0.0, 360.0 * h / w)
    try:
        out, _ = pipeline.apply(img, m)
    except (ValueError, CalibrationError) as e:
        raise UserError(f"{path}: {e}") from None
    if out.ndim != 2:
        raise UserError(f"{path}: the pipeline gives a {out.ndim}-D image; add Grayscale")
    return out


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
    if os.path.isdir(args.output):
        raise UserError(f"{args.output}: is a folder, give an image file name")
    try:
        written = cv2.imwrite(args.output, pano)
    except cv2.error:   # OpenCV 4.6 raises on an unknown extension instead of returning False
        written = False
    if not written:
        raise UserError(f"{args.output}: cannot write the image (unknown extension or missing folder?)")
    print(json.dumps({"width": pm.width, "height": pm.height, "min_fov_deg": pm.min_fov_deg,
                      "max_fov_deg": pm.max_fov_deg}))


def cmd_compare(args):
    pipeline, model = _load_pipeline(args)
    a = _process(pipeline, model, args.a)
    b = _process(pipeline, model, args.b)
    if a.shape != b.shape:
        raise UserError(f"the processed images differ in size: {a.shape} and {b.shape}")
    idf = args.idf or pipeline.default_idf
    try:
        shift, d = vca.compare(a, b, idf)
    except ValueError as e:   # e.g. --idf pld on a float pipeline's output
        raise UserError(f"--idf {idf}: {e}") from None
    print(json.dumps({"shift_px": shift, "heading_deg": round(math.degrees(vca.heading_from_shift(shift, a.shape[1])), 6),
                      "idf": d, "idf_name": idf}))


def memory_files(folder):
    """The snapshot images of a visual memory folder, sorted by name (the rule of :mod:`omnicam.memory_folder`)."""
    from omnicam.memory_folder import snapshot_names
    if not os.path.isdir(folder):
        raise UserError(f"{folder}: no such memory folder")
    files = [os.path.join(folder, n) for n in snapshot_names(folder)]
    if not files:
        raise UserError(f"{folder}: no PNG (or JPEG) snapshots in the memory folder")
    return files


def cmd_localize(args):
    pipeline, model = _load_pipeline(args)
    files = memory_files(args.memory)
    memory = [_process(pipeline, model, f) for f in files]
    shapes = {m.shape for m in memory}
    if len(shapes) != 1:
        raise UserError(f"{args.memory}: the snapshots give images of different sizes {sorted(shapes)}")
    query = _process(pipeline, model, args.query)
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


def cmd_bench(args):
    from omnicam import benchmark
    benchmark.main(as_json=args.json, repeats=args.repeats, quick=args.quick)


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

    b = sub.add_parser("bench", help="benchmark the kernels side by side")
    b.add_argument("--json", action="store_true", help="print one JSON object")
    b.add_argument("--repeats", type=int_in(1, 1000), default=5)
    b.add_argument("--quick", action="store_true", help="144 snapshots instead of 1444")
    b.set_defaults(func=cmd_bench)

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
