"""``omnicam bench relocalize``: the coarse-to-fine global step against brute force, side by side, at scale.

Inputs are two visual memory folders rendered in the simulated world
(``rosrun rosstuhl_sim sim_memory render``, docs/performance.md gives the
commands): ``--memory``, the snapshots of a route network, and ``--queries``,
views rendered off the snapshots' poses (beside them, turned).  Both are run
through one pipeline (default ``config/relocalize_sad.yaml``: 144 x 36 grey
panoramas at 2.5 deg/px, SAD) with the calibration each folder holds.

The N snapshots: the first N rendered ones when the folder holds >= N; else
all M rendered ones followed by N - M derived ones, snapshot ``M + i`` made
from rendered neighbours ``j = i % (M - 1)`` and ``j + 1`` as
``clip(g * ((1 - t) P_j + t P_(j+1)) + noise)`` turned by a random whole
number of columns (t uniform in [0, 1], gain g uniform in [0.85, 1.15],
noise normal with sigma 2 grey levels, seeded): views between two rendered
poses, seen at another exposure and heading.  They make the search as large
as N and put look-alikes of every place in it.

For each N and each query both methods run on the same query one after the
other: brute force (``vca.localize`` on all N, ``--threads``) and the index
(:class:`omnicam.relocalize.GlobalIndex`, descriptor + top-k + exact VCA).
Times are per query, the median over the queries [ms], wall clock and the
process's CPU time over all its threads (on a shared machine the wall time
measures the neighbours too); the agreement is the fraction of queries
whose top-1 snapshot is the same.
"""
import json
import os
import time

import numpy as np

from omnicam import vca
from omnicam.errors import UserError
from omnicam.memory_folder import snapshot_files
from omnicam.process_files import load_pipeline, process_file
from omnicam.relocalize import GlobalIndex, IndexParams

__all__ = ["DEFAULT_PIPELINE", "cpu_model", "load_folder", "grow", "measure", "main"]

DEFAULT_PIPELINE = os.path.join(os.path.dirname(os.path.realpath(__file__)), "..", "..", "config",
                                "relocalize_sad.yaml")


def cpu_model():
    """The CPU's model name from /proc/cpuinfo ("unknown CPU" where it is not there)."""
    try:
        with open("/proc/cpuinfo") as f:
            names = [ln.split(":", 1)[1].strip() for ln in f if ln.startswith("model name")]
    except OSError:
        names = []
    return names[0] if names else "unknown CPU"


def load_folder(folder, pipeline_path):
    """(M, H, W) pipeline outputs of a memory folder's snapshots, with the folder's camera.yaml."""
    calib = os.path.join(folder, "camera.yaml")
    pipeline, model = load_pipeline(pipeline_path, calib if os.path.isfile(calib) else None)
    images = [process_file(pipeline, model, f) for f in snapshot_files(folder)]
    if len({i.shape for i in images}) != 1:
        raise UserError(f"{folder}: the snapshots give images of different sizes")
    return np.stack(images), pipeline.default_idf


def grow(rendered, n, seed=0):
    """N snapshots (n, H, W) uint8 from M rendered ones (see the module doc for the derived ones)."""
    m = rendered.shape[0]
    if n <= m:
        return rendered[:n]
    if m < 2:
        raise UserError("growing a memory needs at least 2 rendered snapshots")
    rng = np.random.default_rng(seed)
    out = np.empty((n,) + rendered.shape[1:], dtype=np.uint8)
    out[:m] = rendered
    chunk = 4096
    for s in range(m, n, chunk):
        i = np.arange(s, min(n, s + chunk)) - m
        j = i % (m - 1)
        t = rng.uniform(0.0, 1.0, (len(i), 1, 1))
        g = rng.uniform(0.85, 1.15, (len(i), 1, 1))
        mix = g * ((1 - t) * rendered[j] + t * rendered[j + 1]) + rng.normal(0.0, 2.0, (len(i),) + rendered.shape[1:])
        img = np.clip(np.rint(mix), 0, 255).astype(np.uint8)
        shifts = rng.integers(0, rendered.shape[2], len(i))
        for a, d in enumerate(shifts):
            out[s + a] = np.roll(img[a], d, axis=1)
    return out


def measure(memory, queries, idf, params, threads):
    """Side-by-side figures for one memory: dict of ms/query (median), agreement [%], build time."""
    t = time.perf_counter()
    index = GlobalIndex.build(memory, idf, params)
    build_s = time.perf_counter() - t
    wall, cpu, same = {"fast": [], "brute": []}, {"fast": [], "brute": []}, 0
    for q in queries:
        t, c = time.perf_counter(), time.process_time()
        D, _ = vca.localize(q, memory, idf, threads=threads)
        best = int(np.argmin(D))
        t1, c1 = time.perf_counter(), time.process_time()
        r = index.query(q, threads=threads)
        t2, c2 = time.perf_counter(), time.process_time()
        wall["brute"].append(t1 - t)
        wall["fast"].append(t2 - t1)
        cpu["brute"].append(c1 - c)
        cpu["fast"].append(c2 - c1)
        same += r.index == best
    med = {f"{k}_{w}": 1e3 * float(np.median(v[w])) for k, v in (("wall", wall), ("cpu", cpu)) for w in v}
    return {"snapshots": int(memory.shape[0]), "ms_per_query": med["wall_fast"], "brute_force_ms": med["wall_brute"],
            "cpu_ms_per_query": med["cpu_fast"], "brute_force_cpu_ms": med["cpu_brute"],
            "agreement_percent": 100.0 * same / len(queries), "queries": len(queries), "build_s": build_s,
            "descriptor_floats": int(index.desc.shape[1])}


def main(args):
    """Run ``omnicam bench relocalize`` with parsed ``args``; prints one line per N (or JSON)."""
    rendered, idf = load_folder(args.memory, args.pipeline)
    queries, _ = load_folder(args.queries, args.pipeline)
    queries = queries[:args.max_queries] if args.max_queries else queries
    if queries.shape[1:] != rendered.shape[1:]:
        raise UserError(f"queries give {queries.shape[1:]} images, the memory {rendered.shape[1:]}")
    if rendered.dtype != np.uint8:
        raise UserError(f"the benchmark needs uint8 pipeline outputs, got {rendered.dtype}")
    idf = args.idf or idf
    params = IndexParams(k=args.k).check()
    print(f"relocalization benchmark: {cpu_model()}, {os.cpu_count()} cores, VCA threads {args.threads}, "
          f"SIMD {vca.simd_level()}; {rendered.shape[0]} rendered snapshots {rendered.shape[2]}x{rendered.shape[1]}, "
          f"{len(queries)} rendered queries, idf {idf}, k {params.k}, "
          f"descriptor {params.bands} bands x {params.harmonics} harmonics", flush=True)
    out = []
    for n in args.snapshots:
        fig = measure(grow(rendered, n, args.seed), queries, idf, params, args.threads)
        out.append(fig)
        if not args.json:
            print(f"relocalize N={n}: {fig['ms_per_query']:.2f} ms/query (brute force {fig['brute_force_ms']:.1f} ms), "
                  f"top-1 agreement {fig['agreement_percent']:.1f} %; CPU {fig['cpu_ms_per_query']:.2f} ms/query "
                  f"(brute force {fig['brute_force_cpu_ms']:.1f} ms) over {fig['queries']} queries", flush=True)
    if args.json:
        print(json.dumps({"cpu": cpu_model(), "results": out}))
    return out
