"""Headless OpenGL renderer of an omnidirectional camera in a :class:`~rosstuhl_sim.sim_world.SimWorld`.

Runs on the CPU: Debian's ``python3-moderngl`` + ``python3-glcontext`` with
the EGL backend on Mesa's llvmpipe (no X server, no GPU).  Each frame:

1. the six faces of a cube map around the camera (axis-aligned in the
   world, ``cube_size`` px each) are drawn into one (6 S x S) texture: the
   ground and the paved paths first without depth (nothing lies below the
   ground), then every object with depth;
2. the atlas is read back and the lens pass (:mod:`rosstuhl_sim.lens_pass`,
   on the CPU with OpenCV) makes the camera image: a lookup table holds,
   per image pixel, the atlas and sky coordinates of its viewing direction
   in the chair's frame computed by the camera model itself
   (:meth:`omnicam.models.CameraModel.directions`), so the simulator and
   :func:`omnicam.unwrap.unwrap` share one model; the pass samples the cube
   map, or the sky photograph where nothing was drawn, applies gain, gamma
   and sensor noise: (model.height, model.width, 3) uint8 BGR, black
   outside the valid ring.  Cube faces (and parts of faces) the table never
   samples are not drawn (:func:`rosstuhl_sim.lens_pass.faces_in_use`).

:meth:`OmniRenderer.render_depth` also returns the depth image: the cube
pass writes, beside each fragment's colour, its Euclidean distance from the
camera centre (and whether it belongs to an object or to the ground), and a
second lens pass looks that up per pixel, so the depth is the metric range
along the pixel's own ray for any camera model (float32 metres; ``inf`` for
the sky, NaN outside the valid ring).

The sky (far field) is one of Blender's CC0 equirectangular photographs
(Debian ``blender-data``, ``studiolights/world/*.exr``, by Greg Zaal,
HDRI Haven), tone-mapped once; its brightest direction is the sun that
lights the world.

Without moderngl / glcontext / EGL every entry point raises
:class:`RendererUnavailable` with the missing piece named.
"""

import dataclasses
import math
import os

import numpy as np

from omnicam.models import CameraModel
from .lens_pass import LensPass, NoiseBank, Tone, faces_in_use
from .skies import OUTDOOR_SKIES, SKY_DIR, RendererUnavailable, load_sky, sky_names  # noqa: F401 (this module's API)

__all__ = ["Appearance", "OmniRenderer", "RendererUnavailable", "CONFIG_DIR", "SKY_DIR", "OUTDOOR_SKIES",
           "sky_names", "load_sky"]

# The shipped calibrations (sim_fisheye.yaml, ...): beside the sources, or in the install space's share/.
CONFIG_DIR = os.path.normpath(os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "config"))
if not os.path.isdir(CONFIG_DIR):
    try:
        import rospkg
        CONFIG_DIR = os.path.join(rospkg.RosPack().get_path("rosstuhl_sim"), "config")
    except Exception:  # no ROS environment: keep the source-tree guess for the error message
        pass


