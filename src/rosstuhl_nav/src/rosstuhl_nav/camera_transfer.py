"""Knowledge transfer while driving (dissertation 4.5.2): repeating a memory taught with another camera.

The navigation pipeline unwraps every image with its own camera's model:
``ReducedVerticalFOV`` asks for elevations, ``Unwrap`` gives those the
camera sees (the request clipped to the camera's valid ring,
:meth:`omnicam.models.CameraModel.elevation_range_deg`), and
``LowResolution`` resamples them.  With one camera every image covers the
same elevations, row for row.  With two (taught with an SP360 looking up,
[-17, 70] deg; repeated with a LoReNav looking down, [-90, 15] deg) the
pipeline's [-40, 50] deg becomes [-17, 50] deg in the snapshots and
[-40, 15] deg in the views: panoramas of other heights, which VCA refuses
to compare ("memory images are (27, 144) but the query is (22, 144)"), or,
where two clipped ranges happen to give one height, rows that show other
elevations.

Equalizing (4.5.2): compare only the elevations that every camera involved
sees, at the coarsest resolution among them.  :func:`transfer_pipeline`
rewrites the pipeline's ``ReducedVerticalFOV`` (inserted before ``Unwrap``
where there is none) to the common elevations; where no ``LowResolution``
follows ``Unwrap`` and ``Unwrap`` has no size of its own, it also sets
``Unwrap``'s size from the coarsest camera's resolution, so both cameras'
panoramas have one size.  Where every camera already gives the same
elevations and size the pipeline is left as it is (one camera: always).

ROS-free; the image aligner uses it per load (``~knowledge_transfer``).
"""
import copy
import json
import math
from dataclasses import dataclass
from typing import Callable, FrozenSet, Optional, Tuple

from omnicam.models import from_msg

from .errors import NavError

__all__ = ["CameraDiffers", "CameraView", "LoadSource", "TransferError", "TransferSources", "camera_view",
           "info_fields", "transfer_note", "transfer_pipeline"]


class TransferError(NavError, ValueError):
    """The cameras cannot be equalized for this pipeline (no common elevations, no Unwrap)."""


@dataclass(frozen=True)
class CameraView:
    """What one camera sees: valid elevations [lo_deg, hi_deg] and its mean resolution [deg per px]."""
    lo_deg: float
    hi_deg: float
    resolution_deg: float

    def __str__(self):
        return f"[{self.lo_deg:.1f}, {self.hi_deg:.1f}] deg at {self.resolution_deg:.3f} deg/px"


def camera_view(info):
    """The :class:`CameraView` of an OmniCameraInfo message or a camera model (None for None).

    Messages are looked up by their fields but the header (one model per camera, not one per snapshot).
    """
    if info is None:
        return None
    if hasattr(info, "valid_elevation_range_deg"):
        return _view_of(info)
    key = json.dumps(info_fields(info), sort_keys=True)
    view = _VIEWS.get(key)
    if view is None:
        if len(_VIEWS) >= 64:
            _VIEWS.clear()
        view = _VIEWS[key] = _view_of(from_msg(info))
    return view


_VIEWS = {}


def info_fields(info):
    """An OmniCameraInfo's fields but its header, JSON-able: what makes one camera (packs keep them too)."""
    return {k: list(v) if isinstance(v, (list, tuple)) else v
            for k, v in ((k, getattr(info, k)) for k in info.__slots__ if k != "header")}


def _view_of(model):
    lo, hi = model.valid_elevation_range_deg()
    return CameraView(float(lo), float(hi), float(model.resolution_deg()))


def _name(element):
    return element if isinstance(element, str) else next(iter(element))


def _params(element):
    """An element's parameters ({} for a bare name, or for ``Unwrap: None`` as the shipped YAML writes it)."""
    value = None if isinstance(element, str) else element[_name(element)]
    return dict(value) if isinstance(value, dict) else {}


