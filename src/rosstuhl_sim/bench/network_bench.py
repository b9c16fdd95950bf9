#!/usr/bin/env python3
"""A route network's memories: size on disk and in RAM per km, planner time and aligner load time per goal.

    /usr/bin/python3 src/rosstuhl_sim/bench/network_bench.py [--scenario campus] [--work DIR] [--storage DIR]

Without ``--storage`` it renders each route of the scenario (default: the shipped campus, 1.2 km in six
routes) into a visual memory folder of its own in the scenario's world (the world sim_camera makes for
it: same seed, every route's path), with the recorder's snapshot spacing (0.5 m, the places at their
nearest snapshot), and imports each as a memory (``memory import``: a snapshots and a places bag, no raw
bag; a closed-loop teaching also writes the raw bag, which nothing loads).  With ``--storage`` it
measures the memories there as they are (e.g. a ``scripts/run --teach-only`` storage).  Then:

* **disk**: each memory's bags (snapshots, places, raw where there is one) and the aligner's packs
  (made on the first load), per km of route;
* **planner**: the indexer's scan of the storage and the plan of each goal (Dijkstra over the places,
  :mod:`rosstuhl_nav.planner`), median of ``--repeats``;
* **aligner**: each goal's plan loaded by the image aligner as the node loads it (packs on, pictures,
  the memories' taus): the first load (packs made from the bags), then again (packs read), and the
  loaded plan's RAM (the aligner's arrays; the process' resident set before and after);

and prints the CPU it ran on, one line per goal and one JSON line of everything.
"""
import argparse
import json
import math
import os
import statistics
import sys
import tempfile
import time

import numpy as np

#: Goals on the campus (itineraries): the whole campus tour, corner to corner, dead end to dead end.
CAMPUS_GOALS = [None, ["S", "N"], ["W", "E"], ["G2", "D2"], ["N", "D2"], ["D1", "S"]]


def package_file(package, *parts):
    import rospkg
    return os.path.join(rospkg.RosPack().get_path(package), *parts)


def cpu_line():
    """The CPU model, its core count and the load average (what a figure here depends on)."""
    model = "unknown CPU"
    try:
        with open("/proc/cpuinfo") as f:
            model = next((ln.split(":", 1)[1].strip() for ln in f if ln.startswith("model name")), model)
    except OSError:
        pass
    load = ", ".join(f"{v:.1f}" for v in os.getloadavg())
    return f"{model}, {os.cpu_count()} cores, load average {load}"


def rss_bytes():
    with open("/proc/self/status") as f:
        return next(int(ln.split()[1]) * 1024 for ln in f if ln.startswith("VmRSS:"))


def session_of(scenario, route):
    return scenario.name if not route.name else f"{scenario.name}-{route.name}"


def route_poses(route, step=0.5):
    """(N, 3) poses every ``step`` m along a Polyline, its end included, and {index: place}."""
    s = np.append(np.arange(0.0, route.length, step), route.length)
    poses = np.array([route.at(float(v)) for v in s])
    places = {int(np.argmin(np.abs(s - at))): name for name, at in route.places}
    return poses, places


def render_storage(scenario, work):
    """Render every route of ``scenario`` into ``work`` and import each as a memory; returns the storage."""
    from rosstuhl_nav import visual_memory_folder as vmf
    from rosstuhl_nav.storage import Storage
    from rosstuhl_sim.render_memory import RenderOptions, render_memory
    from rosstuhl_sim.sim_demo import camera_params
    paths = [np.asarray(p, dtype=float) for p in camera_params(scenario)["paths"]]
    storage = Storage(os.path.join(work, "storage"))
    options = RenderOptions(seed=scenario.world_seed, camera_height=scenario.camera_height)
    for r in scenario.all_routes():
        poses, places = route_poses(r.route)
        folder = os.path.join(work, "folders", session_of(scenario, r))
        started = time.monotonic()
        render_memory(folder, poses, options, places=places, world_paths=paths, progress=False)
        vmf.import_memory(folder, storage, session_of(scenario, r), period=1.0)
        print(f"network_bench: rendered and imported {session_of(scenario, r)}: {len(poses)} snapshots, "
              f"{r.route.length:.0f} m, {time.monotonic() - started:.0f} s", flush=True)
    return storage


