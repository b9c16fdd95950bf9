"""Experiments: VCA configurations x memory pairs declared in one YAML, results D and S in HDF5 (5.1, 5.4).

YAML (relative paths are relative to the YAML file)::

    name: garden                      # required
    configurations:                   # a list, or the path of a YAML file holding one (e.g. the 5.6 grid)
      - name: raw-sad                 # optional; default "c<index>"
        pipeline: [{Unwrap: null}, {LowResolution: {azimuth_resolution: 2.5, elevation_resolution: 2.5}}]
        idf: sad                      # optional: pld after LBP, else sad
        current_pipeline: [...]       # optional r' for the current views (knowledge transfer, 4.5.2)
    pairs:
      - name: overcast-vs-sunny       # optional; default "p<index>"
        memory: memories/overcast     # a visual memory folder (docs/navigation.md)
        current: memories/sunny
        calibration: cam.yaml         # optional: default memory/camera.yaml; none = images are panoramas
        current_calibration: cam2.yaml  # optional: default current/camera.yaml, else `calibration`
        ground_truth: {positions: odometry}   # see omnicam.evaluation.memories
    epsilons: [0, 1, 2, 3, 4, 5]      # optional, for the analysis
    tvcc: {epsilon: 0, stages: 5}     # optional

Unknown keys anywhere are errors naming the key.  Running it (:func:`run`)
computes every (configuration, pair) cell with :func:`omnicam.vca.localize_matrix`:

* cells finished earlier are never recomputed: each one is kept in
  ``RESULT.h5.partial/<cell>.h5``, written to a temporary name and renamed,
  so a killed run loses at most the cell in progress and resumes;
* when all cells are in, ``RESULT.h5`` is assembled under a temporary name
  with the ``complete`` attribute written last and renamed into place; a
  file without ``complete`` is never presented as a result;
* cells run in this process (one at a time, each on every core) or, with
  ``scheduler="tcp://HOST:PORT"``, on a Dask cluster: each task uses
  ``cores / worker threads`` VCA threads so no machine is oversubscribed;
  the workers must see the memory folders at the same paths.

HDF5 layout (format ``rosstuhl-evaluation``, version 1)::

    /                     attrs: format, format_version, name, experiment_yaml, experiment_digest,
                                 omnicam_version, created_utc, complete (last)
    /configurations/<c>   attrs: pipeline (YAML), current_pipeline (YAML), idf
    /pairs/<p>            attrs: memory, current (absolute folders), memory_digest, current_digest (sha256),
                                 calibration, current_calibration ("" = none), ground_truth (YAML)
                          datasets: g (|C|,) int64, memory_files, current_files (names)
    /cells/<c>/<p>        datasets: D (|M|, |C|) float64, S (|M|, |C|) int32
                          attrs: image_shape (H, W), seconds_pipeline, seconds_vca (wall), cpu_seconds_pipeline,
                                 cpu_seconds_vca (process CPU), threads, host, finished_utc
"""

import datetime
import hashlib
import json
import os
import re
import socket
import sys
import time

import numpy as np
import yaml

from omnicam import models, vca
from omnicam.errors import UserError
from omnicam.evaluation.memories import Memory, ground_truth
from omnicam.evaluation.stages import StageCache
from omnicam.models import CalibrationError
from omnicam.pipeline import Pipeline, PipelineError

__all__ = ["FORMAT", "FORMAT_VERSION", "Experiment", "Configuration", "Pair", "run", "load_experiment",
           "panoramas", "pipeline_for", "project_version"]

FORMAT = "rosstuhl-evaluation"
FORMAT_VERSION = 1
_TOP_KEYS = {"name", "configurations", "pairs", "epsilons", "tvcc"}
_CONFIG_KEYS = {"name", "pipeline", "idf", "current_pipeline"}
_PAIR_KEYS = {"name", "memory", "current", "calibration", "current_calibration", "ground_truth"}
_TVCC_KEYS = {"epsilon", "stages"}
_NAME = re.compile(r"^[A-Za-z0-9_.+@-]+$")


