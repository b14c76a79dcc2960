"""The photomatrix: beacons → radiometry → atmosphere → optics → pixels + noise.

One radiometric core (:meth:`Photomatrix.beacon_signals`) gives each beacon's expected
electrons; the analytic path (:meth:`Photomatrix.render`) lays them on the pixel grid as a
pixel-integrated PSF over a background level and adds noise, either on the full sensor
(acquisition) or in small windows around predicted positions (tracking). The rendered path
(:mod:`autoland.sensor.gl`) feeds the same core with a background-radiance image and ground
occlusion.

Noise model per pixel, with mean collected charge μ = S + B + D (signal, background, dark):
Poisson shot noise on μ, then Gaussian read noise, the full well as a ceiling, then an ADC of
``adc_bits`` with a black level. Pixels that receive beacon or distractor light are drawn
exactly (Poisson); the rest of the frame, whose mean is smooth and where read noise is at
least comparable, is drawn from the Gaussian of the same mean and variance μ + σ_read² (exact
to the first two moments; the difference from Poisson+Gaussian is in the skewness,
∝ μ^−½). Gaussian variates come from the Box–Muller transform of the generator's uniforms,
which is exact and about three times faster than ``Generator.standard_normal`` here; the
uniforms are made from the generator's 64-bit words exactly as ``Generator.random(dtype=
float32)`` makes them, two per word (half the cost of asking for them one by one).

Speed: the per-pixel work (PSF integration, noise, ADC) runs in compiled kernels
(:mod:`autoland.sensor._kernels`); per-camera constants are computed once. Every random
number still comes from the Generator passed in, in a fixed order, so the same seed gives the
same frame.
"""

from __future__ import annotations

import dataclasses
import sys
from collections.abc import Sequence
from dataclasses import dataclass, field

import cv2
import numpy as np
from numpy.typing import ArrayLike, NDArray

from autoland.constellation import Constellation
from autoland.frames import CameraPose
from autoland.sensor import _kernels as kern
from autoland.sensor.atmosphere import AtmosphereOptics
from autoland.sensor.camera import Camera
from autoland.sensor.illumination import Illumination
from autoland.sensor.radiometry import (
    FWHM_PER_SIGMA,
    Emitter,
    electrons_per_joule,
)
from autoland.sensor.scene import AnalyticScene

FloatArray = NDArray[np.float64]


@dataclass(frozen=True)
class Distractor:
    """A light that is not a beacon (another lamp, a sun glint) as the camera sees it.

    Parameters
    ----------
    position_m : tuple of 3 float
        Runway frame [m].
    intensity_w_sr : float
        Radiant intensity inside the camera's passband toward the camera [W/sr].
    size_m : float
        1σ radius of an extended source (a glint on wet ground, a lit window) [m]; 0 for a
        point.
    label : str
    """

    position_m: tuple[float, float, float]
    intensity_w_sr: float
    size_m: float = 0.0
    label: str = "light"


@dataclass(frozen=True)
class BeaconSignals:
    """Expected (noise-free) image of each beacon for one pose and exposure.

    Arrays are in constellation order.

    Attributes
    ----------
    ids : list of str
    uv_px : ndarray (n, 2)
        Image position through the lens, where the PSF is centred [px] (NaN behind).
    uv_ideal_px : ndarray (n, 2)
        Ideal pinhole projection [px].
    range_m : ndarray (n,)
        Camera-to-beacon distance [m].
    in_view : ndarray (n,) of bool
        In front of the camera, on the sensor and not occluded.
    transmittance : ndarray (n,)
        Atmospheric transmittance along the line of sight [-].
    intensity_w_sr : ndarray (n,)
        Radiant intensity toward the camera [W/sr].
    band_fraction : ndarray (n,)
        Fraction of the beacon spectrum through the filter at its field angle [-].
    on : ndarray (n,) of bool
        Modulation state during the exposure.
    signal_e : ndarray (n,)
        Expected electrons collected from the beacon in this exposure (0 when off or out of
        view) [e⁻].
    signal_rate_e_s : ndarray (n,)
        Electron rate when on, whether in view or not [e⁻/s].
    background_e : ndarray (n,)
        Expected background + dark electrons per pixel at the beacon's image [e⁻].
    snr : ndarray (n,)
        Integrated SNR S / √(S + NEA (B + D + σ_read² + g²/12)) [-].
    exposure_s : float
    """

    ids: list[str]
    uv_px: FloatArray
    uv_ideal_px: FloatArray
    range_m: FloatArray
    in_view: NDArray[np.bool_]
    transmittance: FloatArray
    intensity_w_sr: FloatArray
    band_fraction: FloatArray
    on: NDArray[np.bool_]
    signal_e: FloatArray
    signal_rate_e_s: FloatArray
    background_e: FloatArray
    snr: FloatArray
    exposure_s: float