def disk_bytes(storage):
    """{folder: bytes} of the storage's bags and packs (snapshots/, places/, raw/; packs apart)."""
    out = {"snapshots": 0, "places": 0, "raw": 0, "packs": 0}
    for kind in ("snapshots", "places", "raw"):
        folder = os.path.join(storage.root, kind)
        for name in (os.listdir(folder) if os.path.isdir(folder) else []):
            key = "packs" if name.endswith(".pack") else kind
            out[key] += os.path.getsize(os.path.join(folder, name))
    return out


def plan_goal(storage, itinerary, repeats):
    """(plan, scan s, plan s median): the indexer's scan and the planner's plan of ``itinerary``."""
    from rosstuhl_nav import indexer, planner
    scans, plans = [], []
    for _ in range(repeats):
        t0 = time.perf_counter()
        memories = indexer.Indexer(storage).scan()[0]
        t1 = time.perf_counter()
        plan = planner.plan(planner.build_graph(memories), itinerary)
        plans.append(time.perf_counter() - t1)
        scans.append(t1 - t0)
    return plan, statistics.median(scans), statistics.median(plans)


def make_runner(storage, pipeline_file):
    """An image aligner runner as the node makes it (node defaults: packs, pictures, the memories' taus)."""
    from rosstuhl_nav import image_aligner, memory_tau
    from rosstuhl_nav.aligner_pictures import SnapshotPictures
    from rosstuhl_nav.preprocessing import make_preprocessor
    params = image_aligner.ImageAlignerNodeParams()
    pipeline, idf = memory_tau.read_pipeline_file(pipeline_file)
    preprocess = make_preprocessor(pipeline)
    core = image_aligner.ImageAligner(preprocess, idf=idf, default_half_window=params.half_window,
                                      global_index_above=params.global_index_above)
    return image_aligner.ImageAlignerRunner(
        core, storage, preprocess, publish_result=lambda *a: None, publish_layout=lambda layout: None,
        clock=time.monotonic, pictures=SnapshotPictures(params.picture_width), pipeline=pipeline,
        memory_taus=lambda names: memory_tau.memory_taus(storage, names, pipeline, idf),
        pack_pipeline=pipeline if params.packed else None)


def load_goal(runner, plan):
    """(load s, loaded bytes, RSS growth bytes, snapshots) of one plan loaded (and kept loaded)."""
    from rosstuhl_nav.image_aligner import MemoryRange
    ranges = [MemoryRange(s.memory, s.start, s.end, s.reverse) for s in plan.segments]
    experiences = [(i, MemoryRange(e.memory, e.start, e.end, e.reverse)) for i, e in plan.experiences]
    runner.load([], [])
    before = rss_bytes()
    t0 = time.perf_counter()
    reply = runner.load(ranges, plan.places, experiences)
    seconds = time.perf_counter() - t0
    if not reply.success:
        raise SystemExit(f"network_bench: the aligner refused the plan: {reply.message}")
    memory = runner.core.memory       # its arrays: the preprocessed snapshots and their stamps, flags, poses
    arrays = sum(int(a.nbytes) for a in (memory.images, memory.stamps, memory.reverse, memory.poses)
                 if isinstance(a, np.ndarray))
    pictures = runner.pictures._state[0] or []      # the front ends' picture of each snapshot
    return seconds, arrays, rss_bytes() - before, reply.size, sum(int(np.asarray(p).nbytes) for p in pictures)


def plan_length(scenario, plan):
    """[m] of a plan: each segment's length on its route (the places' arc lengths)."""
    from rosstuhl_sim.scenario_routes import route_of_step
    return sum(abs(s1 - s0) for _, s0, s1 in (route_of_step(scenario.all_routes(), s.from_place, s.to_place)
                                              for s in plan.segments))


