#!/usr/bin/env python3
"""Speed of the evaluation toolbox (docs/performance.md, "Evaluation toolbox").

    bench/evaluation_bench.py [--quick] [--calib CAMERA.yaml]

1. D and S of two memories of 1444 x 1437 panoramas of 144 x 36 (the
   Steglitz memories' size), SAD on uint8 and PLD on LBP labels, all cores,
   with omnicam.vca.localize_matrix;
2. the straightforward numpy VCA (np.roll over every shift) on a subset of
   the same data, and the ratio;
3. a whole 5.6 sweep (370 configurations of `omnicam evaluate grid`) for
   one such memory pair: every configuration's image shape and IDF from one
   unwrapped image of CAMERA (default: omnicam's zhang_table_5_3.yaml; docs/performance.md's
   figures used rosstuhl_sim's config/sim_fisheye.yaml), the VCA
   time of each distinct (shape, dtype, IDF) measured on 16 current views
   x 1444 snapshots and scaled to 1437 views; the pipelines' time per image
   measured on one image per configuration.

    bench/evaluation_bench.py --kernels

times each kind of cell of the grid (42 x 144) three ways in one run: the
generic kernels, the SIMD ones (view by view) and localize_matrix with
its exact reductions.

    bench/evaluation_bench.py --sweep K [--sample] [--calib CAMERA.yaml] [--threads 2] [--keep DIR]

runs the whole grid (--sample: the first configuration of each family)
for real with ``omnicam.evaluation.experiment.run`` (the stage cache, the
reduced kernels) on a memory of 1444 synthetic camera
images of CAMERA (default rosstuhl_sim's sim_fisheye.yaml when it is
there) against K current views, and extrapolates each cell's process
CPU time to 1437 views (sweep()).  It prints the CPU model, the load and
the time per family.
"""
import argparse
import os
import shutil
import sys
import tempfile
import time

import cv2
import yaml

import numpy as np

from omnicam import lbp, models, vca
from omnicam.evaluation import experiment, grid
from omnicam.evaluation.results import Result
from omnicam.pipeline import Pipeline
from omnicam.relocalize_bench import cpu_model

HERE = os.path.dirname(os.path.abspath(__file__))


def smooth(rng, n, h, w):
    base = rng.integers(0, 256, (n, h, w)).astype(np.float32)
    base = (base + np.roll(base, 1, 2) + np.roll(base, 1, 1)) / 3
    return base.astype(np.uint8)


def numpy_localize(q, memory, idf):
    """The straightforward VCA: every shift by np.roll, whole memory at once."""
    q = q.astype(np.float32) if idf != "pld" else q
    m = memory.astype(np.float32) if idf != "pld" else memory
    best = np.full(len(memory), np.inf)
    arg = np.zeros(len(memory), np.int64)
    for s in range(q.shape[1]):
        r = np.roll(m, -s, axis=2)
        d = (np.mean(np.abs(q - r), axis=(1, 2)) if idf == "sad" else 100.0 * np.mean(q != r, axis=(1, 2)))
        better = d < best
        best[better], arg[better] = d[better], s
    return best, arg


SIM_FISHEYE = os.path.join(HERE, "..", "..", "rosstuhl_sim", "config", "sim_fisheye.yaml")


def camera_memory(folder, rng, n, model):
    """n synthetic colour camera images (smooth blobs and fine noise, JPEG) of `model`'s size, with camera.yaml."""
    os.makedirs(folder)
    for i in range(n):
        coarse = rng.integers(0, 256, (24, 24, 3)).astype(np.uint8)
        img = cv2.resize(coarse, (model.width, model.height), interpolation=cv2.INTER_CUBIC)
        img = np.clip(img + rng.normal(0, 12, img.shape), 0, 255).astype(np.uint8)
        cv2.imwrite(os.path.join(folder, f"{i:06d}.jpg"), img, [cv2.IMWRITE_JPEG_QUALITY, 90])


