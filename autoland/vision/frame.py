"""The frame the detector reads: pixel windows and the sensor's conversion figures.

The detector needs no truth and no simulator: :class:`ImageFrame` is what any camera read-out
gives. The simulator's :class:`autoland.sensor.photomatrix.Frame` has these fields (and the
truth beside them), so it is an :class:`ImageFrame` by structure, without either package
importing the other. :class:`CameraFrame` is the plain record for images from elsewhere
(recorded flights, a real camera).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Protocol, runtime_checkable

import numpy as np
from numpy.typing import ArrayLike, NDArray


@runtime_checkable
class ImageFrame(Protocol):
    """What the detector reads from a frame.

    Attributes
    ----------
    windows : ndarray (k, h, w) of uint16
        Pixel values [DN]; one window covering the sensor for a full frame.
    origins_px : ndarray (k, 2) of int
        Column and row (u₀, v₀) of each window's top-left pixel [px].
    gain_e_per_dn : float
        Conversion gain [e⁻/DN].
    offset_dn, adc_max_dn : int
        Black level and top code [DN].
    read_noise_e : float
        Read noise [e⁻].
    """

    windows: NDArray[np.uint16]
    origins_px: NDArray[np.int64]
    gain_e_per_dn: float
    offset_dn: int
    adc_max_dn: int
    read_noise_e: float


@dataclass(frozen=True)
class CameraFrame:
    """A camera read-out for the detector, with no simulator truth.

    Parameters
    ----------
    windows : ndarray (k, h, w) of uint16
        Pixel values [DN].
    origins_px : ndarray (k, 2) of int
        Column and row (u₀, v₀) of each window's top-left pixel [px].
    gain_e_per_dn : float
        Conversion gain [e⁻/DN].
    offset_dn, adc_max_dn : int
        Black level and top code [DN].
    read_noise_e : float
        Read noise [e⁻].
    """

    windows: NDArray[np.uint16]
    origins_px: NDArray[np.int64]
    gain_e_per_dn: float
    offset_dn: int
    adc_max_dn: int
    read_noise_e: float

    def __post_init__(self) -> None:
        win = np.asarray(self.windows)
        org = np.asarray(self.origins_px)
        if win.ndim != 3 or win.dtype != np.uint16:
            raise ValueError(f"windows must be a (k, h, w) uint16 array, got {win.dtype} "
                             f"of shape {win.shape}")
        if org.shape != (win.shape[0], 2):
            raise ValueError(f"origins_px must be ({win.shape[0]}, 2), got {org.shape}")
        if not (self.gain_e_per_dn > 0 and self.read_noise_e >= 0
                and 0 <= self.offset_dn < self.adc_max_dn):
            raise ValueError("need gain > 0, read noise >= 0 and 0 <= offset < top code")
        object.__setattr__(self, "windows", win)
        object.__setattr__(self, "origins_px", org.astype(np.int64))

    @classmethod
    def from_image(cls, image: ArrayLike, gain_e_per_dn: float, offset_dn: int,
                   adc_max_dn: int, read_noise_e: float) -> CameraFrame:
        """A full frame from one (height, width) image.

        Parameters
        ----------
        image : array_like (h, w) of uint16
            Pixel values [DN].
        gain_e_per_dn : float
            Conversion gain [e⁻/DN].
        offset_dn, adc_max_dn : int
            Black level and top code [DN].
        read_noise_e : float
            Read noise [e⁻].

        Returns
        -------
        CameraFrame
            One window at the origin.
        """
        img = np.asarray(image)
        return cls(img[None], np.zeros((1, 2), dtype=np.int64), gain_e_per_dn, offset_dn,
                   adc_max_dn, read_noise_e)