def project_version():
    """omnicam's version from its package.xml (and the git commit when the source is a checkout)."""
    here = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
    version = "unknown"
    try:
        with open(os.path.join(here, "..", "..", "package.xml")) as f:
            m = re.search(r"<version>([^<]+)</version>", f.read())
            version = m.group(1) if m else version
    except OSError:
        pass
    try:
        import subprocess
        commit = subprocess.run(["git", "-C", here, "rev-parse", "--short", "HEAD"],
                                capture_output=True, text=True, timeout=5).stdout.strip()
        if commit:
            version += f"+g{commit}"
    except (OSError, subprocess.SubprocessError):
        pass
    return version


def _now():
    return datetime.datetime.now(datetime.timezone.utc).strftime("%Y-%m-%dT%H:%M:%SZ")


def _dump(obj):
    return yaml.safe_dump(obj, default_flow_style=True, sort_keys=True, width=1 << 16).strip()


def _check_keys(d, allowed, where):
    if not isinstance(d, dict):
        raise UserError(f"{where}: expected a mapping, got {type(d).__name__}")
    unknown = sorted(set(d) - allowed)
    if unknown:
        raise UserError(f"{where}: unknown key(s) {', '.join(map(str, unknown))} (known: {', '.join(sorted(allowed))})")


def _load_yaml(path, what):
    if not os.path.isfile(path):
        raise UserError(f"{path}: no such {what} file")
    try:
        with open(path) as f:
            return yaml.safe_load(f)
    except (OSError, UnicodeDecodeError, yaml.YAMLError) as e:
        raise UserError(f"{path}: not valid YAML ({str(e).splitlines()[0]})") from None


class Configuration:
    """One VCA configuration: pipeline r (and r' for the current views) and IDF."""

    def __init__(self, name, pipeline, idf=None, current_pipeline=None, where="configuration"):
        self.name = name
        self.pipeline_list = pipeline
        self.current_pipeline_list = current_pipeline
        try:
            # The pairs say what the input is (calibration or panoramas); checked per pair in Experiment.
            self.pipeline = Pipeline.from_list(pipeline, "any")
            self.current_pipeline = (Pipeline.from_list(current_pipeline, "any") if current_pipeline is not None
                                     else None)
        except PipelineError as e:
            raise UserError(f"{where}: {e}") from None
        default = self.pipeline.default_idf
        if idf is not None and idf not in vca.IDFS:
            raise UserError(f"{where}.idf: unknown IDF {idf!r} (expected one of {', '.join(vca.IDFS)})")
        self.idf = idf or default

    def as_dict(self):
        d = {"name": self.name, "pipeline": self.pipeline_list, "idf": self.idf}
        if self.current_pipeline_list is not None:
            d["current_pipeline"] = self.current_pipeline_list
        return d


class Pair:
    """A memory M, current views C, their calibrations and the ground truth spec."""

    def __init__(self, name, memory, current, calibration, current_calibration, ground_truth_spec):
        self.name = name
        self.memory = memory
        self.current = current
        self.calibration = calibration
        self.current_calibration = current_calibration
        self.ground_truth_spec = ground_truth_spec
        self.g = None