def family(name):
    """Configurations of one cost: Sobel by ksize, LBP with 9 points and PCHL by LBP type, the rest by element."""
    head, res = name.split("@")
    parts = head.split("-")
    if parts[0] == "LBP":
        return f"LBP-{parts[1]}-P9@{res}" if parts[2] == "P9" else f"LBP-P2..8@{res}"
    if parts[0] == "PCHL":
        return f"PCHL-{parts[3]}@{res}"
    if parts[0] == "Sobel" or parts[0] == "raw":
        return name
    return parts[0].rstrip("0123456789") + "@" + res


def sweep_sample(work, calib, views, sample):
    """Write the experiment (the whole grid, or its first configuration of each family); (path, family counts)."""
    configs, counts = grid.grid(), {}
    for c in configs:
        counts[family(c["name"])] = counts.get(family(c["name"]), 0) + 1
    if sample:
        seen = set()
        configs = [c for c in configs if family(c["name"]) not in seen and not seen.add(family(c["name"]))]
    with open(os.path.join(work, "grid.yaml"), "w") as f:
        yaml.safe_dump(configs, f)
    spec = dict(name="sweep", configurations="grid.yaml",
                pairs=[dict(name="p", memory="mem", current="cur", calibration=os.path.abspath(calib),
                            ground_truth={"keys": [[0, 0], [views - 1, 1443]]})])
    with open(os.path.join(work, "sweep.yaml"), "w") as f:
        yaml.safe_dump(spec, f)
    return os.path.join(work, "sweep.yaml"), (counts if sample else {family(c["name"]): 1 for c in configs})


def sweep(views, calib, threads, keep, sample):
    """The grid (or a sample, one per family) run for real on 1444 x `views` images, extrapolated to 1444 x 1437.

    From each cell's process CPU time: the VCA's grows with the views and spreads over `threads` cores,
    the pipelines' grows with the images and runs on one core; a family's sample cell counts for all of it
    (the first one of each resolution pays the shared Unwrap once).
    """
    model = models.load_calibration(calib)
    work = keep or tempfile.mkdtemp(prefix="sweep-")
    rng = np.random.default_rng(0)
    for sub, n in (("mem", 1444), ("cur", views)):
        if not os.path.isdir(os.path.join(work, sub)):
            camera_memory(os.path.join(work, sub), rng, n, model)
    path, counts = sweep_sample(work, calib, views, sample)
    out = os.path.join(work, "sweep.h5")
    for stale in (out, out + ".partial"):
        shutil.rmtree(stale, ignore_errors=True) if os.path.isdir(stale) else (
            os.remove(stale) if os.path.exists(stale) else None)
    t, c = time.perf_counter(), time.process_time()
    experiment.run(path, out, threads=threads)
    wall, cpu = time.perf_counter() - t, time.process_time() - c
    scale_v, scale_p = 1437 / views, (1444 + 1437) / (1444 + views)
    print(f"| family | configurations | CPU s per cell, VCA ({views} views) | pipelines | "
          f"extrapolated wall min, 1444 x 1437, {threads} idle cores |")
    print("|---|---|---|---|---|")
    total = 0.0
    with Result(out) as res:
        for name in res.configurations:
            a, fam = res.cell_attrs(name, "p"), family(name)
            n = counts[fam]
            est = n * a["cpu_seconds_vca"] * scale_v / threads + a["cpu_seconds_pipeline"] * scale_p * \
                (1 if fam.startswith("raw") else n)
            total += est
            print(f"| {fam} | {n} | {a['cpu_seconds_vca']:.2f} | {a['cpu_seconds_pipeline']:.2f} | {est / 60:.1f} |")
    print(f"{len(res.configurations)} cells of 1444 x {views}: wall {wall:.0f} s, process CPU {cpu:.0f} s, "
          f"{threads} VCA threads, load average {os.getloadavg()[0]:.1f}; the whole grid extrapolated to "
          f"1444 x 1437 on {threads} idle cores: {total / 3600:.2f} h")
    if not keep:
        shutil.rmtree(work)
    return total / 3600


