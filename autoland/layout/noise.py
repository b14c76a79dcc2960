"""Per-beacon visibility and pixel noise along a path, from the photomatrix's radiometry.

For every pose and beacon: is it in front of the camera, inside the field of view (with a
margin for the tracking window), above the detection threshold; and the one-sigma noise of its
image centre. The noise is the centroid Cramér–Rao bound
(:func:`autoland.vision.centroid_crlb_px`) at the beacon's expected signal and background
(:meth:`autoland.sensor.Photomatrix.beacon_signals`, at the exposure the camera's automatic
exposure picks, :meth:`~autoland.sensor.Photomatrix.expected_exposure`) -- exactly what the
simulator's ``analytic`` vision fidelity draws, and what the detector's Gaussian-fit centroid
reaches (0.97–1.04 of the bound, ``tests/test_vision_centroid.py``). Haze lowers the signal
(Beer–Lambert) and brightens the air light, distance lowers it as 1/R²: both widen the noise.

The detection threshold defaults to the analytic fidelity's calibrated integrated SNR
(:attr:`autoland.sim.vision.VisionConfig.analytic_snr`, 8).

The centroid bound is a smooth function of signal and background; it is tabulated on a
log-log grid per camera (:class:`CentroidTable`, from ``centroid_crlb_px`` itself) and
interpolated, which is within 0.3 % of the direct evaluation (``tests/test_layout.py``) and
keeps an optimiser's thousands of evaluations cheap.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass
from functools import lru_cache

import numpy as np
from numpy.typing import NDArray

from autoland import frames
from autoland.constellation import Beacon, Constellation
from autoland.pose import model
from autoland.sensor import GlidePath, Illumination, Photomatrix, PowerLaw
from autoland.sensor.atmosphere import AtmosphereOptics
from autoland.sensor.camera import Camera
from autoland.vision import centroid_crlb_px

FloatArray = NDArray[np.float64]
BoolArray = NDArray[np.bool_]

# The analytic vision fidelity's detection threshold (autoland.sim.vision.VisionConfig).
DEFAULT_DETECTION_SNR = 8.0
# Half size of a tracking window (Photomatrix.render's roi_half_px) + 1: a beacon closer than
# this to the sensor edge cannot be windowed and centred whole.
DEFAULT_EDGE_MARGIN_PX = 8.0


@dataclass(frozen=True)
class PixelNoise:
    """How the image-centre noise of each beacon is found.

    Parameters
    ----------
    illumination : str
        ``day``, ``dusk`` or ``night`` (:meth:`autoland.sensor.Illumination.preset`).
    power : str or float
        ``"fixed"`` (the constellation's ``power_w``), ``"auto"`` (the beacon power law,
        :class:`autoland.sensor.PowerLaw`) or one power for every beacon [W].
    detection_snr : float
        Integrated SNR a beacon needs to be detected [-].
    floor_px : float
        Smallest centroid noise assumed [px] (residual bias, model error).
    fixed_px : float, optional
        If given, every beacon in view has this noise [px] and no radiometry is done
        (geometry only: in front and inside the field of view).
    edge_margin_px : float
        A beacon must image at least this far inside the sensor edge [px].
    """

    illumination: str = "day"
    power: str | float = "fixed"
    detection_snr: float = DEFAULT_DETECTION_SNR
    floor_px: float = 0.0
    fixed_px: float | None = None
    edge_margin_px: float = DEFAULT_EDGE_MARGIN_PX

    def __post_init__(self) -> None:
        if self.illumination not in ("day", "dusk", "night"):
            raise ValueError(f"illumination {self.illumination!r}: expected day, dusk or night")
        if isinstance(self.power, str) and self.power not in ("fixed", "auto"):
            raise ValueError(f"power {self.power!r}: expected fixed, auto or watts")
        if not isinstance(self.power, str) and not self.power >= 0:
            raise ValueError("power: expected ≥ 0 W")
        if not self.detection_snr >= 0 or not self.floor_px >= 0:
            raise ValueError("detection_snr and floor_px must be ≥ 0")
        if self.fixed_px is not None and not self.fixed_px > 0:
            raise ValueError("fixed_px must be > 0")


@dataclass(frozen=True)
class BeaconVisibility:
    """Visibility and noise of each beacon at each pose; arrays (m poses, n beacons).

    Attributes
    ----------
    in_front : bool
        Depth along the optical axis > 0.
    in_fov : bool
        Images on the sensor, at least ``edge_margin_px`` inside its edge.
    detected : bool
        Integrated SNR ≥ the detection threshold (always True with ``fixed_px``).
    visible : bool
        All three: the beacon gives a centre.
    snr : float
        Integrated SNR [-] (NaN with ``fixed_px``).
    noise_px : float
        One-sigma noise of each image coordinate [px]; inf where not visible.
    uv_px : float (m, n, 2)
        Ideal pinhole image position [px].
    """

    in_front: BoolArray
    in_fov: BoolArray
    detected: BoolArray
    visible: BoolArray
    snr: FloatArray
    noise_px: FloatArray
    uv_px: FloatArray


class CentroidTable:
    """Centroid Cramér–Rao bound of a camera on a log-log grid of signal and background.

    Built from :func:`autoland.vision.centroid_crlb_px` (the camera's read noise and PSF);
    bilinear in (log S, log B) of log σ. Outside the grid the nearest edge is used in B and
    the photon-limited scaling σ ∝ S^−½ is extrapolated in S.

    Parameters
    ----------
    read_noise_e : float
        Camera read noise [e⁻ rms].
    psf_sigma_px : float
        PSF standard deviation [px].
    """

    LOG_S = np.linspace(0.0, 8.0, 81)          # 1 e⁻ .. 1e8 e⁻
    LOG_B = np.linspace(-1.0, 6.0, 36)         # 0.1 e⁻ .. 1e6 e⁻ per pixel

    def __init__(self, read_noise_e: float, psf_sigma_px: float):
        self.read_noise_e = float(read_noise_e)
        self.psf_sigma_px = float(psf_sigma_px)
        self.log_sigma = np.array([[np.log(centroid_crlb_px(10.0**ls, 10.0**lb, read_noise_e,
                                                             psf_sigma_px))
                                    for lb in self.LOG_B] for ls in self.LOG_S])

    def __call__(self, signal_e: FloatArray, background_e: FloatArray) -> FloatArray:
        """σ [px] for arrays of signal S [e⁻] and background B [e⁻/px] (inf where S ≤ 0)."""
        s = np.asarray(signal_e, dtype=float)
        b = np.asarray(background_e, dtype=float)
        with np.errstate(divide="ignore", invalid="ignore"):
            ls = np.log10(np.maximum(s, 1e-300))
            lb = np.clip(np.log10(np.maximum(b, 1e-300)), self.LOG_B[0], self.LOG_B[-1])
        ls_c = np.clip(ls, self.LOG_S[0], self.LOG_S[-1])
        ds = self.LOG_S[1] - self.LOG_S[0]
        db = self.LOG_B[1] - self.LOG_B[0]
        fi = np.clip((ls_c - self.LOG_S[0]) / ds, 0.0, len(self.LOG_S) - 1 - 1e-9)
        fj = np.clip((lb - self.LOG_B[0]) / db, 0.0, len(self.LOG_B) - 1 - 1e-9)
        i, j = fi.astype(int), fj.astype(int)
        u, v = fi - i, fj - j
        t = self.log_sigma
        out = ((1 - u) * (1 - v) * t[i, j] + u * (1 - v) * t[i + 1, j]
               + (1 - u) * v * t[i, j + 1] + u * v * t[i + 1, j + 1])
        out = out - 0.5 * (ls - ls_c) * np.log(10.0)       # σ ∝ S^−½ beyond the grid
        return np.where(s > 0, np.exp(out), np.inf)


@lru_cache(maxsize=8)
def centroid_table(read_noise_e: float, psf_sigma_px: float) -> CentroidTable:
    """The (cached) :class:`CentroidTable` of a camera's read noise [e⁻] and PSF σ [px]."""
    return CentroidTable(read_noise_e, psf_sigma_px)


def _shifted(constellation: Constellation, altitude_m: float) -> Constellation:
    """The constellation lifted by ``altitude_m`` in Y (a moving body's frame at altitude, for
    the radiometry's ground/sky background)."""
    if altitude_m == 0.0:
        return constellation
    lift = np.array([0.0, altitude_m, 0.0])
    beacons = tuple(Beacon(b.id, b.position_m + lift, b.properties) for b in
                    constellation.beacons)
    return dataclasses.replace(constellation, beacons=beacons)


def beacon_visibility(
    constellation: Constellation,
    camera: Camera,
    camera_params: FloatArray,
    atmosphere: AtmosphereOptics,
    noise: PixelNoise,
    frame_altitude_m: float = 0.0,
    *,
    mount: frames.CameraMount,
) -> BeaconVisibility:
    """Visibility and centre noise of every beacon at a stack of camera poses.

    Parameters
    ----------
    constellation : Constellation
        Beacons (positions in the frame of the poses; radiometric fields as in the sensor).
    camera : Camera
    camera_params : ndarray (m, 6)
        Camera (X, Y, Z [m], yaw, pitch, roll [rad]) (:mod:`autoland.pose.model`).
    atmosphere : AtmosphereOptics
    noise : PixelNoise
    frame_altitude_m : float
        Height of the frame's origin above the ground [m].
    mount : frames.CameraMount
        The airframe's camera mount (position on the body [m], attitude [rad]), the one
        ``camera_params`` were made with: the power law (``noise.power == "auto"``) decides
        the beacon power along the glide path flown with it.
    """
    beacons = constellation.positions_m
    k = camera.camera_matrix()
    params = np.asarray(camera_params, dtype=float)
    uv, depth = model.project_pixels(params, beacons, k)
    in_front = depth > 1e-9
    in_fov = in_front & camera.in_image(np.nan_to_num(uv, nan=-1e9),
                                        margin_px=-noise.edge_margin_px)
    m, n = in_front.shape
    if noise.fixed_px is not None:
        visible = in_fov
        sigma = np.where(visible, max(noise.fixed_px, noise.floor_px), np.inf)
        return BeaconVisibility(in_front, in_fov, np.ones((m, n), bool), visible,
                                np.full((m, n), np.nan), sigma, uv)

    lifted = _shifted(constellation, float(frame_altitude_m))
    # The generator only draws the hot-pixel map, which the expected signals do not use.
    pm = Photomatrix(camera, atmosphere, Illumination.preset(noise.illumination), lifted,
                     np.random.default_rng(0))
    if noise.power == "auto":
        pm.set_power(PowerLaw().decide(pm, GlidePath(mount=mount)).power_w)
    elif not isinstance(noise.power, str):
        pm.set_power(float(noise.power))
    rot = model.camera_from_runway(params[:, 3:])
    lift = np.array([0.0, float(frame_altitude_m), 0.0])
    signal = np.zeros((m, n))
    background = np.ones((m, n))
    snr = np.zeros((m, n))
    # Only poses with some beacon at least 2 px inside the sensor are exposed (the lens
    # distortion moves images by < 1 px there, so the photomatrix has it in view too); at the
    # others nothing can be visible (the edge margin is larger), and nothing is computed.
    near_sensor = in_front & camera.in_image(np.nan_to_num(uv, nan=-1e9), margin_px=-2.0)
    for i in np.flatnonzero(near_sensor.any(axis=1)):
        pose = frames.CameraPose(params[i, :3] + lift, rot[i])
        t = pm.expected_exposure(pose)
        sig = pm.beacon_signals(pose, t)
        signal[i] = sig.signal_e           # 0 off the sensor (the photomatrix's in_view)
        background[i] = sig.background_e
        snr[i] = sig.snr
    detected = snr >= noise.detection_snr
    visible = in_fov & detected
    table = centroid_table(camera.read_noise_e, camera.psf_sigma_px)
    sigma = np.maximum(table(signal, background), noise.floor_px)
    sigma = np.where(visible, sigma, np.inf)
    return BeaconVisibility(in_front, in_fov, detected, visible, snr, sigma, uv)
