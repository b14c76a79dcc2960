"""Rendered scene path: a pyrender (OpenGL, headless through EGL) runway scene.

The scene — terrain with a low ridge, a runway with threshold bars, centreline dashes and
edge lines, two hangars, the beacons on their posts — serves twice:

* :meth:`SceneRenderer.background_rate` renders it unlit with each surface's 1.55 µm
  reflectance as its colour, plus the depth buffer; per pixel the core's air-light model
  (:mod:`autoland.sensor.scene`) turns reflectance and range into radiance, and the camera
  model into a background rate, remapped through the lens distortion onto the sensor grid.
  :meth:`SceneRenderer.occluded` compares each beacon's depth with the depth buffer. Both go to
  :meth:`autoland.sensor.photomatrix.Photomatrix.render`, so the beacons' signals come from the
  same radiometric core as on the analytic path.
* :meth:`SceneRenderer.render_visible` renders a lit colour view of the approach, the
  semi-natural simulation's picture, for reports and videos.

Needs ``pyrender`` (with PyOpenGL ≥ 3.1.7 for EGL) and an EGL driver (Mesa's llvmpipe works
headless: ``libegl1 libgl1-mesa-dri``). ``PYOPENGL_PLATFORM`` is set to ``egl`` unless already
set, before OpenGL is imported.
"""

from __future__ import annotations

import os
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from autoland.constellation import Constellation
from autoland.frames import CameraPose, pixel_to_image_yz, project_points
from autoland.sensor.camera import Camera
from autoland.sensor.radiometry import background_rate_e_s

os.environ.setdefault("PYOPENGL_PLATFORM", "egl")

FloatArray = NDArray[np.float64]


@dataclass(frozen=True)
class RunwayScene:
    """Geometry and 1.55 µm reflectances of the rendered scene.

    Parameters
    ----------
    runway_length_m, runway_width_m : float
        Runway from the threshold along +X, centred on the centreline [m].
    terrain_half_size_m : float
        Half size of the square terrain around the runway [m].
    ridge_x_m, ridge_height_m, ridge_width_m : float
        A ridge across the approach far beyond the runway end [m].
    grass, asphalt, paint, roof : float
        Reflectances [-] (docs/references.md, "Illumination and reflectance at 1.55 µm":
        grass 0.2–0.3, asphalt 0.1–0.2; white paint ~0.6).
    """

    runway_length_m: float = 600.0
    runway_width_m: float = 30.0
    terrain_half_size_m: float = 15_000.0
    ridge_x_m: float = 4000.0
    ridge_height_m: float = 60.0
    ridge_width_m: float = 600.0
    grass: float = 0.25
    asphalt: float = 0.15
    paint: float = 0.6
    roof: float = 0.35


