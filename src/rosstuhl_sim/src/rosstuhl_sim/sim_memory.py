"""``rosrun rosstuhl_sim sim_memory ...``: visual memories rendered in the simulated world, without ROS running.

    sim_memory render  (--poses CSV | --route "X,Y X,Y ...") [options] DIR
                       a route rendered into a visual memory folder (render_memory.py)
    sim_memory offsets OUT --calib FILE [--depth] [--min-obstacle-distance M] [options]
                       (alias ``sim_memory simulate``) memory folders on and beside a straight
                       route, for the evaluation toolbox (``omnicam evaluate ...``;
                       evaluation_memories.py), optionally with depth images (depth_images.py)

A user's mistake is one line on stderr and exit status 2 (no traceback).
"""
import json
import math
import sys

from omnicam.cli_args import OneLineParser, finite_float, float_in, int_in

from .errors import SimError


def main(argv=None):
    parser = OneLineParser(prog="sim_memory", description="visual memories rendered in ROSStuhl's simulated world")
    sub = parser.add_subparsers(dest="command", required=True)
    _add_render_parser(sub)
    _add_offsets_parser(sub)
    args = parser.parse_args(argv)
    try:
        return args.func(args)
    except (SimError, ValueError, OSError) as exc:
        print(f"sim_memory {args.command}: {exc}", file=sys.stderr)
        return 2


def _add_render_parser(sub):
    from .render_memory import RenderOptions
    d = RenderOptions()
    p = sub.add_parser("render", help="render a route in the simulated world into a visual memory folder",
                       description="Render a route in the simulated world into a visual memory folder "
                                   "(docs/simulation.md).")
    p.add_argument("folder", help="output folder (created; must not hold PNGs)")
    src = p.add_mutually_exclusive_group(required=True)
    src.add_argument("--poses", metavar="CSV", help="poses x,y,yaw[,place] per row [m, m, rad]")
    src.add_argument("--route", metavar="'X,Y X,Y ...'", help="corners of a generated route [m]")
    p.add_argument("--step", type=float, default=0.5, help="snapshot spacing along --route [m] (%(default)s)")
    p.add_argument("--places", default="", help="comma-separated place names spread evenly over the route "
                                                "(first and last pose included); overrides the CSV's places")
    p.add_argument("--world-route", metavar="CSV",
                   help="poses CSV the world is generated around (default: the route itself)")
    p.add_argument("--calib", default="", help="camera calibration (default: rosstuhl_sim's config/sim_fisheye.yaml)")
    p.add_argument("--seed", type=int, default=d.seed, help="world seed (%(default)s)")
    p.add_argument("--clearance", type=float, default=d.clearance, help="objects' distance from the route [m]")
    p.add_argument("--offset", type=float, default=d.offset, help="lateral offset, + = left [m] (%(default)s)")
    p.add_argument("--yaw-offset", type=float, default=d.yaw_offset_deg, help="added yaw [deg] (%(default)s)")
    # The sim camera node's ranges (SimCameraNodeParams): a cube of 0 or 10^5 px only fails after the world is built.
    p.add_argument("--camera-height", type=float_in(0.1, 10.0), default=d.camera_height, help="[m] (%(default)s)")
    p.add_argument("--cube-size", type=int_in(16, 4096), default=d.cube_size,
                   help="cube-map face [px] (%(default)s)")
    p.add_argument("--grey", action="store_true", help="store 8-bit grey PNGs")
    p.add_argument("--depth", action="store_true", help="also write a depth image beside each snapshot "
                   "(NNNNNN.depth.npy: float32 metres along the ray, inf = sky, NaN = outside the ring) and depth.csv")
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
    p.set_defaults(func=_render)


MAX_ROUTE_M = 10000.0      # [m] a rendered route's length at most (a scenario's, sim_scenario.MAX_ROUTE_M)
MAX_SNAPSHOTS = 100000     # poses of one render at most (--route length / --step)
MAX_CORNERS = 2000
MAX_PLACE_NAME = 200       # [characters] (a scenario's place names, sim_scenario.MAX_TEXT)


def _route_corners(text, step):
    """'X,Y X,Y ...' -> [[x, y], ...] [m]; FolderError naming --route (or --step) otherwise.

    Checked before anything is built: finite corners, at most MAX_CORNERS of them, a route of at most
    MAX_ROUTE_M metres and MAX_SNAPSHOTS poses at ``step`` [m] (1e9 m would be sampled into memory).
    """
    from omnicam.text_files import short
    from rosstuhl_nav.visual_memory_folder import FolderError
    try:
        corners = [[float(v) for v in c.split(",")] for c in text.split()]
    except ValueError:
        corners = None
    if not corners or any(len(c) != 2 for c in corners):
        raise FolderError(f"--route: expected 'X,Y X,Y ...', got {short(text)}")
    if len(corners) > MAX_CORNERS or not all(math.isfinite(v) for c in corners for v in c):
        raise FolderError(f"--route: at most {MAX_CORNERS} corners of finite numbers, got {short(text)}")
    length = sum(math.hypot(b[0] - a[0], b[1] - a[1]) for a, b in zip(corners, corners[1:]))
    if length > MAX_ROUTE_M:
        raise FolderError(f"--route: {length:.3g} m long, at most {MAX_ROUTE_M:.0f} m")
    if not (math.isfinite(step) and step > 0):
        raise FolderError(f"--step must be > 0 m, got {step}")
    if length / step > MAX_SNAPSHOTS:
        raise FolderError(f"--route / --step: {length:.3g} m every {step:g} m is more than {MAX_SNAPSHOTS} snapshots")
    return corners