@dataclasses.dataclass(frozen=True)
class Appearance:
    """How the world looks (not where things are, unless objects are moved or removed).

    sky : str
        Name of a sky photograph in :data:`SKY_DIR` without ``.exr``
        (:func:`sky_names`); the outdoor ones (:data:`OUTDOOR_SKIES`):
        ``city`` (default: overcast, open sky over a distant skyline),
        ``forest``, ``night``, ``sunrise``, ``sunset``; ``courtyard`` has a
        roof overhead, ``interior`` and ``studio`` are rooms.
    sky_yaw_deg : float
        Turns the sky (and with it the sun) about the vertical [deg].
    gain, gamma : float
        Output value ``255 * clip(gain * v, 0, 1) ** gamma`` for a rendered ``v`` in 0..1.
    noise_sigma : float
        Standard deviation of Gaussian sensor noise [8-bit grey levels], fresh each frame.
    seed : int
        Seeds the sensor noise and which objects are moved / removed.
    moved_fraction, removed_fraction : float
        Fractions 0..1 of the movable objects (not landmarks) shifted by
        ``move_distance`` metres or left out (:meth:`SimWorld.arrays`).
    people : int
        People walking by the world's paths (0..64; :mod:`rosstuhl_sim.pedestrians`),
        placed by ``seed``; where they are depends on the time passed to
        :meth:`OmniRenderer.render` (the image's stamp).
    people_speed : float
        Their mean walking speed [m/s].
    """

    sky: str = "city"
    sky_yaw_deg: float = 0.0
    gain: float = 1.0
    gamma: float = 1.0
    noise_sigma: float = 0.0
    seed: int = 0
    moved_fraction: float = 0.0
    removed_fraction: float = 0.0
    move_distance: float = 1.0
    people: int = 0
    people_speed: float = 1.2

    def __post_init__(self):
        for name in ("gain", "gamma"):
            v = getattr(self, name)
            if not (np.isfinite(v) and v > 0):
                raise ValueError(f"Appearance.{name}: must be > 0, got {v!r}")
        if not (np.isfinite(self.noise_sigma) and self.noise_sigma >= 0):
            raise ValueError(f"Appearance.noise_sigma: must be >= 0, got {self.noise_sigma!r}")
        for name in ("moved_fraction", "removed_fraction"):
            v = getattr(self, name)
            if not 0 <= v <= 1:
                raise ValueError(f"Appearance.{name}: must be in [0, 1], got {v!r}")
        if self.moved_fraction + self.removed_fraction > 1:
            raise ValueError("Appearance: moved_fraction + removed_fraction must not exceed 1")
        from .pedestrians import MAX_WALKERS
        whole = isinstance(self.people, (int, np.integer)) and not isinstance(self.people, bool)
        if not (whole and 0 <= self.people <= MAX_WALKERS):
            raise ValueError(f"Appearance.people: must be a whole number in 0..{MAX_WALKERS}, got {self.people!r}")
        if not (np.isfinite(self.people_speed) and 0 < self.people_speed <= 5):
            raise ValueError(f"Appearance.people_speed: must be in (0, 5] m/s, got {self.people_speed!r}")

    def people_key(self):
        """What the walkers depend on (who walks where; not the time)."""
        return (self.people, self.people_speed, self.seed) if self.people else None

    def geometry_key(self):
        """What the uploaded geometry depends on (the walkers are drawn apart: :meth:`people_key`)."""
        return (self.moved_fraction, self.removed_fraction, self.seed if (self.moved_fraction or
                                                                          self.removed_fraction) else 0,
                self.move_distance)


_GEOMETRY_VS = """
#version 330
uniform mat4 mvp;
in vec3 in_pos;
in vec3 in_normal;
in vec2 in_uv;
in vec3 in_tint;
in float in_layer;
in float in_lit;
out vec3 v_normal;
out vec2 v_uv;
out vec3 v_tint;
out vec3 v_pos;
flat out float v_layer;
flat out float v_lit;
void main() {
    gl_Position = mvp * vec4(in_pos, 1.0);
    v_normal = in_normal; v_uv = in_uv; v_tint = in_tint; v_layer = in_layer; v_lit = in_lit; v_pos = in_pos;
}
"""

_GEOMETRY_FS = """
#version 330
uniform sampler2DArray textures;
uniform vec3 sun;
uniform vec3 sun_rgb;
uniform vec3 ambient_rgb;
uniform vec3 eye;            // camera centre, world frame [m]
uniform float is_object;     // 1 while objects are drawn, 0 for the ground and the paths
in vec3 v_normal;
in vec2 v_uv;
in vec3 v_tint;
in vec3 v_pos;
flat in float v_layer;
flat in float v_lit;
layout(location = 0) out vec4 f_color;
layout(location = 1) out vec2 f_range;  // metric distance from the camera centre [m], is_object
void main() {
    f_range = vec2(distance(v_pos, eye), is_object);
    vec3 c = texture(textures, vec3(v_uv, v_layer)).rgb * v_tint;
    if (v_lit > 0.5) {
        // Two-sided: walls and crowns are lit from whichever side the sun is.
        float d = abs(dot(normalize(v_normal), sun));
        float up = 0.5 + 0.5 * v_normal.z;  // sky light reaches upward faces more
        c *= ambient_rgb * (0.6 + 0.4 * up) + sun_rgb * d;
    }
    f_color = vec4(c, 1.0);
}
"""