class SceneRenderer:
    """Headless OpenGL renderer of the runway scene for one camera.

    Parameters
    ----------
    camera : Camera
    constellation : Constellation
    scene : RunwayScene, optional
    """

    def __init__(self, camera: Camera, constellation: Constellation,
                 scene: RunwayScene | None = None) -> None:
        import pyrender
        import trimesh

        self.camera = camera
        self.constellation = constellation
        self.layout = scene or RunwayScene()
        self._pyrender = pyrender
        self._trimesh = trimesh
        k = camera.camera_matrix()
        w, h = camera.width_px, camera.height_px
        # OpenCV's principal point is in pixel-centre coordinates; OpenGL's in corner ones.
        self._gl_camera = pyrender.IntrinsicsCamera(
            fx=k[0, 0], fy=k[1, 1], cx=k[0, 2] + 0.5, cy=k[1, 2] + 0.5, znear=0.5, zfar=40_000.0)
        self._renderer = pyrender.OffscreenRenderer(w, h)
        self._flat = self._build(visible=False)
        self._lit = None
        # Sensor pixel -> ideal pinhole pixel (lens distortion), for cv2.remap.
        vv, uu = np.mgrid[0:h, 0:w].astype(np.float64)
        ideal = camera.undistort(np.column_stack([uu.ravel(), vv.ravel()]))
        self._map_u = ideal[:, 0].reshape(h, w).astype(np.float32)
        self._map_v = ideal[:, 1].reshape(h, w).astype(np.float32)
        # Unit rays of the ideal pixel grid (camera frame), for range and sky direction.
        yz = pixel_to_image_yz(np.stack([uu, vv], axis=-1), k)
        rays = np.concatenate([np.ones_like(yz[..., :1]), yz], axis=-1)
        self._rays = (rays / np.linalg.norm(rays, axis=-1, keepdims=True)).astype(np.float32)
        self._cos4 = self._rays[..., 0] ** 4

    def close(self) -> None:
        """Release the OpenGL context."""
        if getattr(self, "_renderer", None) is not None:
            self._renderer.delete()
            self._renderer = None

    def __del__(self) -> None:  # pragma: no cover - best effort
        try:
            self.close()
        except Exception:  # noqa: BLE001
            pass

    # -- scene construction -------------------------------------------------------------------
    def _mesh(self, tm, rgb, visible, emissive=None):
        pyrender = self._pyrender
        if visible:
            mat = pyrender.MetallicRoughnessMaterial(
                baseColorFactor=[*rgb, 1.0], metallicFactor=0.0, roughnessFactor=0.9,
                emissiveFactor=emissive or [0.0, 0.0, 0.0])
        else:
            mat = pyrender.MetallicRoughnessMaterial(baseColorFactor=[*rgb, 1.0],
                                                     metallicFactor=0.0)
        return pyrender.Mesh.from_trimesh(tm, material=mat, smooth=False)

    def _quad(self, x0, x1, z0, z1, y):
        v = np.array([[x0, y, z0], [x1, y, z0], [x1, y, z1], [x0, y, z1]], dtype=float)
        return self._trimesh.Trimesh(vertices=v, faces=[[0, 2, 1], [0, 3, 2]], process=False)

    def _build(self, visible: bool):
        pyrender, trimesh = self._pyrender, self._trimesh
        s = self.layout
        scene = pyrender.Scene(bg_color=[0.0, 0.0, 0.0, 0.0] if not visible
                               else [0.62, 0.72, 0.85, 1.0],
                               ambient_light=[0.35, 0.35, 0.35] if visible else [1.0, 1.0, 1.0])

        def colour(rho, rgb):
            return rgb if visible else (rho, rho, rho)

        half = s.terrain_half_size_m
        L, W = s.runway_length_m, s.runway_width_m
        # Coplanar surfaces must not overlap (24-bit depth cannot separate centimetres at
        # kilometres): the terrain surrounds the runway, which is tiled into paint and asphalt.
        grass = [self._quad(-half, 0.0, -half, half, 0.0), self._quad(L, half, -half, half, 0.0),
                 self._quad(0.0, L, -half, -W / 2, 0.0), self._quad(0.0, L, W / 2, half, 0.0)]
        scene.add(self._mesh(trimesh.util.concatenate(grass),
                             colour(s.grass, (0.30, 0.45, 0.22)), visible))
        # Ridge: a long triangular prism across the field beyond the runway.
        x, hgt, wdt = s.ridge_x_m, s.ridge_height_m, s.ridge_width_m
        verts = np.array([[x - wdt / 2, 0, -half], [x + wdt / 2, 0, -half], [x, hgt, -half],
                          [x - wdt / 2, 0, half], [x + wdt / 2, 0, half], [x, hgt, half]])
        faces = [[0, 2, 5], [0, 5, 3], [1, 4, 5], [1, 5, 2]]
        ridge = trimesh.Trimesh(vertices=verts, faces=faces, process=False)
        scene.add(self._mesh(ridge, colour(s.grass, (0.33, 0.42, 0.25)), visible))
        marks = []  # (x0, x1, z0, z1)
        for i in range(8):  # threshold bars
            z = -W / 2 + 2.0 + i * (W - 4.0) / 7.5
            marks.append((6.0, 36.0, z, z + 1.5))
        for x0 in np.arange(60.0, L - 40.0, 50.0):  # centreline dashes
            marks.append((x0, x0 + 30.0, -0.45, 0.45))
        for z in (-W / 2, W / 2 - 0.9):  # edge lines
            marks.append((0.0, L, z, z + 0.9))
        mk = np.array(marks)
        xb = np.unique(np.clip(np.r_[0.0, L, mk[:, 0], mk[:, 1]], 0.0, L))
        zb = np.unique(np.clip(np.r_[-W / 2, W / 2, mk[:, 2], mk[:, 3]], -W / 2, W / 2))
        xc, zc = np.meshgrid((xb[:-1] + xb[1:]) / 2, (zb[:-1] + zb[1:]) / 2, indexing="ij")
        painted = np.zeros(xc.shape, dtype=bool)
        for x0, x1, z0, z1 in marks:
            painted |= (xc > x0) & (xc < x1) & (zc > z0) & (zc < z1)
        tiles = {True: [], False: []}
        for i in range(len(xb) - 1):
            for j in range(len(zb) - 1):
                tiles[bool(painted[i, j])].append(self._quad(xb[i], xb[i + 1], zb[j], zb[j + 1],
                                                             0.0))
        scene.add(self._mesh(trimesh.util.concatenate(tiles[False]),
                             colour(s.asphalt, (0.32, 0.32, 0.34)), visible))
        scene.add(self._mesh(trimesh.util.concatenate(tiles[True]),
                             colour(s.paint, (0.92, 0.92, 0.92)), visible))
        for cx, cz in ((150.0, -90.0), (240.0, -90.0)):  # hangars
            box = trimesh.creation.box((40.0, 12.0, 30.0))
            box.apply_translation([cx, 6.0, cz])
            scene.add(self._mesh(box, colour(s.roof, (0.6, 0.6, 0.62)), visible))
        if visible:
            for b in self.constellation.beacons:
                post = trimesh.creation.cylinder(radius=0.15, height=max(b.position_m[1], 0.2))
                post.apply_transform(trimesh.transformations.rotation_matrix(-np.pi / 2,
                                                                             [1, 0, 0]))
                post.apply_translation([b.position_m[0], max(b.position_m[1], 0.2) / 2,
                                        b.position_m[2]])
                scene.add(self._mesh(post, (0.5, 0.5, 0.5), True))
                lamp = trimesh.creation.icosphere(subdivisions=2, radius=0.6)
                lamp.apply_translation(b.position_m)
                scene.add(self._mesh(lamp, (1.0, 0.2, 0.1), True, emissive=[1.0, 0.2, 0.1]))
            sun = pyrender.DirectionalLight(color=np.ones(3), intensity=3.0)
            sun_pose = np.eye(4)
            sun_pose[:3, :3] = _look_rotation(np.array([0.4, -0.8, 0.3]))
            scene.add(sun, pose=sun_pose)
        scene.camera_node = scene.add(self._gl_camera, pose=np.eye(4))
        return scene

    # -- rendering ----------------------------------------------------------------------------
    def _gl_pose(self, pose: CameraPose) -> FloatArray:
        c_t = pose.camera_from_runway.T  # columns: camera X', Y', Z' in the runway frame
        m = np.eye(4)
        m[:3, 0] = c_t[:, 2]  # OpenGL x: right = Z'
        m[:3, 1] = c_t[:, 1]  # OpenGL y: up = Y'
        m[:3, 2] = -c_t[:, 0]  # OpenGL z: backward = −X'
        m[:3, 3] = pose.position_m
        return m

    def render(self, pose: CameraPose) -> tuple[NDArray, NDArray]:
        """Unlit reflectance image (ideal pinhole grid) [-] and z-depth [m] (0 = sky).

        The last pose's result is cached, so :meth:`background_rate` and :meth:`occluded`
        of one pose render once.

        Parameters
        ----------
        pose : CameraPose
            Camera position [m] and orientation in the runway frame.
        """
        key = (pose.position_m.tobytes(), pose.camera_from_runway.tobytes())
        if getattr(self, "_cache_key", None) == key:
            return self._cache
        pyrender = self._pyrender
        self._flat.set_pose(self._flat.camera_node, self._gl_pose(pose))
        colour, depth = self._renderer.render(self._flat, flags=pyrender.RenderFlags.FLAT)
        self._cache_key = key
        self._cache = (colour[..., 0].astype(np.float32) / np.float32(255.0), depth)
        return self._cache

    def render_visible(self, pose: CameraPose) -> NDArray[np.uint8]:
        """Lit colour view of the scene with the beacons (ideal pinhole), (h, w, 3) uint8.

        Parameters
        ----------
        pose : CameraPose
            Camera position [m] and orientation in the runway frame.
        """
        if self._lit is None:
            self._lit = self._build(visible=True)
        self._lit.set_pose(self._lit.camera_node, self._gl_pose(pose))
        colour, _ = self._renderer.render(self._lit)
        return colour

    def background_rate(self, pm, pose: CameraPose) -> NDArray[np.float32]:
        """Scene background rate on the sensor grid [e⁻/s] for a photomatrix's conditions.

        Parameters
        ----------
        pm : Photomatrix
            The photomatrix (camera, atmosphere, illumination, beacons).
        pose : CameraPose
            Camera position [m] and orientation in the runway frame.
        """
        import cv2

        rho, depth = self.render(pose)
        sky = depth <= 0
        atm = pm.atmosphere
        sigma = atm.extinction_per_m(pm.camera.filter_center_m)
        ill = pm.illumination
        l_inf = np.float32(ill.air_light_radiance())
        dy = self._rays @ pose.camera_from_runway[:, 1].astype(np.float32)  # ray · up
        layer = max(atm.scattering_height_m - float(pose.position_m[1]), 1.0)
        with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
            r_sky = np.minimum(np.where(dy > 1e-9, np.float32(layer) / dy, np.inf),
                               np.float32(pm.scene.sky_max_range_m))
            r = np.where(sky, r_sky, depth / self._rays[..., 0])  # z-depth -> range
            trans = (np.exp(np.float32(-sigma) * r) if np.isfinite(sigma)
                     else np.zeros_like(r))
        ground = rho * np.float32(ill.irradiance_w_m2_nm / np.pi)
        radiance = np.where(sky, 0.0, ground * trans) + l_inf * (1 - trans)
        rate = background_rate_e_s(self.camera, radiance, 0.0) * self._cos4
        return cv2.remap(rate.astype(np.float32), self._map_u, self._map_v, cv2.INTER_LINEAR,
                         borderMode=cv2.BORDER_REPLICATE)

    def occluded(self, pose: CameraPose, margin_m: float = 1.0) -> NDArray[np.bool_]:
        """Beacons hidden behind rendered geometry (depth test at their ideal pixel).

        Parameters
        ----------
        pose : CameraPose
            Camera position [m] and orientation in the runway frame.
        margin_m : float
            Depth margin before a beacon counts as hidden [m].
        """
        _, depth = self.render(pose)
        pos = self.constellation.positions_m
        uv, in_front = project_points(pos, pose, self.camera.camera_matrix())
        x_cam = (pos - pose.position_m) @ pose.camera_from_runway[0]
        out = np.zeros(len(pos), dtype=bool)
        h, w = depth.shape
        for j in np.flatnonzero(in_front):
            iu, iv = int(round(uv[j, 0])), int(round(uv[j, 1]))
            if 0 <= iu < w and 0 <= iv < h:
                d = depth[iv, iu]
                out[j] = bool(0 < d < x_cam[j] - margin_m)
        return out


def _look_rotation(direction: FloatArray) -> FloatArray:
    """Rotation whose −z axis points along ``direction`` (for a directional light)."""
    f = direction / np.linalg.norm(direction)
    z = -f
    x = np.cross([0.0, 1.0, 0.0], z)
    if np.linalg.norm(x) < 1e-9:
        x = np.array([1.0, 0.0, 0.0])
    x /= np.linalg.norm(x)
    y = np.cross(z, x)
    return np.column_stack([x, y, z])
