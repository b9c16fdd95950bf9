#!/usr/bin/env python3
"""Bytes per snapshot and the aligner's load time, from the bags and from packs, side by side in one run.

    python3 src/rosstuhl_nav/bench/packed_memory_bench.py [--snapshots N] [--image-size PX]
        [--distinct K] [--storage ROOT --session NAME] [--pipelines NAME ...] [--keep DIR]

Prints the CPU, then one JSON line per navigation pipeline (``lbp_default``:
config/pipeline_lbp.yaml, LBP P = 7 labels; ``lbp_riu2_p8``: uniform
rotation-invariant LBP P = 8; ``pchl``: its column histograms, n = 2, s = 3;
``sobel``: float32 derivatives) for one memory of N snapshots:

- bytes per snapshot: the image message in the snapshots bag (what a load
  reads today, and the bag file over N), the preprocessed snapshot as the
  aligner holds it in RAM (the pipeline's array), the same packed (its
  layer of the pack, :mod:`omnicam.packing`), and a pack record whole
  (stamp, pose, navigation layer, the 360 px picture, checksum);
- the aligner's load of the whole memory (``ImageAlignerRunner.load``: the
  node's defaults, pictures included) three ways: from the bag (packing
  off, today's path), the first packed load (from the bag, writing the
  pack) and a packed load from the pack; wall and process CPU seconds, the
  least of ``--repeat`` runs, and the pack load per 1000 snapshots;
- whether the packed load's snapshots are the bag load's, bit for bit.

The memory is written by this script (``rosstuhl_nav.synthetic`` views of
``--image-size`` px, odometry 0.5 m apart; ``--distinct`` of them rendered,
the others repeating those images) into a scratch root unless
``--storage``/``--session`` name an existing one (e.g. a rendered memory of
``rosrun rosstuhl_sim sim_memory``).
"""
import argparse
import json
import os
import shutil
import tempfile
import time

import numpy as np
import yaml

from omnicam.packing import Codec
from rosstuhl_base.cpu_info import cpu_model
from rosstuhl_nav import bag_io, image_aligner, packed_memory, synthetic
from rosstuhl_nav import storage as st
from rosstuhl_nav.aligner_pictures import SnapshotPictures
from rosstuhl_nav.preprocessing import make_preprocessor

HERE = os.path.dirname(os.path.abspath(__file__))


def pipelines():
    with open(os.path.join(HERE, "..", "config", "pipeline_lbp.yaml")) as f:
        default = yaml.safe_load(f)["pipeline"]
    riu2 = default[:3] + [{"LBP": {"points": 8, "radius": 1.0, "type": "RIU2"}}]
    return {"lbp_default": (default, "pld"), "lbp_riu2_p8": (riu2, "pld"),
            "pchl": (riu2 + [{"PCHL": {"n": 2, "s": 3}}], "sad"),
            "sobel": (default[:3] + [{"Sobel": {"dx": 1, "dy": 0, "ksize": 3}}], "sad")}


def write_memory(storage, name, count, size, distinct):
    """snapshots/<name>.bag: ``count`` synthetic views of ``size`` px, 0.5 m apart on a loop, 1 s apart.

    Only the first ``distinct`` poses are rendered; the others repeat their
    images (a load's cost does not depend on what the images show).
    """
    import rosbag
    from nav_msgs.msg import Odometry
    from omnicam.image_msg import to_image_msg
    from omnicam.msg import OmniCameraInfo
    from rosstuhl_nav.stamps import ns_to_time
    storage.ensure()
    side = max(5.0, count * 0.5 / 4)
    poses = synthetic.route([(0, 0), (side, 0), (side, side), (0, side), (0, 0)], step=0.5)[:count]
    world = synthetic.World(7, extent=side + 10, avoid=poses[:, :2])
    info = OmniCameraInfo(**synthetic.omni_model(size))
    images = [world.omni_image(x, y, yaw, size=size) for x, y, yaw in poses[:distinct]]
    with rosbag.Bag(storage.bag_path(st.SNAPSHOTS, name), "w") as bag:
        for k, (x, y, yaw) in enumerate(poses):
            t = ns_to_time((1000 + k) * 10 ** 9)
            msg = to_image_msg(images[k % len(images)])
            msg.header.stamp = info.header.stamp = t
            bag.write(st.IMAGE_TOPIC, msg, t)
            bag.write(st.INFO_TOPIC, info, t)
            odom = Odometry()
            odom.header.stamp = t
            odom.pose.pose.position.x, odom.pose.pose.position.y = float(x), float(y)
            odom.pose.pose.orientation.w = 1.0
            bag.write(st.ODOM_TOPIC, odom, t)
    return len(poses)


def timed(fn, repeat):
    """(least wall s, least process CPU s, the last result) of ``repeat`` calls."""
    wall, cpu, out = [], [], None
    for _ in range(repeat):
        t, c = time.perf_counter(), time.process_time()
        out = fn()
        cpu.append(time.process_time() - c)
        wall.append(time.perf_counter() - t)
    return min(wall), min(cpu), out


