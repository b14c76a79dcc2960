"""The camera side of the vision approach: what a SWIR photomatrix records of the beacons.

Public API::

    from autoland.sensor import (AtmosphereOptics, Illumination, Camera, SWIR_640, Emitter,
                                 Photomatrix, Frame, BeaconSignals, Distractor, GlidePath,
                                 PowerLaw, acquisition_range)

    pm = Photomatrix(SWIR_640, AtmosphereOptics(2000, model="kim"), Illumination.preset("day"),
                     load_constellation(), rng)
    frame = pm.render(pose)                 # full sensor (acquisition)
    frame = pm.render(pose, roi=predicted)  # tracking windows
"""

from autoland.sensor.approach import GlidePath, default_mount
from autoland.sensor.atmosphere import (
    EXTINCTION_MODELS,
    AtmosphereOptics,
    db_per_km,
    fog_extinction,
    rain_extinction,
    snow_extinction,
)
from autoland.sensor.camera import CAMERA_PRESETS, SWIR_640, Camera, camera_preset
from autoland.sensor.illumination import Illumination
from autoland.sensor.photomatrix import BeaconSignals, Distractor, Frame, Photomatrix
from autoland.sensor.power import (
    PowerDecision,
    PowerLaw,
    acquisition_range,
    meteorological_minimum,
)
from autoland.sensor.radiometry import Emitter, photon_energy_j
from autoland.sensor.scene import AnalyticScene

__all__ = [
    "AnalyticScene", "AtmosphereOptics", "BeaconSignals", "CAMERA_PRESETS", "Camera",
    "Distractor", "EXTINCTION_MODELS", "Emitter", "Frame", "GlidePath",
    "Illumination", "Photomatrix", "PowerDecision", "PowerLaw", "SWIR_640",
    "acquisition_range", "camera_preset", "db_per_km", "default_mount", "fog_extinction",
    "meteorological_minimum", "photon_energy_j", "rain_extinction", "snow_extinction",
]