_LENS_VS = """
#version 330
in vec2 in_xy;
void main() { gl_Position = vec4(in_xy, 0.0, 1.0); }
"""


# The depth lens pass: per image pixel the range the cube faces hold in that pixel's direction.  Sampled
# NEAREST: interpolating would invent ranges between a near edge and the far background behind it.
_DEPTH_FS = """
#version 330
uniform sampler2D lut;
uniform sampler2D cube_range;  // per cube texel: (distance [m], is_object); 0 distance = nothing drawn
out vec2 f_range;
void main() {
    vec4 l = texelFetch(lut, ivec2(gl_FragCoord.xy), 0);
    if (l.x < 0.0) { f_range = vec2(-1.0, 0.0); return; }  // outside the valid ring
    f_range = texture(cube_range, l.xy).rg;
}
"""


def _face_bases():
    """(6, 3, 3) rows right, up, forward of the cube faces +x, -x, +y, -y, +z, -z."""
    out = []
    for f, u in (((1, 0, 0), (0, 0, 1)), ((-1, 0, 0), (0, 0, 1)), ((0, 1, 0), (0, 0, 1)), ((0, -1, 0), (0, 0, 1)),
                 ((0, 0, 1), (-1, 0, 0)), ((0, 0, -1), (1, 0, 0))):
        f, u = np.array(f, float), np.array(u, float)
        out.append(np.stack([np.cross(f, u), u, f]))
    return np.array(out)


def _perspective(near, far):
    """90-degree square frustum (OpenGL clip space)."""
    return np.array([[1, 0, 0, 0], [0, 1, 0, 0],
                     [0, 0, -(far + near) / (far - near), -2 * far * near / (far - near)], [0, 0, -1, 0]])


def direction_table(model):
    """(H, W, 4) float64: per pixel the unit viewing direction (x forward, y left, z up) in the chair's frame and
    1 inside the valid ring, 0 outside (from ``model.directions``)."""
    v, u = np.mgrid[0:model.height, 0:model.width].astype(np.float64)
    az, el, valid = model.directions(u, v)
    ok = valid & np.isfinite(el)
    az, el = np.where(ok, az, 0.0), np.where(ok, el, 0.0)
    return np.stack([np.cos(el) * np.cos(az), np.cos(el) * np.sin(az), np.sin(el), ok.astype(np.float64)], -1)


def lookup_table(model, cube_size):
    """(H, W, 4) float32 lens table: per pixel the cube-atlas (u, v) of its direction (u = -1 outside the valid
    ring) and the sky photograph's (u, v) at chair yaw 0.

    The cube faces are drawn turned with the chair (:meth:`OmniRenderer.render_cube`), so the atlas
    coordinates of a pixel never change; the sky turns by shifting its u.
    """
    table = direction_table(model)
    d, ok = table[..., :3], table[..., 3] > 0.5
    bases = _face_bases()
    a = np.abs(d)
    face = np.where((a[..., 0] >= a[..., 1]) & (a[..., 0] >= a[..., 2]), np.where(d[..., 0] > 0, 0, 1),
                    np.where(a[..., 1] >= a[..., 2], np.where(d[..., 1] > 0, 2, 3), np.where(d[..., 2] > 0, 4, 5)))
    c = np.einsum("...ij,...j->...i", bases[face], d)
    half = 0.5 / cube_size  # stay half a texel inside each face: no bleeding across face borders
    st = np.clip(c[..., :2] / c[..., 2:3] * 0.5 + 0.5, half, 1.0 - half)
    au = np.where(ok, (face + st[..., 0]) / 6.0, -1.0)
    sky_u = np.mod((np.pi - np.arctan2(d[..., 1], d[..., 0])) / (2 * np.pi), 1.0)
    sky_v = np.arccos(np.clip(d[..., 2], -1, 1)) / np.pi
    return np.stack([au, st[..., 1], sky_u, sky_v], -1).astype(np.float32)


GL_TEXTURE_2D_ARRAY = 0x8C1A
GL_TEXTURE_BASE_LEVEL = 0x813C
GL_TEXTURE_MAX_LEVEL = 0x813D