@dataclass
class Frame:
    """One exposure: the pixel windows read out, and the truth that made them.

    Parameters
    ----------
    distractor_uv_px : array (n, 2)
        Pixel positions of the distractor lights rendered [px].

    Attributes
    ----------
    windows : ndarray (k, h, w) of uint16
        Pixel values [DN]; one window covering the sensor for a full frame.
    origins_px : ndarray (k, 2) of int
        Column and row (u₀, v₀) of each window's top-left pixel [px].
    sensor_shape : (int, int)
        Sensor (height, width) [px].
    exposure_s, time_s : float
        Integration time and the time of the exposure [s].
    gain_e_per_dn : float
        Conversion gain [e⁻/DN].
    offset_dn, adc_max_dn : int
        Black level and top code [DN].
    read_noise_e : float
        Read noise [e⁻].
    truth : BeaconSignals
        Expected signals and true image positions of the beacons.
    background_mean_e : float
        Mean expected background + dark charge over the windows [e⁻].
    frame_index : int
    """

    windows: NDArray[np.uint16]
    origins_px: NDArray[np.int64]
    sensor_shape: tuple[int, int]
    exposure_s: float
    time_s: float
    gain_e_per_dn: float
    offset_dn: int
    adc_max_dn: int
    read_noise_e: float
    truth: BeaconSignals
    background_mean_e: float = 0.0
    frame_index: int = 0
    distractor_uv_px: FloatArray = field(default_factory=lambda: np.zeros((0, 2)))

    @property
    def is_full(self) -> bool:
        """True when the single window covers the whole sensor."""
        return self.windows.shape[0] == 1 and self.windows.shape[1:] == self.sensor_shape

    @property
    def image(self) -> NDArray[np.uint16]:
        """The frame as one (height, width) array [DN]; unread pixels are 0."""
        if self.is_full:
            return self.windows[0]
        out = np.zeros(self.sensor_shape, dtype=np.uint16)
        h, w = self.windows.shape[1:]
        for win, (u0, v0) in zip(self.windows, self.origins_px, strict=True):
            out[v0 : v0 + h, u0 : u0 + w] = win
        return out

    def electrons(self) -> FloatArray:
        """Windows converted to electrons, (DN − offset) × gain, shape (k, h, w) [e⁻]."""
        return (self.windows.astype(np.float32) - self.offset_dn) * self.gain_e_per_dn


# Bit generators whose raw output is a full 64-bit word (MT19937's is 32 bits).
_RAW64 = frozenset({"PCG64", "PCG64DXSM", "Philox", "SFC64"})
_LITTLE_ENDIAN = sys.byteorder == "little"  # the low 32 bits of a word come first
_SMALL_NORMALS = 16384  # below this many, Box–Muller runs in the kernel (scalar libm)
_NO_FLAGS = np.zeros(0, dtype=bool)


def _uniform_pairs(rng: np.random.Generator, half: int, out=None):
    """Box–Muller uniforms u1 ∈ (0, 1], u2 ∈ [0, 1) (float32, ``half`` each) from ``rng``.

    The sequence is that of ``rng.random(half, float32)`` twice (u1 = 1 − the first); the
    rare u1 < 2⁻¹⁰ are redrawn in float64 from their exact conditional law (uniform on
    [0, 2⁻¹⁰)) and returned as log u1, so the tail reaches beyond 8σ instead of stopping at
    5.8σ. ``out`` optionally gives the (u1, u2, index scratch) buffers to fill. Returns u1, u2,
    the redrawn indices and their log u1 (float32).
    """
    if out is None:
        u1 = np.empty(half, dtype=np.float32)
        u2 = np.empty(half, dtype=np.float32)
        scratch = None
    else:
        u1, u2, scratch = out
    if _LITTLE_ENDIAN and type(rng.bit_generator).__name__ in _RAW64:
        small = np.empty(half, dtype=np.int64) if scratch is None else scratch
        raw32 = rng.bit_generator.random_raw(half).view(np.uint32)
        ns = kern.uniforms_from_raw(raw32, half, u1, u2, small)
        small = small[:ns]
    else:
        rng.random(half, dtype=np.float32, out=u1)
        np.subtract(np.float32(1.0), u1, out=u1)  # (0, 1]
        rng.random(half, dtype=np.float32, out=u2)
        small = np.flatnonzero(u1 < np.float32(2.0**-10))
    if small.size:
        fine = 1.0 - rng.random(small.size)  # (0, 1]
        small_log = np.log(fine * 2.0**-10).astype(np.float32)
    else:
        small_log = np.zeros(0, dtype=np.float32)
    return u1, u2, small, small_log