class Experiment:
    """A parsed, checked experiment YAML (see the module docstring)."""

    def __init__(self, path):
        self.path = os.path.abspath(path)
        base = os.path.dirname(self.path)
        data = _load_yaml(self.path, "experiment")
        where = self.path
        _check_keys(data, _TOP_KEYS, where)
        for key in ("name", "configurations", "pairs"):
            if key not in data:
                raise UserError(f"{where}: missing key {key!r}")
        self.name = str(data["name"])
        with open(self.path) as f:
            self.text = f.read()
        configs = data["configurations"]
        cwhere = f"{where}: configurations"
        if isinstance(configs, str):
            cpath = configs if os.path.isabs(configs) else os.path.join(base, configs)
            configs = _load_yaml(cpath, "configurations")
            cwhere = f"{cpath}"
            if isinstance(configs, dict) and set(configs) == {"configurations"}:
                configs = configs["configurations"]
        if not isinstance(configs, list) or not configs:
            raise UserError(f"{cwhere}: expected a non-empty list of configurations")
        self.configurations = []
        for i, c in enumerate(configs):
            w = f"{cwhere}[{i}]"
            _check_keys(c, _CONFIG_KEYS, w)
            if "pipeline" not in c:
                raise UserError(f"{w}: missing key 'pipeline'")
            p = c["pipeline"]
            if isinstance(p, str):
                p = _load_yaml(p if os.path.isabs(p) else os.path.join(base, p), "pipeline")
            self.configurations.append(Configuration(self._name(c.get("name"), f"c{i}", w), p, c.get("idf"),
                                                     c.get("current_pipeline"), w))
        self._unique([c.name for c in self.configurations], cwhere)
        pairs = data["pairs"]
        if not isinstance(pairs, list) or not pairs:
            raise UserError(f"{where}: pairs: expected a non-empty list")
        self.pairs = []
        for i, p in enumerate(pairs):
            w = f"{where}: pairs[{i}]"
            _check_keys(p, _PAIR_KEYS, w)
            for key in ("memory", "current", "ground_truth"):
                if key not in p:
                    raise UserError(f"{w}: missing key {key!r}")
            mem = Memory(self._path(base, p["memory"]))
            cur = Memory(self._path(base, p["current"]))
            calib = self._path(base, p["calibration"]) if p.get("calibration") else mem.calibration
            ccalib = (self._path(base, p["current_calibration"]) if p.get("current_calibration")
                      else cur.calibration or calib)
            for c in (calib, ccalib):
                if c:
                    self._calibration(c)
            pair = Pair(self._name(p.get("name"), f"p{i}", w), mem, cur, calib, ccalib, p["ground_truth"])
            pair.g = ground_truth(p["ground_truth"], mem, cur, base, f"{w}.ground_truth")
            self.pairs.append(pair)
        self._unique([p.name for p in self.pairs], f"{where}: pairs")
        for c in self.configurations:
            for p in self.pairs:
                pipeline_for(c.pipeline_list, p.calibration, f"{where}: configuration {c.name} on pair {p.name}")
                pipeline_for(c.current_pipeline_list or c.pipeline_list, p.current_calibration,
                             f"{where}: configuration {c.name} on pair {p.name} (current views)")
        eps = data.get("epsilons", list(range(6)))
        if not isinstance(eps, list) or not eps or not all(isinstance(e, int) and not isinstance(e, bool) and e >= 0
                                                           for e in eps):
            raise UserError(f"{where}: epsilons: expected a list of integers >= 0, got {eps!r}")
        self.epsilons = eps
        tv = data.get("tvcc", {}) or {}
        _check_keys(tv, _TVCC_KEYS, f"{where}: tvcc")
        self.tvcc_epsilon = int(tv.get("epsilon", 0))
        self.tvcc_stages = int(tv.get("stages", 5))

    @staticmethod
    def _name(name, default, where):
        name = default if name is None else str(name)
        if not _NAME.match(name):
            raise UserError(f"{where}.name: {name!r} may only hold letters, digits and _ . + - @")
        return name

    @staticmethod
    def _unique(names, where):
        seen = set()
        for n in names:
            if n in seen:
                raise UserError(f"{where}: name {n!r} is used twice")
            seen.add(n)

    @staticmethod
    def _path(base, p):
        return os.path.abspath(p if os.path.isabs(str(p)) else os.path.join(base, str(p)))

    @staticmethod
    def _calibration(path):
        try:
            return models.load_calibration(path)
        except (CalibrationError, OSError) as e:
            raise UserError(f"{path}: {e}") from None

    def pair_record(self, pair):
        return {"memory": pair.memory.source, "current": pair.current.source,
                "memory_digest": pair.memory.digest(), "current_digest": pair.current.digest(),
                "calibration": pair.calibration or "", "current_calibration": pair.current_calibration or "",
                "calibration_digest": _file_digest(pair.calibration),
                "current_calibration_digest": _file_digest(pair.current_calibration),
                "ground_truth": _dump(pair.ground_truth_spec)}

    def cell_digest(self, config, pair):
        """sha256 of everything a cell's D and S depend on (configuration and data, not names)."""
        rec = self.pair_record(pair)
        key = {k: rec[k] for k in ("memory_digest", "current_digest", "calibration_digest",
                                   "current_calibration_digest")}
        key.update(pipeline=config.pipeline_list, current_pipeline=config.current_pipeline_list, idf=config.idf)
        return hashlib.sha256(json.dumps(key, sort_keys=True).encode()).hexdigest()

    def digest(self):
        """sha256 over every cell's digest and name: two files of one experiment have equal digests."""
        h = hashlib.sha256()
        for c in self.configurations:
            for p in self.pairs:
                h.update(f"{c.name}/{p.name}/{self.cell_digest(c, p)}\n".encode())
        return h.hexdigest()