def make_runner(storage, spec, idf, packed):
    pre = make_preprocessor(spec)
    return image_aligner.ImageAlignerRunner(
        image_aligner.ImageAligner(pre, idf=idf), storage, pre, publish_result=lambda *a: None,
        publish_layout=lambda layout: None, clock=lambda: None, release=image_aligner.release_memory,
        pictures=SnapshotPictures(), pack_pipeline=spec if packed else None)


def load(runner, ranges):
    reply = runner.load(ranges, [])
    if not reply.success:
        raise SystemExit(f"load failed: {reply.message}")
    return runner.core.memory


def measure(storage, session, name, spec, idf, repeat):
    """The figures of one pipeline (one JSON-able dict)."""
    bag = storage.bag_path(st.SNAPSHOTS, session)
    sizes = [len(msg.data) for _, msg, _ in bag_io.read_all(bag, topics=[st.IMAGE_TOPIC])]
    snaps = image_aligner.read_snapshots(bag)
    ranges = [image_aligner.MemoryRange(session, snaps[0][0], snaps[-1][0], False)]
    n = len(snaps)
    snaps = None
    plain = make_runner(storage, spec, idf, False)
    t_bag, c_bag, from_bag = timed(lambda: load(plain, ranges), repeat)
    packed = make_runner(storage, spec, idf, True)
    path = packed_memory.pack_path(storage, session, packed.packs.key)
    if os.path.exists(path):
        os.remove(path)
    t_first, c_first, _ = timed(lambda: load(packed, ranges), 1)
    t_pack, c_pack, from_pack = timed(lambda: load(packed, ranges), repeat)
    header = json.loads(open(path, "rb").read().split(b"\n")[1])
    nav = Codec.from_dict(header["layers"][0]["codec"])
    stack = from_bag.images[0].nbytes
    return {"pipeline": name, "snapshots": n, "snapshot": f"{list(from_bag.images.shape[1:])} {from_bag.images.dtype}",
            "idf": idf, "bag_image_bytes_per_snapshot": int(np.mean(sizes)),
            "bag_file_bytes_per_snapshot": int(os.path.getsize(bag) / n),
            "ram_stack_bytes_per_snapshot": stack, "packed_bytes_per_snapshot": nav.bytes_per_snapshot,
            "packed_encoding": f"{nav.encoding} {nav.bits}" if nav.bits else nav.encoding,
            "packed_over_ram_stack": round(nav.bytes_per_snapshot / stack, 4),
            "packed_over_bag_image": round(nav.bytes_per_snapshot / np.mean(sizes), 5),
            "pack_record_bytes": header["record_bytes"],
            "pack_layers": [layer["name"] for layer in header["layers"]],
            "load_bag_s": round(t_bag, 3), "load_bag_cpu_s": round(c_bag, 3),
            "first_packed_load_s": round(t_first, 3), "first_packed_load_cpu_s": round(c_first, 3),
            "load_pack_s": round(t_pack, 3), "load_pack_cpu_s": round(c_pack, 3),
            "load_pack_s_per_1000": round(t_pack * 1000 / n, 3),
            "bag_over_pack": round(t_bag / t_pack, 1),
            "identical": bool(np.array_equal(from_bag.images, from_pack.images)
                              and from_bag.images.dtype == from_pack.images.dtype),
            "load_average": round(os.getloadavg()[0], 1)}


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--snapshots", type=int, default=1000, help="snapshots of the written memory (default 1000)")
    parser.add_argument("--image-size", type=int, default=640, help="[px] side of its images (default 640)")
    parser.add_argument("--distinct", type=int, default=50, help="of them rendered, the rest repeat (default 50)")
    parser.add_argument("--storage", help="an existing storage root (with --session) instead of a written memory")
    parser.add_argument("--session")
    parser.add_argument("--pipelines", nargs="+", default=None, help="of: " + ", ".join(pipelines()))
    parser.add_argument("--repeat", type=int, default=3)
    parser.add_argument("--keep", help="write the memory here (kept) instead of a scratch root")
    args = parser.parse_args()
    chosen = pipelines()
    names = args.pipelines or list(chosen)
    if args.storage and not args.session:
        parser.error("--storage needs --session")
    print(json.dumps({"cpu": cpu_model(), "cores": os.cpu_count()}), flush=True)
    scratch = None
    try:
        if args.storage:
            storage, session = st.Storage(args.storage), args.session
        else:
            root = args.keep or tempfile.mkdtemp(prefix="packed-bench-")
            scratch = None if args.keep else root
            storage, session = st.Storage(root), "bench"
            if not os.path.exists(storage.bag_path(st.SNAPSHOTS, session)):
                t = time.perf_counter()
                n = write_memory(storage, session, args.snapshots, args.image_size, args.distinct)
                print(json.dumps({"wrote": n, "image_size": args.image_size, "distinct": args.distinct,
                                  "seconds": round(time.perf_counter() - t, 1)}), flush=True)
        for name in names:
            spec, idf = chosen[name]
            print(json.dumps(measure(storage, session, name, spec, idf, args.repeat)), flush=True)
    finally:
        if scratch:
            shutil.rmtree(scratch, ignore_errors=True)


if __name__ == "__main__":
    main()
