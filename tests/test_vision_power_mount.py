"""The in-flight adaptive beacon power is decided for the camera mount the aircraft carries."""

from __future__ import annotations

import math

import numpy as np
import pytest

from autoland.flight.profile import load_profile
from autoland.frames import CameraMount
from autoland.sensor import GlidePath, PowerLaw
from autoland.sim.vision import VisionConfig, VisionPipeline

# 5 km by day: the law's power is the required one, not clipped to a limit, so it depends on
# where the beacons sit in the image (measured: 0.6 % apart for these two mounts).
CONFIG = VisionConfig(visibility_m=5000.0, illumination="day", power="auto", fidelity="analytic")
LOOK_DOWN = CameraMount(position_body_m=(1.0, 0.0, 0.0), pitch_rad=math.radians(-4.0))


def _pipeline(mount: CameraMount) -> VisionPipeline:
    return VisionPipeline(CONFIG, mount, np.random.default_rng(1), np.random.default_rng(2))


@pytest.mark.parametrize("aircraft", ["autoland-uav", "c172x"])
def test_the_power_law_sees_the_profile_mount(aircraft):
    mount = load_profile(aircraft).mount
    vp = _pipeline(mount)
    decision = PowerLaw().decide(vp.photomatrix, GlidePath(mount=mount))
    assert decision.limited_by == "required"
    np.testing.assert_array_equal(vp.photomatrix.powers_w, decision.power_w)


def test_a_different_mount_gets_a_different_power():
    """The check above can fail: the decision for another mount is another power."""
    uav = _pipeline(load_profile("autoland-uav").mount).photomatrix.powers_w
    down = _pipeline(LOOK_DOWN).photomatrix.powers_w
    assert not np.array_equal(uav, down)
