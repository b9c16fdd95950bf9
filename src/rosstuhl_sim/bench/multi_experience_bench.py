#!/usr/bin/env python3
"""Multi-experience memories offline: a day and a dusk teaching of a scenario's route, views rendered at dusk.

Renders the scenario's route in its world (the world sim_camera makes for it: same seed, same paths)
under a repeat appearance, beside and yawed from the route as a repeat starts, and compares every view
with the whole memory through the image aligner (the navigation pipeline, each teaching's own tau) for
three plans over the same storage:

  day only          the first teaching's memory
  dusk only         the other experience's memory as the plan
  day + dusk        the planner's plan over both, with its experiences (docs/navigation.md,
                    "Multi-experience memories")

Per view, judged from ground truth (the route distance of the view against each plan snapshot's
odometry travel, scaled to the route's length): top-1 correct (the best snapshot within 0.5 m), the
IDF margin (best IDF over 1.5 m away / best IDF within 0.5 m: above 1 the right place wins, by that
factor), and the best correct IDF over its teaching's own tau (the localizer's test; 1 = at tau).

    /work/wt/simrun python3 src/rosstuhl_sim/bench/multi_experience_bench.py \\
        --storage ~/.ros/rosstuhl_demo/night-KEY/storage --day SESSION --dusk SESSION \\
        --appearance '{sky: sunset, sky_yaw_deg: 15, gain: 0.5, gamma: 1.3, noise_sigma: 4.0, seed: 5}'

The sessions are those of ``teach.json`` (``session`` and ``experiences[0].session``) of a
``scripts/run --experience ...`` run.
"""
import argparse
import json
import math
import os
import sys

import numpy as np
import yaml


def package_file(package, *parts):
    import rospkg
    return os.path.join(rospkg.RosPack().get_path(package), *parts)


def render_views(scenario, appearance, offset, yaw_deg, step):
    """[(route distance [m], BGR image)] along the scenario's route, ``offset`` m to the left, yawed."""
    from omnicam.models import load_calibration
    from rosstuhl_sim import sim_render, sim_world
    from rosstuhl_sim.sim_camera import parse_appearance
    from rosstuhl_sim.sim_demo import camera_params
    params = camera_params(scenario)
    world = sim_world.SimWorld.generate(seed=params["world_seed"],
                                        paths=[np.asarray(p, dtype=float).reshape(-1, 2) for p in params["paths"]])
    calibration = scenario.calibration if os.path.isabs(scenario.calibration) else \
        package_file("rosstuhl_sim", "config", scenario.calibration)
    look = parse_appearance(appearance, sim_render.Appearance, source="--appearance")
    renderer = sim_render.OmniRenderer(world, load_calibration(calibration), camera_height=scenario.camera_height,
                                       appearance=look)
    views = []
    for s in np.arange(step / 2, scenario.route.length, step):
        x, y, yaw = scenario.route.at(float(s))
        x, y = x - offset * math.sin(yaw), y + offset * math.cos(yaw)
        views.append((float(s), renderer.render(x, y, yaw + math.radians(yaw_deg), float(s))))
    return views


def plan_for(storage, names, itinerary):
    """(ranges, places, experiences) of the planner's plan over the memories ``names`` only."""
    from rosstuhl_nav import indexer, planner
    from rosstuhl_nav.image_aligner import MemoryRange
    memories = [m for m in indexer.Indexer(storage).scan()[0] if m.name in names]
    p = planner.plan(planner.build_graph(memories), itinerary)
    rng = lambda s: MemoryRange(s.memory, s.start, s.end, s.reverse)   # noqa: E731
    return [rng(s) for s in p.segments], p.places, [(i, rng(e)) for i, e in p.experiences]


