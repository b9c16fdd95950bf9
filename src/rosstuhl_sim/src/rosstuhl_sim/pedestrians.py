"""People walking through the simulated world: moving occluders for the camera (no GL here).

A repeat meets people the teaching never saw.  :func:`walkers_near` places
``count`` walkers by the taught paths, seeded: about half cross a path
(a straight walk of ``walk_length`` m through a point of the path, at 40-90
degrees to it), the others walk beside it (parallel, 1.2-2.5 m off the
path's centre line).  Each walks to and fro along its segment at its own
speed, so where a walker is depends only on the time: the simulated camera
renders them at its image's stamp, and a run under simulated time shows
the same people at the same places whatever the machine's load.

A walker is a body (a tapered 8-sided prism, shirt above trousers) and a
head, 1.55-1.90 m tall.  Nobody walks into the chair: a walker whose
position comes closer than ``keep_off`` m to the camera is drawn that far
away along the same bearing (people step aside; the chair has no collision
model).  Walkers occlude but do not collide: the simulated chair's
physics ignores them.

Units: metres, seconds; frame as :mod:`rosstuhl_sim.sim_world` (x east, y
north, z up, the ground at z = 0).
"""
import dataclasses
import math

import numpy as np

from .sim_world import _Builder, oriented_normals, simplify_polyline

__all__ = ["Walker", "WalkerMeshes", "walkers_near", "MAX_WALKERS"]

MAX_WALKERS = 64                 # more would cost more per frame than the whole world
_SIDES = 8                       # a body's prism sides
_SHIRTS = ((0.75, 0.15, 0.15), (0.15, 0.3, 0.7), (0.85, 0.8, 0.7), (0.2, 0.5, 0.25), (0.9, 0.55, 0.1),
           (0.35, 0.35, 0.38))
_TROUSERS = ((0.12, 0.12, 0.18), (0.3, 0.25, 0.2), (0.45, 0.45, 0.5))
_SKIN = ((0.85, 0.65, 0.5), (0.55, 0.38, 0.28), (0.95, 0.78, 0.65))


@dataclasses.dataclass(frozen=True)
class Walker:
    """One person walking to and fro between ``a`` and ``b`` (x, y) [m] at ``speed`` [m/s].

    ``phase`` [s] is where on its round trip the walker is at time 0;
    ``height`` [m] the person's height; the tints are RGB factors 0..1.
    """

    a: tuple
    b: tuple
    speed: float
    phase: float
    height: float = 1.75
    shirt: tuple = (0.75, 0.15, 0.15)
    trousers: tuple = (0.12, 0.12, 0.18)
    skin: tuple = (0.85, 0.65, 0.5)

    def position(self, t):
        """(x, y) [m] at time ``t`` [s]: a triangle wave along a-b (out and back)."""
        a, b = np.asarray(self.a, float), np.asarray(self.b, float)
        length = float(np.hypot(*(b - a)))
        if length == 0 or self.speed == 0:
            return a
        s = (self.speed * (t + self.phase)) % (2 * length)
        s = s if s <= length else 2 * length - s
        return a + (b - a) * (s / length)


def walkers_near(paths, count, seed=0, speed=1.2, walk_length=8.0):
    """``count`` seeded :class:`Walker`\\ s by the polylines ``paths`` ((K, 2) arrays [m]).

    ``speed``: the mean walking speed [m/s] (each walker 0.8-1.2 x that).
    Raises ValueError for a count outside 0..MAX_WALKERS, a non-positive
    speed or length, or walkers wanted but no path of non-zero length.
    """
    if not (isinstance(count, (int, np.integer)) and 0 <= count <= MAX_WALKERS):
        raise ValueError(f"people: must be a whole number of walkers in 0..{MAX_WALKERS}, got {count!r}")
    for name, v in (("people_speed", speed), ("walk_length", walk_length)):
        if not (math.isfinite(v) and 0 < v <= 100):
            raise ValueError(f"{name}: must be in (0, 100], got {v!r}")
    if count == 0:
        return []
    lines = [simplify_polyline(np.asarray(p, float).reshape(-1, 2), 0.05) for p in paths]
    segs = [(p[i], p[i + 1]) for p in lines for i in range(len(p) - 1) if np.hypot(*(p[i + 1] - p[i])) > 1e-6]
    if not segs:
        raise ValueError("people: walkers need a path to walk by (the scenario's route)")
    lengths = np.array([np.hypot(*(b - a)) for a, b in segs])
    rng = np.random.default_rng(seed)
    out = []
    for k in range(count):
        i = rng.choice(len(segs), p=lengths / lengths.sum())
        a, b = segs[i]
        along = (b - a) / lengths[i]
        normal = np.array([-along[1], along[0]])
        at = a + (b - a) * rng.uniform(0, 1)
        if k % 2 == 0:     # crossing the path
            angle = math.radians(rng.uniform(40, 90)) * rng.choice([-1, 1])
            d = along * math.cos(angle) + normal * math.sin(angle)
            ends = (at - d * walk_length / 2, at + d * walk_length / 2)
        else:              # beside it
            side = normal * rng.uniform(1.2, 2.5) * rng.choice([-1, 1])
            ends = (at + side - along * walk_length / 2, at + side + along * walk_length / 2)
        v = speed * rng.uniform(0.8, 1.2)
        out.append(Walker(tuple(map(float, ends[0])), tuple(map(float, ends[1])), float(v),
                          float(rng.uniform(0, 2 * walk_length / v)), float(rng.uniform(1.55, 1.9)),
                          _SHIRTS[rng.integers(len(_SHIRTS))], _TROUSERS[rng.integers(len(_TROUSERS))],
                          _SKIN[rng.integers(len(_SKIN))]))
    return out