def _place_names(text):
    """--places' names; FolderError naming --places for a name too long or with control characters."""
    from omnicam.text_files import short
    from rosstuhl_nav.visual_memory_folder import FolderError
    names = text.split(",")
    bad = next((n for n in names if len(n) > MAX_PLACE_NAME or any(ord(c) < 32 for c in n)), None)
    if bad is not None:
        raise FolderError(f"--places: a place name has at most {MAX_PLACE_NAME} characters without control "
                          f"characters, got {short(bad)}")
    return names


def _render(args):
    """``sim_memory render``."""
    from omnicam.models import CalibrationError
    from rosstuhl_nav.visual_memory_folder import FolderError

    from . import render_memory as rm
    from .sim_render import Appearance
    try:
        if args.poses:
            poses, places = rm.read_poses_csv(args.poses)
        else:
            poses, places = rm.route_poses(_route_corners(args.route, args.step), args.step), {}
        if args.places:
            places = rm.places_evenly(_place_names(args.places), len(poses))
        world_paths = [rm.read_poses_csv(args.world_route)[0][:, :2]] if args.world_route else None
        options = rm.RenderOptions(calibration=args.calib, seed=args.seed, clearance=args.clearance,
                                   offset=args.offset, yaw_offset_deg=args.yaw_offset,
                                   camera_height=args.camera_height, cube_size=args.cube_size, grey=args.grey,
                                   depth=args.depth)
        appearance = Appearance(sky=args.sky, sky_yaw_deg=args.sky_yaw, gain=args.gain, gamma=args.gamma,
                                noise_sigma=args.noise, seed=args.appearance_seed, moved_fraction=args.moved,
                                removed_fraction=args.removed, move_distance=args.move_distance)
        n = rm.render_memory(args.folder, poses, options, appearance, places, world_paths, progress=not args.quiet)
    except (FolderError, CalibrationError) as exc:
        raise ValueError(str(exc)) from None
    length = float(sum(math.hypot(*d) for d in (poses[1:, :2] - poses[:-1, :2])))
    print(f"rendered {n} snapshots ({length:.1f} m, offset {args.offset:+.2f} m, sky {args.sky}) into {args.folder}")
    return 0


def _add_offsets_parser(sub):
    s = sub.add_parser("offsets", aliases=["simulate"],
                       help="render memory folders on and beside a straight route (for omnicam evaluate)")
    s.add_argument("output", help="folder for the memory folders (route, left0.2, right0.2, ...)")
    s.add_argument("--calib", required=True, help="camera YAML (e.g. rosstuhl_sim's config/sim_fisheye.yaml)")
    s.add_argument("--offset", type=finite_float, action="append", help="lateral offset magnitude [m] "
                   "(default 0.2 0.4 0.8)")
    s.add_argument("--length", type=finite_float, default=15.0, help="route length [m]")
    s.add_argument("--spacing", type=finite_float, default=0.5, help="distance between views [m]")
    s.add_argument("--seed", type=int, default=7, help="world seed")
    s.add_argument("--sky", default="city", help="sky photograph (rosstuhl_sim.sim_render.sky_names())")
    s.add_argument("--repeat-sky", help="also render a route repeat under this sky")
    s.add_argument("--yaw-noise", type=finite_float, default=0.0, help="turn each view by up to +-this [deg]")
    s.add_argument("--depth", action="store_true", help="also write a depth image beside each view "
                   "(NNNNNN.depth.npy: float32 metres along the ray, inf = sky, NaN = outside the ring) and depth.csv")
    s.add_argument("--depth-fill-sky-blobs", action="store_true", help="correct the depth images as dissertation "
                   "5.5.1 did: small blobs at infinity get the median depth around them")
    s.add_argument("--min-obstacle-distance", type=finite_float, metavar="M", help="leave out every view whose "
                   "nearest object in the camera's field of view is closer than M metres (dropped_views.csv)")
    s.add_argument("-q", "--quiet", action="store_true")
    s.set_defaults(func=_offsets)


def _offsets(args):
    """``sim_memory offsets``: prints {folder name: path} as JSON."""
    from . import evaluation_memories
    out = evaluation_memories.render_memories(
        args.output, args.calib, offsets=args.offset or (0.2, 0.4, 0.8), length=args.length, spacing=args.spacing,
        seed=args.seed, sky=args.sky, repeat_sky=args.repeat_sky, yaw_noise_deg=args.yaw_noise,
        progress=not args.quiet, depth=args.depth, fill_sky_blobs=args.depth_fill_sky_blobs,
        min_obstacle_distance=args.min_obstacle_distance, log=lambda line: print(line, file=sys.stderr))
    print(json.dumps(out))
    return 0
