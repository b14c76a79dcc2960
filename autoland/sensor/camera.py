"""The SWIR photomatrix: optics, filter, detector and read-out, and its pixel geometry.

Pixel convention (OpenCV): pixel (i, j) (column i, row j) covers u ∈ [i − ½, i + ½],
v ∈ [j − ½, j + ½]; its centre is at integer coordinates, so an intensity-weighted mean of
pixel indices estimates (u, v) directly. The ideal pinhole projection is
:func:`autoland.frames.project_points`; lens distortion is OpenCV's radial–tangential model
(k1, k2, p1, p2, k3) applied to the normalised coordinates x = z'/x', y = −y'/x'.

The point-spread function is a circular Gaussian of standard deviation
σ² = σ_defocus² + σ_diffraction², σ_diffraction = 0.42 λ N (the Gaussian that best matches the
Airy core), integrated exactly over each pixel's square (products of error-function
differences), never sampled at pixel centres. The swir-640 preset defocuses deliberately to
σ ≈ 0.6 px: a diffraction-limited f/1.4 spot (σ ≈ 0.06 px) would be badly undersampled by
15 µm pixels, and centroiding wants σ ≈ 0.5–1 px (docs/references.md, "Centroiding point sources").
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass, field
from functools import cached_property

import numpy as np
from numpy.typing import ArrayLike, NDArray
from scipy.special import ndtr

from autoland.frames import CameraPose, image_yz_to_pixel, pixel_to_image_yz, project_points
from autoland.sensor._kernels import project_lens

FloatArray = NDArray[np.float64]


def pixel_integrated_gaussian(offsets_px: ArrayLike, centre_px: ArrayLike, sigma_px: ArrayLike):
    """Fraction of a 1-D Gaussian falling in unit pixels centred at ``offsets_px``.

    Parameters
    ----------
    offsets_px : array (..., m)
        Pixel centres [px].
    centre_px : array (..., 1) or broadcastable
        Gaussian centre [px].
    sigma_px : array broadcastable
        Standard deviation [px].

    Returns
    -------
    ndarray
        Φ((x + ½ − c)/σ) − Φ((x − ½ − c)/σ) [-].
    """
    x = np.asarray(offsets_px, dtype=float) - np.asarray(centre_px, dtype=float)
    s = np.asarray(sigma_px, dtype=float)
    return ndtr((x + 0.5) / s) - ndtr((x - 0.5) / s)


@dataclass(frozen=True)
class Camera:
    """Intrinsics and radiometric figures of a SWIR camera.

    Parameters
    ----------
    name : str
    width_px, height_px : int
        Sensor format [px].
    pixel_pitch_m : float
        Pixel pitch [m].
    focal_length_m : float
        Lens focal length [m].
    f_number : float
        Working f-number N = f / D [-].
    optics_transmission : float
        Lens transmission at the beacon wavelength [-].
    filter_center_m, filter_fwhm_m : float
        Band-pass filter centre at normal incidence and full width at half maximum [m]; the
        filter is an ideal top hat of that width.
    filter_peak_transmission : float
        In-band filter transmission [-].
    filter_effective_index : float
        Effective index n* of the interference filter: the passband shifts to
        λ₀ √(1 − sin²θ / n*²) at angle of incidence θ [-].
    quantum_efficiency : float
        At the beacon wavelength [e⁻/photon].
    exposure_s : float
        Longest (default) integration time [s]; the exposure control shortens it.
    min_exposure_s : float
        Shortest integration time [s].
    frame_rate_hz : float
        Frame rate [Hz].
    read_noise_e : float
        Read noise [e⁻ rms].
    dark_current_e_s : float
        Mean dark current at ``dark_reference_c`` [e⁻/s per pixel].
    sensor_temperature_c, dark_reference_c, dark_doubling_c : float
        Focal-plane temperature, the temperature the dark current is quoted at, and the rise
        that doubles it [°C].
    full_well_e : float
        Full-well capacity [e⁻].
    adc_bits : int
        ADC resolution [bit].
    offset_dn : int
        Black level [DN].
    distortion : tuple of 5 float
        OpenCV (k1, k2, p1, p2, k3) [-].
    defocus_sigma_px : float
        Gaussian defocus blur, standard deviation [px].
    hot_pixel_fraction : float
        Fraction of pixels with a dark current far above the mean [-].
    hot_pixel_factor : float
        Median multiplier of a hot pixel's dark current (log-normal, factor-of-3 spread) [-].
    notes : str
        Where the figures come from.
    """

    name: str = "swir-640"
    width_px: int = 640
    height_px: int = 512
    pixel_pitch_m: float = 15e-6
    focal_length_m: float = 25e-3
    f_number: float = 1.4
    optics_transmission: float = 0.90
    filter_center_m: float = 1552e-9
    filter_fwhm_m: float = 12e-9
    filter_peak_transmission: float = 0.90
    filter_effective_index: float = 2.0
    quantum_efficiency: float = 0.80
    exposure_s: float = 2e-3
    min_exposure_s: float = 1e-6
    frame_rate_hz: float = 60.0
    read_noise_e: float = 50.0
    dark_current_e_s: float = 5e3
    sensor_temperature_c: float = 20.0
    dark_reference_c: float = 20.0
    dark_doubling_c: float = 8.0
    full_well_e: float = 60e3
    adc_bits: int = 14
    offset_dn: int = 256
    distortion: tuple[float, float, float, float, float] = (-0.03, 0.0, 0.0, 0.0, 0.0)
    defocus_sigma_px: float = 0.6
    hot_pixel_fraction: float = 2e-4
    hot_pixel_factor: float = 100.0
    notes: str = field(default="", compare=False)

    def __post_init__(self) -> None:
        positive = (
            "width_px", "height_px", "pixel_pitch_m", "focal_length_m", "f_number",
            "filter_fwhm_m", "exposure_s", "min_exposure_s", "full_well_e",
        )
        for key in positive:
            if not getattr(self, key) > 0:
                raise ValueError(f"camera {self.name}: {key} must be > 0")
        for key in ("optics_transmission", "filter_peak_transmission", "quantum_efficiency"):
            if not 0 < getattr(self, key) <= 1:
                raise ValueError(f"camera {self.name}: {key} must be in (0, 1]")
        if len(self.distortion) != 5:
            raise ValueError(f"camera {self.name}: distortion must be (k1, k2, p1, p2, k3)")
        if not 8 <= self.adc_bits <= 16:
            raise ValueError(f"camera {self.name}: adc_bits must be 8..16")

    # -- geometry ---------------------------------------------------------------------------
    @property
    def focal_length_px(self) -> float:
        """Focal length in pixels [px]."""
        return self.focal_length_m / self.pixel_pitch_m

    def camera_matrix(self) -> FloatArray:
        """OpenCV intrinsic matrix K [px]; principal point at the sensor centre."""
        return self._matrix.copy()

    @cached_property
    def _matrix(self) -> FloatArray:
        """K, computed once (read-only; :meth:`camera_matrix` hands out copies)."""
        f = self.focal_length_px
        k = np.array(
            [
                [f, 0.0, (self.width_px - 1) / 2.0],
                [0.0, f, (self.height_px - 1) / 2.0],
                [0.0, 0.0, 1.0],
            ]
        )
        k.flags.writeable = False
        return k

    @cached_property
    def _dist(self) -> FloatArray:
        d = np.asarray(self.distortion, dtype=float)
        d.flags.writeable = False
        return d

    def dist_coeffs(self) -> FloatArray:
        """OpenCV distortion vector (k1, k2, p1, p2, k3) [-]."""
        return self._dist.copy()

    def distort(self, uv_ideal_px: ArrayLike) -> FloatArray:
        """Apply the OpenCV lens model to ideal pinhole pixels (n, 2) [px] -> [px].

        Parameters
        ----------
        uv_ideal_px : array (n, 2)
            Ideal pinhole pixel coordinates [px].
        """
        uv = np.asarray(uv_ideal_px, dtype=float)
        k1, k2, p1, p2, k3 = self.distortion
        if not any(self.distortion):
            return uv.copy()
        k = self._matrix
        yz = pixel_to_image_yz(uv, k)
        x, y = yz[..., 1], -yz[..., 0]
        r2 = x * x + y * y
        radial = 1.0 + r2 * (k1 + r2 * (k2 + r2 * k3))
        xd = x * radial + 2 * p1 * x * y + p2 * (r2 + 2 * x * x)
        yd = y * radial + p1 * (r2 + 2 * y * y) + 2 * p2 * x * y
        return image_yz_to_pixel(np.stack([-yd, xd], axis=-1), k)

    def undistort(self, uv_px: ArrayLike) -> FloatArray:
        """Inverse of :meth:`distort` (OpenCV's iterative undistortPoints) [px] -> [px].

        Parameters
        ----------
        uv_px : array (n, 2)
            Pixel coordinates [px].
        """
        uv = np.asarray(uv_px, dtype=float)
        if not any(self.distortion) or uv.size == 0:
            return uv.copy()
        import cv2

        k = self._matrix
        flat = uv.reshape(-1, 1, 2)
        out = cv2.undistortPoints(
            flat, k, self._dist, P=k,
            criteria=(cv2.TERM_CRITERIA_COUNT | cv2.TERM_CRITERIA_EPS, 20, 1e-9),
        )
        return out.reshape(uv.shape)

    def project(
        self, points_m: ArrayLike, pose: CameraPose
    ) -> tuple[FloatArray, FloatArray, NDArray]:
        """Project runway-frame points through the lens.

        Parameters
        ----------
        points_m : array (n, 3)
            Points in the runway frame [m].
        pose : CameraPose
            Camera position [m] and orientation in the runway frame.

        Returns
        -------
        uv_px : ndarray (n, 2)
            Distorted pixel coordinates, where the image forms [px] (NaN behind the camera).
        uv_ideal_px : ndarray (n, 2)
            Ideal pinhole pixel coordinates [px].
        in_front : ndarray (n,) of bool
        """
        p = np.atleast_2d(np.asarray(points_m, dtype=float))
        c = pose.camera_from_runway
        if p.ndim != 2 or p.shape[1] != 3 or np.shape(c) != (3, 3):
            uv_ideal, in_front = project_points(points_m, pose, self._matrix)
            return self.distort(uv_ideal), uv_ideal, in_front
        return project_lens(np.ascontiguousarray(p), np.asarray(pose.position_m, dtype=float),
                            np.ascontiguousarray(c, dtype=float), self._matrix, self._dist,
                            self._distorted)

    @cached_property
    def _distorted(self) -> bool:
        return bool(any(self.distortion))

    def in_image(self, uv_px: ArrayLike, margin_px: float = 0.0) -> NDArray[np.bool_]:
        """True where pixel coordinates lie on the sensor (widened by ``margin_px``); False
        for NaN.

        Parameters
        ----------
        uv_px : array (n, 2)
            Pixel coordinates [px].
        margin_px : float
            Widening of the sensor's edges [px] (negative: keep inside).
        """
        uv = np.asarray(uv_px, dtype=float)
        u, v = uv[..., 0], uv[..., 1]
        lo = -0.5 - margin_px
        return ((u >= lo) & (u <= self.width_px - 0.5 + margin_px)
                & (v >= lo) & (v <= self.height_px - 0.5 + margin_px))

    def pixel_rays(self, uv_px: ArrayLike) -> FloatArray:
        """Unit line-of-sight vectors (camera frame X', Y', Z') of pixel positions (n, 2).

        Parameters
        ----------
        uv_px : array (n, 2)
            Pixel coordinates [px].
        """
        uv = np.asarray(uv_px, dtype=float).reshape(-1, 2)
        yz = pixel_to_image_yz(self.undistort(uv), self._matrix)
        rays = np.empty((len(uv), 3))
        rays[:, 0] = 1.0
        rays[:, 1:] = yz
        return rays / np.sqrt(np.einsum("ij,ij->i", rays, rays))[:, None]

    # -- radiometry -------------------------------------------------------------------------
    @property
    def aperture_diameter_m(self) -> float:
        """Entrance-pupil diameter D = f / N [m]."""
        return self.focal_length_m / self.f_number

    @property
    def collecting_area_m2(self) -> float:
        """Entrance-pupil area π D² / 4 [m²]."""
        return np.pi * self.aperture_diameter_m**2 / 4.0

    @property
    def pixel_etendue_m2_sr(self) -> float:
        """A_pixel × π / (4 N²): pixel area times the solid angle of the exit cone [m² sr]."""
        return self.pixel_pitch_m**2 * np.pi / (4.0 * self.f_number**2)

    @property
    def dark_current_at_temperature_e_s(self) -> float:
        """Mean dark current at the sensor temperature [e⁻/s]."""
        dt = self.sensor_temperature_c - self.dark_reference_c
        return self.dark_current_e_s * 2.0 ** (dt / self.dark_doubling_c)

    @property
    def adc_max_dn(self) -> int:
        """Largest code of the ADC [DN]."""
        return 2**self.adc_bits - 1

    @property
    def gain_e_per_dn(self) -> float:
        """Conversion gain: the full well maps to the top code [e⁻/DN]."""
        return self.full_well_e / (self.adc_max_dn - self.offset_dn)

    @property
    def psf_sigma_px(self) -> float:
        """Gaussian PSF standard deviation, defocus and diffraction in quadrature [px]."""
        sigma_diff = 0.42 * self.filter_center_m * self.f_number / self.pixel_pitch_m
        return float(np.hypot(self.defocus_sigma_px, sigma_diff))

    @cached_property
    def noise_equivalent_area_px(self) -> float:
        """1 / Σ p_i² of the pixel-integrated PSF, averaged over sub-pixel phase [px].

        The number of pixels whose noise a matched filter collects: integrated SNR
        = S / √(S + NEA σ²_pixel).
        """
        s = self.psf_sigma_px
        r = int(np.ceil(5 * s)) + 1
        x = np.arange(-r, r + 1, dtype=float)
        phases = np.linspace(-0.5, 0.5, 11)
        values = []
        for pu in phases:
            gx = pixel_integrated_gaussian(x, pu, s)
            for pv in phases:
                gy = pixel_integrated_gaussian(x, pv, s)
                values.append(1.0 / (np.sum(gx**2) * np.sum(gy**2)))
        return float(np.mean(values))

    @cached_property
    def peak_fraction_worst(self) -> float:
        """Fraction of a source's electrons in its brightest pixel at the worst phase [-]."""
        s = self.psf_sigma_px
        g = pixel_integrated_gaussian(np.array([0.0]), 0.5, s)[0]
        return float(g * g)

    @cached_property
    def peak_fraction_best(self) -> float:
        """Fraction in the brightest pixel for a source at a pixel centre [-]."""
        g = pixel_integrated_gaussian(np.array([0.0]), 0.0, self.psf_sigma_px)[0]
        return float(g * g)

    def filter_band_m(self, field_angle_rad: ArrayLike = 0.0) -> tuple[FloatArray, FloatArray]:
        """Passband edges (low, high) [m] at an angle of incidence [rad].

        Parameters
        ----------
        field_angle_rad : array_like
            Angle of incidence on the filter [rad].
        """
        theta = np.asarray(field_angle_rad, dtype=float)
        shift = np.sqrt(1.0 - np.sin(theta) ** 2 / self.filter_effective_index**2)
        centre = self.filter_center_m * shift
        return centre - self.filter_fwhm_m / 2, centre + self.filter_fwhm_m / 2

    @property
    def filter_equivalent_width_nm(self) -> float:
        """∫ T(λ) dλ of the filter, the bandwidth a flat background passes through [nm]."""
        return self.filter_peak_transmission * self.filter_fwhm_m * 1e9

    def replace(self, **changes) -> Camera:
        """Copy with some fields changed.

        Parameters
        ----------
        **changes
            Fields and their new values (SI, as the fields).
        """
        return dataclasses.replace(self, **changes)


SWIR_640 = Camera(
    notes=(
        "Representative 640x512, 15 um InGaAs camera (ranges in docs/references.md 'SWIR camera'): "
        "QE 0.8 at 1550 nm (70-85 %), read noise 50 e- (30-150, high gain), dark current "
        "5e3 e-/s at 20 C for a TEC-stabilised sensor (10 to >1e4 e-/s; doubling every 7-9 C), "
        "full well 60 ke- high gain (25-85 ke-), 14-bit ADC (12-14), 60 Hz (30-300). Lens "
        "25 mm f/1.4 (FOV 21.7 x 17.5 deg, within the 43-22 deg of 12.5-25 mm lenses). "
        "Filter 12 nm FWHM centred 1552 nm so that the blue shift across the field keeps a "
        "1550 nm laser diode in band. Not the datasheet of one product."
    )
)

CAMERA_PRESETS: dict[str, Camera] = {"swir-640": SWIR_640}


def camera_preset(name: str) -> Camera:
    """Camera by preset name (``swir-640``).

    Parameters
    ----------
    name : str
        Preset name (``swir-640``).
    """
    if name not in CAMERA_PRESETS:
        raise ValueError(f"camera {name!r}: expected one of {sorted(CAMERA_PRESETS)}")
    return CAMERA_PRESETS[name]