def kernel_classes():
    """(label, memory, current, idf) on 300 snapshots and 4 views of each kind of cell of the grid (42 x 144)."""
    rng = np.random.default_rng(2)
    blur = [cv2.GaussianBlur(rng.integers(0, 256, (42, 144)).astype(np.uint8), (0, 0), 1.2) for _ in range(304)]
    lbp8 = np.stack([lbp.lbp(b, 8, 1.0, "default") for b in blur])
    lbp9 = np.stack([lbp.lbp(b, 9, 1.0, "default") for b in blur])
    lbp9ri = np.stack([lbp.lbp(b, 9, 1.0, "ri") for b in blur])
    nk = np.stack([Pipeline.from_list([{"LocalZeroMean": {"k": 3}}], "panorama").apply(b, None)[0] for b in blur])
    sobel = np.stack([Pipeline.from_list([{"Sobel": {"ksize": 3}}], "panorama").apply(b, None)[0] for b in blur])
    pchl = Pipeline.from_list([{"LBP": {"points": 8, "radius": 1.0}}, {"PCHL": {"n": 1, "s": 3}}], "panorama")
    hist = np.stack([pchl.apply(b, None)[0] for b in blur])
    out = []
    for label, a, idf in (("uint8 SAD", np.stack(blur), "sad"), ("uint8 SSD", np.stack(blur), "ssd"),
                          ("LBP P8 uint8 PLD", lbp8, "pld"), ("LBP P9 uint16 PLD", lbp9, "pld"),
                          ("LBP-RI P9 uint16 PLD", lbp9ri, "pld"), ("N3 float32 SAD", nk, "sad"),
                          ("Sobel k3 float32 SAD", sobel, "sad"), ("PCHL s3 256 x 144 float32 SAD", hist, "sad")):
        out.append((label, a[:300], a[300:], idf))
    return out


