"""A seeded, generated outdoor world for the camera simulator (no GL here).

The world is plain numpy geometry so that it can be built, inspected and
tested without OpenGL; :mod:`rosstuhl_sim.sim_render` draws it.

Frame: metres, x / y on the ground (REP 103: x east, y north, z up), the
ground at z = 0.

Geometry is a triangle soup with per-vertex attributes:

- ``positions`` (N, 3, 3) float32: the three corners of each triangle [m];
- ``normals`` (N, 3) float32: unit face normals (flat shading);
- ``uvs`` (N, 3, 2) float32: texture coordinates (textures repeat);
- ``tints`` (N, 3, 3) float32: RGB colour factors per corner, 0..1+;
- ``layers`` (N,) int16: index into ``textures`` ((L, S, S, 3) uint8 RGB);
- ``lit`` (N,) bool: False for emissive surfaces (landmarks keep their colour);
- ``object_of`` (N,) int32: index into ``objects``, -1 for the ground and
  the paved paths (the "flat" triangles, drawn first, behind everything).

:meth:`SimWorld.generate` lays paved paths along the given polylines, grass
elsewhere, and places objects of ten kinds (``objects[i].kind``; an eleventh, ``landmark``, by hand): buildings
with facade textures, walls, hedges, fences, trees, bushes, parked cars,
lamp posts, bollards and benches, all at least ``clearance`` metres from
every path.  :meth:`SimWorld.add_landmark` puts a distinctive, unlit object
at a known position (for tests).  :meth:`SimWorld.arrays` returns the
geometry with a few objects moved or removed (appearance changes).
"""

import dataclasses
import math

import numpy as np

__all__ = ["SimWorld", "WorldObject", "TEXTURE_NAMES", "TEXTURE_SIZE", "distance_to_polylines",
           "simplify_polyline"]

TEXTURE_SIZE = 256
TEXTURE_NAMES = ("grass", "paving", "facade_plaster", "facade_brick", "facade_concrete", "roof", "wall",
                 "bark", "foliage", "hedge", "metal", "wood", "white")
_LAYER = {name: i for i, name in enumerate(TEXTURE_NAMES)}
# Metres covered by one repeat of a texture (u, v).
_REPEAT = {"grass": (2.0, 2.0), "paving": (2.0, 2.0), "facade_plaster": (3.5, 3.2), "facade_brick": (3.0, 3.0),
           "facade_concrete": (4.0, 3.5), "roof": (4.0, 4.0), "wall": (2.0, 1.0), "bark": (1.0, 1.5),
           "foliage": (2.0, 2.0), "hedge": (1.5, 1.0), "metal": (1.0, 1.0), "wood": (1.5, 0.5),
           "white": (1.0, 1.0)}


@dataclasses.dataclass
class WorldObject:
    """One placed object: what it is, where it stands, whether appearance changes may move it."""

    # "building", "wall", "hedge", "fence", "tree", "bush", "car", "lamp_post", "bollard", "bench", "landmark"
    kind: str
    x: float        # [m] reference point on the ground (centre of the footprint)
    y: float
    radius: float   # [m] radius of a circle around (x, y) that holds the footprint
    height: float   # [m] top above the ground
    movable: bool = True


def distance_to_polylines(points, polylines):
    """Distance [m] of each point to the nearest segment of any polyline.

    Parameters
    ----------
    points : (M, 2) array [m]
    polylines : list of (K, 2) arrays [m]; a single point (K = 1) counts as a point

    Returns
    -------
    (M,) float64 array; +inf when there are no polylines.
    """
    p = np.asarray(points, dtype=np.float64).reshape(-1, 2)
    best = np.full(len(p), np.inf)
    for line in polylines:
        line = np.asarray(line, dtype=np.float64).reshape(-1, 2)
        if len(line) == 1:
            best = np.minimum(best, np.hypot(*(p - line[0]).T))
            continue
        a, b = line[:-1], line[1:]
        ab = b - a
        L2 = np.maximum(np.einsum("ij,ij->i", ab, ab), 1e-12)
        # (M, S) projections of every point on every segment, clamped to the segment.
        t = np.clip(((p[:, None, :] - a[None]) * ab[None]).sum(-1) / L2[None], 0.0, 1.0)
        q = a[None] + t[..., None] * ab[None]
        best = np.minimum(best, np.hypot(*(p[:, None, :] - q).transpose(2, 0, 1)).min(axis=1))
    return best


def simplify_polyline(line, tolerance=0.05):
    """Ramer-Douglas-Peucker: a sub-polyline of ``line`` (K, 2) within ``tolerance`` metres of it.

    Taught routes come as poses every few centimetres; the world's placement
    works on segments, so this keeps generation fast and the paving light.
    """
    line = np.asarray(line, dtype=np.float64).reshape(-1, 2)
    if len(line) <= 2:
        return line
    keep = np.zeros(len(line), bool)
    keep[[0, -1]] = True
    stack = [(0, len(line) - 1)]
    while stack:
        i, j = stack.pop()
        if j <= i + 1:
            continue
        d = distance_to_polylines(line[i + 1:j], [line[[i, j]]])
        k = int(np.argmax(d))
        if d[k] > tolerance:
            keep[i + 1 + k] = True
            stack += [(i, i + 1 + k), (i + 1 + k, j)]
    return line[keep]


# --- textures (procedural, seeded, tileable) ----------------------------------

def _noise(rng, size, scale, aspect=1.0):
    """Tileable smooth noise in [0, 1]: white noise low-passed in the Fourier domain.

    ``scale`` is the feature size in pixels; ``aspect`` > 1 stretches features along rows (v).
    """
    k = np.fft.fftfreq(size)
    kx, ky = np.meshgrid(k, k)
    filt = np.exp(-((kx * scale) ** 2 + (ky * scale * aspect) ** 2) * 4.0)
    n = np.real(np.fft.ifft2(np.fft.fft2(rng.normal(size=(size, size))) * filt))
    n -= n.min()
    return n / max(n.max(), 1e-12)


