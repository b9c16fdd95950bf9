"""The localizer's runtime cascade (TVCC, dissertation 4.2): the stages beyond the image aligner's.

A cascade file (``omnicam evaluate cascade``; the tau file format with
``stages``, :func:`omnicam.cascade.load_stages`) lists VCA configurations
best first, each with its tau.  Stage 0 must be the navigation pipeline
and IDF: the image aligner has already compared the current view with the
window in it.  :class:`RuntimeCascade` holds stages 1.. for the loaded
plan: their own preprocessed snapshots (the same synthetic memory as the
aligner's, so indexes agree) and the last few raw views by stamp.  For a
view whose stage-0 match is above tau, :meth:`RuntimeCascade.deeper_for`
gives the callable :meth:`rosstuhl_nav.localizer.Localizer.on_result`
asks: the first deeper stage whose best IDF over the allowed snapshots is
<= its tau gives ``(index, idf, heading)``; none gives None.  A heading is
that stage's whole-column shift (:func:`omnicam.vca.heading_from_shift`,
rad, + = left).

No ROS: loading and preprocessing are passed in; times are stamps in ns.
"""
import collections
import threading

import numpy as np

from omnicam import cascade, vca


class RuntimeCascade:
    """Stages 1.. of a cascade for the localizer.

    Parameters
    ----------
    stages : list of dicts ``name, pipeline, idf, tau`` (:func:`omnicam.cascade.load_stages`), stage 0 first
    make_preprocess : callable (pipeline list) -> callable (image, info) -> (H, W) array
    views : int
        How many recent raw views to keep (the aligner's result arrives after its view).
    """

    def __init__(self, stages, make_preprocess, views=16):
        if len(stages) < 1:
            raise ValueError("a cascade needs at least one stage")
        self.stages = list(stages)
        self._prep = [make_preprocess(s["pipeline"]) for s in self.stages[1:]]
        self._views = collections.OrderedDict()
        self._keep = int(views)
        self._lock = threading.Condition()
        self._cascade = None
        self._generation = 0
        self.accepted = collections.Counter()   # stage name -> views it accepted

    @property
    def taus(self):
        return [s["tau"] for s in self.stages]

    def add_view(self, stamp_ns, image, info):
        with self._lock:
            self._views[int(stamp_ns)] = (image, info)
            while len(self._views) > self._keep:
                self._views.popitem(last=False)
            self._lock.notify_all()

    def begin_load(self):
        """Forget the loaded plan (a new layout came); returns a token for :meth:`load`."""
        with self._lock:
            self._generation += 1
            self._cascade = None
            return self._generation

    def load(self, token, size, load_memory):
        """Preprocess the plan's snapshots for every deeper stage.

        load_memory : callable (preprocess) -> (N, H, W) array of the plan's
            snapshots in that representation (the aligner's synthetic memory).

        Returns False when a newer layout came meanwhile (nothing installed).
        Raises ValueError when a stage's memory does not have ``size`` snapshots.
        """
        built = []
        for spec, prep in zip(self.stages[1:], self._prep):
            memory = np.asarray(load_memory(prep))
            if len(memory) != size:
                raise ValueError(f"stage {spec['name']!r}: {len(memory)} snapshots, the aligner's memory {size}")
            built.append(cascade.Stage(spec["name"], lambda view, p=prep: p(*view), spec["idf"], spec["tau"], memory))
        with self._lock:
            if token != self._generation:
                return False
            self._cascade = cascade.Cascade(built) if built else None
            return True

    @property
    def ready(self):
        return self._cascade is not None

    def missing(self, stamp_ns):
        """Why :meth:`deeper_for` has nothing for this view: "" (it has), or the reason."""
        with self._lock:
            if self._cascade is None:
                return "the deeper stages are not loaded (yet)"
            return "" if int(stamp_ns) in self._views else "the raw view of this result has not arrived"

    def deeper_for(self, stamp_ns, wait=0.0):
        """The ``deeper`` callable for the view of ``stamp_ns`` (None when it or the stages are missing).

        wait : float, s
            How long to wait for that view (its raw image and the aligner's
            result come on two topics; the result may be first).
        """
        with self._lock:
            self._lock.wait_for(lambda: int(stamp_ns) in self._views, timeout=wait)
            view = self._views.get(int(stamp_ns))
            casc = self._cascade
        if view is None or casc is None:
            return None

        def deeper(indexes):
            if len(indexes) == 0:
                return None
            r = casc.localize(view, indexes=indexes)
            if not r.accepted:
                return None
            stage = casc.stages[r.stage]
            self.accepted[stage.name] += 1
            return r.index, r.idf, float(vca.heading_from_shift(r.shift, stage.memory.shape[2]))
        return deeper