def _file_digest(path):
    if not path:
        return ""
    with open(path, "rb") as f:
        return hashlib.sha256(f.read()).hexdigest()


def load_experiment(path):
    return Experiment(path)


# --- computing one cell (runs in this process or on a Dask worker) ----------

def pipeline_for(pipeline_list, calibration, where):
    """The pipeline built for the images (`calibration` a path: camera images, None: panoramas), or UserError."""
    from omnicam.process_files import source_of
    try:
        if Pipeline.from_list(pipeline_list, "any").unwraps and not calibration:
            raise UserError(f"{where}: the pipeline unwraps, but there is no calibration (camera.yaml in the "
                            "memory folder or `calibration:` in the pair); without one the images are panoramas")
        return Pipeline.from_list(pipeline_list, source_of(calibration))
    except PipelineError as e:
        raise UserError(f"{where}: {e}") from None


def panoramas(files, pipeline_list, calibration):
    """(N, H, W) images of `files` through a pipeline (calibration path or None for panorama input)."""
    from omnicam.process_files import process_file   # the same per-image step as `omnicam localize`
    pipeline = pipeline_for(pipeline_list, calibration, files[0] if files else "")
    model = models.load_calibration(calibration) if calibration else None
    out = []
    for path in files:
        p = np.asarray(process_file(pipeline, model, path))
        if out and p.shape != out[0].shape:
            raise UserError(f"{path}: gives a {p.shape} image, {files[0]} a {out[0].shape} one")
        out.append(p)
    return np.stack(out)


#: prefix outputs shared by the cells this process (or Dask worker) computes (omnicam.evaluation.stages)
STAGES = StageCache()


def _cached_panoramas(files, pipeline_list, calibration):
    pipeline = pipeline_for(pipeline_list, calibration, files[0] if files else "")
    return STAGES.panoramas(pipeline, pipeline_list, files, calibration)


