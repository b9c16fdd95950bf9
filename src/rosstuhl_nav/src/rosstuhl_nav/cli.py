"""``rosrun rosstuhl_nav memory ...`` / ``python3 -m rosstuhl_nav ...``: storage tools without ROS running.

    memory list    [--storage ROOT]                 memories, places, problems (what the indexer sees)
    memory recover [--storage ROOT]                 repair what a killed recorder left
    memory export  [--storage ROOT] SESSION DIR     snapshots bag -> visual memory folder
    memory import  [--storage ROOT] DIR SESSION     visual memory folder -> snapshots (+ places) bag
    memory demo    [--storage ROOT]                 write a synthetic taught route (places A, B, C)
    memory calibrate [--storage ROOT] --pipeline FILE [--margin M] SESSION...
                                                    each memory's own tau -> snapshots/SESSION.tau.yaml
                                                    (what the recorder does after a demonstration)
    memory render  (--poses CSV | --route "X,Y X,Y ...") [options] DIR
                                                    render a route in the simulated world into a
                                                    visual memory folder (render_memory.py; exit 2 on errors)

A user's mistake is one line on stderr and exit status 2 (no traceback);
``recover`` exits 1 when it found problems it could not repair.
"""
import os
import sys

from omnicam.cli_args import OneLineParser, finite_float

from . import bag_io, indexer, memory_tau, visual_memory_folder
from .preprocessing import PipelineError
from .recorder import Recorder
from .storage import Storage, default_root


def main(argv=None):
    parser = OneLineParser(prog="memory", description="ROSStuhl visual memory storage tools")
    parser.add_argument("--storage", default=default_root(), help="storage root (default: %(default)s)")
    sub = parser.add_subparsers(dest="command", required=True)
    sub.add_parser("list")
    sub.add_parser("recover")
    p = sub.add_parser("export")
    p.add_argument("session")
    p.add_argument("folder")
    p = sub.add_parser("import")
    p.add_argument("folder")
    p.add_argument("session")
    sub.add_parser("demo")
    p = sub.add_parser("calibrate", help="calibrate each memory's failure threshold tau on its taught views")
    p.add_argument("session", nargs="+")
    p.add_argument("--pipeline", required=True, help="pipeline YAML with pipeline and idf (as navigation.launch's "
                   "pipeline_file)")
    p.add_argument("--margin", type=finite_float, default=memory_tau.MARGIN,
                   help="tau = margin * the taught views' threshold (default %(default)s)")
    _add_render_parser(sub)
    args = parser.parse_args(argv)
    if args.command == "render":
        return _render(args)
    storage = Storage(args.storage)
    try:
        if args.command in ("list", "recover", "export", "calibrate") and not os.path.isdir(storage.root):
            raise ValueError(f"{storage.root}: no such storage root (--storage)")
        if args.command == "list":
            memories, problems = indexer.Indexer(storage).scan()
            for m in memories:
                places = ", ".join(f"{p}@{i}" for (p, _), i in zip(m.places, m.place_indexes))
                print(f"{m.name}: {len(m.stamps)} snapshots; places {places or '-'}")
            for line in problems:
                print(f"problem: {line}", file=sys.stderr)
        elif args.command == "recover":
            recovered, problems = Recorder(storage).recover()
            for path in recovered:
                print(f"recovered {path}")
            for line in problems:
                print(f"problem: {line}", file=sys.stderr)
            return 1 if problems else 0
        elif args.command == "export":
            n = visual_memory_folder.export_memory(storage, args.session, args.folder)
            print(f"exported {n} snapshots of {args.session} to {args.folder}")
        elif args.command == "import":
            n = visual_memory_folder.import_memory(args.folder, storage, args.session)
            print(f"imported {n} snapshots from {args.folder} as {args.session}")
        elif args.command == "calibrate":
            spec, idf = memory_tau.read_pipeline_file(args.pipeline)
            for session in args.session:
                path, content = memory_tau.calibrate_session(storage, session, spec, idf, margin=args.margin)
                print(f"{session}: tau {content['tau']:.6g} (recall {content['recall']:.2f} on its "
                      f"{sum(content['cases'].values())} taught views) -> {path}")
        elif args.command == "demo":
            from . import synthetic
            poses = synthetic.route([(0, 0), (5, 0), (8, 3)], step=0.1)
            world = synthetic.World(11, avoid=poses[:, :2])
            name = storage.new_session("demo")
            n = synthetic.write_session(storage, name, world, poses, {0: "A", 50: "B", len(poses) - 1: "C"})
            os.remove(storage.bag_path("raw", name, active=True))   # the reservation: write_session wrote the bag
            print(f"wrote session {name}: {n} snapshots, places A, B, C")
    except (visual_memory_folder.FolderError, bag_io.BagError, memory_tau.MemoryTauError, PipelineError, ValueError,
            OSError) as exc:
        print(f"memory: {exc}", file=sys.stderr)
        return 2
    return 0