def _normal_pairs(rng: np.random.Generator, half: int, out=None):
    """Box–Muller radius r = √(−2 ln u1) and (cos θ, sin θ), θ = 2π u2 (float32, vectorised).

    The normals are r cos θ (the first ``half``) and r sin θ (the rest). ``out`` optionally
    gives four scratch buffers (u1, u2, index scratch, cos) that the results are written into.
    """
    u1, u2, small, small_log = _uniform_pairs(rng, half, None if out is None else out[:3])
    np.log(u1, out=u1)
    if small.size:
        u1[small] = small_log
    np.multiply(u1, np.float32(-2.0), out=u1)
    np.sqrt(u1, out=u1)
    np.multiply(u2, np.float32(2.0 * np.pi), out=u2)
    cos_t = np.cos(u2) if out is None else np.cos(u2, out=out[3])
    return u1, cos_t, np.sin(u2, out=u2)


def _box_muller(rng: np.random.Generator, n: int) -> NDArray[np.float32]:
    """n standard normal variates (float32) by the Box–Muller transform (see
    :func:`_uniform_pairs` for the uniforms and the tail)."""
    half = (n + 1) // 2
    if n <= _SMALL_NORMALS:
        u1, u2, small, small_log = _uniform_pairs(rng, half)
        out = np.empty(n, dtype=np.float32)
        kern.box_muller_small(u1, u2, small, small_log, n, out)
        return out
    r, c, s = _normal_pairs(rng, half)
    out = np.empty(2 * half, dtype=np.float32)
    np.multiply(c, r, out=out[:half])
    np.multiply(s, r, out=out[half:])
    return out[:n]