def measure_goals(scenario, storage, pipeline_file, goals, repeats):
    runner = make_runner(storage, pipeline_file)
    rows = []
    for itinerary in goals:
        plan, scan_s, plan_s = plan_goal(storage, itinerary, repeats)
        km = plan_length(scenario, plan) / 1000.0
        first = load_goal(runner, plan)
        again = load_goal(runner, plan)
        rows.append(dict(goal=" ".join(itinerary), km=round(km, 3), segments=len(plan.segments),
                         memories=len({s.memory for s in plan.segments}), snapshots=first[3],
                         index_scan_ms=round(1e3 * scan_s, 2), plan_ms=round(1e3 * plan_s, 3),
                         load_first_s=round(first[0], 3), load_again_s=round(again[0], 3),
                         ram_arrays_mb=round(again[1] / 1e6, 2), ram_rss_first_mb=round(first[2] / 1e6, 1),
                         ram_rss_again_mb=round(again[2] / 1e6, 1), ram_pictures_mb=round(again[4] / 1e6, 1),
                         ram_arrays_mb_per_km=round(again[1] / 1e6 / km, 2) if km else None))
        print("network_bench: goal " + ", ".join(f"{k} {v}" for k, v in rows[-1].items()), flush=True)
    runner.load([], [])
    return rows


def main(argv):
    p = argparse.ArgumentParser(prog="network_bench", description=__doc__.split("\n")[0])
    p.add_argument("--scenario", default="campus", help="a shipped scenario name or a file (default: campus)")
    p.add_argument("--storage", default=None, help="measure this storage's memories (default: render them)")
    p.add_argument("--work", default=None, help="where to render (default: a temporary folder, removed after)")
    p.add_argument("--pipeline", default=None, help="pipeline YAML (default: rosstuhl_nav's pipeline_lbp.yaml)")
    p.add_argument("--repeats", type=int, default=20, help="planner timings per goal (median)")
    args = p.parse_args(argv)
    from rosstuhl_nav.storage import Storage
    from rosstuhl_sim.sim_scenario import load_scenario
    path = args.scenario if os.path.isfile(args.scenario) else \
        package_file("rosstuhl_sim", "config", "scenarios", args.scenario + ".yaml")
    scenario = load_scenario(path)
    pipeline = args.pipeline or package_file("rosstuhl_nav", "config", "pipeline_lbp.yaml")
    print(f"network_bench: {scenario.name}: {len(scenario.routes) + 1} routes, {scenario.length:.0f} m; "
          f"CPU: {cpu_line()}", flush=True)
    with tempfile.TemporaryDirectory(prefix="network_bench_") as tmp:
        storage = Storage(os.path.expanduser(args.storage)) if args.storage else \
            render_storage(scenario, args.work or tmp)
        goals = [g or list(scenario.itinerary) for g in (CAMPUS_GOALS if scenario.name == "campus" else [None])]
        rows = measure_goals(scenario, storage, pipeline, goals, max(1, args.repeats))
        disk = disk_bytes(storage)
    km = scenario.length / 1000.0
    memory_mb = (disk["snapshots"] + disk["places"]) / 1e6
    print(f"network_bench: disk {memory_mb:.1f} MB of memory bags for {km:.3f} km: {memory_mb / km:.1f} MB/km "
          f"(+ packs {disk['packs'] / 1e6 / km:.1f} MB/km, raw {disk['raw'] / 1e6 / km:.1f} MB/km)")
    print(json.dumps(dict(scenario=scenario.name, km=round(km, 3), cpu=cpu_line(),
                          disk_mb_per_km={k: round(v / 1e6 / km, 2) for k, v in disk.items()},
                          goals=rows, rendered=args.storage is None)))
    return 0 if all(math.isfinite(r["load_first_s"]) for r in rows) else 1


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