def _add_render_parser(sub):
    from .render_memory import RenderOptions
    d = RenderOptions()
    p = sub.add_parser("render", help="render a route in the simulated world into a visual memory folder",
                       description="Render a route in omnicam's simulated world into a visual memory folder "
                                   "(docs/simulation.md).")
    p.add_argument("folder", help="output folder (created; must not hold PNGs)")
    src = p.add_mutually_exclusive_group(required=True)
    src.add_argument("--poses", metavar="CSV", help="poses x,y,yaw[,place] per row [m, m, rad]")
    src.add_argument("--route", metavar="'X,Y X,Y ...'", help="corners of a generated route [m]")
    p.add_argument("--step", type=float, default=0.5, help="snapshot spacing along --route [m] (%(default)s)")
    p.add_argument("--places", default="", help="comma-separated place names spread evenly over the route "
                                                "(first and last pose included); overrides the CSV's places")
    p.add_argument("--world-route", metavar="CSV", help="poses CSV the world is generated around "
                                                       "(default: the route itself)")
    p.add_argument("--calib", default="", help="camera calibration (default: omnicam's config/sim_fisheye.yaml)")
    p.add_argument("--seed", type=int, default=d.seed, help="world seed (%(default)s)")
    p.add_argument("--clearance", type=float, default=d.clearance, help="objects' distance from the route [m]")
    p.add_argument("--offset", type=float, default=d.offset, help="lateral offset, + = left [m] (%(default)s)")
    p.add_argument("--yaw-offset", type=float, default=d.yaw_offset_deg, help="added yaw [deg] (%(default)s)")
    p.add_argument("--camera-height", type=float, default=d.camera_height, help="[m] (%(default)s)")
    p.add_argument("--cube-size", type=int, default=d.cube_size, help="cube-map face [px] (%(default)s)")
    p.add_argument("--grey", action="store_true", help="store 8-bit grey PNGs")
    p.add_argument("--sky", default="city", help="sky photograph (city, forest, night, sunrise, sunset, ...)")
    p.add_argument("--sky-yaw", type=float, default=0.0, help="turn the sky and sun [deg]")
    p.add_argument("--gain", type=float, default=1.0)
    p.add_argument("--gamma", type=float, default=1.0)
    p.add_argument("--noise", type=float, default=0.0, help="sensor noise sigma [grey levels]")
    p.add_argument("--moved", type=float, default=0.0, help="fraction of objects moved")
    p.add_argument("--removed", type=float, default=0.0, help="fraction of objects removed")
    p.add_argument("--move-distance", type=float, default=1.0, help="[m] (%(default)s)")
    p.add_argument("--appearance-seed", type=int, default=0, help="seeds noise and moved/removed objects")
    p.add_argument("--quiet", action="store_true", help="no progress bar")


def _render(args):
    """``memory render``: one line on stderr and exit status 2 for any user error."""
    import math as _math
    from . import render_memory as rm
    try:
        from omnicam.models import CalibrationError
        from omnicam.sim_render import Appearance, RendererUnavailable
        if args.poses:
            poses, places = rm.read_poses_csv(args.poses)
        else:
            try:
                corners = [[float(v) for v in c.split(",")] for c in args.route.split()]
            except ValueError:
                raise visual_memory_folder.FolderError(f"--route: expected 'X,Y X,Y ...', got {args.route!r}") \
                    from None
            if any(len(c) != 2 for c in corners):
                raise visual_memory_folder.FolderError(f"--route: expected 'X,Y X,Y ...', got {args.route!r}")
            poses, places = rm.route_poses(corners, args.step), {}
        if args.places:
            places = rm.places_evenly(args.places.split(","), len(poses))
        world_paths = [rm.read_poses_csv(args.world_route)[0][:, :2]] if args.world_route else None
        options = rm.RenderOptions(calibration=args.calib, seed=args.seed, clearance=args.clearance,
                                   offset=args.offset, yaw_offset_deg=args.yaw_offset,
                                   camera_height=args.camera_height, cube_size=args.cube_size, grey=args.grey)
        appearance = Appearance(sky=args.sky, sky_yaw_deg=args.sky_yaw, gain=args.gain, gamma=args.gamma,
                                noise_sigma=args.noise, seed=args.appearance_seed, moved_fraction=args.moved,
                                removed_fraction=args.removed, move_distance=args.move_distance)
        n = rm.render_memory(args.folder, poses, options, appearance, places, world_paths, progress=not args.quiet)
    except (visual_memory_folder.FolderError, CalibrationError, RendererUnavailable, ValueError, OSError) as exc:
        print(f"memory render: {exc}", file=sys.stderr)
        return 2
    length = float(sum(_math.hypot(*d) for d in (poses[1:, :2] - poses[:-1, :2])))
    print(f"rendered {n} snapshots ({length:.1f} m, offset {args.offset:+.2f} m, sky {args.sky}) into {args.folder}")
    return 0
