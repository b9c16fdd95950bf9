"""The image aligner's runtime cascade (TVCC, dissertation 4.2): the stages beyond the navigation pipeline.

A cascade file (``omnicam evaluate cascade``; the tau file format with
``stages``, :func:`omnicam.cascade.load_stages`) lists VCA configurations
best first, each with its tau.  Stage 0 must be the navigation pipeline
and IDF: it is the aligner's own comparison.  :class:`AlignerCascade`
holds stages 1.. for the loaded plan: their own preprocessed snapshots,
made in the same pass over the snapshots bags as stage 0's (one read of
each bag: :meth:`AlignerCascade.collecting`), so indexes agree.  Each view
is compared in every deeper stage with the same window snapshots as in
stage 0 (:meth:`AlignerCascade.compare`); the results travel in the
AlignerResult (``stage_*``), and the localizer decides: where stage 0's
best match over its candidates is above tau, the first deeper stage whose
best IDF over the same candidates is <= its tau gives the match
(:meth:`rosstuhl_nav.localizer.Localizer.on_result`).  A heading is that
stage's whole-column shift (:func:`omnicam.vca.heading_from_shift`, rad,
+ = left).

No ROS: preprocessing is passed in.
"""
from dataclasses import dataclass

import numpy as np

from omnicam import vca

from .errors import NavError


class CascadeError(NavError):
    """A cascade whose stages cannot be used (e.g. snapshots of different sizes in a stage)."""


@dataclass(frozen=True)
class StageResult:
    """One deeper stage's VCA of a view against the window: one entry per window snapshot."""
    name: str
    tau: float
    idfs: np.ndarray       # (K,) float, best IDF against each window snapshot
    headings: np.ndarray   # (K,) float [rad], + = left


class AlignerCascade:
    """Stages 1.. of a runtime cascade, for the image aligner.

    Parameters
    ----------
    stages : list of dicts ``name, pipeline, idf, tau`` (:func:`omnicam.cascade.load_stages`), stage 0 first
    make_preprocess : callable (pipeline list) -> callable (image, info) -> (H, W) array
    threads : int, VCA threads (0: all cores)
    """

    def __init__(self, stages, make_preprocess, threads=0):
        if len(stages) < 1:
            raise ValueError("a cascade needs at least one stage")
        self.stages = list(stages)
        self._prep = [make_preprocess(s["pipeline"]) for s in self.stages[1:]]
        self.threads = int(threads)
        self._memories = None

    @property
    def taus(self):
        return [s["tau"] for s in self.stages]

    @property
    def deeper(self):
        """The stages beyond stage 0."""
        return self.stages[1:]

    @property
    def preprocessors(self):
        """The deeper stages' pipelines, callables (image, info) -> (H, W) array, in :attr:`deeper`'s order."""
        return list(self._prep)

    def collecting(self, preprocess):
        """(preprocess that also preprocesses each snapshot for every deeper stage, their outputs).

        Pass the first to :func:`rosstuhl_nav.image_aligner.load_synthetic_memory`
        and the second to :meth:`install` once the load succeeded.
        """
        outputs = [[] for _ in self._prep]

        def both(image, info):
            for out, prep in zip(outputs, self._prep):
                out.append(np.asarray(prep(image, info)))
            return preprocess(image, info)
        return both, outputs

    def install(self, outputs, size):
        """The deeper stages' snapshots of a loaded plan of ``size`` snapshots; CascadeError if they do not fit."""
        memories = []
        for spec, out in zip(self.deeper, outputs):
            if len(out) != size:
                raise CascadeError(f"stage {spec['name']!r}: {len(out)} snapshots, the aligner's memory {size}")
            if out and any(o.shape != out[0].shape for o in out):
                raise CascadeError(f"stage {spec['name']!r}: its pipeline made snapshots of different sizes")
            memories.append(np.stack(out) if out else np.zeros((0, 1, 1), np.float32))
        self._memories = memories

    def unload(self):
        self._memories = None

    @property
    def ready(self):
        return self._memories is not None

    def compare(self, image, info, indexes):
        """The view (raw ``image``, its camera ``info``) in every deeper stage against snapshots ``indexes``.

        Returns a list of :class:`StageResult`, stage 1 first (empty before :meth:`install`).
        """
        if self._memories is None or len(indexes) == 0:
            return []
        idx = np.asarray(indexes, dtype=np.int64)
        out = []
        for spec, prep, memory in zip(self.deeper, self._prep, self._memories):
            query = np.asarray(prep(image, info))
            D, S = vca.localize(query, memory[idx], idf=spec["idf"], threads=self.threads)
            headings = np.asarray(vca.heading_from_shift(np.asarray(S), query.shape[1]), dtype=float)
            out.append(StageResult(spec["name"], float(spec["tau"]), np.asarray(D, dtype=float), headings))
        return out


def stage_fields(stages):
    """StageResult list -> the AlignerResult's flat ``stage_names, stage_taus, stage_idfs, stage_headings``."""
    return ([s.name for s in stages], [s.tau for s in stages],
            [float(v) for s in stages for v in s.idfs], [float(v) for s in stages for v in s.headings])


def stages_from_fields(names, taus, idfs, headings, count):
    """The AlignerResult's flat ``stage_*`` fields for ``count`` window snapshots -> StageResult list.

    Raises ValueError when the arrays do not hold ``len(names) * count`` entries.
    """
    if not (len(taus) == len(names) and len(idfs) == len(headings) == len(names) * count):
        raise ValueError(f"aligner result's cascade fields: {len(names)} stages, {len(taus)} taus, "
                         f"{len(idfs)} IDFs and {len(headings)} headings for {count} snapshots")
    idfs, headings = np.asarray(idfs, dtype=float), np.asarray(headings, dtype=float)
    return [StageResult(name, float(tau), idfs[s * count:(s + 1) * count], headings[s * count:(s + 1) * count])
            for s, (name, tau) in enumerate(zip(names, taus))]