class Photomatrix:
    """Simulated SWIR photomatrix looking at a beacon constellation.

    Parameters
    ----------
    camera : Camera
    atmosphere : AtmosphereOptics
    illumination : Illumination
    constellation : Constellation
        Beacons; their optional fields (``power_w``, ``wavelength_m``, ``pattern``, ...) set the
        emitters (see :class:`autoland.sensor.radiometry.Emitter`).
    rng : numpy.random.Generator
        The module's generator: the hot-pixel map is drawn from it once, noise every frame.
    scene : AnalyticScene, optional
        Background model; the default is a 600 m × 30 m runway on grass.
    distractors : sequence of Distractor
        Other lights in the scene.
    power_w : float or sequence of float, optional
        Override the beacons' optical power [W].
    """

    def __init__(
        self,
        camera: Camera,
        atmosphere: AtmosphereOptics,
        illumination: Illumination,
        constellation: Constellation,
        rng: np.random.Generator,
        *,
        scene: AnalyticScene | None = None,
        distractors: Sequence[Distractor] = (),
        power_w: float | Sequence[float] | None = None,
    ) -> None:
        if not isinstance(rng, np.random.Generator):
            raise TypeError("rng must be a numpy.random.Generator")
        self.camera = camera
        self._atmosphere = atmosphere
        self._arrays = None
        self.illumination = illumination
        self.constellation = constellation
        self.rng = rng
        self.scene = scene or AnalyticScene()
        self.distractors = tuple(distractors)
        self.emitters = [Emitter.from_beacon(b) for b in constellation.beacons]
        if power_w is not None:
            self.set_power(power_w)
        self._frame_index = 0
        self._buffers: dict[str, np.ndarray] = {}  # scratch reused between frames
        npix = camera.width_px * camera.height_px
        frac = camera.hot_pixel_fraction
        n_hot = int(rng.binomial(npix, frac)) if frac else 0
        flat = np.sort(rng.choice(npix, size=n_hot, replace=False)) if n_hot else np.zeros(0, int)
        self.hot_pixels_vu = np.column_stack(np.unravel_index(flat, (camera.height_px,
                                                                     camera.width_px)))
        self.hot_pixel_factor = camera.hot_pixel_factor * np.exp(rng.normal(0, np.log(3), n_hot))

    # -- configuration ----------------------------------------------------------------------
    @property
    def powers_w(self) -> FloatArray:
        """Beacon optical powers [W]."""
        return np.array([e.power_w for e in self.emitters])

    def set_power(self, power_w: float | Sequence[float]) -> None:
        """Set beacon optical power [W], one value for all or one per beacon.

        Parameters
        ----------
        power_w : float or sequence of float
            Optical power [W], one for all or one per beacon.
        """
        p = np.broadcast_to(np.asarray(power_w, dtype=float), (len(self.emitters),))
        if np.any(~np.isfinite(p)) or np.any(p < 0):
            raise ValueError("beacon power must be finite and >= 0 W")
        self.emitters = [dataclasses.replace(e, power_w=float(v)) for e, v in
                         zip(self.emitters, p, strict=True)]
        self._arrays = None

    @property
    def atmosphere(self) -> AtmosphereOptics:
        """Atmospheric optics (assigning it recomputes the extinction)."""
        return self._atmosphere

    @atmosphere.setter
    def atmosphere(self, value: AtmosphereOptics) -> None:
        self._atmosphere = value
        self._arrays = None

    def _emitter_arrays(self) -> dict:
        if self._arrays is None:
            em = self.emitters
            wl = np.array([e.wavelength_m for e in em])
            sig = {w: self._atmosphere.extinction_per_m(w) for w in set(wl.tolist())}
            sigma_ext = np.array([sig[w] for w in wl])
            gaussian = np.array([e.pattern == "gaussian" for e in em])
            modulated = np.array([e.modulation_hz > 0 for e in em])
            self._arrays = dict(
                pos=np.ascontiguousarray(self.constellation.positions_m, dtype=float),
                power=np.array([e.power_w for e in em]),
                axis=np.array([e.axis for e in em]),
                gaussian=gaussian,
                any_gaussian=bool(gaussian.any()),
                beam_sigma=np.array([np.radians(e.half_angle_deg) / np.sqrt(2 * np.log(2))
                                     for e in em]),
                peak=np.array([e.peak_intensity_per_w for e in em]),
                sigma_ext=sigma_ext,
                opaque=np.isinf(sigma_ext),
                any_opaque=bool(np.isinf(sigma_ext).any()),
                epj=np.array([electrons_per_joule(self.camera, w) for w in wl]),
                wl=wl,
                sigma_bg=self._atmosphere.extinction_per_m(self.camera.filter_center_m),
                spec_sigma=np.array([e.spectral_width_m for e in em]) / FWHM_PER_SIGMA,
                modulated=modulated,
                any_modulated=bool(modulated.any()),
                mod_hz=np.array([e.modulation_hz for e in em]),
            )
        return self._arrays

    def _const(self) -> dict:
        """Per-camera constants of the render path (recomputed if the camera is replaced)."""
        cam = self.camera
        c = getattr(self, "_consts", None)
        if (c is not None and c["camera"] is cam and c["hot"] is self.hot_pixels_vu
                and c["hot_factor"] is self.hot_pixel_factor):
            return c
        fw = float(cam.full_well_e)
        self._consts = c = dict(
            camera=cam,
            hot=self.hot_pixels_vu,
            hot_factor=self.hot_pixel_factor,
            psf_sigma=cam.psf_sigma_px,
            dark=cam.dark_current_at_temperature_e_s,
            nea=cam.noise_equivalent_area_px,
            noise_floor=cam.read_noise_e**2 + cam.gain_e_per_dn**2 / 12.0,
            fw64=fw,
            fw=np.float32(fw),
            inv_g=np.float32(1.0 / cam.gain_e_per_dn),
            offset=np.float32(cam.offset_dn),
            adc_max=np.float32(cam.adc_max_dn),
            read=np.float32(cam.read_noise_e),
            read2=np.float32(cam.read_noise_e**2),
            bg_factor=(cam.filter_equivalent_width_nm * cam.pixel_etendue_m2_sr
                       * electrons_per_joule(cam, cam.filter_center_m)),
            hot_v=np.ascontiguousarray(self.hot_pixels_vu[:, 0], dtype=np.int64),
            hot_u=np.ascontiguousarray(self.hot_pixels_vu[:, 1], dtype=np.int64),
            hot_gain=np.asarray(self.hot_pixel_factor, dtype=float) - 1.0,
            filter=(float(cam.filter_center_m), float(cam.filter_effective_index),
                    float(cam.filter_fwhm_m), float(cam.filter_peak_transmission),
                    float(cam.collecting_area_m2), float(cam.width_px), float(cam.height_px)),
        )
        return c

    def _scratch(self, name: str, shape: tuple, dtype) -> np.ndarray:
        """A work buffer kept between frames (fresh large arrays cost page faults)."""
        buf = self._buffers.get(name)
        if buf is None or buf.shape != shape or buf.dtype != dtype:
            buf = self._buffers[name] = np.empty(shape, dtype=dtype)
        return buf

    # -- radiometric core -------------------------------------------------------------------
    def background_rate_at(self, pose: CameraPose, rays_camera: ArrayLike) -> FloatArray:
        """Scene background electron rate per pixel along camera-frame rays (n, 3) [e⁻/s].

        Parameters
        ----------
        pose : CameraPose
            Camera position [m] and orientation in the runway frame.
        rays_camera : array (n, 3)
            Lines of sight in the camera frame [-].
        """
        rays = np.asarray(rays_camera, dtype=float)
        cos_f = rays[..., 0] / np.sqrt(np.einsum("...i,...i->...", rays, rays))
        return self._background_rate(pose, rays, np.clip(cos_f, -1.0, 1.0) ** 4)

    def _background_rate(self, pose: CameraPose, rays: FloatArray, cos4) -> FloatArray:
        """Background rate along rays with their cos⁴ field fall-off given [e⁻/s].

        Same as :func:`autoland.sensor.radiometry.background_rate_e_s` (radiance × filter
        equivalent width × pixel étendue × cos⁴ θ × electrons per joule).
        """
        dirs = rays @ pose.camera_from_runway
        radiance = self.scene.radiance(pose.position_m, dirs, self._atmosphere,
                                       self.illumination, self.camera.filter_center_m,
                                       self._emitter_arrays()["sigma_bg"])
        return radiance * (self._const()["bg_factor"] * cos4)

    def beacon_signals(
        self,
        pose: CameraPose,
        exposure_s: float | None = None,
        time_s: float = 0.0,
        occluded: ArrayLike | None = None,
        background_rate_e_s: ArrayLike | None = None,
    ) -> BeaconSignals:
        """Expected signal of every beacon (no noise).

        Parameters
        ----------
        pose : CameraPose
        exposure_s : float, optional
            Integration time [s]; the camera's ``exposure_s`` by default.
        time_s : float
            Time of the exposure, for modulated beacons [s].
        occluded : array (n,) of bool, optional
            Beacons hidden by terrain or objects (from the rendered scene).
        background_rate_e_s : array (n,), optional
            Scene background rate at each beacon's pixel [e⁻/s], e.g. from a rendered image;
            by default from the analytic scene.
        """
        return self._beacon_signals(pose, exposure_s, time_s, occluded, background_rate_e_s)[0]

    def _beacon_signals(self, pose, exposure_s=None, time_s=0.0, occluded=None,
                        background_rate_e_s=None, extra_rays=None):
        """:meth:`beacon_signals`, and the background rate along ``extra_rays`` (k, 3) (unit
        camera-frame rays) from the same scene evaluation."""
        cam = self.camera
        const = self._const()
        t = cam.exposure_s if exposure_s is None else float(exposure_s)
        a = self._emitter_arrays()
        pos = a["pos"]
        uv, uv_ideal, in_front = cam.project(pos, pose)
        occ = _NO_FLAGS if occluded is None else np.ascontiguousarray(occluded, dtype=bool)
        (rng_m, intensity, band, trans, rate, in_view, on, signal, rays,
         cos4) = kern.beacon_radiometry(
            pos, np.asarray(pose.position_m, dtype=float),
            np.ascontiguousarray(pose.camera_from_runway, dtype=float), uv, in_front, occ,
            a["axis"], a["power"], a["gaussian"], a["peak"], a["beam_sigma"], a["wl"],
            a["spec_sigma"], a["sigma_ext"], a["epj"], a["modulated"], a["mod_hz"],
            const["filter"], t, float(time_s))
        extra_bg = None
        n = len(pos)
        if background_rate_e_s is None:
            if extra_rays is not None:
                rays = np.concatenate([rays, extra_rays])
                cos4 = np.concatenate([cos4, np.clip(extra_rays[:, 0], -1.0, 1.0) ** 4])
            rates = self._background_rate(pose, rays, cos4)
            bg_rate, extra_bg = rates[:n], rates[n:]
        else:
            bg_rate = np.asarray(background_rate_e_s, dtype=float)
            if extra_rays is not None:
                extra_bg = self.background_rate_at(pose, extra_rays)
        bg = (bg_rate + const["dark"]) * t
        noise2 = const["nea"] * (bg + const["noise_floor"])
        snr = signal / np.sqrt(signal + noise2)
        sig = BeaconSignals(
            ids=self.constellation.ids,
            uv_px=uv,
            uv_ideal_px=uv_ideal,
            range_m=rng_m,
            in_view=in_view,
            transmittance=trans,
            intensity_w_sr=intensity,
            band_fraction=band,
            on=on,
            signal_e=signal,
            signal_rate_e_s=rate,
            background_e=bg,
            snr=snr,
            exposure_s=t,
        )
        return sig, extra_bg

    def background_rate_map(self, pose: CameraPose) -> NDArray[np.float32]:
        """Full-sensor scene background rate [e⁻/s], from a coarse grid (8 px) interpolated.

        Parameters
        ----------
        pose : CameraPose
            Camera position [m] and orientation in the runway frame.
        """
        cam = self.camera
        rays, cos4 = self._coarse_rays()
        grid = self._background_rate(pose, rays, cos4).astype(np.float32)
        return cv2.resize(grid, (cam.width_px, cam.height_px), interpolation=cv2.INTER_LINEAR)

    def _coarse_rays(self) -> tuple[FloatArray, FloatArray]:
        """Unit rays of the coarse background grid (gh, gw, 3) and their cos⁴ field angle."""
        cache = getattr(self, "_rays_cache", None)
        if cache is None or cache[0] is not self.camera:
            cam = self.camera
            us = np.arange(cam.width_px // 8) * 8 + 3.5
            vs = np.arange(cam.height_px // 8) * 8 + 3.5
            uu, vv = np.meshgrid(us, vs)
            rays = cam.pixel_rays(np.column_stack([uu.ravel(), vv.ravel()]))
            rays = rays.reshape(len(vs), len(us), 3)
            cache = (cam, rays, np.clip(rays[..., 0], -1.0, 1.0) ** 4)
            self._rays_cache = cache
        return cache[1], cache[2]

    def expected_exposure(
        self, pose: CameraPose, time_s: float = 0.0, background_fill: float = 0.5,
        peak_fill: float = 0.8,
    ) -> float:
        """Exposure an ideal automatic exposure control would choose, from the expected scene [s].

        The longest exposure, up to the camera's ``exposure_s``, that keeps the background
        around the beacons (the brightest of their pixels; the frame median when none is in
        view) below ``background_fill`` and the brightest beacon's peak pixel (source at a
        pixel centre) below ``peak_fill`` of the full well. The sky above the horizon may
        saturate: no beacon is seen against it except at the last metres of the flare.

        This reads the expected scene (no frame is taken): the idealisation of a converged
        exposure loop, for studies over poses that are not flown (acquisition range, the
        power law). A camera in the loop meters its frames instead:
        :class:`autoland.sensor.exposure.AutoExposure`.

        Parameters
        ----------
        pose : CameraPose
            Camera position [m] and orientation in the runway frame.
        time_s : float
            Time [s] (modulated beacons).
        background_fill : float
            Largest background as a fraction of the full well [-].
        peak_fill : float
            Largest beacon peak as a fraction of the full well [-].
        """
        cam = self.camera
        dark = cam.dark_current_at_temperature_e_s
        sig = self.beacon_signals(pose, 1.0, time_s)
        if np.any(sig.in_view):
            bg_max = float(np.max(sig.background_e[sig.in_view]))
        else:
            bg_max = float(np.median(self._background_rate(pose, *self._coarse_rays()))) + dark
        t = min(cam.exposure_s, background_fill * cam.full_well_e / bg_max)
        peak = sig.signal_rate_e_s[sig.in_view] * cam.peak_fraction_best
        if peak.size:
            t = min(t, peak_fill * cam.full_well_e / (float(np.max(peak)) + bg_max))
        return float(np.clip(t, cam.min_exposure_s, cam.exposure_s))

    # -- analytic rendering -----------------------------------------------------------------
    def render(
        self,
        pose: CameraPose,
        roi: ArrayLike | None = None,
        *,
        roi_half_px: int = 7,
        exposure_s: float | None = None,
        time_s: float | None = None,
        background_rate_e_s: ArrayLike | None = None,
        occluded: ArrayLike | None = None,
    ) -> Frame:
        """Render one frame by the analytic path.

        Parameters
        ----------
        pose : CameraPose
        roi : array (k, 2), optional
            Predicted (u, v) centres [px] of tracking windows of (2 ``roi_half_px`` + 1)²
            pixels each (moved inward at the sensor edges). None renders the full sensor.
        roi_half_px : int
            Half size of a tracking window [px].
        exposure_s : float, optional
            Integration time [s]; the camera's ``exposure_s`` by default (see
            :class:`autoland.sensor.exposure.AutoExposure` for a metering loop and
            :meth:`expected_exposure` for the ideal one).
        time_s : float, optional
            Exposure time stamp [s]; by default frame index / frame rate.
        background_rate_e_s : array (height, width), optional
            Full-sensor scene background rate from a rendered scene [e⁻/s].
        occluded : array (n,) of bool, optional
            Beacons hidden from the camera.
        """
        cam = self.camera
        const = self._const()
        t = cam.exposure_s if exposure_s is None else float(exposure_s)
        if not t > 0:
            raise ValueError("exposure must be > 0 s")
        index = self._frame_index
        self._frame_index += 1
        if time_s is None:
            time_s = index / cam.frame_rate_hz
        height, width = cam.height_px, cam.width_px
        bg_full = None
        truth_bg = None
        if background_rate_e_s is not None:
            bg_full = np.asarray(background_rate_e_s, dtype=np.float32)
            if bg_full.shape != (height, width):
                raise ValueError(f"background map must have shape {(height, width)}")
            truth_bg = self._sample_map(bg_full, self.constellation.positions_m, pose)
        dark_e = np.float32(const["dark"] * t)

        origins = None
        rays = None
        if roi is not None:
            centres = np.ascontiguousarray(np.atleast_2d(np.asarray(roi, dtype=float)))
            size = 2 * int(roi_half_px) + 1
            if size > min(height, width):
                raise ValueError("tracking window larger than the sensor")
            origins = kern.roi_origins(centres, int(roi_half_px), width, height)
            if bg_full is None:
                rays = cam.pixel_rays(origins + roi_half_px)
        truth, window_rate = self._beacon_signals(pose, t, time_s, occluded, truth_bg, rays)

        # Light sources on the image: beacons that are on and in view, then distractors.
        sel = truth.signal_e > 0
        src_uv = truth.uv_px[sel]
        src_e = truth.signal_e[sel]
        src_s = np.full(len(src_e), const["psf_sigma"])
        d_uv = np.zeros((0, 2))
        if self.distractors:
            d_uv, d_e, d_sigma = self._distractor_signals(pose, t)
            ok = d_e > 0
            src_uv = np.concatenate([src_uv, d_uv[ok]])
            src_e = np.concatenate([src_e, d_e[ok]])
            src_s = np.concatenate([src_s, d_sigma[ok]])
        hot_extra = (const["hot_gain"] * dark_e).astype(np.float32)

        if roi is None:
            origins = np.zeros((1, 2), dtype=np.int64)
            rate = bg_full if bg_full is not None else self.background_rate_map(pose)
            mean = self._scratch("mean", (height, width), np.float32)
            total = kern.full_mean(np.ascontiguousarray(rate), np.float32(t), dark_e, mean)
            if hot_extra.size:
                mean[const["hot_v"], const["hot_u"]] += hot_extra
                total += float(hot_extra.sum(dtype=np.float64))
            background_mean = total / mean.size
            bounds = self._add_sources_full(mean, src_uv, src_e, src_s)
            windows = self._noise_full(mean, bounds)[None]
        else:
            k = len(origins)
            if bg_full is not None:
                mean = np.stack([bg_full[v : v + size, u : u + size] for u, v in origins])
                mean = mean * np.float32(t) + dark_e
            else:
                level = (window_rate * t + dark_e).astype(np.float32)
                mean = np.empty((k, size, size), dtype=np.float32)
                mean[:] = level[:, None, None]
            mean64 = np.empty(mean.shape)
            total = kern.roi_mean(origins, size, const["hot_v"], const["hot_u"], hot_extra,
                                  np.ascontiguousarray(src_uv), src_e, src_s, mean, mean64)
            background_mean = total / mean.size
            z = _box_muller(self.rng, mean.size)
            shot = self.rng.poisson(mean64)
            windows = np.empty(mean.shape, dtype=np.uint16)
            kern.shot_read_adc(shot.reshape(-1), z, const["read"], const["fw64"], const["fw"],
                               const["inv_g"], const["offset"], const["adc_max"],
                               windows.reshape(-1))
        return Frame(
            windows=windows,
            origins_px=origins,
            sensor_shape=(height, width),
            exposure_s=t,
            time_s=float(time_s),
            gain_e_per_dn=cam.gain_e_per_dn,
            offset_dn=cam.offset_dn,
            adc_max_dn=cam.adc_max_dn,
            read_noise_e=cam.read_noise_e,
            truth=truth,
            background_mean_e=background_mean,
            frame_index=index,
            distractor_uv_px=d_uv,
        )

    def _add_sources_full(self, mean, src_uv, src_e, src_s) -> NDArray[np.int64]:
        """Add pixel-integrated PSF patches to a full frame; return their (b0, b1, a0, a1)."""
        if not len(src_e):
            return np.zeros((0, 4), dtype=np.int64)
        cam = self.camera
        floor = 0.02 * max(cam.read_noise_e, 1.0)
        radius = src_s * np.sqrt(2.0 * np.log(np.maximum(src_e * 0.4 / floor, 2.0))) + 1.0
        r = int(min(np.ceil(np.max(radius)), 60))
        bounds = np.empty((len(src_e), 4), dtype=np.int64)
        kern.add_psf_patches(mean, np.rint(src_uv[:, 0]), np.rint(src_uv[:, 1]), r,
                             np.ascontiguousarray(src_uv[:, 0]),
                             np.ascontiguousarray(src_uv[:, 1]), np.asarray(src_s, float),
                             np.asarray(src_e, float), bounds)
        return bounds[bounds[:, 0] < bounds[:, 1]]

    def _noise_full(self, mean: NDArray, bounds: NDArray) -> NDArray[np.uint16]:
        """Shot + read noise and the ADC of a full frame: Gaussian of matched variance, exact
        Poisson in the source patches (overlapping patches are redrawn whole: still exact)."""
        const = self._const()
        h, w = mean.shape
        half = (mean.size + 1) // 2
        bufs = (self._scratch("u1", (half,), np.float32), self._scratch("u2", (half,), np.float32),
                self._scratch("small", (half,), np.int64),
                self._scratch("cos", (half,), np.float32))
        r, c, s = _normal_pairs(self.rng, half, bufs)
        out = np.empty((h, w), dtype=np.uint16)
        kern.gaussian_noise_adc(mean, r, c, s, const["read2"], const["fw"], const["inv_g"],
                                const["offset"], const["adc_max"], out)
        cols = np.arange(w, dtype=np.int64)
        for b0, b1, a0, a1 in bounds:
            mu = mean[b0:b1, a0:a1].astype(np.float64)
            shot = self.rng.poisson(mu)
            idx = ((np.arange(b0, b1, dtype=np.int64) * w)[:, None] + cols[a0:a1]).reshape(-1)
            z = kern.pair_normals(r, c, s, idx)
            patch = np.empty(shot.shape, dtype=np.uint16)
            kern.shot_read_adc(shot.reshape(-1), z, const["read"], const["fw64"], const["fw"],
                               const["inv_g"], const["offset"], const["adc_max"],
                               patch.reshape(-1))
            out[b0:b1, a0:a1] = patch
        return out

    def _distractor_signals(self, pose: CameraPose, t: float):
        cam = self.camera
        pos = np.array([d.position_m for d in self.distractors], dtype=float)
        uv, _, in_front = cam.project(pos, pose)
        rel = pos - pose.position_m
        rng_m = np.linalg.norm(rel, axis=1)
        cos_f = np.clip((rel @ pose.camera_from_runway.T)[:, 0] / rng_m, 0.0, 1.0)
        inten = np.array([d.intensity_w_sr for d in self.distractors])
        trans = self.atmosphere.transmittance(rng_m, cam.filter_center_m)
        e = inten * trans / rng_m**2 * cam.collecting_area_m2 * cos_f * t * electrons_per_joule(
            cam, cam.filter_center_m
        )
        size_px = np.array([d.size_m for d in self.distractors]) / rng_m * cam.focal_length_px
        sigma = np.hypot(cam.psf_sigma_px, size_px)
        ok = in_front & cam.in_image(np.nan_to_num(uv, nan=-1e9), margin_px=3 * sigma.max())
        return np.nan_to_num(uv, nan=-1e9), np.where(ok, e, 0.0), sigma

    def _sample_map(self, rate_map: NDArray, points_m: FloatArray, pose: CameraPose) -> FloatArray:
        """Values of a full-sensor map at the (nearest) pixels where points image."""
        uv, _, _ = self.camera.project(points_m, pose)
        h, w = rate_map.shape
        uv = np.nan_to_num(uv, nan=-1.0)
        iu = np.clip(np.rint(uv[:, 0]), 0, w - 1).astype(int)
        iv = np.clip(np.rint(uv[:, 1]), 0, h - 1).astype(int)
        return rate_map[iv, iu].astype(float)