def _worker_threads():
    """VCA threads for one task: every core in-process, cores / task slots on a Dask worker."""
    try:
        from distributed import get_worker
        slots = max(1, int(get_worker().state.nthreads if hasattr(get_worker(), "state") else get_worker().nthreads))
    except (ImportError, ValueError, AttributeError):
        return 0
    return max(1, (os.cpu_count() or 1) // slots)


def compute_cell(task):
    """D, S and timings of one cell; `task` is a plain dict so it travels to Dask workers."""
    t0, c0 = time.perf_counter(), time.process_time()
    m = _cached_panoramas(task["memory_files"], task["pipeline"], task["calibration"])
    c = _cached_panoramas(task["current_files"], task["current_pipeline"] or task["pipeline"],
                          task["current_calibration"])
    if m.shape[1:] != c.shape[1:]:
        raise UserError(f"{task['cell']}: memory images are {m.shape[1:]} but current views {c.shape[1:]} "
                        "after the pipeline (different cameras? equalize VFOV and resolution)")
    if m.dtype != c.dtype:
        c = c.astype(m.dtype)
    t1, c1 = time.perf_counter(), time.process_time()
    threads = _worker_threads() if task["threads"] is None else task["threads"]
    try:
        D, S = vca.localize_matrix(m, c, task["idf"], threads=threads)
    except ValueError as e:
        raise UserError(f"{task['cell']}: {e}") from None
    t2, c2 = time.perf_counter(), time.process_time()
    return dict(D=D, S=S.astype(np.int32), image_shape=list(m.shape[1:]), seconds_pipeline=t1 - t0,
                seconds_vca=t2 - t1, cpu_seconds_pipeline=c1 - c0, cpu_seconds_vca=c2 - c1,
                threads=threads if threads else (os.cpu_count() or 1), host=socket.gethostname())


# --- the run -------------------------------------------------------------------

#: per-cell attributes; cpu_seconds_*: this process's CPU time (all its threads) during the cell's
#: pipelines and VCA, exact in-process (one cell at a time), shared by concurrent cells on a Dask worker
_CELL_ATTRS = ("image_shape", "seconds_pipeline", "seconds_vca", "cpu_seconds_pipeline", "cpu_seconds_vca",
               "threads", "host")


def _partial_dir(output):
    return output + ".partial"


def _cell_path(output, config, pair, digest):
    name = hashlib.sha256(f"{config}/{pair}/{digest}".encode()).hexdigest()[:32]
    return os.path.join(_partial_dir(output), name + ".h5")


def _write_cell(path, digest, config, pair, result):
    import h5py
    tmp = path + ".tmp"
    with h5py.File(tmp, "w") as f:
        f.create_dataset("D", data=result["D"])
        f.create_dataset("S", data=result["S"])
        for k in _CELL_ATTRS:
            f.attrs[k] = result[k]
        f.attrs["finished_utc"] = _now()
        f.attrs["configuration"] = config
        f.attrs["pair"] = pair
        f.attrs["cell_digest"] = digest
    os.replace(tmp, path)


def _read_cell(path, digest):
    """A finished cell file, or None when it is missing, unreadable or of other inputs."""
    import h5py
    if not os.path.isfile(path):
        return None
    try:
        with h5py.File(path, "r") as f:
            if f.attrs.get("cell_digest") != digest:
                return None
            return dict(D=f["D"][()], S=f["S"][()], **{k: f.attrs[k] for k in f.attrs})
    except (OSError, KeyError):
        return None


def _existing_output(output, digest):
    """True when `output` already holds this experiment, complete; errors for other files."""
    import h5py
    if not os.path.exists(output):
        return False
    try:
        with h5py.File(output, "r") as f:
            if f.attrs.get("format") != FORMAT:
                raise UserError(f"{output}: exists and is not an evaluation result; choose another output")
            if f.attrs.get("experiment_digest") != digest:
                raise UserError(f"{output}: holds another experiment ({f.attrs.get('name')!r} or other inputs); "
                                "choose another output or delete it")
            return bool(f.attrs.get("complete", False))
    except OSError as e:
        raise UserError(f"{output}: exists but is not a readable HDF5 file ({e}); delete it to rerun") from None


def run(experiment, output, scheduler=None, threads=None, progress=True, log=sys.stderr):
    """Compute every missing cell of `experiment` and write `output` (see the module docstring).

    Parameters
    ----------
    experiment : Experiment or str (YAML path)
    output : str
        Result file (.h5).
    scheduler : None, "local" or "tcp://HOST:PORT"
        None: in this process; otherwise a Dask scheduler address.
    threads : int or None
        VCA threads per cell; None: all cores in-process, cores / worker
        threads on Dask.

    Returns
    -------
    dict with computed, reused (cell counts) and output.
    """
    if not isinstance(experiment, Experiment):
        experiment = Experiment(experiment)
    output = os.path.abspath(output)
    digest = experiment.digest()
    if _existing_output(output, digest):
        print(f"{output}: already complete; nothing to compute", file=log)
        return dict(computed=0, reused=len(experiment.configurations) * len(experiment.pairs), output=output)
    os.makedirs(_partial_dir(output), exist_ok=True)
    tasks, done = [], {}
    for c in experiment.configurations:
        for p in experiment.pairs:
            cd = experiment.cell_digest(c, p)
            path = _cell_path(output, c.name, p.name, cd)
            if _read_cell(path, cd) is not None:
                done[(c.name, p.name)] = path
                continue
            tasks.append(dict(cell=f"{c.name}/{p.name}", config=c.name, pair=p.name, digest=cd, path=path,
                              memory_files=p.memory.files, current_files=p.current.files,
                              pipeline=c.pipeline_list, current_pipeline=c.current_pipeline_list, idf=c.idf,
                              calibration=p.calibration, current_calibration=p.current_calibration,
                              threads=threads))
    reused = len(done)
    tasks.sort(key=_prefix_order)
    from tqdm import tqdm
    bar = tqdm(total=len(tasks), desc=f"{experiment.name}: cells", unit="cell", disable=not progress or not tasks,
               file=log)
    if reused and progress:
        print(f"{output}: resuming, {reused} cell(s) already computed", file=log)
    try:
        if scheduler is None:
            for t in tasks:
                t = dict(t, threads=0 if threads is None else threads)
                _write_cell(t["path"], t["digest"], t["config"], t["pair"], compute_cell(t))
                done[(t["config"], t["pair"])] = t["path"]
                bar.update()
        else:
            _run_dask(tasks, scheduler, done, bar)
    finally:
        bar.close()
    _assemble(experiment, output, digest, done)
    return dict(computed=len(tasks), reused=reused, output=output)


def _prefix_order(task):
    """Cells of one pair with a common pipeline prefix next to each other (the stage cache keeps them)."""
    return (task["memory_files"], task["current_files"], task["calibration"] or "",
            [_dump(e) for e in task["pipeline"]], _dump(task["current_pipeline"]), task["idf"])


def _run_dask(tasks, scheduler, done, bar):
    try:
        from distributed import Client, as_completed
    except ImportError:
        raise UserError("--scheduler needs Dask's distributed (Debian: python3-distributed)") from None
    try:
        client = Client(scheduler, timeout="10s")
    except (OSError, TimeoutError, ValueError) as e:
        raise UserError(f"cannot reach the Dask scheduler {scheduler}: {e}") from None
    try:
        futures = {client.submit(compute_cell, t, key=f"cell-{t['digest'][:16]}", pure=False): t for t in tasks}
        for fut in as_completed(futures):
            t = futures[fut]
            _write_cell(t["path"], t["digest"], t["config"], t["pair"], fut.result())
            done[(t["config"], t["pair"])] = t["path"]
            bar.update()
    finally:
        client.close()


def _assemble(experiment, output, digest, done):
    import h5py
    tmp = output + ".tmp"
    with h5py.File(tmp, "w") as f:
        f.attrs["format"] = FORMAT
        f.attrs["format_version"] = FORMAT_VERSION
        f.attrs["name"] = experiment.name
        f.attrs["experiment_path"] = experiment.path
        f.attrs["experiment_yaml"] = experiment.text
        f.attrs["experiment_digest"] = digest
        f.attrs["omnicam_version"] = project_version()
        f.attrs["created_utc"] = _now()
        f.attrs["epsilons"] = np.array(experiment.epsilons, dtype=np.int64)
        f.attrs["tvcc_epsilon"] = experiment.tvcc_epsilon
        f.attrs["tvcc_stages"] = experiment.tvcc_stages
        f.attrs["configuration_order"] = [c.name for c in experiment.configurations]
        f.attrs["pair_order"] = [p.name for p in experiment.pairs]
        for c in experiment.configurations:
            g = f.create_group(f"configurations/{c.name}")
            g.attrs["pipeline"] = _dump(c.pipeline_list)
            g.attrs["current_pipeline"] = _dump(c.current_pipeline_list) if c.current_pipeline_list is not None else ""
            g.attrs["idf"] = c.idf
        for p in experiment.pairs:
            g = f.create_group(f"pairs/{p.name}")
            for k, v in experiment.pair_record(p).items():
                g.attrs[k] = v
            g.create_dataset("g", data=p.g)
            g.create_dataset("memory_files", data=np.array(p.memory.names, dtype=h5py.string_dtype()))
            g.create_dataset("current_files", data=np.array(p.current.names, dtype=h5py.string_dtype()))
        for (cname, pname), path in done.items():
            cell = _read_cell(path, experiment.cell_digest(
                next(c for c in experiment.configurations if c.name == cname),
                next(p for p in experiment.pairs if p.name == pname)))
            if cell is None:
                raise UserError(f"{path}: a finished cell became unreadable; run again")
            g = f.create_group(f"cells/{cname}/{pname}")
            g.create_dataset("D", data=cell["D"], compression="gzip", shuffle=True)
            g.create_dataset("S", data=cell["S"], compression="gzip", shuffle=True)
            for k in _CELL_ATTRS + ("finished_utc",):
                if k in cell:      # cells computed before the CPU times were recorded lack them
                    g.attrs[k] = cell[k]
        f.flush()
        f.attrs["complete"] = True
    os.replace(tmp, output)
    for path in done.values():
        os.remove(path)
    try:
        os.rmdir(_partial_dir(output))
    except OSError:
        pass
