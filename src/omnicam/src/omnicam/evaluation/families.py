"""What a VCA configuration is, read from its pipeline: representation family, resolution, VFOV, parameters.

The 5.7 figures group configurations as the dissertation does: by
representation family (raw intensities, N(0, sigma), N_k(0, sigma), Sobel
gradients, panoramas of textons (LBP), PCHL) and by angular resolution.
:func:`describe` reads this from the pipeline list itself (not from the
configuration's name), so any configuration file is grouped correctly.
"""

import dataclasses

__all__ = ["FAMILIES", "FAMILY_LABELS", "Description", "describe", "family_order"]

#: the families in the order the figures show them
FAMILIES = ("raw", "N", "N_k", "Sobel", "LBP", "PCHL")
#: how the figures and tables name them (the dissertation's symbols)
FAMILY_LABELS = {"raw": "raw", "N": "N(0,s)", "N_k": "N_k(0,s)", "Sobel": "Sobel dx=1", "LBP": "textons (LBP)",
                 "PCHL": "PCHL"}
_BY_ELEMENT = {"ZeroMean": "N", "LocalZeroMean": "N_k", "Sobel": "Sobel", "LBP": "LBP", "PCHL": "PCHL"}


@dataclasses.dataclass(frozen=True)
class Description:
    """A configuration as the figures group it.

    family : one of :data:`FAMILIES`
    resolution : azimuth resolution of ``LowResolution`` [deg/px], or None (native)
    vfov : (min, max) elevation [deg] of ``ReducedVerticalFOV``, or None (the camera's own)
    lbp : (type, points, radius) of the last ``LBP`` element, or None
    pchl : (n, s) of ``PCHL``, or None
    parameters : a short text of the family's parameters ("k=5", "P8 R1 RIU2", ...)
    """

    family: str
    resolution: object
    vfov: object
    lbp: object
    pchl: object
    parameters: str


def _element(entry):
    if isinstance(entry, str):
        return entry, {}
    (name, params), = entry.items()
    return name, dict(params or {})


def describe(pipeline_list):
    """The :class:`Description` of a pipeline given as its YAML list (elements as in omnicam.pipeline)."""
    family, resolution, vfov, lbp, pchl, parameters = "raw", None, None, None, None, ""
    for entry in pipeline_list or ():
        name, p = _element(entry)
        if name == "LowResolution":
            resolution = float(p["azimuth_resolution"])
        elif name == "ReducedVerticalFOV":
            vfov = (float(p["min_fov"]), float(p["max_fov"]))
        elif name in _BY_ELEMENT:
            family = _BY_ELEMENT[name]
            if name == "LBP":
                lbp = (str(p.get("type", "DEFAULT")), int(p["points"]), float(p["radius"]))
                parameters = f"P{lbp[1]} R{lbp[2]:g} {lbp[0]}"
            elif name == "PCHL":
                pchl = (int(p.get("n", 1)), int(p.get("s", 1)))
                parameters = f"n{pchl[0]} s{pchl[1]} over {parameters}"
            elif name == "LocalZeroMean":
                parameters = f"k={p['k']}"
            elif name == "Sobel":
                parameters = f"dx={p.get('dx', 1)} dy={p.get('dy', 0)} k={p.get('ksize', 3)}"
    return Description(family, resolution, vfov, lbp, pchl, parameters)


def family_order(families):
    """`families` (an iterable of names) in figure order, unknown ones last."""
    present = set(families)
    return [f for f in FAMILIES if f in present] + sorted(present - set(FAMILIES))
