"""Automatic exposure: a metering loop that sets the next frame's integration time.

A camera's exposure control measures the frames it has taken and corrects the integration
time of the next one; it does not know the scene. :class:`AutoExposure` does that with what a
beacon tracker measures:

* the brightest beacon's **peak** — predicted at the sub-pixel phase that concentrates the
  most light in one pixel (source on a pixel centre), P = F · p_best + B, from the flux F the
  detector's Gaussian fit measured (saturated pixels are left out of that fit, so it holds for
  mildly saturated images too) and the local background B under it. Metering the flux rather
  than the brightest pixel makes the exposure independent of where the image falls on the
  pixel grid: the peak pixel moves between p_worst F and p_best F (0.20 F and 0.35 F for
  σ_psf = 0.6 px) as the aircraft moves, and metering it would let the next frame saturate;
* the **background** B around the beacons (the brightest of them).

Without identified beacons (acquisition, or the detector not run) it meters the frame itself:
the brightest pixel that shows the PSF's spread into its neighbours (a lone hot pixel does
not), taken conservatively as seen at the worst phase, and the background median (of each
window's border on tracking windows, of the frame on a full one).

The control law, per frame, on the charge above the black level (linear in the exposure t):

    t' = t · min(target · full well / P,  background_fill · full well / B,  max_increase)

halved at least when a metered beacon (or the background) is saturated, whose true
brightness is then only bounded below (quartered when the frame's median is saturated and
nothing else was metered); then bounded to [min_exposure_s, max_exposure_s] (the
camera's shortest and longest integration times by default). With nothing metered it opens up
by ``max_increase`` a frame toward the longest exposure, which is what acquisition wants.
Being linear, the sensor lets one step land on the target when the metering is good: from
an exposure 2000× too short (nothing visible) it takes four frames at ×8, from a saturated one
one to three. At the target the predicted peak is 70 % of the full well at the most
concentrating phase, so no phase, shot noise or a few per cent of range closure in 40 ms
saturates it.

:meth:`autoland.sensor.photomatrix.Photomatrix.expected_exposure` is the idealisation of this
loop once converged, read from the expected scene, for studies over poses that are not flown.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from autoland.sensor.camera import Camera, pixel_integrated_gaussian

SOURCES = ("beacons", "frame", "none")


@dataclass(frozen=True)
class Metering:
    """What the exposure control measured on one frame.

    Attributes
    ----------
    exposure_s : float
        Integration time of the metered frame [s].
    peak_e : float
        Predicted charge of the brightest beacon's brightest pixel at the most concentrating
        sub-pixel phase, background included [e⁻]; NaN when nothing was metered.
    background_e : float
        Background + dark charge per pixel around the beacons (or of the frame) [e⁻].
    saturated : bool
        A metered beacon, or the background, reached the top code.
    source : {"beacons", "frame", "none"}
        Identified beacons, the frame's brightest point source, or nothing.
    n_beacons : int
        Beacons metered.
    """

    exposure_s: float
    peak_e: float
    background_e: float
    saturated: bool
    source: str
    n_beacons: int = 0


class AutoExposure:
    """Metering exposure control for the photomatrix (see module docstring).

    Parameters
    ----------
    camera : Camera
    target_fill : float
        Target predicted peak, fraction of the full well [-].
    background_fill : float
        Largest background, fraction of the full well [-].
    min_exposure_s, max_exposure_s : float, optional
        Bounds of the integration time [s]; the camera's ``min_exposure_s`` and
        ``exposure_s`` by default.
    initial_exposure_s : float, optional
        Exposure of the first frame [s]; the longest by default.
    max_increase : float
        Largest factor by which one frame lengthens the exposure [-].
    saturated_decrease : float
        Largest factor kept after a frame with a saturated beacon or background [-].

    Examples
    --------
    >>> ae = AutoExposure(camera)                                  # doctest: +SKIP
    >>> frame = pm.render(pose, exposure_s=ae.exposure_s)          # doctest: +SKIP
    >>> ae.update(frame, detector.detect(frame))  # the next frame's exposure  # doctest: +SKIP
    """

    def __init__(
        self,
        camera: Camera,
        target_fill: float = 0.7,
        background_fill: float = 0.5,
        min_exposure_s: float | None = None,
        max_exposure_s: float | None = None,
        initial_exposure_s: float | None = None,
        max_increase: float = 8.0,
        saturated_decrease: float = 0.5,
    ) -> None:
        self.camera = camera
        self.target_fill = float(target_fill)
        self.background_fill = float(background_fill)
        self.min_exposure_s = float(camera.min_exposure_s if min_exposure_s is None
                                    else min_exposure_s)
        self.max_exposure_s = float(camera.exposure_s if max_exposure_s is None
                                    else max_exposure_s)
        self.max_increase = float(max_increase)
        self.saturated_decrease = float(saturated_decrease)
        if not 0 < self.target_fill < 1 or not 0 < self.background_fill < 1:
            raise ValueError("target_fill and background_fill must be in (0, 1)")
        if not 0 < self.min_exposure_s <= self.max_exposure_s:
            raise ValueError("exposure bounds must satisfy 0 < min_exposure_s <= max_exposure_s")
        if not self.max_increase > 1 or not 0 < self.saturated_decrease < 1:
            raise ValueError("max_increase must be > 1 and saturated_decrease in (0, 1)")
        start = self.max_exposure_s if initial_exposure_s is None else float(initial_exposure_s)
        self.exposure_s = self._bounded(start)
        self.last: Metering | None = None
        s = camera.psf_sigma_px
        g = pixel_integrated_gaussian(np.array([0.0, 1.0]), 0.0, s)
        self._neighbour_ratio = float(g[1] / g[0])

    def _bounded(self, t: float) -> float:
        return float(min(max(t, self.min_exposure_s), self.max_exposure_s))

    # -- metering ---------------------------------------------------------------------------
    def meter(self, frame, detections=None) -> Metering:
        """Measure a frame (and the detector's findings on it, if given).

        Parameters
        ----------
        frame : autoland.sensor.photomatrix.Frame
        detections : autoland.vision.detector.Detections, optional
            Identified beacons: their fitted fluxes are metered (those matched to predictions
            while tracking, or an acquisition's fix); otherwise the frame's brightest point
            source is.
        """
        if (detections is not None and np.any(detections.found)
                and (detections.has_fix or detections.mode == "tracking")):
            m = self._meter_beacons(frame, detections)
            if m is not None:
                return m
        return self._meter_frame(frame)

    def _meter_beacons(self, frame, det) -> Metering | None:
        cam = self.camera
        peaks, backgrounds, saturated = [], [], False
        for j in np.flatnonzero(det.found):
            blob = det.blobs[int(det.blob_index[j])]
            pixel = _pixel_e(frame, blob.peak_u_px, blob.peak_v_px)
            background = pixel - blob.peak_e
            backgrounds.append(background)
            saturated |= blob.n_saturated > 0
            if np.isfinite(blob.flux_e) and blob.flux_e > 0:
                peak = blob.flux_e * cam.peak_fraction_best + max(background, 0.0)
            else:  # no flux: the peak pixel, as if seen at the worst phase
                peak = _worst_phase_peak(cam, pixel, background)
            if blob.n_saturated:
                peak = max(peak, _saturated_peak(cam, blob.n_saturated))
            peaks.append(peak)
        if not peaks:
            return None
        return Metering(frame.exposure_s, float(max(peaks)), float(max(backgrounds)),
                        bool(saturated), "beacons", len(peaks))

    def _meter_frame(self, frame) -> Metering:
        cam = self.camera
        dn = frame.windows
        k, h, w = dn.shape
        g, off = frame.gain_e_per_dn, frame.offset_dn

        def e(x):  # DN → electrons above the black level
            return (np.asarray(x, dtype=float) - off) * g

        sat_dn = frame.adc_max_dn - max(1, int(np.ceil(2 * frame.read_noise_e / g)))
        if h * w >= 64 * 64:
            med = float(np.median(dn.reshape(-1)[::7]))
            background = float(e(med))
            bg_sat = med >= sat_dn
        else:
            ring = np.concatenate([dn[:, 0, :], dn[:, -1, :], dn[:, 1:-1, 0], dn[:, 1:-1, -1]],
                                  axis=1)
            med = float(np.max(np.median(ring, axis=1)))
            background = float(e(med))
            bg_sat = med >= sat_dn
        flat = dn.reshape(-1)
        n_top = min(64, flat.size)
        top = np.argpartition(flat, flat.size - n_top)[flat.size - n_top:]
        top = top[np.argsort(-flat[top].astype(np.int64), kind="stable")]
        noise = np.sqrt(max(background, 0.0) + frame.read_noise_e**2)
        for i in top:
            win, rc = divmod(int(i), h * w)
            r, c = divmod(rc, w)
            value = float(e(flat[i]))
            excess = value - background
            if excess < 5.0 * noise:
                break
            nb = [float(e(dn[win, rr, cc])) - background for rr, cc in
                  ((r - 1, c), (r + 1, c), (r, c - 1), (r, c + 1)) if 0 <= rr < h and 0 <= cc < w]
            if nb and max(nb) >= 0.5 * self._neighbour_ratio * excess:
                peak = _worst_phase_peak(cam, value, background)
                sat = bool(dn[win, r, c] >= sat_dn)
                if sat:  # count the saturated pixels of the image (±6 px box)
                    box = dn[win, max(r - 6, 0):r + 7, max(c - 6, 0):c + 7]
                    peak = max(peak, _saturated_peak(cam, int(np.sum(box >= sat_dn))))
                return Metering(frame.exposure_s, peak, background, sat or bg_sat, "frame", 0)
        return Metering(frame.exposure_s, float("nan"), background, bool(bg_sat), "none", 0)

    # -- control ----------------------------------------------------------------------------
    def next_exposure(self, metering: Metering) -> float:
        """The exposure the control law sets after a metering [s] (does not change state).

        Parameters
        ----------
        metering : Metering
            The last frame's metering (:meth:`meter`).
        """
        fw = self.camera.full_well_e
        factor = self.max_increase
        if np.isfinite(metering.peak_e) and metering.peak_e > 0:
            factor = min(factor, self.target_fill * fw / metering.peak_e)
        if metering.background_e > 0:
            factor = min(factor, self.background_fill * fw / metering.background_e)
        if metering.saturated:
            factor = min(factor, self.saturated_decrease)
        if metering.source == "none" and metering.saturated:  # most of the frame saturated
            factor = min(factor, self.saturated_decrease**2)
        return self._bounded(metering.exposure_s * factor)

    def update(self, frame, detections=None) -> float:
        """Meter a frame and set the exposure of the next one; returns it [s].

        Parameters
        ----------
        frame : autoland.sensor.photomatrix.Frame
            The frame just read out.
        detections : autoland.vision.detector.Detections, optional
            The detector's findings on it (see :meth:`meter`).
        """
        self.last = self.meter(frame, detections)
        self.exposure_s = self.next_exposure(self.last)
        return self.exposure_s


def _pixel_e(frame, u: int, v: int) -> float:
    """Charge of sensor pixel (u, v) in a frame's windows [e⁻] (NaN if not read out)."""
    h, w = frame.windows.shape[1:]
    for win, (u0, v0) in zip(frame.windows, frame.origins_px, strict=True):
        if u0 <= u < u0 + w and v0 <= v < v0 + h:
            return (float(win[v - v0, u - u0]) - frame.offset_dn) * frame.gain_e_per_dn
    return float("nan")


def _saturated_peak(cam: Camera, n_saturated: int) -> float:
    """Peak charge a Gaussian image must have to saturate ``n_saturated`` pixels [e⁻].

    Pixels above the full well W form a disc of area A = π r² where S p_best e^(−r²/2σ'²) = W
    (σ'² = σ_psf² + 1/12 for the pixel), so the peak S p_best ≈ W e^(A / 2πσ'²); capped at
    10⁴ W. A lower bound in practice (blooming and the discrete pixels only add to A).
    """
    s2 = cam.psf_sigma_px**2 + 1.0 / 12.0
    return cam.full_well_e * float(np.exp(min(n_saturated / (2.0 * np.pi * s2), np.log(1e4))))


def _worst_phase_peak(cam: Camera, pixel_e: float, background_e: float) -> float:
    """Peak at the most concentrating phase of a source whose brightest pixel held
    ``pixel_e`` at the least concentrating one (the conservative reading) [e⁻]."""
    excess = max(pixel_e - background_e, 0.0)
    return excess * cam.peak_fraction_best / cam.peak_fraction_worst + max(background_e, 0.0)