def measure(storage, pipeline_file, names, itinerary, views, info, length):
    """The per-view figures of one plan (see the module's docstring)."""
    from rosstuhl_nav import image_aligner, memory_tau
    from rosstuhl_nav.preprocessing import make_preprocessor
    from rosstuhl_sim.sim_demo import PlanTeachings
    from omnicam.image_msg import to_image_msg
    pipeline, idf = memory_tau.read_pipeline_file(pipeline_file)
    preprocess = make_preprocessor(pipeline)
    results, layouts = [], []
    runner = image_aligner.ImageAlignerRunner(
        image_aligner.ImageAligner(preprocess, idf=idf, off_route=False), storage, preprocess,
        publish_result=lambda header, out, *stages: results.append(out), publish_layout=layouts.append,
        clock=lambda: 1, release=lambda: None,
        memory_taus=lambda m: memory_tau.memory_taus(storage, m, pipeline, idf))
    ranges, places, experiences = plan_for(storage, names, itinerary)
    reply = runner.load(ranges, places, experiences)
    if not reply.success:
        raise SystemExit(f"multi_experience_bench: cannot load {names}: {reply.message}")
    layout = layouts[-1]
    travel = np.asarray(layout.travel)
    along = travel * length / travel[-1]   # odometry travel scaled to the route's length (wheel-odometry scale)
    teachings = PlanTeachings(list(layout.segment_starts), [r.memory for r in layout.ranges], list(layout.segment_taus),
                              [r.memory for r in layout.experiences], list(layout.experience_taus))
    runner.window(0, -1)
    runner.on_info(0, info)
    rows = []
    for s, image in views:
        runner.on_image(to_image_msg(image, encoding="bgr8"))
        idx, _, idfs, _, _, _, numbers = results[-1]
        near, far = np.abs(along[idx] - s) <= 0.5, np.abs(along[idx] - s) > 1.5
        if not near.any():
            continue
        good = int(np.flatnonzero(near)[np.argmin(idfs[near])])
        memory, tau = teachings.of(int(idx[good]), int(numbers[good]))
        rows.append(dict(correct=bool(near[int(np.argmin(idfs))]), margin=float(idfs[far].min() / idfs[good]),
                         over_tau=float(idfs[good] / tau), memory=memory))
    return rows, [r.memory for r in ranges]


def summary(name, rows, plan_memories, labels):
    margin = np.array([r["margin"] for r in rows])
    over = np.array([r["over_tau"] for r in rows])
    shares = {labels.get(m, m): round(float(np.mean([r["memory"] == m for r in rows])), 3)
              for m in sorted({r["memory"] for r in rows})}
    return dict(plan=name, plan_segments=[labels.get(m, m) for m in plan_memories], views=len(rows),
                top1_correct=round(float(np.mean([r["correct"] for r in rows])), 3),
                margin_median=round(float(np.median(margin)), 3), margin_p5=round(float(np.percentile(margin, 5)), 3),
                margin_min=round(float(margin.min()), 3),
                idf_over_tau_median=round(float(np.median(over)), 3),
                idf_over_tau_p95=round(float(np.percentile(over, 95)), 3), steered_by=shares)


def main(argv):
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("--storage", required=True)
    p.add_argument("--day", required=True, help="the first teaching's session")
    p.add_argument("--dusk", required=True, help="the other experience's session")
    p.add_argument("--scenario", default="night")
    p.add_argument("--appearance", required=True, help="the views' appearance, a YAML mapping")
    p.add_argument("--offset", type=float, default=0.2, help="[m] to the left of the route")
    p.add_argument("--yaw", type=float, default=5.0, help="[deg] added to the route's heading")
    p.add_argument("--step", type=float, default=0.5, help="[m] between views")
    p.add_argument("--pipeline", default=None, help="pipeline YAML (default: rosstuhl_nav's pipeline_lbp.yaml)")
    args = p.parse_args(argv)
    from rosstuhl_nav.image_aligner import read_snapshots
    from rosstuhl_nav.storage import Storage
    from rosstuhl_sim.sim_scenario import load_scenario
    scenario = load_scenario(package_file("rosstuhl_sim", "config", "scenarios", args.scenario + ".yaml"))
    storage = Storage(os.path.expanduser(args.storage))
    info = read_snapshots(storage.bag_path("snapshots", args.day))[0][2]
    views = render_views(scenario, yaml.safe_load(args.appearance), args.offset, args.yaw, args.step)
    pipeline = args.pipeline or package_file("rosstuhl_nav", "config", "pipeline_lbp.yaml")
    print(json.dumps(dict(scenario=scenario.name, appearance=args.appearance, offset_m=args.offset,
                          yaw_deg=args.yaw, views=len(views))))
    for name, names in (("day only", {args.day}), ("dusk only", {args.dusk}), ("day + dusk", {args.day, args.dusk})):
        rows, plan_memories = measure(storage, pipeline, names, list(scenario.itinerary), views, info,
                                      scenario.route.length)
        print(json.dumps(summary(name, rows, plan_memories, {args.day: "day", args.dusk: "dusk"})))
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
