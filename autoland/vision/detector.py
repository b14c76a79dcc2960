"""Beacon detector: frame → identified sub-pixel beacon centres with a quality figure.

Steps, for each window of a frame (:class:`autoland.vision.frame.ImageFrame`: the pixel
windows and the sensor's conversion figures, which the simulator's photomatrix frames have):

1. Convert to electrons; optionally subtract a beacons-off reference frame (modulated
   beacons), which removes a sunlit background and fixed hot pixels at √2 more noise.
2. Background: a grey opening (erosion then dilation) with a square larger than the PSF on
   full frames, which follows the horizon and runway edges but removes point sources; the
   median of the border ring on small tracking windows. The opening of noise is biased low;
   the bias, in units of the local noise, is measured on a sample of pixels and added back.
3. Noise-adaptive threshold: background + k σ, σ² = B + σ_read² + g²/12 from the camera's
   noise model, scaled by the ratio of the measured (MAD) to the modelled noise when the
   data are noisier than the model says.
4. Connected components (8-connectivity) of the pixels above threshold.
5. Rejection of false blobs: too large (sun glints, lit surfaces), elongated, and hot pixels
   (a lone pixel whose neighbours show none of the spread the PSF must give them).
6. Sub-pixel centre by the chosen estimator (:mod:`autoland.vision.centroid`), in a window of
   ±⌈3σ_psf⌉ px (centre of gravity) or ±(⌈3σ_psf⌉ + 1) px (fit), saturated pixels left out.
7. Identification (:mod:`autoland.vision.identify`): gated assignment to predicted positions
   when tracking, constellation geometry over the approach corridor when acquiring.
8. A fix needs ``min_beacons`` identified beacons, not all saturated; otherwise the result
   carries no fix and the reason. Nothing here raises on an empty or saturated frame.

Speed: steps 3–6 and the acquisition geometry run in compiled kernels
(:mod:`autoland.vision._kernels`) that read the frame's uint16 windows directly (no float
copies of the frame); the grey opening is OpenCV's. The per-pixel arithmetic is float32, in
the order of the NumPy references of ``tests/test_sensor_kernels.py``, so the same frame gives
the same blobs; of equally bright local maxima within 2 px the earlier pixel (raster order)
wins. A Detector keeps work buffers between frames: use one per thread.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import cv2
import numpy as np
from numpy.typing import ArrayLike, NDArray

from autoland.constellation import Constellation
from autoland.frames import image_yz_to_pixel
from autoland.sensor.camera import Camera, pixel_integrated_gaussian
from autoland.vision import _kernels as kern
from autoland.vision.centroid import (
    CENTROID_METHODS,
    centroid_cog,
    centroid_parabola,
)
from autoland.vision.frame import ImageFrame
from autoland.vision.identify import (
    ApproachCorridor,
    ConstellationMatcher,
    MatchResult,
    match_tracking,
)

FloatArray = NDArray[np.float64]


@dataclass(frozen=True)
class DetectorConfig:
    """Detector settings.

    Parameters
    ----------
    k_sigma : float
        Detection threshold in local noise standard deviations [-]. At 5σ a 640×512 frame of
        pure Gaussian noise has ≈ 0.09 false pixels.
    method : {"gauss", "cog", "parabola"}
        Centroid estimator.
    window_half_px : int, optional
        Half size of the centroid window [px]; by default from σ_psf (see module docstring).
    opening_px : int
        Side of the square of the background opening on full frames [px].
    max_blob_area_px : int
        Larger blobs are rejected as glints or extended lights [px].
    max_elongation : float
        Ratio of the principal second moments' square roots above which a blob (of ≥ 6 px) is
        rejected [-].
    hot_pixel_test : bool
        Reject lone pixels without PSF spread.
    max_candidates : int
        Brightest blobs kept for identification.
    gate_px : float
        Tracking gate: largest distance from the predicted position [px].
    min_beacons : int
        Identified beacons needed for a fix.
    fallback_to_acquisition : bool
        When tracking finds fewer than ``min_beacons``, try acquisition on the same blobs.
    """

    k_sigma: float = 5.0
    method: str = "gauss"
    window_half_px: int | None = None
    opening_px: int = 9
    max_blob_area_px: int = 150
    max_elongation: float = 3.0
    hot_pixel_test: bool = True
    max_candidates: int = 10
    gate_px: float = 6.0
    min_beacons: int = 3
    fallback_to_acquisition: bool = True

    def __post_init__(self) -> None:
        if self.method not in CENTROID_METHODS:
            raise ValueError(f"centroid method {self.method!r}: expected {CENTROID_METHODS}")
        if not self.k_sigma > 0:
            raise ValueError("k_sigma must be > 0")


@dataclass
class Blob:
    """A connected group of pixels above threshold.

    Attributes
    ----------
    u_px, v_px : float
        Sub-pixel centre, image (distorted) coordinates [px]; NaN if not centred.
    peak_u_px, peak_v_px : int
        Brightest pixel [px].
    peak_e : float
        Brightest pixel above background [e⁻].
    flux_e : float
        Source charge (fit amplitude or window sum) [e⁻].
    area_px : int
        Pixels above threshold.
    n_saturated : int
        Saturated pixels.
    snr : float
        Integrated SNR, flux / √(flux + NEA σ²) [-].
    peak_snr : float
        Peak pixel above background over the local noise [-].
    rejected : str
        Why the blob is not a beacon candidate ('' if it is).
    """

    u_px: float
    v_px: float
    peak_u_px: int
    peak_v_px: int
    peak_e: float
    flux_e: float
    area_px: int
    n_saturated: int
    snr: float
    peak_snr: float
    rejected: str = ""


@dataclass
class Detections:
    """What the detector found in one frame (beacon arrays in constellation order).

    Attributes
    ----------
    ids : list of str
    uv_px : ndarray (n, 2)
        Measured centres in image (distorted) coordinates [px]; NaN when not found.
    uv_undistorted_px : ndarray (n, 2)
        The same with lens distortion removed (ideal pinhole pixels) [px].
    found : ndarray (n,) of bool
    snr, peak_snr, flux_e : ndarray (n,)
        Quality per beacon (NaN when not found).
    area_px, n_saturated : ndarray (n,) of int
    saturated : ndarray (n,) of bool
    blob_index : ndarray (n,) of int
        Index into ``blobs``; −1 when not found.
    blobs : list of Blob
        Every blob, the rejected ones with their reason.
    mode : {"tracking", "acquisition"}
    has_fix : bool
    reason : str
        Why there is no fix ('' when there is one).
    ambiguous : bool
    """

    ids: list[str]
    uv_px: FloatArray
    uv_undistorted_px: FloatArray
    found: NDArray[np.bool_]
    snr: FloatArray
    peak_snr: FloatArray
    flux_e: FloatArray
    area_px: NDArray[np.int64]
    n_saturated: NDArray[np.int64]
    saturated: NDArray[np.bool_]
    blob_index: NDArray[np.int64]
    blobs: list[Blob] = field(default_factory=list)
    mode: str = "acquisition"
    has_fix: bool = False
    reason: str = ""
    ambiguous: bool = False


_REASONS = ("", "too large: glint or extended light", "elongated",
            "extended: no point-like peak", "hot pixel: no PSF spread",
            "centroid failed or inconsistent with the peak")
_MAX_ABOVE = 200_000  # pixels above threshold looked at, at most
_NO_LEVEL = np.zeros(1, dtype=np.uint16)
_NO_TABLE = np.zeros(1, dtype=np.float32)


def _median(x: NDArray[np.float32]) -> np.float32:
    """np.median of a float32 vector (the same value: the mean of the two middle elements in
    float32 for an even count), by a sort, which is several times faster here."""
    s = np.sort(x)
    n = s.size
    if n % 2:
        return s[n // 2]
    return np.float32(s[n // 2 - 1] + s[n // 2]) / 2


class Detector:
    """Detect, centre and identify beacons in frames.

    Parameters
    ----------
    constellation : Constellation
    camera : Camera
        Intrinsics, distortion, PSF and noise model of the camera that took the frames.
    config : DetectorConfig, optional
    corridor : ApproachCorridor, optional
        Where acquisition may assume the camera is.
    """

    def __init__(
        self,
        constellation: Constellation,
        camera: Camera,
        config: DetectorConfig | None = None,
        corridor: ApproachCorridor | None = None,
    ) -> None:
        self.constellation = constellation
        self.camera = camera
        self.config = config or DetectorConfig()
        self.corridor = corridor or ApproachCorridor()
        self._matcher: ConstellationMatcher | None = None
        s = camera.psf_sigma_px
        if self.config.window_half_px is not None:
            self.half = int(self.config.window_half_px)
        else:
            self.half = int(np.ceil(3 * s)) + (0 if self.config.method == "cog" else 1)
        self.half = max(self.half, 1)
        # Neighbour-to-peak ratio of the PSF for a source at a pixel centre: the least spread
        # a real source gives its 4-neighbours.
        g = pixel_integrated_gaussian(np.array([0.0, 1.0]), 0.0, s)
        self._neighbour_ratio = float(g[1] / g[0])
        # Sharpness of the PSF: 1 − (mean of the ring at 2 px) / peak, least over phases.
        sharp = []
        for ph in np.linspace(0.0, 0.5, 6):
            gx = pixel_integrated_gaussian(np.arange(-2, 3, dtype=float), ph, s)
            img = np.outer(gx, gx)
            ring = np.r_[img[0], img[-1], img[1:-1, 0], img[1:-1, -1]].mean()
            sharp.append(1.0 - ring / img.max())
        self._sharpness = float(min(sharp))
        self._k = camera.camera_matrix()
        self._psf_sigma = float(s)
        self._kernel = np.ones((self.config.opening_px, self.config.opening_px), np.uint8)

    @property
    def matcher(self) -> ConstellationMatcher:
        """The acquisition matcher (built on first use: it tabulates the corridor)."""
        if self._matcher is None:
            self._matcher = ConstellationMatcher(self.constellation, self.corridor)
        return self._matcher

    # -- public -----------------------------------------------------------------------------
    def detect(
        self,
        frame: ImageFrame,
        predicted_px: ArrayLike | dict | None = None,
        reference: ImageFrame | None = None,
    ) -> Detections:
        """Find and identify the beacons in a frame.

        Parameters
        ----------
        frame : ImageFrame
            The pixel windows to search (a photomatrix frame, or a :class:`CameraFrame`).
        predicted_px : array (n, 2) or dict id -> (u, v), optional
            Predicted image positions (distorted pixels) for tracking; NaN or missing for
            beacons without a prediction. None acquires from the constellation geometry.
        reference : ImageFrame, optional
            A frame with the (modulated) beacons off, same windows, subtracted first.

        Returns
        -------
        Detections
        """
        cfg = self.config
        n = len(self.constellation)
        predicted = self._predicted_array(predicted_px)
        blobs, centres = self._blobs(frame, reference)
        accepted = [i for i, b in enumerate(blobs) if not b.rejected and np.isfinite(b.u_px)]
        accepted.sort(key=lambda i: -blobs[i].flux_e)
        for i in accepted[cfg.max_candidates:]:
            blobs[i].rejected = "not among the brightest candidates"
        accepted = accepted[: cfg.max_candidates]
        need = min(cfg.min_beacons, n)
        mode = "tracking" if predicted is not None else "acquisition"
        result = MatchResult(np.full(n, -1, dtype=np.int64))
        reason = ""
        if not blobs:
            reason = "no blob above the detection threshold"
        elif not accepted:
            reason = "no candidate blob left after rejecting glints, hot pixels and extended lights"
        else:
            uv = centres[accepted]
            if predicted is not None:
                result = match_tracking(uv, predicted, cfg.gate_px)
                result.reason = ""
                if np.sum(result.assignment >= 0) < need and cfg.fallback_to_acquisition:
                    acquired = self._acquire(uv, blobs, accepted)
                    if np.sum(acquired.assignment >= 0) >= need and not acquired.ambiguous:
                        mode, result = "acquisition", acquired
            else:
                result = self._acquire(uv, blobs, accepted)
            reason = result.reason
        assignment = np.where(result.assignment >= 0,
                              np.array(accepted + [-1])[result.assignment], -1)
        det = self._assemble(blobs, centres, assignment, mode, result.ambiguous)
        n_found = int(det.found.sum())
        if not reason and n_found < need:
            reason = f"only {n_found} of {n} beacons identified ({need} needed)"
        if not reason and result.ambiguous:
            reason = "ambiguous identification"
        if not reason and np.all(det.saturated[det.found]):
            reason = "all identified beacons saturated"
        det.has_fix = not reason
        det.reason = reason
        return det

    # -- internals --------------------------------------------------------------------------
    def _predicted_array(self, predicted_px) -> FloatArray | None:
        if predicted_px is None:
            return None
        ids = self.constellation.ids
        if isinstance(predicted_px, dict):
            out = np.full((len(ids), 2), np.nan)
            for i, bid in enumerate(ids):
                if bid in predicted_px and predicted_px[bid] is not None:
                    out[i] = np.asarray(predicted_px[bid], dtype=float)
            return out
        arr = np.asarray(predicted_px, dtype=float)
        if arr.shape != (len(ids), 2):
            raise ValueError(f"predicted_px must have shape ({len(ids)}, 2)")
        return arr

    def _acquire(self, uv: FloatArray, blobs: list[Blob], accepted: list[int]) -> MatchResult:
        cam = self.camera
        rays = cam.pixel_rays(uv)
        flux = np.array([blobs[i].flux_e for i in accepted])

        def project(r):
            r = np.asarray(r, dtype=float)
            with np.errstate(divide="ignore", invalid="ignore"):
                yz = np.where(r[:, :1] > 0, r[:, 1:3] / r[:, :1], np.nan)
            return image_yz_to_pixel(yz, self._k)

        return self.matcher.match(rays, flux, project, focal_px=cam.focal_length_px,
                                  image_size_px=(cam.width_px, cam.height_px))

    def _prepare(self, frame: ImageFrame, reference: ImageFrame | None) -> dict:
        """Background level and noise model of the windows, and the pixels above threshold.

        The noise model is σ²_DN = max(a (level − offset) + b, b); β (the level's bias) and s
        (the noise scale), in σ units, are measured on a sample of pixels of large windows.
        Tracking windows get per-window tables (level = the border-ring median, background,
        threshold, noise); large windows keep their integer grey-opening level per pixel and
        the kernels evaluate the same float32 expressions per pixel as the NumPy maps did.
        """
        cfg = self.config
        g = frame.gain_e_per_dn
        k, h, w = frame.windows.shape
        a_var = 1.0 / g
        b_var = (frame.read_noise_e**2 + g * g / 12.0) / (g * g)
        diff = reference is not None
        if diff and (reference.windows.shape != frame.windows.shape
                     or not np.array_equal(reference.origins_px, frame.origins_px)):
            raise ValueError("reference frame must have the same windows as the frame")
        win = np.ascontiguousarray(frame.windows, dtype=np.uint16)
        ref = np.ascontiguousarray(reference.windows, dtype=np.uint16) if diff else win
        base = ref if diff else win
        if diff:
            a_var, b_var = 2 * a_var, 2 * b_var
        a32, b32 = np.float32(a_var), np.float32(b_var)
        off32 = np.float32(frame.offset_dn)
        big = h * w >= 64 * 64
        beta, scale = 0.0, 1.0
        if big:
            level = self._scratch("level", (k, h, w), np.uint16)
            for i in range(k):
                cv2.morphologyEx(base[i], cv2.MORPH_OPEN, self._kernel, dst=level[i])
            # Bias of the level and the noise scale from a sample of pixels, in σ units (full
            # frames; a ring median is unbiased and small windows are dominated by the source).
            idx = self._sample_index(k * h * w)
            l_s = level.reshape(-1)[idx].astype(np.float32)
            d_s = win.reshape(-1)[idx].astype(np.float32)
            if diff:
                d_s -= ref.reshape(-1)[idx].astype(np.float32)
                d_s += l_s
            sig_s = np.sqrt(np.maximum(a_var * (l_s - frame.offset_dn) + b_var, b_var))
            z = ((d_s - l_s) / sig_s)[base.reshape(-1)[idx] < frame.adc_max_dn]
            if z.size > 50:
                beta = float(_median(z))
                scale = float(min(max(_median(np.abs(z - beta)) * 1.4826, 1.0), 10.0))
            lev = bgdn = sig_e = _NO_TABLE
        else:
            ring = np.concatenate([base[:, 0, :], base[:, -1, :], base[:, 1:-1, 0],
                                   base[:, 1:-1, -1]], axis=1)
            ring.sort(axis=1)
            m = ring.shape[1]  # even: 2 (h + w) − 4
            lev = ((ring[:, m // 2 - 1].astype(float) + ring[:, m // 2]) / 2.0).astype(
                np.float32)
            level = _NO_LEVEL
            # Per-window tables in float32, in the order of operations of the per-pixel maps.
            sig_dn = (lev - off32) * a32
            sig_dn += b32
            np.maximum(sig_dn, b32, out=sig_dn)
            np.sqrt(sig_dn, out=sig_dn)
            thr = sig_dn * np.float32(beta + cfg.k_sigma * scale)
            thr += lev
            bgdn = lev + np.float32(beta) * sig_dn
            sig_e = sig_dn * np.float32(scale) * np.float32(g)
        model = np.array([frame.offset_dn, a_var, b_var, beta, scale], dtype=np.float32)
        bg = (win.reshape(-1), ref.reshape(-1), diff, level.reshape(-1), not big, h * w, lev,
              bgdn, sig_e, model, np.float32(g))
        if big:
            flat = kern.threshold_full(win.reshape(-1), ref.reshape(-1), diff, level.reshape(-1),
                                       model, np.float32(beta + cfg.k_sigma * scale),
                                       _MAX_ABOVE, self._scratch("mask", (k * h * w,), np.uint8))
        else:
            flat = kern.threshold_windows(win.reshape(-1), ref.reshape(-1), diff, lev, thr,
                                          h * w, _MAX_ABOVE)
        return dict(bg=bg, flat=flat, shape=(k, h, w))

    def _scratch(self, name: str, shape: tuple, dtype) -> np.ndarray:
        """A work buffer kept between frames (fresh large arrays cost page faults)."""
        bufs = self.__dict__.setdefault("_buffers", {})
        buf = bufs.get(name)
        if buf is None or buf.shape != shape or buf.dtype != dtype:
            buf = bufs[name] = np.empty(shape, dtype=dtype)
        return buf

    def _sample_index(self, n: int) -> NDArray[np.int64]:
        cache = getattr(self, "_sample_cache", None)
        if cache is None or cache[0] != n:
            step = max(1, n // 6000)
            idx = np.arange(step // 2, n, step, dtype=np.int64)
            self._sample_cache = (n, idx)
        return self._sample_cache[1]

    def _blobs(self, frame: ImageFrame,
               reference: ImageFrame | None) -> tuple[list[Blob], FloatArray]:
        cfg = self.config
        cam = self.camera
        p = self._prepare(frame, reference)
        flat = p["flat"]
        if not flat.size:
            return [], np.zeros((0, 2))
        k, h, w = p["shape"]
        g = frame.gain_e_per_dn
        sat_dn = frame.adc_max_dn - max(1, int(np.ceil(2 * frame.read_noise_e / g)))
        ints, flags, reals = kern.analyse_blobs(flat, h, w, p["bg"], sat_dn,
                                                np.float32(0.5 * self._sharpness),
                                                np.float32(0.5 * self._neighbour_ratio),
                                                cfg.max_blob_area_px, cfg.max_elongation,
                                                cfg.hot_pixel_test)
        pw, pr, pc, area, nsat = ints[:, 0], ints[:, 1], ints[:, 2], ints[:, 4], ints[:, 5]
        peak_e = reals[:, 0].astype(np.float32)  # float32 values, carried in float64
        peak_sigma = reals[:, 1].astype(np.float32)
        if cfg.method == "gauss":
            u, v, flux, code = kern.measure_candidates(
                ints, flags, reals, self.half, np.ascontiguousarray(frame.origins_px,
                                                                    dtype=np.int64),
                h, w, p["bg"], sat_dn, self._psf_sigma, cam.peak_fraction_worst)
        else:
            u, v, flux, code = self._measure(frame, p, ints, flags, reals, sat_dn)
        nea = cam.noise_equivalent_area_px
        # σ > 0 always (read noise): no division by zero; NaN fluxes give NaN quietly.
        snr = flux / np.sqrt(np.maximum(flux, 0) + nea * peak_sigma**2)
        psnr = peak_e / peak_sigma
        origins = frame.origins_px
        blobs = [
            Blob(u_px=a, v_px=b, peak_u_px=c, peak_v_px=d, peak_e=e, flux_e=f, area_px=g_,
                 n_saturated=h_, snr=i, peak_snr=j, rejected=_REASONS[k_])
            for a, b, c, d, e, f, g_, h_, i, j, k_ in zip(
                u.tolist(), v.tolist(), (pc + origins[pw, 0]).tolist(),
                (pr + origins[pw, 1]).tolist(), peak_e.tolist(), flux.tolist(), area.tolist(),
                nsat.tolist(), snr.tolist(), psnr.tolist(), code.tolist(), strict=True)
        ]
        return blobs, np.column_stack([u, v])

    def _measure(self, frame, p, ints, flags, reals, sat_dn):
        """Step 6 with the centre-of-gravity or log-parabola estimator (see
        :func:`autoland.vision._kernels.measure_candidates` for the Gaussian fit)."""
        cam = self.camera
        k, h, w = p["shape"]
        code = ints[:, 6].copy()
        pw, pr, pc, area, nsat = ints[:, 0], ints[:, 1], ints[:, 2], ints[:, 4], ints[:, 5]
        peak_e = reals[:, 0].astype(np.float32)
        peak_sigma = reals[:, 1].astype(np.float32)
        mr, mc = reals[:, 3], reals[:, 4]
        cand = np.flatnonzero(code == 0)
        u = np.full(len(pw), np.nan)
        v = np.full(len(pw), np.nan)
        flux = np.full(len(pw), np.nan)
        if not cand.size:
            return u, v, flux, code
        sat_c = nsat[cand] > 0
        extra = (int(min(np.ceil(np.sqrt(area[cand][sat_c].max()) / 2), 6)) if sat_c.any()
                 else 0)
        r = self.half + extra
        cr = np.where(sat_c, np.rint(mr[cand]), pr[cand]).astype(np.int64)
        cc = np.where(sat_c, np.rint(mc[cand]), pc[cand]).astype(np.int64)
        win_e, win_var, valid, inside = kern.centroid_windows(pw[cand], cr, cc, r, h, w,
                                                              p["bg"], sat_dn)
        org = frame.origins_px[pw[cand]]
        u0 = (cc - r + org[:, 0]).astype(float)
        v0 = (cr - r + org[:, 1]).astype(float)
        cu, cv_, fl, ok = self._centroids(win_e, win_var, valid, inside, u0, v0, None, sat_c)
        # An unsaturated point source cannot hold more than peak / (worst peak fraction).
        ok &= sat_c | (fl <= 2.0 * peak_e[cand] / cam.peak_fraction_worst
                       + 10.0 * peak_sigma[cand])
        u[cand], v[cand], flux[cand] = cu, cv_, fl
        code[cand[~ok]] = 5
        return u, v, flux, code

    def _centroids(self, data, var, valid, inside, u0, v0, init, saturated):
        """Sub-pixel centres of candidate windows by the centre of gravity or the log-parabola;
        returns u, v, flux, ok (sensor px)."""
        gu, gv, gf = centroid_cog(data, u0, v0, inside)
        if self.config.method == "parabola":
            pu, pv = centroid_parabola(data, u0, v0)
            use = np.isfinite(pu) & np.isfinite(pv) & ~saturated
            gu = np.where(use, pu, gu)
            gv = np.where(use, pv, gv)
        return gu, gv, gf, np.isfinite(gu) & np.isfinite(gv)

    def _assemble(self, blobs, centres, assignment, mode, ambiguous) -> Detections:
        n = len(self.constellation)
        uv = np.full((n, 2), np.nan)
        snr = np.full(n, np.nan)
        psnr = np.full(n, np.nan)
        flux = np.full(n, np.nan)
        area = np.zeros(n, dtype=np.int64)
        nsat = np.zeros(n, dtype=np.int64)
        found = assignment >= 0
        for j in np.flatnonzero(found):
            b = blobs[assignment[j]]
            uv[j] = centres[assignment[j]]
            snr[j], psnr[j], flux[j] = b.snr, b.peak_snr, b.flux_e
            area[j], nsat[j] = b.area_px, b.n_saturated
        und = np.full((n, 2), np.nan)
        if found.any():
            und[found] = self.camera.undistort(uv[found])
        return Detections(
            ids=self.constellation.ids, uv_px=uv, uv_undistorted_px=und, found=found,
            snr=snr, peak_snr=psnr, flux_e=flux, area_px=area, n_saturated=nsat,
            saturated=nsat > 0, blob_index=assignment.astype(np.int64), blobs=blobs, mode=mode,
            ambiguous=ambiguous,
        )
