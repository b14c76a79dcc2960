"""Atmospheric optics at 1.55 µm against the published models' figures.

Figures and publications: docs/references.md, "Atmosphere at 1.55 µm".
"""

import numpy as np
import pytest

from autoland.sensor.atmosphere import (
    AtmosphereOptics,
    db_per_km,
    fog_extinction,
    koschmieder_visibility,
    rain_extinction,
    snow_extinction,
)
from autoland.sensor.illumination import Illumination, horizontal_irradiance

# docs/references.md, "Atmosphere at 1.55 µm": dB/km at 1550 nm for V = 0.2/0.5/1/2/5/10 km.
TABLE = {
    "kim": [85.0, 34.0, 10.1, 4.29, 1.04, 0.44],
    "kruse": [59.6, 21.0, 9.3, 3.96, 1.21, 0.44],
    "naboulsi-advection": [87.2, 34.9, 17.4],
}
V_KM = [0.2, 0.5, 1.0, 2.0, 5.0, 10.0]


@pytest.mark.parametrize("model", sorted(TABLE))
def test_extinction_matches_reference_table(model):
    # Tolerance 1.5 %: the table gives 2-3 significant figures (0.44 is ±1.1 %).
    for v_km, expected in zip(V_KM, TABLE[model], strict=False):
        got = float(db_per_km(fog_extinction(v_km * 1000.0, 1550e-9, model)))
        assert got == pytest.approx(expected, rel=0.015), (model, v_km, got)


def test_models_differ_near_one_km_and_report_names_the_model():
    sig = {m: float(fog_extinction(1000.0, 1550e-9, m)) for m in TABLE}
    assert max(sig.values()) / min(sig.values()) > 1.5  # the reason the model is a parameter
    text = AtmosphereOptics(1000.0, model="kruse").describe()
    assert "kruse" in text and "koschmieder" in text


def test_mor_definition_uses_three_over_mor_at_550nm():
    # With the WMO 5 % threshold σ(550 nm) = ln(20)/MOR ≈ 3.0/MOR (docs/references.md, same
    # section).
    mor = 2000.0
    sigma550 = fog_extinction(mor, 550e-9, "kim", "mor")
    assert float(sigma550) == pytest.approx(np.log(20.0) / mor, rel=1e-12)
    assert float(koschmieder_visibility(mor, "mor")) == pytest.approx(mor * 3.912 / np.log(20))
    # The same number read as MOR means clearer air than read as Koschmieder visibility.
    assert fog_extinction(mor, 1550e-9, "kim", "mor") < fog_extinction(mor, 1550e-9, "kim")


def test_zero_and_infinite_visibility():
    atm0 = AtmosphereOptics(0.0)
    assert np.isinf(atm0.extinction_per_m())
    assert atm0.transmittance(100.0) == 0.0
    inf = AtmosphereOptics(np.inf)
    assert inf.extinction_per_m() == 0.0
    assert inf.transmittance(5000.0) == 1.0


def test_rain_and_snow_add_to_fog():
    r, s = 25.0, 2.0
    assert db_per_km(rain_extinction(r)) == pytest.approx(1.076 * r**0.67, rel=1e-12)
    assert db_per_km(snow_extinction(s, "wet")) == pytest.approx(3.94 * s**0.72, rel=1e-12)
    assert db_per_km(snow_extinction(s, "dry")) == pytest.approx(5.58 * s**1.38, rel=1e-12)
    base = AtmosphereOptics(5000.0).extinction_per_m()
    wet = AtmosphereOptics(5000.0, rain_mm_h=r).extinction_per_m()
    assert wet == pytest.approx(base + rain_extinction(r), rel=1e-12)


def test_bad_inputs_raise_value_errors():
    with pytest.raises(ValueError, match="model"):
        AtmosphereOptics(1000.0, model="nope")
    with pytest.raises(ValueError):
        AtmosphereOptics(-1.0)
    with pytest.raises(ValueError):
        rain_extinction(-1.0)


def test_illumination_presets_order_and_airglow_floor():
    day, dusk, night = (Illumination.preset(n).irradiance_w_m2_nm for n in ("day", "dusk", "night"))
    assert day > 100 * dusk > 100 * 100 * night
    # At the AM1.5 elevation the horizontal irradiance is below the 37°-tilted G173 figure
    # (0.27 W m⁻² nm⁻¹), which faces the sun.
    assert 0.15 < horizontal_irradiance(41.81) < 0.27
    assert horizontal_irradiance(-40.0) == pytest.approx(2e-7)