def _template(walker):
    """Triangles of ``walker`` standing at the origin: (positions (T, 3, 3), uvs, tints, layers, lit, normals)."""
    b = _Builder()
    h = walker.height
    legs, torso, head_r = 0.47 * h, 0.33 * h, 0.065 * h
    head_z = h - head_r * 1.15    # the crown at the height
    centres = []
    for make, centre in ((lambda: b.prism(0.0, 0.0, 0.0, 0.16, legs, _SIDES, "white", tint=walker.trousers,
                                          r_top=0.19), legs / 2),
                         (lambda: b.prism(0.0, 0.0, legs, 0.2, torso, _SIDES, "white", tint=walker.shirt,
                                          r_top=0.17), legs + torso / 2),
                         (lambda: b.blob(0.0, 0.0, head_z, head_r, head_r, head_r * 1.15, "white",
                                         np.random.default_rng(0), tint=walker.skin, subdiv=1, jitter=0.0), head_z)):
        before = sum(len(p) for p in b.pos)
        make()
        centres.append(np.full(sum(len(p) for p in b.pos) - before, centre))
    pos, uv, tint, layer, lit, _ = b.arrays()
    # Flat shading wants outward normals (away from each part's centre); the builders' winding is not consistent.
    out = pos.mean(axis=1) - np.column_stack([np.zeros((len(pos), 2)), np.concatenate(centres)])
    return pos, uv, tint, layer, lit, oriented_normals(pos, out)


class WalkerMeshes:
    """The triangles of a set of walkers at any time (the meshes made once, moved per frame).

    ``arrays(t, eye_xy)`` returns the geometry dict of
    :meth:`rosstuhl_sim.sim_world.SimWorld.arrays` (``positions, normals,
    uvs, tints, layers, lit``) of every walker at time ``t`` [s], each kept
    ``keep_off`` m from ``eye_xy`` (the camera's ground position) at least.
    """

    def __init__(self, walkers, keep_off=1.0):
        if not (math.isfinite(keep_off) and keep_off >= 0):
            raise ValueError(f"keep_off: must be >= 0 m, got {keep_off!r}")
        self.walkers = list(walkers)
        self.keep_off = float(keep_off)
        parts = [_template(w) for w in self.walkers]
        self._counts = np.array([len(p[0]) for p in parts], dtype=np.int64)
        cat = (lambda i, shape: np.concatenate([p[i] for p in parts]) if parts else np.zeros(shape, np.float32))
        self._pos = cat(0, (0, 3, 3))
        self._normals = cat(5, (0, 3))
        self._uv, self._tint = cat(1, (0, 3, 2)), cat(2, (0, 3, 3))
        self._layer = np.concatenate([p[3] for p in parts]) if parts else np.zeros(0, np.int16)
        self._lit = np.concatenate([p[4] for p in parts]) if parts else np.zeros(0, bool)

    @property
    def triangle_count(self):
        return len(self._pos)

    def positions(self, t, eye_xy=None):
        """(N, 2) ground positions [m] of the walkers at ``t`` [s], stepped aside from ``eye_xy``."""
        xy = np.array([w.position(t) for w in self.walkers], dtype=np.float64).reshape(-1, 2)
        if eye_xy is not None and self.keep_off > 0 and len(xy):
            rel = xy - np.asarray(eye_xy, dtype=np.float64)
            dist = np.linalg.norm(rel, axis=1)
            near = dist < self.keep_off
            # Straight ahead of the eye when exactly on it: any bearing is as good.
            unit = np.where(dist[:, None] > 1e-9, rel / np.maximum(dist, 1e-9)[:, None], [1.0, 0.0])
            xy[near] = np.asarray(eye_xy)[None] + unit[near] * self.keep_off
        return xy

    def arrays(self, t, eye_xy=None):
        offset = np.repeat(self.positions(t, eye_xy), self._counts, axis=0)
        pos = self._pos.copy()
        pos[:, :, :2] += offset[:, None, :].astype(np.float32)
        return dict(positions=pos, normals=self._normals, uvs=self._uv, tints=self._tint, layers=self._layer,
                    lit=self._lit)
