"""The layout noise model's adaptive beacon power is decided for the mount it is given."""

from __future__ import annotations

import math

import numpy as np
import pytest

from autoland.constellation import load_constellation
from autoland.frames import CameraMount
from autoland.layout import PixelNoise, beacon_visibility, glide_path
from autoland.sensor import GlidePath, Illumination, Photomatrix, PowerLaw, default_mount
from autoland.sensor.atmosphere import AtmosphereOptics
from autoland.sensor.camera import camera_preset

# 5 km by day: the law's power is the required one, not clipped to a limit, so it depends on
# where the beacons sit in the image (as in tests/test_vision_power_mount.py).
ATMOSPHERE = AtmosphereOptics(5000.0)
LOOK_DOWN = CameraMount(position_body_m=(1.0, 0.0, 0.0), pitch_rad=math.radians(-4.0))
CONST = load_constellation("paper-3")
CAMERA = camera_preset("swir-640")
PATH = glide_path(distances_m=np.linspace(2500.0, 50.0, 12))


def _decided_power_w(mount: CameraMount) -> float:
    pm = Photomatrix(CAMERA, ATMOSPHERE, Illumination.preset("day"), CONST,
                     np.random.default_rng(0))
    decision = PowerLaw().decide(pm, GlidePath(mount=mount))
    assert decision.limited_by == "required"
    return decision.power_w


def _snr(mount: CameraMount, power) -> np.ndarray:
    return beacon_visibility(CONST, CAMERA, PATH.camera_params(mount), ATMOSPHERE,
                             PixelNoise(power=power), mount=mount).snr


@pytest.mark.parametrize("mount", [default_mount(), LOOK_DOWN], ids=["profile", "look-down"])
def test_auto_power_is_the_law_for_the_given_mount(mount):
    # Same photomatrix computation at the same power: equal to the last bit.
    np.testing.assert_array_equal(_snr(mount, "auto"), _snr(mount, _decided_power_w(mount)))


def test_the_two_mounts_get_different_powers():
    """The check above can fail: for another mount the law decides another power."""
    assert _decided_power_w(default_mount()) != _decided_power_w(LOOK_DOWN)