def build_mipmaps(textures):
    """Build the mipmaps of a moderngl ``TextureArray`` whose context is current.

    moderngl 5.7 (Debian 12) never initialises a TextureArray's ``max_level``
    and ``build_mipmaps()`` compares its base with it, so it fails with
    "invalid base" whenever that uninitialised value is negative: at random
    (seen once in a run of the navigation suite).  Then the same three
    GL calls it would make are made through libOpenGL (GLVND dispatches them
    to the current context); the caller sets the filter afterwards.
    """
    import moderngl
    try:
        textures.build_mipmaps()
        return "moderngl"
    except moderngl.Error as e:
        if "invalid base" not in str(e):
            raise
    import ctypes
    import ctypes.util
    try:
        gl = ctypes.CDLL(ctypes.util.find_library("OpenGL") or "libOpenGL.so.0")
    except OSError as e:
        raise RendererUnavailable(f"moderngl could not build the world's texture mipmaps and libOpenGL is "
                                  f"missing to do it directly (apt install libopengl0): {e}") from None
    textures.use(0)
    gl.glTexParameteri(GL_TEXTURE_2D_ARRAY, GL_TEXTURE_BASE_LEVEL, 0)
    gl.glTexParameteri(GL_TEXTURE_2D_ARRAY, GL_TEXTURE_MAX_LEVEL, 1000)
    gl.glGenerateMipmap(GL_TEXTURE_2D_ARRAY)
    error = gl.glGetError()
    if error:
        raise RendererUnavailable(f"glGenerateMipmap failed with GL error 0x{error:04x}")
    return "libOpenGL"


_VERTEX_FLOATS = 13   # position 3, normal 3, uv 2, tint 3, layer 1, lit 1


def _vertex_data(arrays):
    """(3 N, 13) float32 vertex attributes of the N triangles of a geometry dict (sim_world's layout)."""
    pos = arrays["positions"].reshape(-1, 3)
    normal = np.repeat(arrays["normals"], 3, axis=0)
    uv = arrays["uvs"].reshape(-1, 2)
    tint = arrays["tints"].reshape(-1, 3)
    layer = np.repeat(arrays["layers"].astype(np.float32), 3)[:, None]
    lit = np.repeat(arrays["lit"].astype(np.float32), 3)[:, None]
    return np.hstack([pos, normal, uv, tint, layer, lit]).astype("f4")