def _fbm(rng, size, scales, weights=None):
    weights = weights or [1.0 / (i + 1) for i in range(len(scales))]
    out = sum(w * _noise(rng, size, s) for s, w in zip(scales, weights))
    out -= out.min()
    return out / max(out.max(), 1e-12)


def _mix(a, b, t):
    t = np.asarray(t)[..., None]
    return np.asarray(a, dtype=np.float64) * (1 - t) + np.asarray(b, dtype=np.float64) * t


def _facade(rng, S, wall_rgb, glass_rgb, frame_rgb, bricks=False):
    wall = _mix(np.array(wall_rgb) * 0.85, np.array(wall_rgb) * 1.1, _fbm(rng, S, [40, 10, 3]))
    if bricks:
        rows, cols = 24, 8
        v, u = np.mgrid[0:S, 0:S]
        row = v * rows // S
        offset = (row % 2) * (S // cols // 2)
        mortar = ((v % (S // rows)) < 2) | (((u + offset) % (S // cols)) < 2)
        brick_tone = rng.uniform(0.8, 1.15, size=(rows, cols + 1))[row, ((u + offset) % S) * cols // S]
        wall = wall * brick_tone[..., None]
        wall[mortar] = np.array([185, 180, 170])
    img = wall
    # One window per repeat (one storey, one bay), a frame and a sill.
    x0, x1, y0, y1 = int(S * 0.25), int(S * 0.75), int(S * 0.2), int(S * 0.72)
    glass = _mix(np.array(glass_rgb) * 0.6, np.array(glass_rgb) * 1.3,
                 np.linspace(0, 1, y1 - y0)[:, None] * 0.6 + 0.4 * _noise(rng, S, 30)[y0:y1, x0:x1])
    img[y0 - 6:y1 + 6, x0 - 6:x1 + 6] = frame_rgb
    img[y0:y1, x0:x1] = glass
    img[y0:y1, (x0 + x1) // 2 - 3:(x0 + x1) // 2 + 3] = frame_rgb
    img[y1 + 6:y1 + 14, x0 - 12:x1 + 12] = np.array(frame_rgb) * 0.8
    return img


# Real ground textures: top views of the ground in blender-data's sky photographs (CC0), reprojected
# from the equirectangular image onto the ground plane: (photo, azimuth [deg], distance [m]) per layer.
_PHOTO_GROUND = {
    "grass": [("sunrise", 0.0, 2.5)],
    "paving": [("courtyard", 60.0, 2.2), ("sunset", 270.0, 2.5), ("forest", 90.0, 2.5)],  # one per world
}
_PHOTO_CAMERA_HEIGHT = 1.7  # [m] assumed height of the photographer's camera
_PHOTO_BALANCE = {"grass": (85.0, 115.0, 50.0)}  # mean RGB the photo is scaled to


def photo_ground(sky, azimuth_deg, distance, size_m, px, height=_PHOTO_CAMERA_HEIGHT):
    """A ``size_m`` square of the ground ``distance`` m from the camera of an equirectangular photo, top view.

    ``sky``: (H, W, 3) uint8, row 0 the zenith, column u at azimuth
    ``pi - 2 pi (u + 0.5) / W`` (rosstuhl_sim.sim_render.load_sky).  Returns (px, px, 3) uint8.
    """
    import cv2
    H, W = sky.shape[:2]
    a = math.radians(azimuth_deg)
    f = np.array([math.cos(a), math.sin(a)])
    left = np.array([-f[1], f[0]])
    t = (np.arange(px) + 0.5) / px * size_m - size_m / 2
    gx, gy = np.meshgrid(t, t)
    pts = distance * f[None, None] + gx[..., None] * left + gy[..., None] * f
    az = np.arctan2(pts[..., 1], pts[..., 0])
    el = -np.arctan2(height, np.hypot(pts[..., 0], pts[..., 1]))
    u = ((np.pi - az) / (2 * np.pi) * W - 0.5) % W
    v = (np.pi / 2 - el) / np.pi * H - 0.5
    return cv2.remap(sky, u.astype(np.float32), v.astype(np.float32), cv2.INTER_CUBIC,
                     borderMode=cv2.BORDER_WRAP)


def make_tileable(img):
    """Seamless repeat: the periodic component of the image (Moisan 2011, "periodic plus smooth"
    decomposition), after flattening the photo's lighting gradients."""
    import cv2
    f = img.astype(np.float64)
    n, m = f.shape[:2]
    low = cv2.GaussianBlur(f, (0, 0), n / 6)
    f = f / np.maximum(low, 1.0) * low.reshape(-1, 3).mean(axis=0)
    v = np.zeros_like(f)
    v[0] += f[-1] - f[0]
    v[-1] += f[0] - f[-1]
    v[:, 0] += f[:, -1] - f[:, 0]
    v[:, -1] += f[:, 0] - f[:, -1]
    q, r = np.meshgrid(np.arange(n), np.arange(m), indexing="ij")
    den = 2 * np.cos(2 * np.pi * q / n) + 2 * np.cos(2 * np.pi * r / m) - 4
    den[0, 0] = 1.0
    smooth_hat = np.fft.fft2(v, axes=(0, 1)) / den[..., None]
    smooth_hat[0, 0] = 0.0
    return np.clip(f - np.real(np.fft.ifft2(smooth_hat, axes=(0, 1))), 0, 255)


def _photo_layers(seed, size):
    """{layer: (size, size, 3) float RGB} from the sky photographs; {} when blender-data is not installed."""
    try:
        from rosstuhl_sim.skies import RendererUnavailable, load_sky
    except ImportError:
        return {}
    out = {}
    for layer, choices in _PHOTO_GROUND.items():
        name, az, dist = choices[seed % len(choices)]
        try:
            sky = load_sky(name)[0]
        except RendererUnavailable:
            return {}
        tile = make_tileable(photo_ground(sky, az, dist, _REPEAT[layer][0], size))
        if layer in _PHOTO_BALANCE:  # the sunrise's golden light: back to a daylight green
            tile *= np.array(_PHOTO_BALANCE[layer]) / tile.reshape(-1, 3).mean(axis=0)
        out[layer] = np.clip(tile, 0, 255)
    return out


def make_textures(seed=0, size=TEXTURE_SIZE, photos=True):
    """The texture layers of :data:`TEXTURE_NAMES`: (L, size, size, 3) uint8 RGB, seeded.

    With ``photos`` (and blender-data installed) grass and paving are real
    ground from the sky photographs (:data:`_PHOTO_GROUND`, one paving per
    seed), otherwise every layer is procedural.
    """
    rng = np.random.default_rng(seed)
    S = size
    t = {}
    n = _fbm(rng, S, [60, 20, 6, 2])
    grass = _mix([70, 105, 40], [120, 150, 60], n)
    grass *= (0.8 + 0.4 * _noise(rng, S, 1.2))[..., None]  # blades
    dry = _noise(rng, S, 50) > 0.72
    grass[dry] = _mix(grass[dry], [150, 140, 80], 0.5)
    t["grass"] = grass
    # Paving: square slabs with joints and weathering.
    v, u = np.mgrid[0:S, 0:S]
    slab = S // 4
    joints = ((u % slab) < 3) | ((v % slab) < 3)
    tone = rng.uniform(0.85, 1.1, size=(5, 5))[v // slab, u // slab]
    paving = _mix([120, 118, 112], [170, 168, 160], _fbm(rng, S, [30, 6, 1.5])) * tone[..., None]
    paving[joints] *= 0.55
    t["paving"] = paving
    t["facade_plaster"] = _facade(rng, S, [215, 195, 160], [60, 80, 100], [240, 240, 235])
    t["facade_brick"] = _facade(rng, S, [160, 75, 55], [50, 65, 85], [230, 225, 215], bricks=True)
    t["facade_concrete"] = _facade(rng, S, [150, 150, 148], [40, 55, 70], [70, 70, 75])
    tiles = ((v % (S // 8)) < 3)
    roof = _mix([70, 45, 40], [120, 70, 55], _fbm(rng, S, [20, 4]))
    roof[tiles] *= 0.6
    t["roof"] = roof
    wall = _mix([110, 105, 95], [175, 170, 155], _fbm(rng, S, [15, 4, 1.5]))
    wall[((v % (S // 2)) < 4) | (((u + (v // (S // 2)) * S // 4) % (S // 2)) < 4)] *= 0.6
    t["wall"] = wall
    t["bark"] = _mix([50, 35, 25], [110, 85, 60], _noise(rng, S, 3, aspect=12.0))
    leaves = _fbm(rng, S, [12, 4, 1.5])
    t["foliage"] = _mix([25, 55, 20], [90, 140, 50], leaves ** 1.5)
    t["hedge"] = _mix([20, 60, 25], [70, 120, 45], _fbm(rng, S, [6, 2, 1]))
    t["metal"] = _mix([60, 62, 66], [120, 122, 128], _noise(rng, S, 8, aspect=0.1))
    planks = ((v % (S // 4)) < 5)
    wood = _mix([110, 70, 40], [170, 120, 70], _noise(rng, S, 4, aspect=0.05))
    wood[planks] *= 0.5
    t["wood"] = wood
    t["white"] = np.full((S, S, 3), 255.0)
    if photos:
        t.update(_photo_layers(seed, S))
    return np.stack([np.clip(t[name], 0, 255).astype(np.uint8) for name in TEXTURE_NAMES])


# --- meshes ---------------------------------------------------------------------

class _Builder:
    """Collects triangles with attributes (see the module doc)."""

    def __init__(self):
        self.pos, self.uv, self.tint, self.layer, self.lit, self.obj = [], [], [], [], [], []

    def tri(self, p, uv, layer, tint=(1.0, 1.0, 1.0), lit=True, obj=-1):
        """Add triangles: p (T, 3, 3), uv (T, 3, 2); tint (3,) or (T, 3, 3)."""
        p = np.asarray(p, dtype=np.float32).reshape(-1, 3, 3)
        T = len(p)
        tint = np.asarray(tint, dtype=np.float32)
        tint = np.broadcast_to(tint if tint.ndim == 3 else tint.reshape(1, 1, 3), (T, 3, 3))
        self.pos.append(p)
        self.uv.append(np.asarray(uv, dtype=np.float32).reshape(T, 3, 2))
        self.tint.append(np.array(tint, dtype=np.float32))
        self.layer.append(np.full(T, _LAYER[layer], np.int16))
        self.lit.append(np.full(T, bool(lit)))
        self.obj.append(np.full(T, obj, np.int32))

    def quad(self, a, b, c, d, uv, layer, **kw):
        """Quad a-b-c-d (corners in order) with corner uvs (4, 2)."""
        uv = np.asarray(uv, dtype=np.float32)
        self.tri([[a, b, c], [a, c, d]], [[uv[0], uv[1], uv[2]], [uv[0], uv[2], uv[3]]], layer, **kw)

    def box(self, cx, cy, z0, sx, sy, sz, yaw, side, top=None, obj=-1, tint=(1.0, 1.0, 1.0), lit=True,
            bottom=False):
        """An upright box (footprint sx along yaw, sy across), sides textured by metres."""
        c, s = math.cos(yaw), math.sin(yaw)
        half = np.array([[sx, sy], [-sx, sy], [-sx, -sy], [sx, -sy]]) / 2.0
        corners = np.column_stack([cx + half[:, 0] * c - half[:, 1] * s, cy + half[:, 0] * s + half[:, 1] * c])
        ru, rv = _REPEAT[side]
        for i in range(4):
            p0, p1 = corners[i], corners[(i + 1) % 4]
            length = float(np.hypot(*(p1 - p0)))
            a, b = [*p0, z0], [*p1, z0]
            self.quad(a, b, [*p1, z0 + sz], [*p0, z0 + sz],
                      [[0, z0 / rv], [length / ru, z0 / rv], [length / ru, (z0 + sz) / rv], [0, (z0 + sz) / rv]],
                      side, obj=obj, tint=tint, lit=lit)
        top = top or side
        tu, tv = _REPEAT[top]
        zs = [z0 + sz] + ([z0] if bottom else [])
        for z in zs:
            q = [[*p, z] for p in corners]
            self.quad(*q, [[p[0] / tu, p[1] / tv] for p in corners], top, obj=obj, tint=tint, lit=lit)

    def prism(self, cx, cy, z0, r, h, n, layer, obj=-1, tint=(1.0, 1.0, 1.0), r_top=None):
        r_top = r if r_top is None else r_top
        ang = np.linspace(0, 2 * np.pi, n + 1)
        ru, rv = _REPEAT[layer]
        for i in range(n):
            a0, a1 = ang[i], ang[i + 1]
            b0 = [cx + r * math.cos(a0), cy + r * math.sin(a0), z0]
            b1 = [cx + r * math.cos(a1), cy + r * math.sin(a1), z0]
            t1 = [cx + r_top * math.cos(a1), cy + r_top * math.sin(a1), z0 + h]
            t0 = [cx + r_top * math.cos(a0), cy + r_top * math.sin(a0), z0 + h]
            u0, u1 = a0 * r / ru, a1 * r / ru
            self.quad(b0, b1, t1, t0, [[u0, z0 / rv], [u1, z0 / rv], [u1, (z0 + h) / rv], [u0, (z0 + h) / rv]],
                      layer, obj=obj, tint=tint)
        if r_top > 0:
            top = [[cx + r_top * math.cos(a), cy + r_top * math.sin(a), z0 + h] for a in ang[:n]]
            for i in range(1, n - 1):
                self.tri([[top[0], top[i], top[i + 1]]], [[[0, 0], [0.5, 0], [0.5, 0.5]]], layer, obj=obj, tint=tint)

    def blob(self, cx, cy, cz, rx, ry, rz, layer, rng, obj=-1, tint=(1.0, 1.0, 1.0), subdiv=1, lit=True,
             jitter=0.18):
        """A lumpy ellipsoid (tree crowns) from a subdivided icosahedron."""
        v, f = _icosphere(subdiv)
        v = v * (1.0 + rng.uniform(-jitter, jitter, size=(len(v), 1)))
        p = v[f] * np.array([rx, ry, rz]) + np.array([cx, cy, cz])
        ru, rv = _REPEAT[layer]
        uv = np.stack([(np.arctan2(v[f][..., 1], v[f][..., 0]) + np.pi) * max(rx, ry) / ru,
                       (v[f][..., 2] * rz + cz) / rv], axis=-1)
        self.tri(p, uv, layer, obj=obj, tint=tint, lit=lit)

    def arrays(self):
        pos = np.concatenate(self.pos) if self.pos else np.zeros((0, 3, 3), np.float32)
        return (pos, np.concatenate(self.uv) if self.uv else np.zeros((0, 3, 2), np.float32),
                np.concatenate(self.tint) if self.tint else np.zeros((0, 3, 3), np.float32),
                np.concatenate(self.layer) if self.layer else np.zeros(0, np.int16),
                np.concatenate(self.lit) if self.lit else np.zeros(0, bool),
                np.concatenate(self.obj) if self.obj else np.zeros(0, np.int32))


def _icosphere(subdiv):
    t = (1.0 + 5 ** 0.5) / 2.0
    v = np.array([[-1, t, 0], [1, t, 0], [-1, -t, 0], [1, -t, 0], [0, -1, t], [0, 1, t], [0, -1, -t], [0, 1, -t],
                  [t, 0, -1], [t, 0, 1], [-t, 0, -1], [-t, 0, 1]], dtype=np.float64)
    f = np.array([[0, 11, 5], [0, 5, 1], [0, 1, 7], [0, 7, 10], [0, 10, 11], [1, 5, 9], [5, 11, 4], [11, 10, 2],
                  [10, 7, 6], [7, 1, 8], [3, 9, 4], [3, 4, 2], [3, 2, 6], [3, 6, 8], [3, 8, 9], [4, 9, 5],
                  [2, 4, 11], [6, 2, 10], [8, 6, 7], [9, 8, 1]])
    for _ in range(subdiv):
        verts = list(v)
        cache = {}

        def mid(i, j):
            key = (min(i, j), max(i, j))
            if key not in cache:
                verts.append((verts[i] + verts[j]) / 2.0)
                cache[key] = len(verts) - 1
            return cache[key]
        nf = []
        for a, b, c in f:
            ab, bc, ca = mid(a, b), mid(b, c), mid(c, a)
            nf += [[a, ab, ca], [b, bc, ab], [c, ca, bc], [ab, bc, ca]]
        v, f = np.array(verts), np.array(nf)
    v /= np.linalg.norm(v, axis=1, keepdims=True)
    return v, f


def _face_normals(pos, object_of, objects):
    """Unit face normals, pointing up for the ground and away from each object's centre otherwise.

    (Triangle winding is not consistent across the builders; shading wants outward normals.)
    """
    centre = np.zeros((len(pos), 3))
    if objects:
        table = np.array([[o.x, o.y, o.height / 2] for o in objects])
        has = object_of >= 0
        centre[has] = table[object_of[has]]
    out = np.where((object_of >= 0)[:, None], pos.mean(axis=1) - centre, np.array([0.0, 0.0, 1.0]))
    return oriented_normals(pos, out)


def oriented_normals(pos, out):
    """(N, 3) float32 unit normals of the triangles ``pos`` (N, 3, 3), each turned to agree with ``out`` (N, 3)."""
    n = np.cross(pos[:, 1] - pos[:, 0], pos[:, 2] - pos[:, 0])
    n /= np.maximum(np.linalg.norm(n, axis=1, keepdims=True), 1e-12)
    flip = np.einsum("ij,ij->i", n, out) < 0
    n[flip] *= -1
    return n.astype(np.float32)


# --- the world ----------------------------------------------------------------------

class SimWorld:
    """Geometry, textures and objects of a simulated world (see the module doc).

    Build one with :meth:`generate` (or ``SimWorld()`` for an empty one, ground
    only after :meth:`add_ground`); attributes are read-only by convention.
    """

    SIMPLIFY = 0.05  # [m] tolerance of the polylines generation works on

    def __init__(self, textures=None, paths=(), clearance=0.0):
        self.textures = make_textures(0) if textures is None else textures
        self.paths = [np.asarray(p, dtype=np.float64).reshape(-1, 2) for p in paths]
        if any(len(p) == 0 or not np.all(np.isfinite(p)) for p in self.paths):
            raise ValueError("SimWorld: every path must be a non-empty (K, 2) array of finite metres")
        # What generation works on: within SIMPLIFY m of the paths (placement keeps that much more clearance).
        self._simple = [simplify_polyline(p, self.SIMPLIFY) for p in self.paths]
        self.clearance = float(clearance)
        self.objects = []
        self.bounds = (0.0, 0.0, 0.0, 0.0)  # (xmin, ymin, xmax, ymax) of the ground [m]
        self._b = _Builder()
        self._cache = None
        self.version = 0  # counts changes of the geometry (the renderer re-uploads when it changes)

    # --- building blocks -----------------------------------------------------------
    def _add_object(self, kind, x, y, radius, height, movable=True):
        self.objects.append(WorldObject(kind, float(x), float(y), float(radius), float(height), movable))
        self._cache = None
        self.version += 1
        return len(self.objects) - 1

    def add_ground(self, bounds, seed=0, path_width=2.0):
        """Grass over ``bounds`` (xmin, ymin, xmax, ymax) [m] and paved paths along ``self.paths``."""
        rng = np.random.default_rng(seed)
        x0, y0, x1, y1 = (float(v) for v in bounds)
        self.bounds = (x0, y0, x1, y1)
        cell = max(4.0, max(x1 - x0, y1 - y0) / 120.0)
        nx, ny = max(1, int(math.ceil((x1 - x0) / cell))), max(1, int(math.ceil((y1 - y0) / cell)))
        xs, ys = np.linspace(x0, x1, nx + 1), np.linspace(y0, y1, ny + 1)
        # Smoothly varying tint per grid vertex: no two places of the lawn look alike.
        tone = np.clip(1.0 + 0.18 * rng.normal(size=(ny + 1, nx + 1)), 0.6, 1.4)
        hue = 0.08 * rng.normal(size=(ny + 1, nx + 1))
        X, Y = np.meshgrid(xs, ys)
        P = np.stack([X, Y, np.zeros_like(X)], -1)
        tint = np.stack([tone * (1 + hue), tone, tone * (1 - hue)], -1)
        ru, rv = _REPEAT["grass"]
        UV = np.stack([X / ru, Y / rv], -1)
        a, b, c, d = (slice(0, -1), slice(0, -1)), (slice(0, -1), slice(1, None)), (slice(1, None), slice(1, None)), \
            (slice(1, None), slice(0, -1))
        for arr_tri in ((a, b, c), (a, c, d)):
            p = np.stack([P[s].reshape(-1, 3) for s in arr_tri], 1)
            uv = np.stack([UV[s].reshape(-1, 2) for s in arr_tri], 1)
            tt = np.stack([tint[s].reshape(-1, 3) for s in arr_tri], 1)
            self._b.tri(p, uv, "grass", tint=tt)
        w = path_width / 2.0
        pu, pv = _REPEAT["paving"]
        for line in self._simple:
            for p0, p1 in zip(line[:-1], line[1:]):
                d = p1 - p0
                L = float(np.hypot(*d))
                if L < 1e-9:
                    continue
                n = np.array([-d[1], d[0]]) / L * w
                q = [p0 + n, p0 - n, p1 - n, p1 + n]
                self._b.quad(*[[*v, 0.0] for v in q], [[v[0] / pu, v[1] / pv] for v in q], "paving")
            for p in line:  # round joints
                ang = np.linspace(0, 2 * np.pi, 13)
                ring = [[p[0] + w * math.cos(t), p[1] + w * math.sin(t), 0.0] for t in ang[:-1]]
                for i in range(1, 11):
                    q = [ring[0], ring[i], ring[i + 1]]
                    self._b.tri([q], [[[v[0] / pu, v[1] / pv] for v in q]], "paving")
        self._cache = None
        self.version += 1

    def add_landmark(self, x, y, z, size=0.3, color=(0, 0, 255), shape="box"):
        """A distinctive unlit object centred at (x, y, z) [m]; returns its object index.

        ``color`` is BGR 0..255 (the renderer's output order) and is drawn
        exactly (no lighting), so tests can find it by colour.  ``shape`` is
        ``"box"`` (a cube of side ``size``) or ``"ball"`` (a sphere of diameter ``size``).
        Landmarks are never moved or removed by appearance changes.
        """
        rgb = np.array(color[::-1], dtype=np.float32) / 255.0
        i = self._add_object("landmark", x, y, size * 0.75, z + size / 2, movable=False)
        if shape == "box":
            self._b.box(x, y, z - size / 2, size, size, size, 0.0, "white", obj=i, tint=rgb, lit=False, bottom=True)
        elif shape == "ball":
            self._b.blob(x, y, z, size / 2, size / 2, size / 2, "white", np.random.default_rng(0), obj=i, tint=rgb,
                         subdiv=2, lit=False, jitter=0.0)
        else:
            raise ValueError(f"add_landmark: unknown shape {shape!r} (expected 'box' or 'ball')")
        return i

    def add_building(self, x, y, length, depth, height, yaw, facade="facade_plaster", tint=(1, 1, 1)):
        i = self._add_object("building", x, y, math.hypot(length, depth) / 2, height)
        self._b.box(x, y, 0.0, length, depth, height, yaw, facade, top="roof", obj=i, tint=tint)
        return i

    def add_wall(self, x, y, length, thickness, height, yaw):
        i = self._add_object("wall", x, y, math.hypot(length, thickness) / 2, height)
        self._b.box(x, y, 0.0, length, thickness, height, yaw, "wall", obj=i)
        return i

    def add_hedge(self, x, y, length, thickness, height, yaw, tint=(1, 1, 1)):
        i = self._add_object("hedge", x, y, math.hypot(length, thickness) / 2, height)
        self._b.box(x, y, 0.0, length, thickness, height, yaw, "hedge", obj=i, tint=tint)
        return i

    def add_tree(self, x, y, height, crown_radius, rng, detail=1):
        i = self._add_object("tree", x, y, crown_radius, height)
        trunk_h = height * rng.uniform(0.35, 0.5)
        self._b.prism(x, y, 0.0, 0.12 + 0.03 * height, trunk_h + crown_radius * 0.5, 6, "bark", obj=i,
                      r_top=0.08 + 0.02 * height)
        crown_h = height - trunk_h
        tone = rng.uniform(0.75, 1.2)
        self._b.blob(x, y, trunk_h + crown_h / 2, crown_radius, crown_radius * rng.uniform(0.85, 1.15),
                     crown_h / 2, "foliage", rng, obj=i, tint=(tone * rng.uniform(0.85, 1.1), tone, tone * 0.9),
                     subdiv=detail)
        return i

    def add_post(self, x, y, height, kind="lamp_post"):
        i = self._add_object(kind, x, y, 0.2, height)
        if kind == "lamp_post":
            self._b.prism(x, y, 0.0, 0.07, height, 6, "metal", obj=i, r_top=0.05)
            self._b.box(x, y, height, 0.45, 0.25, 0.15, 0.0, "metal", obj=i, tint=(0.6, 0.6, 0.6), bottom=True)
        else:
            self._b.prism(x, y, 0.0, 0.1, height, 8, "metal", obj=i, tint=(0.9, 0.45, 0.2))
        return i

    def add_bush(self, x, y, radius, rng):
        i = self._add_object("bush", x, y, radius, radius * 1.3)
        tone = rng.uniform(0.7, 1.2)
        self._b.blob(x, y, radius * 0.6, radius, radius * rng.uniform(0.8, 1.2), radius * 0.7, "hedge", rng, obj=i,
                     tint=(tone * rng.uniform(0.8, 1.2), tone, tone * rng.uniform(0.7, 1.0)), subdiv=0, jitter=0.25)
        return i

    def add_car(self, x, y, yaw, colour):
        """A parked car of 4.2 x 1.8 m (body, cabin, wheels); ``colour`` RGB 0..1."""
        i = self._add_object("car", x, y, 2.35, 1.5)
        c, s = math.cos(yaw), math.sin(yaw)
        self._b.box(x, y, 0.3, 4.2, 1.8, 0.7, yaw, "metal", obj=i, tint=colour, bottom=True)
        self._b.box(x - 0.3 * c, y - 0.3 * s, 1.0, 2.2, 1.6, 0.5, yaw, "metal",
                    obj=i, tint=tuple(0.35 * v + 0.05 for v in colour))
        for ax, ay in ((1.35, 0.8), (1.35, -0.8), (-1.35, 0.8), (-1.35, -0.8)):
            self._b.box(x + ax * c - ay * s, y + ax * s + ay * c, 0.0, 0.6, 0.22, 0.6, yaw, "metal", obj=i,
                        tint=(0.15, 0.15, 0.15))
        return i

    def add_fence(self, x, y, length, height, yaw):
        """A wooden fence: posts every 2 m and two rails."""
        i = self._add_object("fence", x, y, length / 2 + 0.1, height)
        c, s = math.cos(yaw), math.sin(yaw)
        n = max(2, int(round(length / 2.0)) + 1)
        for t in np.linspace(-length / 2, length / 2, n):
            self._b.box(x + t * c, y + t * s, 0.0, 0.1, 0.1, height, yaw, "wood", obj=i)
        for z in (height * 0.35, height * 0.8):
            self._b.box(x, y, z, length, 0.04, 0.1, yaw, "wood", obj=i, tint=(0.9, 0.85, 0.8), bottom=True)
        return i

    def add_bench(self, x, y, yaw):
        """A bench of 1.6 m; its back on the far side of ``yaw``'s left normal (it faces yaw + 90 deg)."""
        i = self._add_object("bench", x, y, 0.9, 0.9)
        c, s = math.cos(yaw), math.sin(yaw)
        back = (-0.22 * -s, -0.22 * c)  # behind the seat
        self._b.box(x, y, 0.42, 1.6, 0.42, 0.06, yaw, "wood", obj=i)
        self._b.box(x + back[0], y + back[1], 0.5, 1.6, 0.05, 0.4, yaw, "wood", obj=i)
        for sx in (-0.7, 0.7):
            self._b.box(x + sx * c, y + sx * s, 0.0, 0.06, 0.42, 0.42, yaw, "metal", obj=i)
        return i

    # --- generation ----------------------------------------------------------------
    @classmethod
    def generate(cls, seed=0, paths=(), clearance=1.2, margin=60.0, path_width=2.0, density=1.0):
        """A seeded world around ``paths``.

        Parameters
        ----------
        seed : int
            Same seed and paths, same world.
        paths : list of (K, 2) arrays [m]
            Polylines (e.g. the taught route) paved ``path_width`` wide; every
            object keeps at least ``max(clearance, path_width / 2)`` metres from every path.
        clearance : float [m]
        margin : float [m]
            The ground extends this far beyond the paths' bounding box (at
            least 40 m around the origin when there are no paths); objects
            fill it up to ``0.85 margin``.
        density : float
            Scales the number of scattered trees and buildings (0: only the
            objects along the paths).
        """
        rng = np.random.default_rng(seed)
        world = cls(make_textures(seed), paths, clearance)
        pts = np.concatenate(world.paths) if world.paths else np.zeros((1, 2))
        lo, hi = pts.min(axis=0) - margin, pts.max(axis=0) + margin
        world.add_ground((lo[0], lo[1], hi[0], hi[1]), seed=seed, path_width=path_width)
        keep = max(float(clearance), path_width / 2.0 + 0.1) + cls.SIMPLIFY
        placer = _Placer(world, keep, lo + 0.15 * margin, hi - 0.15 * margin)
        for line in world._simple:
            placer.along(line, rng)
        placer.scatter(rng, density)
        return world

    # --- queries ----------------------------------------------------------------------
    def distance_to_paths(self, points):
        """(M,) distance [m] of ground points (M, 2) to the nearest path (within SIMPLIFY m)."""
        return distance_to_polylines(points, self._simple)

    def arrays(self, moved_fraction=0.0, removed_fraction=0.0, seed=0, move_distance=1.0):
        """The geometry (module doc) with some movable objects moved or removed.

        Returns a dict of ``positions, normals, uvs, tints, layers, lit, object_of``.
        A fraction ``removed_fraction`` of the movable objects is left out,
        another ``moved_fraction`` is shifted by ``move_distance`` metres in a
        random direction (only where it keeps the clearance to the paths);
        chosen by ``seed``.
        """
        if self._cache is None:
            pos, uv, tint, layer, lit, obj = self._b.arrays()
            self._cache = dict(positions=pos, normals=_face_normals(pos, obj, self.objects), uvs=uv, tints=tint,
                               layers=layer, lit=lit, object_of=obj)
        out = dict(self._cache)
        if moved_fraction <= 0 and removed_fraction <= 0:
            return out
        rng = np.random.default_rng(seed)
        movable = np.array([i for i, o in enumerate(self.objects) if o.movable], dtype=np.int64)
        order = rng.permutation(movable)
        n_rem = int(round(removed_fraction * len(movable)))
        n_mov = int(round(moved_fraction * len(movable)))
        removed, moved = order[:n_rem], order[n_rem:n_rem + n_mov]
        obj = out["object_of"]
        pos = out["positions"].copy()
        keep_dist = max(self.clearance, 0.0)
        for i in moved:
            sel = obj == i
            for _ in range(8):  # a few directions; an object hemmed in by the path stays put
                a = rng.uniform(0, 2 * np.pi)
                d = np.array([math.cos(a), math.sin(a)]) * move_distance
                xy = pos[sel][:, :, :2].reshape(-1, 2) + d
                if self.distance_to_paths(xy).min() >= keep_dist + self.SIMPLIFY:
                    pos[sel, :, 0] += d[0]
                    pos[sel, :, 1] += d[1]
                    break
        keep = ~np.isin(obj, removed)
        out["positions"] = pos
        return {k: v[keep] for k, v in out.items()}

    @property
    def triangle_count(self):
        return len(self.arrays()["positions"])

    def summary(self):
        """{kind: count} of the placed objects."""
        counts = {}
        for o in self.objects:
            counts[o.kind] = counts.get(o.kind, 0) + 1
        return counts


class _Placer:
    """Places objects with the paths' clearance and without overlapping each other."""

    def __init__(self, world, keep, lo, hi):
        self.w, self.keep, self.lo, self.hi = world, keep, np.asarray(lo), np.asarray(hi)
        self.circles = []  # (x, y, r) of placed footprints

    def _free(self, footprint, x, y, r):
        """Footprint (M, 2) points off the paths and the circle (x, y, r) off other objects."""
        if np.any(footprint < self.lo) or np.any(footprint > self.hi):
            return False
        if self.w.paths and self.w.distance_to_paths(footprint).min() < self.keep:
            return False
        for cx, cy, cr in self.circles:
            if math.hypot(cx - x, cy - y) < cr + r:
                return False
        return True

    @staticmethod
    def _rect(x, y, sx, sy, yaw, step=0.25):
        """Points on the outline of a rotated rectangle (and its centre)."""
        c, s = math.cos(yaw), math.sin(yaw)
        pts = [(0.0, 0.0)]
        nx, ny = max(2, int(sx / step) + 1), max(2, int(sy / step) + 1)
        for u in np.linspace(-sx / 2, sx / 2, nx):
            pts += [(u, -sy / 2), (u, sy / 2)]
        for v in np.linspace(-sy / 2, sy / 2, ny):
            pts += [(-sx / 2, v), (sx / 2, v)]
        p = np.array(pts)
        return np.column_stack([x + p[:, 0] * c - p[:, 1] * s, y + p[:, 0] * s + p[:, 1] * c])

    @staticmethod
    def _circle(x, y, r, n=16):
        a = np.linspace(0, 2 * np.pi, n, endpoint=False)
        return np.column_stack([x + r * np.cos(a), y + r * np.sin(a)])

    def rect(self, x, y, sx, sy, yaw, pad=0.3):
        fp = self._rect(x, y, sx, sy, yaw)
        r = math.hypot(sx, sy) / 2
        if not self._free(fp, x, y, r + pad):
            return False
        self.circles.append((x, y, r))
        return True

    def disc(self, x, y, r, pad=0.2):
        if not self._free(self._circle(x, y, r), x, y, r + pad):
            return False
        self.circles.append((x, y, r))
        return True

    def along(self, line, rng):
        """Objects beside one path: buildings, walls, hedges, alley trees, posts, benches."""
        seg = np.diff(line, axis=0)
        lengths = np.hypot(*seg.T)
        total = float(lengths.sum())
        if total < 1e-6:
            return
        cum = np.concatenate([[0.0], np.cumsum(lengths)])

        def at(s):
            i = int(np.clip(np.searchsorted(cum, s, side="right") - 1, 0, len(seg) - 1))
            t = (s - cum[i]) / max(lengths[i], 1e-12)
            p = line[i] + t * seg[i]
            yaw = math.atan2(seg[i][1], seg[i][0])
            return p, yaw, np.array([-math.sin(yaw), math.cos(yaw)])

        keep = self.keep
        w = self.w
        # Benches and lamp posts first: they sit closest to the path.
        for s in np.arange(rng.uniform(5, 15), total, 37.0):
            p, yaw, n = at(s)
            side = rng.choice([-1, 1])
            q = p + side * n * (keep + 0.5)
            by = yaw + math.pi if side > 0 else yaw  # the seat faces the path (yaw + 90 deg)
            if self.rect(q[0], q[1], 1.7, 0.6, by, pad=0.1):
                w.add_bench(q[0], q[1], by)
        for s in np.arange(rng.uniform(0, 10), total, 19.0):
            p, yaw, n = at(s)
            side = 1 if (int(s) // 19) % 2 else -1
            q = p + side * n * (keep + 0.3)
            if self.disc(q[0], q[1], 0.25, pad=0.05):
                w.add_post(q[0], q[1], rng.uniform(3.5, 4.5), "lamp_post")
        for s in np.arange(rng.uniform(0, 6), total, 11.0):
            if rng.random() < 0.35:
                p, yaw, n = at(s)
                q = p + rng.choice([-1, 1]) * n * (keep + 0.2)
                if self.disc(q[0], q[1], 0.15, pad=0.05):
                    w.add_post(q[0], q[1], rng.uniform(0.7, 1.0), "bollard")
        # Hedges and low walls in stretches.
        s = rng.uniform(0, 8)
        while s < total:
            p, yaw, n = at(s)
            length = rng.uniform(3, 9)
            side = rng.choice([-1, 1])
            kind = rng.choice(["hedge", "wall", "fence", "none", "none"])
            off = keep + rng.uniform(1.0, 3.0)
            q = p + side * n * off
            if kind == "hedge" and self.rect(q[0], q[1], length, 0.7, yaw):
                w.add_hedge(q[0], q[1], length, 0.7, rng.uniform(0.8, 1.6), yaw,
                            tint=(rng.uniform(0.8, 1.1), rng.uniform(0.9, 1.1), 1.0))
            elif kind == "wall" and self.rect(q[0], q[1], length, 0.3, yaw):
                w.add_wall(q[0], q[1], length, 0.3, rng.uniform(0.6, 2.2), yaw)
            elif kind == "fence" and self.rect(q[0], q[1], length, 0.2, yaw):
                w.add_fence(q[0], q[1], length, rng.uniform(0.9, 1.3), yaw)
            s += length + rng.uniform(3, 10)
        # Alley trees.
        for s in np.arange(rng.uniform(0, 5), total, 9.0):
            if rng.random() < 0.6:
                p, yaw, n = at(s)
                r = rng.uniform(1.2, 2.5)
                q = p + rng.choice([-1, 1]) * n * (keep + r + rng.uniform(1.5, 4.0))
                if self.disc(q[0], q[1], r, pad=0.3):
                    w.add_tree(q[0], q[1], rng.uniform(4, 9), r, rng)
        # Bushes near the path.
        for s in np.arange(rng.uniform(0, 4), total, 6.0):
            if rng.random() < 0.5:
                p, yaw, n = at(s + rng.uniform(-2, 2))
                r = rng.uniform(0.4, 1.0)
                q = p + rng.choice([-1, 1]) * n * (keep + r + rng.uniform(0.3, 5.0))
                if self.disc(q[0], q[1], r, pad=0.2):
                    w.add_bush(q[0], q[1], r, rng)
        # Rows of parked cars.
        palette = [(0.7, 0.1, 0.1), (0.1, 0.2, 0.6), (0.85, 0.85, 0.85), (0.1, 0.1, 0.1), (0.5, 0.5, 0.55),
                   (0.9, 0.7, 0.1), (0.2, 0.45, 0.25)]
        for s in np.arange(rng.uniform(10, 30), total, 55.0):
            side = rng.choice([-1, 1])
            for k in range(int(rng.integers(2, 6))):
                p, yaw, n = at(min(s + 2.6 * k, total))
                q = p + side * n * (keep + rng.uniform(3.5, 4.5))
                cy = yaw + math.pi / 2 + rng.normal(0, 0.05)  # parked across the path's direction
                if self.rect(q[0], q[1], 4.3, 1.9, cy, pad=0.1):
                    w.add_car(q[0], q[1], cy, palette[int(rng.integers(len(palette)))])
        # Buildings facing the path.
        facades = ["facade_plaster", "facade_brick", "facade_concrete"]
        for s in np.arange(rng.uniform(0, 10), total, 16.0):
            p, yaw, n = at(s)
            for side in (-1, 1):
                if rng.random() < 0.45:
                    continue
                length, depth = rng.uniform(8, 18), rng.uniform(6, 12)
                q = p + side * n * (keep + rng.uniform(6, 14) + depth / 2)
                if self.rect(q[0], q[1], length, depth, yaw, pad=1.0):
                    tone = rng.uniform(0.85, 1.15)
                    w.add_building(q[0], q[1], length, depth, rng.uniform(4, 14), yaw, rng.choice(facades),
                                   tint=(tone, tone * rng.uniform(0.95, 1.05), tone * rng.uniform(0.9, 1.05)))

    def scatter(self, rng, density):
        """Trees and buildings everywhere else (fewer far out)."""
        area = float(np.prod(self.hi - self.lo))
        facades = ["facade_plaster", "facade_brick", "facade_concrete"]
        for _ in range(int(density * area / 2500)):
            x, y = rng.uniform(self.lo, self.hi)
            length, depth, yaw = rng.uniform(8, 25), rng.uniform(6, 15), rng.uniform(0, np.pi)
            if self.rect(x, y, length, depth, yaw, pad=2.0):
                self.w.add_building(x, y, length, depth, rng.uniform(5, 18), yaw, rng.choice(facades))
        for _ in range(int(density * area / 350)):
            x, y = rng.uniform(self.lo, self.hi)
            r = rng.uniform(1.0, 3.0)
            near = self.w.distance_to_paths([[x, y]])[0] < 30 if self.w.paths else True
            if self.disc(x, y, r, pad=0.5):
                self.w.add_tree(x, y, rng.uniform(4, 12), r, rng, detail=1 if near else 0)