def transfer_pipeline(spec, cameras):
    """(spec, common elevations or None): ``spec`` equalized for ``cameras`` (:class:`CameraView` list).

    The spec is the pipeline list (one-key mappings or names, as
    :func:`rosstuhl_nav.preprocessing.make_preprocessor` takes it); it is
    returned unchanged, with None, when every camera gives the same
    elevations and panorama size under it (fewer than two distinct
    cameras, or cameras that all see the whole request).  Otherwise a new
    list whose ``ReducedVerticalFOV`` is the common elevations (lo, hi) deg,
    returned with them.  Raises TransferError for cameras that share no
    elevation within the request, or for a pipeline without ``Unwrap``
    when the cameras differ (raw images of two cameras cannot be compared).
    """
    spec = list(spec or [])
    cameras = list(dict.fromkeys(c for c in cameras if c is not None))
    if len(cameras) < 2:
        return spec, None
    names = [_name(e) for e in spec]
    if "Unwrap" not in names:
        raise TransferError(f"the pipeline has no Unwrap: images of cameras {', '.join(map(str, cameras))} "
                            "cannot be compared")
    unwrap = names.index("Unwrap")
    rvf = names.index("ReducedVerticalFOV") if "ReducedVerticalFOV" in names else None
    want = (-90.0, 90.0) if rvf is None else (float(_params(spec[rvf])["min_fov"]),
                                              float(_params(spec[rvf])["max_fov"]))
    seen = [(max(want[0], c.lo_deg), min(want[1], c.hi_deg)) for c in cameras]
    lo, hi = max(s[0] for s in seen), min(s[1] for s in seen)
    if not lo < hi:
        raise TransferError(f"the cameras share no elevations within the pipeline's [{want[0]:g}, {want[1]:g}] deg: "
                            + ", ".join(map(str, cameras)))
    unwrap_size = _params(spec[unwrap]).get("width") and _params(spec[unwrap]).get("height")
    resized = "LowResolution" in names[unwrap + 1:] or bool(unwrap_size)
    coarse = max(c.resolution_deg for c in cameras)
    same_rows = all(math.isclose(s[0], seen[0][0]) and math.isclose(s[1], seen[0][1]) for s in seen)
    same_size = resized or len({round(c.resolution_deg, 9) for c in cameras}) == 1
    if same_rows and same_size:
        return spec, None
    out = copy.deepcopy(spec)
    out_rvf = {"ReducedVerticalFOV": {"min_fov": round(lo, 6), "max_fov": round(hi, 6)}}
    if rvf is None:
        out.insert(unwrap, out_rvf)
        unwrap += 1
    else:
        out[rvf] = out_rvf
    if not resized:   # Unwrap's own size: the coarsest camera's, so that every panorama has one size
        out[unwrap] = {"Unwrap": {**_params(out[unwrap]), "width": max(1, int(round(360.0 / coarse))),
                                  "height": max(1, int(round((hi - lo) / coarse)))}}
    return out, (lo, hi)


class CameraDiffers(NavError):
    """A snapshot of a camera the load's pipeline was not made for: the load starts again for ``cameras``."""

    def __init__(self, cameras):
        super().__init__(f"snapshots of another camera ({len(cameras)} cameras)")
        self.cameras = cameras


@dataclass(frozen=True)
class LoadSource:
    """What one load preprocesses with: the pipeline (``spec``), its callable, its pack store (or None).

    ``common``: the elevations equalized to (None: the configured
    pipeline); ``cameras``: the CameraViews it was made for (None: no
    check); :meth:`check` raises :class:`CameraDiffers` for a snapshot of
    another camera.
    """
    spec: list
    preprocess: Callable
    packs: object
    common: Optional[Tuple[float, float]] = None
    cameras: Optional[FrozenSet[CameraView]] = None

    def check(self, info):
        if self.cameras is None or info is None:
            return
        view = camera_view(info)
        if view not in self.cameras:
            raise CameraDiffers(self.cameras | {view})

    def checked(self, preprocess):
        """``preprocess`` checking each snapshot's camera first."""
        def run(image, info):
            self.check(info)
            return preprocess(image, info)
        return run


class TransferSources:
    """The load sources of one image aligner: the configured pipeline, and one per set of cameras to equalize.

    ``make_preprocessor(spec)`` and ``make_packs(spec, preprocess)`` (None
    without packs) build a source's parts, once per distinct spec.
    ``enabled`` False: every load uses the configured pipeline unchecked
    (as before knowledge transfer).
    """

    def __init__(self, spec, preprocess, packs, make_preprocessor, make_packs, enabled=True):
        self.spec, self.enabled = list(spec or []), bool(enabled)
        self.make_preprocessor, self.make_packs = make_preprocessor, make_packs
        self.configured = LoadSource(self.spec, preprocess, packs)
        self._parts = {json.dumps(self.spec, sort_keys=True): (preprocess, packs)}

    def first(self, live_info):
        """The configured pipeline, checking every snapshot against the live camera (where enabled and known)."""
        live = camera_view(live_info) if self.enabled else None
        if live is None:
            return self.configured
        return LoadSource(self.spec, self.configured.preprocess, self.configured.packs, None, frozenset([live]))

    def for_cameras(self, cameras):
        """The source equalized for ``cameras`` (a frozenset of CameraView); TransferError where impossible."""
        ordered = sorted(cameras, key=lambda c: (c.lo_deg, c.hi_deg, c.resolution_deg))   # one spec per set
        spec, common = transfer_pipeline(self.spec, ordered)
        key = json.dumps(spec, sort_keys=True)
        if key not in self._parts:
            prep = self.make_preprocessor(spec)
            self._parts[key] = (prep, self.make_packs(spec, prep) if self.make_packs else None)
        prep, packs = self._parts[key]
        return LoadSource(spec, prep, packs, common, frozenset(cameras))


def transfer_note(source):
    """The load's line on knowledge transfer ("" where the pipeline was not changed)."""
    if source.common is None:
        return ""
    cams = "; ".join(str(c) for c in sorted(source.cameras, key=lambda c: (c.lo_deg, c.hi_deg)))
    return (f"knowledge transfer: cameras {cams}: comparing elevations [{source.common[0]:.1f}, "
            f"{source.common[1]:.1f}] deg, which all of them see (the memory's tau was calibrated with its own "
            "camera)")
