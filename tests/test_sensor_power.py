"""Acquisition range and the beacon power law."""

import numpy as np
import pytest

from autoland.constellation import load_constellation
from autoland.sensor.approach import GlidePath
from autoland.sensor.atmosphere import AtmosphereOptics
from autoland.sensor.camera import SWIR_640
from autoland.sensor.illumination import Illumination
from autoland.sensor.photomatrix import Photomatrix
from autoland.sensor.power import PowerLaw, acquisition_range, meteorological_minimum


def pm_at(visibility, illumination="day", power=None):
    pm = Photomatrix(SWIR_640, AtmosphereOptics(visibility), Illumination.preset(illumination),
                     load_constellation(), np.random.default_rng(0))
    if power is not None:
        pm.set_power(power)
    return pm


@pytest.mark.parametrize("illumination", ["day", "night"])
def test_acquisition_range_falls_with_visibility(illumination):
    vis = [20000, 8000, 4000, 2000, 1000, 500]
    ranges = [acquisition_range(pm_at(v, illumination)) for v in vis]
    assert all(a > b for a, b in zip(ranges, ranges[1:], strict=False) if a > 0), ranges
    assert ranges[0] > 2 * ranges[3]


def test_acquisition_range_is_where_the_snr_crosses_the_threshold():
    pm = pm_at(4000)
    r = acquisition_range(pm)
    glide = GlidePath()
    inside = pm.beacon_signals(glide.camera_pose(0.98 * r), pm.expected_exposure(
        glide.camera_pose(0.98 * r)))
    outside = pm.beacon_signals(glide.camera_pose(1.02 * r), pm.expected_exposure(
        glide.camera_pose(1.02 * r)))
    assert np.all(inside.snr >= 15.0)
    assert np.sum(outside.snr >= 15.0) < 3


def test_adaptive_power_extends_acquisition_in_haze():
    law = PowerLaw(acquisition_range_m=3000.0)
    # At 3 km visibility the law needs a little more than 2 W to reach 3 km; below it is
    # capped by eye safety (5.4 W for these beams) and gains in range as √(P ratio) at most
    # under extinction: expect > 20 %.
    for v, gain in ((3000.0, 1.0), (2000.0, 1.2), (1000.0, 1.2)):
        fixed = acquisition_range(pm_at(v, power=2.0))
        pm = pm_at(v)
        dec = law.decide(pm)
        pm.set_power(dec.power_w)
        assert dec.power_w > 2.0
        assert acquisition_range(pm) > gain * fixed, v


def test_power_law_meets_the_snr_at_the_acquisition_range_when_not_capped():
    law = PowerLaw(acquisition_range_m=3000.0)
    pm = pm_at(5000)
    dec = law.decide(pm)
    assert dec.limited_by == "required"
    # the weakest beacon meets the threshold exactly (1 %: the exposure search is exact)
    assert dec.snr_at_acquisition.min() == pytest.approx(15.0, rel=0.01)
    pm.set_power(dec.power_w)
    assert acquisition_range(pm) == pytest.approx(3000.0, rel=0.01)


def test_power_law_caps_at_eye_safety_and_max_power():
    pm = pm_at(800)
    dec = PowerLaw().decide(pm)
    peak = max(e.peak_intensity_per_w for e in pm.emitters)
    assert dec.limited_by == "eye_safety"
    assert dec.power_w * peak == pytest.approx(10.0, rel=1e-9)  # 10 W/sr
    dec = PowerLaw(max_power_w=1.0).decide(pm)
    assert dec.limited_by == "max_power" and dec.power_w == 1.0
    # clear night: the minimum power is plenty
    assert PowerLaw().decide(pm_at(20000, "night")).limited_by == "min_power"
    # decide() leaves the photomatrix as it was
    assert np.all(pm.powers_w == 2.0)


@pytest.mark.slow
def test_adaptive_power_lowers_the_meteorological_minimum():
    def make(v):
        return pm_at(v)

    fixed = meteorological_minimum(make, 3000.0, power=2.0)
    adaptive = meteorological_minimum(make, 3000.0, power="auto")
    assert adaptive < 0.9 * fixed