def kernels_side_by_side():
    """Process CPU s per 1444 x 1437 cell on one thread: the generic kernels view by view (scalar), the best
    SIMD path view by view (what localize does), and localize_matrix (exact reductions on top: their cost,
    once per cell, scaled by the images, the rest by the views); one run."""
    print("| cell (42 x 144) | scalar, per view | SIMD, per view | localize_matrix | ratio scalar / matrix |")
    print("|---|---|---|---|---|")
    start = vca.simd_level()
    for label, m, c, idf in kernel_classes():
        times, views = [], 1444 * 1437 / len(c) / len(m)
        for level, matrix in (("scalar", False), (start, False), (start, True)):
            vca.set_simd_level(level)
            t = time.process_time()
            if matrix:
                vca.localize_matrix(m, c, idf, threads=1)
            else:
                for j in range(len(c)):
                    vca.localize(c[j], m, idf, threads=1)
            times.append((time.process_time() - t) * views)
        vca.set_simd_level(start)
        t = time.process_time()
        vca.exact_reduction(*(vca._as_kernel_array(a, idf, "x") for a in (m, c)), idf)
        once = time.process_time() - t
        times[2] += once * ((1444 + 1437) / (len(m) + len(c)) - views)
        print(f"| {label} | {times[0]:.0f} | {times[1]:.0f} | {times[2]:.0f} | {times[0] / times[2]:.1f}x |",
              flush=True)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="144 x 143 instead of 1444 x 1437")
    ap.add_argument("--calib", default=None, help="camera calibration (default: zhang_table_5_3.yaml; "
                    "--sweep: rosstuhl_sim's sim_fisheye.yaml)")
    ap.add_argument("--sweep", type=int, metavar="K", help="run the whole grid on 1444 x K images and extrapolate")
    ap.add_argument("--threads", type=int, default=2, help="VCA threads for --sweep")
    ap.add_argument("--keep", help="--sweep: keep (and reuse) the images in this folder")
    ap.add_argument("--sample", action="store_true", help="--sweep: one configuration of each family")
    ap.add_argument("--kernels", action="store_true", help="the grid's kinds of cell: scalar, SIMD, reduced")
    args = ap.parse_args(argv)
    print(f"CPU: {cpu_model()}, cores: {os.cpu_count()}, SIMD: {vca.simd_level()}, "
          f"load average: {os.getloadavg()[0]:.1f}")
    if args.kernels:
        kernels_side_by_side()
        return 0
    if args.sweep:
        calib = args.calib or (SIM_FISHEYE if os.path.isfile(SIM_FISHEYE) else
                               os.path.join(HERE, "..", "config", "zhang_table_5_3.yaml"))
        sweep(args.sweep, calib, args.threads, args.keep, args.sample)
        return 0
    args.calib = args.calib or os.path.join(HERE, "..", "config", "zhang_table_5_3.yaml")
    m_n, c_n = (144, 143) if args.quick else (1444, 1437)
    rng = np.random.default_rng(0)
    mem, cur = smooth(rng, m_n, 36, 144), smooth(rng, c_n, 36, 144)
    lm = np.stack([lbp.lbp(i, 8, 1.0, "default") for i in mem])
    lc = np.stack([lbp.lbp(i, 8, 1.0, "default") for i in cur])
    per_query = {}
    for name, a, b, idf in (("SAD uint8", mem, cur, "sad"), ("PLD LBP P8 R1", lm, lc, "pld")):
        t = time.perf_counter()
        D, S = vca.localize_matrix(a, b, idf, threads=0)
        dt = time.perf_counter() - t
        per_query[idf] = dt / c_n
        k = 3
        t = time.perf_counter()
        for j in range(k):
            Dn, Sn = numpy_localize(b[j], a, idf)
            assert np.allclose(Dn, D[:, j], atol=1e-3), "numpy and omnicam disagree"
        dn = (time.perf_counter() - t) / k
        print(f"{name}: D, S of {m_n} x {c_n} at 144 x 36, all cores: {dt:.2f} s "
              f"({dt / c_n * 1e3:.2f} ms per view); numpy np.roll VCA: {dn * 1e3:.0f} ms per view "
              f"({k} views) -> {dn / (dt / c_n):.0f}x")
    # The 5.6 sweep.
    model = models.load_calibration(args.calib)
    img = np.random.default_rng(1).integers(0, 256, (model.height, model.width, 3)).astype(np.uint8)
    classes, pipe_s = {}, 0.0
    for c in grid.grid():
        p = Pipeline.from_list(c["pipeline"])
        t = time.perf_counter()
        out, _ = p.apply(img, model)
        pipe_s += time.perf_counter() - t
        key = (out.shape, out.dtype.str, c["idf"])
        classes[key] = classes.get(key, 0) + 1
    total = 0.0
    q = 16
    for (shape, dt_, idf), count in sorted(classes.items(), key=lambda kv: -kv[1]):
        dtype = np.dtype(dt_)
        hi = 256 if dtype == np.uint8 else 512
        a = rng.integers(0, hi, (m_n, *shape)).astype(dtype)
        b = rng.integers(0, hi, (q, *shape)).astype(dtype)
        t = time.perf_counter()
        vca.localize_matrix(a, b, idf, threads=0)
        cell = (time.perf_counter() - t) / q * c_n
        total += cell * count
    images = m_n + c_n
    print(f"5.6 sweep, {sum(classes.values())} configurations ({len(classes)} distinct shape/dtype/IDF), one pair "
          f"{m_n} x {c_n} of {args.calib.split('/')[-1]} images: VCA {total / 60:.1f} min + pipelines "
          f"{pipe_s / len(grid.grid()) * 1e3:.1f} ms per image per configuration = "
          f"{pipe_s * images / 60:.1f} min -> {(total + pipe_s * images) / 3600:.2f} h (extrapolated)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
