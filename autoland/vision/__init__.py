"""Beacon detection: frames to identified sub-pixel beacon centres with a quality figure.

Public API::

    from autoland.vision import Detector, DetectorConfig, Detections, ApproachCorridor

    det = Detector(constellation, camera)
    found = det.detect(frame)                        # acquisition (constellation geometry)
    found = det.detect(frame, predicted_px=uv_pred)  # tracking
"""

from autoland.vision.centroid import (
    CENTROID_METHODS,
    centroid_cog,
    centroid_crlb_px,
    centroid_crlb_px_batch,
    centroid_gauss,
    centroid_parabola,
)
from autoland.vision.detector import Blob, Detections, Detector, DetectorConfig
from autoland.vision.frame import CameraFrame, ImageFrame
from autoland.vision.identify import ApproachCorridor, ConstellationMatcher, match_tracking

__all__ = [
    "ApproachCorridor", "Blob", "CENTROID_METHODS", "CameraFrame", "ConstellationMatcher",
    "Detections", "ImageFrame",
    "Detector", "DetectorConfig", "centroid_cog", "centroid_crlb_px", "centroid_crlb_px_batch",
    "centroid_gauss",
    "centroid_parabola", "match_tracking",
]
