"""``rosrun rosstuhl_nav memory ...`` / ``python3 -m rosstuhl_nav ...``: storage tools without ROS running.

    memory list    [--storage ROOT]                 memories, places, problems (what the indexer sees)
    memory recover [--storage ROOT]                 repair what a killed recorder left
    memory export  [--storage ROOT] SESSION DIR     snapshots bag -> visual memory folder
    memory import  [--storage ROOT] DIR SESSION     visual memory folder -> snapshots (+ places) bag
    memory unpack  BAG                              any snapshots bag -> a cached memory folder; prints
                                                    its path (for omnicam evaluate --memory, bag_memory.py)
    memory demo    [--storage ROOT]                 write a synthetic taught route (places A, B, C)
    memory calibrate [--storage ROOT] --pipeline FILE [--margin M] SESSION...
                                                    each memory's own tau -> snapshots/SESSION.tau.yaml
                                                    (what the recorder does after a demonstration)
    memory pack [--storage ROOT] --pipeline FILE [--picture-width PX] [--cascade FILE] SESSION...
                                                    each memory's pack, snapshots/SESSION.KEY.pack, as the
                                                    image_aligner configured alike makes it on its first load
                                                    (packed_memory.py); prints bytes per snapshot

A user's mistake is one line on stderr and exit status 2 (no traceback);
``recover`` exits 1 when it found problems it could not repair.

Rendering a route in the simulated world is ``rosrun rosstuhl_sim sim_memory render``.
"""
import os
import sys

from omnicam.cli_args import OneLineParser, cut_message, finite_float

from . import bag_io, bag_memory, indexer, memory_tau, packed_memory, visual_memory_folder
from .image_aligner import ImageAlignerNodeParams, aligner_pack_store
from .packed_memory import PackError
from .preprocessing import PipelineError, make_preprocessor
from .recorder import Recorder
from .storage import Storage, default_root


def pack(storage, args):
    """``memory pack``: each session's pack (read when fresh, else made from its bag); one line per session."""
    from omnicam.packing import choose
    from .aligner_pictures import SnapshotPictures
    spec, idf = memory_tau.read_pipeline_file(args.pipeline)
    if not 0 <= args.picture_width <= 4096:
        raise ValueError(f"--picture-width must be in 0..4096 px (0: no pictures), got {args.picture_width}")
    cascade = None
    if args.cascade:
        from omnicam.cascade import load_stages
        from .aligner_cascade import AlignerCascade
        cascade = AlignerCascade(load_stages(args.cascade, spec, idf), make_preprocessor)
    pictures = SnapshotPictures(args.picture_width) if args.picture_width else None
    store = aligner_pack_store(storage, spec, make_preprocessor(spec), cascade, pictures)
    for session in args.session:
        bag = storage.bag_path("snapshots", session)
        if not os.path.isfile(bag):
            raise ValueError(f"{bag}: no such snapshots bag")
        notes = []
        memory, how = store.get(session, notes=notes)
        for line in notes:
            print(f"memory: {line}", file=sys.stderr)
        path = packed_memory.pack_path(storage, session, store.key)
        if memory.size == 0 or not os.path.isfile(path):
            raise PackError(f"{session}: no pack written ({'no snapshots' if memory.size == 0 else notes[-1]})")
        nav = choose(memory.layers[0])
        print(f"{session}: {memory.size} snapshots {'already packed' if how == 'read' else 'packed'} in {path}: "
              f"{nav.bytes_per_snapshot} bytes per snapshot ({memory.layers[0][0].nbytes} as loaded, "
              f"{memory.layers[0].dtype} {memory.layers[0].shape[1:]}, {nav.encoding}"
              f"{f' {nav.bits} bits' if nav.bits else ''}); {os.path.getsize(path) // memory.size} bytes per "
              f"snapshot with pictures and the rest, the bag's {os.path.getsize(bag) // memory.size}")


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
    p = sub.add_parser("unpack", help="unpack a snapshots bag into a cached memory folder and print its path")
    p.add_argument("bag")
    sub.add_parser("demo")
    for name, what in (("calibrate", "calibrate each memory's failure threshold tau on its taught views"),
                       ("pack", "pack each memory's preprocessed snapshots as the image aligner loads them")):
        p = sub.add_parser(name, help=what)
        p.add_argument("session", nargs="+")
        p.add_argument("--pipeline", required=True, help="pipeline YAML with pipeline and idf (as "
                       "navigation.launch's pipeline_file)")
        if name == "calibrate":
            p.add_argument("--margin", type=finite_float, default=memory_tau.MARGIN,
                           help="tau = margin * the taught views' threshold (default %(default)s)")
    p.add_argument("--picture-width", type=int, default=ImageAlignerNodeParams.picture_width,
                   help="the aligner's ~picture_width (default %(default)s; 0: no pictures)")
    p.add_argument("--cascade", default="", help="the aligner's ~cascade_file, if it has one")
    args = parser.parse_args(argv)
    storage = Storage(args.storage)
    try:
        if args.command in ("list", "recover", "export", "calibrate", "pack") and not os.path.isdir(storage.root):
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
        elif args.command == "unpack":
            print(bag_memory.unpack_bag(args.bag))
        elif args.command == "calibrate":
            spec, idf = memory_tau.read_pipeline_file(args.pipeline)
            for session in args.session:
                path, content = memory_tau.calibrate_session(storage, session, spec, idf, margin=args.margin)
                print(f"{session}: tau {content['tau']:.6g} (recall {content['recall']:.2f} on its "
                      f"{sum(content['cases'].values())} taught views) -> {path}")
        elif args.command == "pack":
            pack(storage, args)
        elif args.command == "demo":
            from . import synthetic
            poses = synthetic.route([(0, 0), (5, 0), (8, 3)], step=0.1)
            world = synthetic.World(11, avoid=poses[:, :2])
            name = storage.new_session("demo")
            n = synthetic.write_session(storage, name, world, poses, {0: "A", 50: "B", len(poses) - 1: "C"})
            os.remove(storage.bag_path("raw", name, active=True))   # the reservation: write_session wrote the bag
            print(f"wrote session {name}: {n} snapshots, places A, B, C")
    except (visual_memory_folder.FolderError, bag_io.BagError, bag_memory.BagMemoryError, memory_tau.MemoryTauError,
            PipelineError, PackError, ValueError, OSError) as exc:
        print(cut_message(f"memory: {exc}"), file=sys.stderr)    # a 100 KB session name is quoted cut
        return 2
    return 0