class OmniRenderer:
    """Renders what an omnidirectional camera on the chair sees.

    Parameters
    ----------
    world : SimWorld
    model : CameraModel
        The camera (size, projection, mounting yaw); images have its size.
    camera_height : float
        Optical centre above the ground [m].
    cube_size : int
        Side of each cube-map face [px]; about the image radius x 0.5 to 1 is enough.
    appearance : Appearance
    backend : str
        glcontext backend (``"egl"``: headless, no X server).
    near, far : float
        Clipping distances [m]; beyond ``far`` the sky shows.

    Raises
    ------
    RendererUnavailable
        moderngl / glcontext / EGL missing, or the sky file missing.
    """

    CHUNK = 12.0  # [m] side of the ground cells objects are grouped in for per-face culling
    cull = True   # draw only the chunks in each face's frustum (False: all objects on every face, for the benchmark)

    def __init__(self, world, model, camera_height=1.3, cube_size=256, appearance=None, backend="egl", near=0.05,
                 far=600.0):
        if not isinstance(model, CameraModel):
            raise ValueError(f"OmniRenderer needs a camera model, got {type(model).__name__}")
        if not (np.isfinite(camera_height) and camera_height > 0):
            raise ValueError(f"camera_height: must be > 0 m, got {camera_height!r}")
        if not 16 <= int(cube_size) <= 4096:
            raise ValueError(f"cube_size: must be in 16..4096 px, got {cube_size!r}")
        try:
            import moderngl
        except ImportError as e:
            raise RendererUnavailable(f"the simulated camera needs python3-moderngl (apt install python3-moderngl "
                                      f"python3-glcontext): {e}") from None
        try:
            self.ctx = moderngl.create_standalone_context(backend=backend)
        except Exception as e:  # glcontext raises ValueError / Exception with the loader's message
            raise RendererUnavailable(f"no headless OpenGL context with glcontext backend {backend!r} ({e}); the "
                                      "simulated camera needs python3-glcontext and Mesa's EGL (libegl1, "
                                      "libegl-mesa0, libgl1-mesa-dri)") from None
        self.world, self.model = world, model
        self.camera_height, self.cube_size = float(camera_height), int(cube_size)
        self.near, self.far = float(near), float(far)
        ctx = self.ctx
        self._geo = ctx.program(vertex_shader=_GEOMETRY_VS, fragment_shader=_GEOMETRY_FS)
        tex = world.textures
        self._textures = ctx.texture_array((tex.shape[2], tex.shape[1], tex.shape[0]), 3,
                                           np.ascontiguousarray(tex).tobytes())
        build_mipmaps(self._textures)
        self._textures.filter = (moderngl.LINEAR_MIPMAP_LINEAR, moderngl.LINEAR)
        # No anisotropic filtering: on llvmpipe it costs about 6x the whole cube pass.
        self._textures.anisotropy = 1.0
        self._textures.repeat_x = self._textures.repeat_y = True
        S = self.cube_size
        self._cube = ctx.texture((6 * S, S), 4)
        self._cube.filter = (moderngl.LINEAR, moderngl.LINEAR)
        self._cube.repeat_x = self._cube.repeat_y = False
        self._cube_depth = ctx.depth_renderbuffer((6 * S, S))
        self._cube_fbo = ctx.framebuffer(color_attachments=[self._cube], depth_attachment=self._cube_depth)
        self._range = None  # the depth passes' textures, made by the first render_depth()
        self._lut = None      # the lookup table's texture, for the depth pass (_lut_texture)
        self._sky_rgb = None  # the sky photograph (RGB), handed to each new lens pass
        self._lens_targets(model)
        self._bases = _face_bases()
        self._geo["textures"].value = 0
        self._proj = _perspective(self.near, self.far)
        self._geometry_key = None
        self._vaos = []
        self._people = None   # (WalkerMeshes, buffer, vertex array) while the appearance has people
        self._people_key = None
        self._time = 0.0      # [s] the time the walkers are drawn at
        self._sky_name = None
        self.set_appearance(appearance or Appearance())

    # --- state ----------------------------------------------------------------------
    def _lens_targets(self, model):
        """The lens pass and the cube faces it samples for ``model`` (the camera's own size)."""
        if self._lut is not None:
            self._lut.release()
            self._lut = None
        lut = self._lut_table = lookup_table(model, self.cube_size)
        self._lens = LensPass(lut, self.cube_size)
        self._face_boxes = faces_in_use(lut, self.cube_size)
        if self._sky_rgb is not None:
            self._lens.set_sky(self._sky_rgb)
        self.model = model

    def _lut_texture(self):
        """The lookup table as a texture, made on first use: only the depth pass samples it on the GPU."""
        if self._lut is None:
            import moderngl
            m = self.model
            self._lut = self.ctx.texture((m.width, m.height), 4, self._lut_table.tobytes(), dtype="f4")
            self._lut.filter = (moderngl.NEAREST, moderngl.NEAREST)
        return self._lut

    def set_model(self, model):
        """Render through another camera model from the next frame on (another camera on the same chair:
        knowledge transfer, 4.5.2); the world, the appearance and the cube pass stay."""
        if not isinstance(model, CameraModel):
            raise ValueError(f"set_model needs a camera model, got {type(model).__name__}")
        self._lens_targets(model)
        self._noise = self._noise_bank(self.appearance)   # the noise starts again, as for a renderer made for it
        if self._range is not None:   # the depth pass's output has the camera's size too
            r = self._range
            r["fbo"].release()
            r["out"].release()
            r["out"] = self.ctx.texture((model.width, model.height), 2, dtype="f4")
            r["fbo"] = self.ctx.framebuffer(color_attachments=[r["out"]])

    def set_appearance(self, appearance):
        """Switch sky, exposure, noise and moved / removed objects (geometry re-uploaded only if it changed)."""
        if not isinstance(appearance, Appearance):
            raise ValueError(f"set_appearance needs an Appearance, got {type(appearance).__name__}")
        if appearance.sky != self._sky_name:
            sky, sun, sun_rgb, ambient = load_sky(appearance.sky)
            self._sky_rgb = sky
            self._lens.set_sky(sky)
            self._sun = (sun, sun_rgb, ambient)
            self._sky_name = appearance.sky
        sun, sun_rgb, ambient = self._sun
        c, s = math.cos(math.radians(appearance.sky_yaw_deg)), math.sin(math.radians(appearance.sky_yaw_deg))
        self._geo["sun"].value = tuple(float(v) for v in (c * sun[0] - s * sun[1], s * sun[0] + c * sun[1], sun[2]))
        self._geo["sun_rgb"].value = tuple(float(v) for v in sun_rgb)
        self._geo["ambient_rgb"].value = tuple(float(v) for v in ambient)
        self._tone = Tone(appearance.gain, appearance.gamma)
        key = (appearance.geometry_key(), getattr(self.world, "version", 0))
        if key != self._geometry_key:
            self._upload(self.world.arrays(appearance.moved_fraction, appearance.removed_fraction, appearance.seed,
                                           appearance.move_distance))
            self._geometry_key = key
        if appearance.people_key() != self._people_key:
            self._set_people(appearance)
        self.appearance = appearance
        self._noise = self._noise_bank(appearance)

    def _noise_bank(self, appearance):
        """A fresh, seeded noise sequence for ``appearance`` at this camera's size (None without noise)."""
        if not appearance.noise_sigma:
            return None
        return NoiseBank(appearance.noise_sigma, appearance.seed, self.model.width * self.model.height * 3)

    def _upload(self, arrays):
        """Vertex buffers of the flat (ground, paths) and object triangles, objects sorted into ground chunks.

        Each cube face draws only the chunks whose bounding box meets its
        frustum (llvmpipe transforms every submitted vertex: drawing all
        objects six times would cost most of the frame).
        """
        for vao, buf in self._vaos:
            if vao is not None:
                vao.release()
                buf.release()
        self._vaos = []
        flat = arrays["object_of"] < 0
        self._chunks = []
        for sel in (flat, ~flat):
            idx = np.nonzero(sel)[0]
            if len(idx) == 0:
                self._vaos.append((None, None))
                self._chunks.append(None)
                continue
            # Sort into ground chunks; flat triangles keep grass before paving (drawn without depth test).
            centre = arrays["positions"][idx].mean(axis=1)
            cell = np.floor(centre[:, :2] / self.CHUNK).astype(np.int64)
            key = (cell[:, 0] + 2 ** 20) * 2 ** 21 + (cell[:, 1] + 2 ** 20)
            if sel is flat:
                key = key + (arrays["layers"][idx] != 0).astype(np.int64) * 2 ** 42
            order = np.argsort(key, kind="stable")
            idx, key = idx[order], key[order]
            starts = np.concatenate([[0], np.nonzero(np.diff(key))[0] + 1])
            ends = np.concatenate([starts[1:], [len(idx)]])
            pos = arrays["positions"][idx]
            lo = np.minimum.reduceat(pos.min(axis=1), starts)
            hi = np.maximum.reduceat(pos.max(axis=1), starts)
            self._chunks.append((starts * 3, (ends - starts) * 3, (lo + hi) / 2, (hi - lo) / 2))
            data = _vertex_data({k: v[idx] for k, v in arrays.items()})
            buf = self.ctx.buffer(data.tobytes())
            vao = self.ctx.vertex_array(self._geo, [(buf, "3f 3f 2f 3f 1f 1f", "in_pos", "in_normal", "in_uv",
                                                     "in_tint", "in_layer", "in_lit")])
            self._vaos.append((vao, buf))

    def _set_people(self, appearance):
        """The walkers of ``appearance`` (a vertex buffer sized for them, filled anew each frame)."""
        from .pedestrians import WalkerMeshes, walkers_near
        if self._people is not None:
            self._people[2].release()
            self._people[1].release()
            self._people = None
        self._people_key = appearance.people_key()
        if not appearance.people:
            return
        meshes = WalkerMeshes(walkers_near(self.world.paths, appearance.people, appearance.seed,
                                           appearance.people_speed))
        buf = self.ctx.buffer(reserve=meshes.triangle_count * 3 * _VERTEX_FLOATS * 4)
        vao = self.ctx.vertex_array(self._geo, [(buf, "3f 3f 2f 3f 1f 1f", "in_pos", "in_normal", "in_uv",
                                                 "in_tint", "in_layer", "in_lit")])
        self._people = (meshes, buf, vao)

    @property
    def people(self):
        """The appearance's walkers (:class:`rosstuhl_sim.pedestrians.WalkerMeshes`), None without people."""
        return None if self._people is None else self._people[0]

    def _draw_people(self, eye):
        """Fill the walkers' buffer for the current time, seen from ``eye`` (they step aside from it)."""
        meshes, buf, _ = self._people
        buf.write(_vertex_data(meshes.arrays(self._time, eye[:2])).tobytes())

    def _visible_runs(self, chunks, eye, r, u, f):
        """(first, count) vertex runs of the chunks that meet one face's frustum, in buffer order."""
        first, count, centre, half = chunks
        rel = centre - eye
        visible = np.linalg.norm(rel, axis=1) - np.linalg.norm(half, axis=1) < self.far
        for n in (f - r, f + r, f - u, f + u):  # the four side planes, normals inward
            visible &= rel @ n + np.abs(half) @ np.abs(n) >= 0
        runs = []
        for i in np.nonzero(visible)[0]:
            if runs and runs[-1][0] + runs[-1][1] == first[i]:
                runs[-1][1] += int(count[i])
            else:
                runs.append([int(first[i]), int(count[i])])
        return runs

    # --- rendering ------------------------------------------------------------------
    def render_cube(self, x, y, yaw=0.0, z=None):
        """Draw the cube faces at (x, y, z) [m] (z defaults to the camera height), turned by ``yaw`` [rad]: only
        the faces, and the part of each, that the camera's lookup table samples (the rest stays clear)."""
        import moderngl
        z = self.camera_height if z is None else float(z)
        S = self.cube_size
        ctx = self.ctx
        self._cube_fbo.use()
        self._cube_fbo.clear(0.0, 0.0, 0.0, 0.0, depth=1.0)
        eye = np.array([x, y, z], dtype=np.float64)
        self._geo["eye"].value = tuple(float(v) for v in eye)
        c, s = math.cos(yaw), math.sin(yaw)
        turn = np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])
        if self._people is not None:
            self._draw_people(eye)
        for i, (r, u, f) in enumerate(self._bases):
            box = self._face_boxes[i]
            if box is None:
                continue
            view = np.eye(4)
            view[:3, :3] = np.stack([turn @ r, turn @ u, -(turn @ f)])
            view[:3, 3] = -view[:3, :3] @ eye
            mvp = (self._proj @ view).T.astype("f4")  # column-major for GLSL
            self._geo["mvp"].write(mvp.tobytes())
            ctx.viewport = (i * S, 0, S, S)
            ctx.scissor = (i * S + box[0], box[1], box[2], box[3])
            self._textures.use(0)
            for (vao, _), chunks, depth in zip(self._vaos, self._chunks, (False, True)):
                if vao is None:
                    continue
                self._geo["is_object"].value = 1.0 if depth else 0.0
                if depth:
                    ctx.enable(moderngl.DEPTH_TEST)
                else:
                    ctx.disable(moderngl.DEPTH_TEST)
                runs = (self._visible_runs(chunks, eye, turn @ r, turn @ u, turn @ f) if self.cull
                        else [(0, vao.vertices)])
                for first, count in runs:
                    vao.render(moderngl.TRIANGLES, vertices=count, first=first)
            if self._people is not None:   # a few hundred triangles: drawn on every face, depth-tested
                self._geo["is_object"].value = 1.0
                ctx.enable(moderngl.DEPTH_TEST)
                self._people[2].render(moderngl.TRIANGLES)
        ctx.scissor = None
        ctx.disable(moderngl.DEPTH_TEST)

    def render(self, x, y, yaw, t=0.0):
        """The camera image at chair pose (x, y, yaw) [m, m, rad; yaw CCW from +x, REP 103] at time ``t`` [s].

        ``t`` only moves the appearance's people (the image's stamp).

        Returns
        -------
        (model.height, model.width, 3) uint8 BGR image (black outside the valid ring).
        """
        if not all(np.isfinite(v) for v in (x, y, yaw, t)):
            raise ValueError(f"render: pose and time must be finite, got ({x}, {y}, {yaw}) at {t}")
        self._time = float(t)
        if self.ctx is None:
            raise RendererUnavailable("render: this renderer was closed")
        if getattr(self.world, "version", 0) != self._geometry_key[1]:
            self.set_appearance(self.appearance)  # objects were added to the world: upload again
        self.render_cube(float(x), float(y), float(yaw))
        S = self.cube_size
        # Texture row 0 (OpenGL's bottom row) is atlas row 0: the lookup table's v counts from it.
        atlas = np.frombuffer(self._cube.read(alignment=1), np.uint8).reshape(S, 6 * S, 4)
        sky_shift = (yaw - math.radians(self.appearance.sky_yaw_deg)) / (2 * math.pi)
        return self._lens.apply(atlas, sky_shift, self._tone, self._noise)

    def _enable_depth(self):
        """Make the range textures and passes (once): afterwards every cube pass also writes ranges."""
        if self._range is not None:
            return
        import moderngl
        ctx, S, m = self.ctx, self.cube_size, self.model
        cube_range = ctx.texture((6 * S, S), 2, dtype="f4")
        cube_range.filter = (moderngl.NEAREST, moderngl.NEAREST)
        cube_range.repeat_x = cube_range.repeat_y = False
        self._cube_fbo.release()
        self._cube_fbo = ctx.framebuffer(color_attachments=[self._cube, cube_range],
                                         depth_attachment=self._cube_depth)
        out = ctx.texture((m.width, m.height), 2, dtype="f4")
        program = ctx.program(vertex_shader=_LENS_VS, fragment_shader=_DEPTH_FS)
        program["lut"].value = 0
        program["cube_range"].value = 1
        quad = ctx.buffer(np.array([-1, -1, 3, -1, -1, 3], dtype="f4").tobytes())
        self._range = dict(cube=cube_range, out=out, fbo=ctx.framebuffer(color_attachments=[out]),
                           vao=ctx.vertex_array(program, [(quad, "2f", "in_xy")]))

    def render_depth(self, x, y, yaw, t=0.0):
        """The camera image and its depth image at chair pose (x, y, yaw) [m, m, rad] at time ``t`` [s].

        The depth is the metric distance along each pixel's viewing ray from
        the camera centre to the surface it sees (not a cube face's z: the
        faces store the fragment's Euclidean distance from the eye, and the
        lens pass looks it up in the pixel's own direction, nearest texel).

        Returns
        -------
        image : (H, W, 3) uint8 BGR, as :meth:`render`
        depth : (H, W) float32 [m]; ``inf`` where the sky shows (nothing within ``far``),
            NaN outside the camera's valid ring
        obstacle : (H, W) bool, True where the pixel sees an object (not the ground or a paved path)
        """
        if self.ctx is None:
            raise RendererUnavailable("render_depth: this renderer was closed")
        self._enable_depth()
        image = self.render(x, y, yaw, t)
        r = self._range
        r["fbo"].use()
        self.ctx.viewport = (0, 0, self.model.width, self.model.height)
        self._lut_texture().use(0)
        r["cube"].use(1)
        r["vao"].render()
        data = np.frombuffer(r["fbo"].read(components=2, dtype="f4", alignment=1), np.float32)
        data = data.reshape(self.model.height, self.model.width, 2)
        depth = data[..., 0].copy()
        obstacle = (data[..., 1] > 0.5) & (depth > 0)
        depth[depth == 0] = np.inf
        depth[depth < 0] = np.nan
        return image, depth, obstacle

    def close(self):
        """Release the GL context (the renderer cannot be used afterwards)."""
        if getattr(self, "ctx", None) is not None:
            self.ctx.release()
            self.ctx = None

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()
