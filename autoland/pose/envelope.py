"""The approach envelope and the default camera used by the pose studies, tests and benchmark.

Frames are made with :func:`autoland.frames.camera_pose_from_body` and
:func:`autoland.frames.project_points` (not with the solver's own model), so the solver is
checked against the project's one definition of the camera.

Default camera: 640×512 InGaAs, 15 µm pixels, f = 25 mm (focal 1666.7 px), principal point
at the centre. Its mount is the airframe's (the profile's ``[camera_mount]``), passed in.
Approach: 3° glide path to an aim point 150 m past the threshold.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from numpy.typing import NDArray

from autoland import frames
from autoland.pose import model

FloatArray = NDArray[np.float64]
DEG = np.pi / 180.0

IMAGE_SIZE_PX = (640, 512)
PIXEL_PITCH_M = 15e-6
FOCAL_LENGTH_M = 25e-3
_F_PX = FOCAL_LENGTH_M / PIXEL_PITCH_M
DEFAULT_CAMERA_MATRIX: FloatArray = np.array(
    [[_F_PX, 0.0, IMAGE_SIZE_PX[0] / 2.0], [0.0, _F_PX, IMAGE_SIZE_PX[1] / 2.0], [0.0, 0.0, 1.0]]
)
DEFAULT_RANGES_M = (50.0, 100.0, 200.0, 400.0, 700.0, 1000.0, 1500.0, 2000.0, 3000.0, 4000.0)


@dataclass(frozen=True)
class Envelope:
    """The approach envelope the studies sweep.

    Parameters
    ----------
    ranges_m : tuple of float
        Along-track distances of the aircraft before the threshold (−X) [m]; 50 m to the
        acquisition range.
    glide_deg : float
        Glide-path angle [deg].
    aim_x_m : float
        Aim point on the centreline, runway X [m].
    height_dev_deg : float
        Height off the glide path, uniform within ± this angle seen from the aim point [deg].
    lateral_dev_deg : float
        Lateral offset, uniform within ± this angle seen from the aim point [deg].
    yaw_deg, roll_deg : float
        Aircraft yaw and roll, uniform within ± these [deg].
    pitch_deg : tuple of float
        Aircraft pitch range (min, max) [deg].
    min_height_m : float
        Floor on the body height above the runway plane [m].
    """

    ranges_m: tuple[float, ...] = DEFAULT_RANGES_M
    glide_deg: float = 3.0
    aim_x_m: float = 150.0
    height_dev_deg: float = 0.7
    lateral_dev_deg: float = 2.0
    yaw_deg: float = 5.0
    pitch_deg: tuple[float, float] = (-2.0, 6.0)
    roll_deg: float = 10.0
    min_height_m: float = 3.0


@dataclass
class FrameSet:
    """Synthetic frames with ground truth.

    Parameters
    ----------
    beacons_m : array (n, 3)
        Beacon positions, runway frame [m].
    camera_matrix : array (3, 3)
        Camera intrinsics K [px].

    Attributes
    ----------
    range_m : ndarray (m,)
        Nominal along-track distance before the threshold [m].
    truth : ndarray (m, 6)
        Camera pose parameters (X, Y, Z [m], yaw, pitch, roll [rad]).
    body_position_m, body_ypr_rad : ndarray (m, 3)
        Aircraft body pose [m], [rad].
    image_px : ndarray (m, n, 2)
        Noise-free pixel coordinates [px].
    """

    range_m: FloatArray
    truth: FloatArray
    body_position_m: FloatArray
    body_ypr_rad: FloatArray
    image_px: FloatArray
    beacons_m: FloatArray
    camera_matrix: FloatArray = field(repr=False)

    def __len__(self) -> int:
        return len(self.range_m)

    def noisy(self, noise_px: float, rng: np.random.Generator) -> FloatArray:
        """Pixels with i.i.d. Gaussian noise of ``noise_px`` [px] per axis added.

        Parameters
        ----------
        noise_px : float
            Standard deviation per axis [px].
        rng : numpy.random.Generator
            Source of the noise.
        """
        return self.image_px + noise_px * rng.standard_normal(self.image_px.shape)

    def slant_range_m(self) -> FloatArray:
        """Distance of the camera from the runway-frame origin (the threshold) [m]."""
        return np.linalg.norm(self.truth[:, :3], axis=1)


def in_image(uv: FloatArray, size_px: tuple[int, int] = IMAGE_SIZE_PX,
             margin_px: float = 2.0) -> NDArray[np.bool_]:
    """True where every point of a frame lies inside the image (``uv`` (..., n, 2)).

    Parameters
    ----------
    uv : array (..., n, 2)
        Pixel coordinates [px].
    size_px : (int, int)
        Image width and height [px].
    margin_px : float
        Margin inside the edges a point must keep [px].
    """
    ok = (
        (uv[..., 0] >= margin_px) & (uv[..., 0] <= size_px[0] - margin_px)
        & (uv[..., 1] >= margin_px) & (uv[..., 1] <= size_px[1] - margin_px)
    )
    return np.all(ok, axis=-1)


def sample_frames(
    beacons_m: FloatArray,
    rng: np.random.Generator,
    per_range: int = 100,
    envelope: Envelope | None = None,
    camera_matrix: FloatArray = DEFAULT_CAMERA_MATRIX,
    *,
    mount: frames.CameraMount,
    size_px: tuple[int, int] = IMAGE_SIZE_PX,
) -> FrameSet:
    """Draw frames over the envelope, keeping those with every beacon in the image.

    Parameters
    ----------
    beacons_m : ndarray (n, 3)
        Beacon positions, runway frame [m].
    rng : numpy.random.Generator
        Source of the random draws.
    per_range : int
        Frames wanted per range [-]; fewer are returned where the beacons rarely fit the
        field of view (after 20 × ``per_range`` draws).
    envelope : Envelope, optional
    camera_matrix : ndarray (3, 3)
        Intrinsics [px].
    mount : frames.CameraMount
        Camera mount on the airframe (its profile's).
    size_px : tuple of int
        Image width and height [px].
    """
    env = envelope or Envelope()
    beacons_m = np.asarray(beacons_m, dtype=float)
    out: dict[str, list] = {k: [] for k in ("r", "truth", "bp", "by", "uv")}
    for rng_x in env.ranges_m:
        kept, tries = 0, 0
        while kept < per_range and tries < 20 * per_range:
            tries += 1
            x = -rng_x
            dist_aim = env.aim_x_m - x
            g = (env.glide_deg + rng.uniform(-1, 1) * env.height_dev_deg) * DEG
            lat = rng.uniform(-1, 1) * env.lateral_dev_deg * DEG
            pos = np.array([x, max(dist_aim * np.tan(g), env.min_height_m),
                            dist_aim * np.tan(lat)])
            ypr = np.array([rng.uniform(-1, 1) * env.yaw_deg,
                            rng.uniform(*env.pitch_deg),
                            rng.uniform(-1, 1) * env.roll_deg]) * DEG
            pose = frames.camera_pose_from_body(pos, ypr, mount)
            uv, front = frames.project_points(beacons_m, pose, camera_matrix)
            if not (np.all(front) and in_image(uv, size_px)):
                continue
            kept += 1
            cam_ypr = model.ypr_from_camera_dcm(pose.camera_from_runway)
            out["r"].append(rng_x)
            out["truth"].append(np.concatenate([pose.position_m, cam_ypr]))
            out["bp"].append(pos)
            out["by"].append(ypr)
            out["uv"].append(uv)
    n = len(beacons_m)
    return FrameSet(
        range_m=np.array(out["r"], dtype=float),
        truth=np.array(out["truth"], dtype=float).reshape(-1, 6),
        body_position_m=np.array(out["bp"], dtype=float).reshape(-1, 3),
        body_ypr_rad=np.array(out["by"], dtype=float).reshape(-1, 3),
        image_px=np.array(out["uv"], dtype=float).reshape(-1, n, 2),
        beacons_m=beacons_m,
        camera_matrix=np.asarray(camera_matrix, dtype=float),
    )
