"""MIL intensity/length rules, wind, shear, discrete gust, presets and the turbulence CLI.

Expected numbers are worked by hand from the formulas of MIL-F-8785C as quoted in
docs/references.md, "MIL turbulence intensities and scale lengths" (the working is in the
comments), not taken from the code.
"""

from __future__ import annotations

import inspect
import math
import re

import numpy as np
import pytest
from click.testing import CliRunner

import autoland.turbulence as turbulence_pkg
from autoland.turbulence import (
    DrydenTurbulence,
    OneMinusCosineGust,
    SteadyWind,
    load_turbulence_preset,
    log_wind_shear,
    mil_low_altitude,
    mil_medium_high_altitude,
    mil_turbulence,
)
from autoland.turbulence.cli import cli
from autoland.turbulence.presets import PresetError

FT = 0.3048
KT = 1852.0 / 3600.0


# ---------------------------------------------------------------------------- MIL rules
def test_low_altitude_rules_against_hand_values():
    # h = 100 ft, W20 = 30 kt: k = 0.177 + 0.000823·100 = 0.2593; ln k = −1.34977;
    # k^0.4 = e^(−0.53991) = 0.58280; k^1.2 = e^(−1.61972) = 0.19795.
    # σ_w = 0.1·30 kt = 3 kt = 1.54333 m/s; σ_u = σ_v = 1.54333/0.58280 = 2.64813 m/s;
    # L_u = L_v = 100/0.19795 = 505.17 ft = 153.976 m; L_w = 100 ft = 30.48 m.
    sigma, length = mil_low_altitude(100 * FT, 30 * KT)
    np.testing.assert_allclose(sigma, [2.64813, 2.64813, 1.54333], rtol=2e-5)
    np.testing.assert_allclose(length, [153.976, 153.976, 30.48], rtol=2e-5)
    # MIL-HDBK-1797 convention: L_v = L_u/2, L_w = h/2, same σ.
    sigma97, length97 = mil_low_altitude(100 * FT, 30 * KT, spec="MIL-HDBK-1797")
    np.testing.assert_allclose(sigma97, sigma)
    np.testing.assert_allclose(length97, [153.976, 76.988, 15.24], rtol=2e-5)
    # h = 1000 ft: k = 1, isotropic — σ = 0.1 W20 on all axes, L = 1000 ft.
    sigma, length = mil_low_altitude(1000 * FT, 15 * KT)
    np.testing.assert_allclose(sigma, 1.5 * KT, rtol=1e-12)
    np.testing.assert_allclose(length, 1000 * FT, rtol=1e-12)
    # Below 10 ft the height is clamped (documented choice).
    np.testing.assert_allclose(mil_low_altitude(0.5, 10.0)[1], mil_low_altitude(10 * FT, 10.0)[1])


def test_medium_high_altitude_and_blend_against_table_values():
    # MIL-F-8785C Fig. 7 as tabulated: moderate (10⁻³) at 7500 ft is 10.1 ft/s; severe
    # (10⁻⁵) at 15 000 ft is 22.1 ft/s; L = 1750 ft (Dryden), 2500 ft (von Kármán).
    sigma, length = mil_medium_high_altitude(7500 * FT, "moderate")
    np.testing.assert_allclose(sigma, 10.1 * FT)
    np.testing.assert_allclose(length, 1750 * FT)
    assert mil_medium_high_altitude(15000 * FT, "severe")[0][0] == pytest.approx(22.1 * FT)
    assert mil_medium_high_altitude(15000 * FT, 1e-5)[0][0] == pytest.approx(22.1 * FT)
    assert mil_medium_high_altitude(5000 * FT, "light", "von-karman")[1][0] == pytest.approx(
        2500 * FT)
    # 1797: L_u = 2 L_v = 2 L_w = 1750 ft.
    np.testing.assert_allclose(mil_medium_high_altitude(5000 * FT, "light", "MIL-HDBK-1797")[1],
                               np.array([1750, 875, 875]) * FT)
    # Blend at 1500 ft, moderate, W20 = 30 kt: at 1000 ft σ = 3 kt = 1.54333 m/s, L = 1000 ft;
    # at 2000 ft σ = 9.6 + (250/2000)(10.6 − 9.6) = 9.725 ft/s = 2.96418 m/s, L = 1750 ft;
    # halfway: σ = 2.25376 m/s, L = 1375 ft = 419.1 m.
    sigma, length = mil_turbulence(1500 * FT, 30 * KT, "moderate")
    np.testing.assert_allclose(sigma, 2.25376, rtol=1e-5)
    np.testing.assert_allclose(length, 419.1, rtol=1e-6)
    # Continuity at both ends of the blend.
    for h_ft in (1000.0, 2000.0):
        lo = mil_turbulence(h_ft * FT * (1 - 1e-9), 30 * KT, "moderate")
        hi = mil_turbulence(h_ft * FT * (1 + 1e-9), 30 * KT, "moderate")
        np.testing.assert_allclose(lo[0], hi[0], rtol=1e-6)
        np.testing.assert_allclose(lo[1], hi[1], rtol=1e-6)
    # Severity names imply the standard W20 (moderate → 30 kt) below 1000 ft.
    np.testing.assert_allclose(mil_turbulence(50.0, severity="moderate")[0],
                               mil_low_altitude(50.0, 30 * KT)[0])


@pytest.mark.parametrize("call,match", [
    (lambda: mil_low_altitude(-1.0, 10.0), "height_m"),
    (lambda: mil_low_altitude(400.0, 10.0), "1000 ft"),
    (lambda: mil_low_altitude(50.0, -3.0), "wind_speed_20ft_m_s"),
    (lambda: mil_low_altitude(50.0, 10.0, spec="MIL-F-8785B"), "accepted"),
    (lambda: mil_medium_high_altitude(3000.0, "awful"), "light, moderate, severe"),
    (lambda: mil_medium_high_altitude(3000.0, 0.5), "accepted"),
    (lambda: mil_medium_high_altitude(30000.0, "light"), "80000 ft"),
    (lambda: mil_turbulence(50.0), "wind_speed_20ft_m_s is needed"),
    (lambda: mil_turbulence(500.0, wind_speed_20ft_m_s=10.0), "severity is needed"),
])
def test_mil_rules_reject_bad_input(call, match):
    with pytest.raises(ValueError, match=match):
        call()


# ---------------------------------------------------------------------------- wind
def test_steady_wind_is_meteorological():
    # From 270° (west) the air moves toward the east: +east. From north: −north.
    np.testing.assert_allclose(SteadyWind(10.0, 270.0).ned_m_s(), [0.0, 10.0, 0.0], atol=1e-12)
    np.testing.assert_allclose(SteadyWind(10.0, 0.0).ned_m_s(), [-10.0, 0.0, 0.0], atol=1e-12)
    np.testing.assert_allclose(SteadyWind(4.0, 135.0).ned_m_s(),
                               [4 / math.sqrt(2), -4 / math.sqrt(2), 0.0], atol=1e-12)
    # With a height, the speed is W20 scaled by the shear law (200 ft terminal: × 1.47060).
    np.testing.assert_allclose(SteadyWind(10.0, 270.0).ned_m_s(height_m=200 * FT),
                               [0.0, 14.7060, 0.0], atol=1e-4)
    with pytest.raises(ValueError, match="speed_m_s"):
        SteadyWind(-1.0, 0.0)


def test_log_wind_shear_against_hand_values():
    # u = W20 ln(h/z0)/ln(20/z0): at 20 ft exactly W20; terminal (z0 = 0.15 ft) at 200 ft:
    # ln(1333.33)/ln(133.33) = 7.19544/4.89285 = 1.47060; other phases (z0 = 2 ft) at
    # 200 ft: ln(100)/ln(10) = 2 exactly; zero at and below z0.
    assert log_wind_shear(8.0, 20 * FT) == pytest.approx(8.0, rel=1e-12)
    assert log_wind_shear(8.0, 200 * FT) == pytest.approx(8.0 * 1.47060, rel=1e-5)
    assert log_wind_shear(8.0, 200 * FT, terminal=False) == pytest.approx(16.0, rel=1e-12)
    np.testing.assert_array_equal(log_wind_shear(8.0, [0.0, 0.1 * FT, 1.0 * FT], False),
                                  [0.0, 0.0, 0.0])
    assert log_wind_shear(8.0, [0.0, 0.1 * FT]).tolist() == [0.0, 0.0]
    with pytest.raises(ValueError, match="speed_20ft_m_s"):
        log_wind_shear(-2.0, 10.0)


def test_one_minus_cosine_gust_against_formula():
    gust = OneMinusCosineGust(amplitude_m_s=6.0, length_m=100.0, start_m=1000.0, axis="w")
    x = np.array([0.0, 1000.0, 1025.0, 1050.0, 1100.0, 1500.0])
    # (V_m/2)(1 − cos(πx'/d_m)): x' = 25 → 3(1 − cos 45°) = 0.87868; 50 → 3; 100 → 6; holds.
    np.testing.assert_allclose(gust.velocity_m_s(x), [0.0, 0.0, 0.87868, 3.0, 6.0, 6.0],
                               atol=1e-5)
    np.testing.assert_allclose(gust.vector_m_s(1050.0), [0.0, 0.0, 3.0])
    bump = OneMinusCosineGust(6.0, 100.0, 0.0, axis="v", ramp_down=True)
    np.testing.assert_allclose(bump.velocity_m_s([50.0, 100.0, 150.0, 200.0, 300.0]),
                               [3.0, 6.0, 3.0, 0.0, 0.0], atol=1e-12)
    assert bump.vector_m_s([100.0]).shape == (1, 3)
    with pytest.raises(ValueError, match="length_m"):
        OneMinusCosineGust(1.0, 0.0)
    with pytest.raises(ValueError, match="axis"):
        OneMinusCosineGust(1.0, 10.0, axis="x")


# ---------------------------------------------------------------------------- presets
def test_shipped_presets_load_and_build():
    paper = load_turbulence_preset("paper")
    assert paper.model == "fixed" and paper.spec == "MIL-F-8785C"
    assert paper.sigma_m_s == (2.0, 2.0, 2.0) and paper.length_m == (300.0, 300.0, 300.0)
    turb = paper.build(span_m=8.0, seed=3)
    np.testing.assert_allclose(turb.sigma_m_s, 2.0)
    assert turb.output_names == ("u", "v", "w", "p", "q", "r")
    for name, w20_kt in (("mil-light", 15), ("mil-moderate", 30), ("mil-severe", 45)):
        preset = load_turbulence_preset(name)
        assert preset.model == "mil-low-altitude" and preset.needs_height
        assert preset.wind_speed_20ft_m_s == pytest.approx(w20_kt * KT)
        built = preset.build(height_m=60.0, seed=1)
        sigma, length = mil_low_altitude(60.0, w20_kt * KT)
        np.testing.assert_allclose(built.sigma_m_s, sigma)
        np.testing.assert_allclose(built.length_m, length)
        built.set_height(30.0)  # MIL presets follow the height
        np.testing.assert_allclose(built.length_m, mil_low_altitude(30.0, w20_kt * KT)[1])
        with pytest.raises(ValueError, match="needs height_m"):
            preset.build()
    calm = load_turbulence_preset("none").build(seed=0)
    assert np.all(calm.sample(60.0, 1 / 120, 100) == 0.0)


def _write(tmp_path, text):
    path = tmp_path / "custom.toml"
    path.write_text(text)
    return path


@pytest.mark.parametrize("text,match", [
    ('model = "fixed"\nsigma_m_s = 2.0\nlength_m = 300.0\ncolour = "red"\n',
     r"unknown key 'colour'.*accepted: description, length_m, model, sigma_m_s, spec"),
    ('model = "fixed"\nsigma_m_s = "two"\nlength_m = 300.0\n', r"'sigma_m_s' must be"),
    ('model = "fixed"\nsigma_m_s = [1.0, 2.0]\nlength_m = 300.0\n', r"'sigma_m_s' must be"),
    ('model = "fixed"\nsigma_m_s = 1.0\nlength_m = 0.0\n', r"'length_m' must be"),
    ('model = "fixed"\nsigma_m_s = 1.0\n', r"needs key 'length_m'"),
    ('model = "gusty"\n', r"'model' must be one of fixed"),
    ('model = "none"\nspec = "MIL-F-8785B"\n', r"'spec' must be one of"),
    ('model = "mil-low-altitude"\nseverity = "light"\n', r"exactly one of"),
    ('model = "mil-low-altitude"\nwind_speed_20ft_kt = 15\nseverity = "bad"\n',
     r"'severity' must be"),
    ('model = "mil-low-altitude"\nwind_speed_20ft_kt = true\n', r"'wind_speed_20ft_kt' must"),
    ('model = "fixed"\nsigma_m_s = [1.0, 2.0\n', r"not valid TOML"),
])
def test_bad_preset_files_name_file_key_and_accepted(tmp_path, text, match):
    path = _write(tmp_path, text)
    with pytest.raises(PresetError, match=match) as info:
        load_turbulence_preset(path)
    assert str(path) in str(info.value)


def test_custom_preset_file_and_unknown_name(tmp_path):
    path = _write(tmp_path, 'model = "mil-medium-high-altitude"\nseverity = 1e-4\n'
                            'spec = "von-karman"\n')
    preset = load_turbulence_preset(path)
    turb = preset.build(height_m=3000.0)
    assert turb.spec == "von-karman"
    np.testing.assert_allclose(turb.length_m, 2500 * FT)
    with pytest.raises(FileNotFoundError, match="known: .*paper"):
        load_turbulence_preset("no-such-preset")


# ---------------------------------------------------------------------------- CLI
@pytest.mark.slow
def test_cli_plot_writes_pngs_and_says_where(tmp_path):
    runner = CliRunner()
    result = runner.invoke(cli, ["plot", "paper", "--airspeed", "60", "--duration", "120",
                                 "--span", "10", "--out", str(tmp_path / "plots")])
    assert result.exit_code == 0, result.output
    written = re.findall(r"wrote (\S+\.png)", result.output)
    assert len(written) == 2
    for path in written:
        with open(path, "rb") as fh:
            assert fh.read(8) == b"\x89PNG\r\n\x1a\n"
    result = runner.invoke(cli, ["plot", "mil-light", "--airspeed", "30", "--height", "50",
                                 "--duration", "60", "--out", str(tmp_path)])
    assert result.exit_code == 0, result.output


@pytest.mark.parametrize("args,match", [
    (["plot", "mil-light", "--airspeed", "30", "--out", "X"], "needs --height"),
    (["plot", "nope", "--airspeed", "30", "--out", "X"], "no turbulence preset"),
    (["plot", "paper", "--airspeed", "-3", "--out", "X"], "--airspeed"),
    (["plot", "paper", "--airspeed", "30", "--duration", "0", "--out", "X"], "--duration"),
    (["plot", "paper", "--airspeed", "30", "--span", "0", "--out", "X"], "--span"),
    (["plot", "paper", "--airspeed", "fast", "--out", "X"], "--airspeed"),
    (["plot", "paper", "--out", "X"], "--airspeed"),
])
def test_cli_bad_input_exits_2_without_traceback(tmp_path, args, match):
    args = [str(tmp_path / a) if a == "X" else a for a in args]
    result = CliRunner().invoke(cli, args)
    assert result.exit_code == 2, result.output
    assert isinstance(result.exception, SystemExit)
    assert match in result.output
    assert "Traceback" not in result.output


def test_cli_list_shows_presets():
    result = CliRunner().invoke(cli, ["list"])
    assert result.exit_code == 0
    for name in ("paper", "mil-light", "mil-moderate", "mil-severe", "none"):
        assert name in result.output


# ---------------------------------------------------------------------------- docstrings
def _public_callables():
    for name in turbulence_pkg.__all__:
        obj = getattr(turbulence_pkg, name)
        if inspect.isclass(obj):
            yield f"{name}", obj
            for meth_name, meth in vars(obj).items():
                if not meth_name.startswith("_") and callable(getattr(obj, meth_name)):
                    yield f"{name}.{meth_name}", getattr(obj, meth_name)
                elif isinstance(meth, classmethod):
                    yield f"{name}.{meth_name}", getattr(obj, meth_name)
        else:
            yield name, obj


def _undocumented(qualname, obj):
    """``qualname(arg)`` for every argument of ``obj`` its numpydoc docstring leaves out."""
    doc = inspect.getdoc(obj) or ""
    try:
        params = inspect.signature(obj).parameters
    except (TypeError, ValueError):
        return []
    missing = []
    for pname in params:
        if pname in ("self", "cls"):
            continue
        # numpydoc: "name : type", "a, name, b : type" or "**name" at the start of a line.
        if not re.search(rf"^\s*((\w+\s*,\s*)*{pname}(\s*,\s*\w+)*\s*:|\*{{1,2}}{pname}\s*$)",
                         doc, re.MULTILINE):
            missing.append(f"{qualname}({pname})")
    return missing


def test_every_public_callable_documents_every_argument():
    missing = [m for q, obj in _public_callables() for m in _undocumented(q, obj)]
    assert not missing, missing
    checked = {q for q, _ in _public_callables()}
    assert {"DrydenTurbulence.sample", "DrydenTurbulence.step", "DrydenTurbulence.from_mil",
            "TurbulencePreset.build", "mil_low_altitude", "SteadyWind.ned_m_s"} <= checked
    # And the units convention: every documented float argument states its unit in brackets.
    assert "[m/s]" in inspect.getdoc(DrydenTurbulence)


def test_surface_layer_w_follows_mil_low_altitude_structure():
    """`paper-surface`: the vertical component takes MIL-F-8785C's low-altitude structure.

    Checked against the MIL rules themselves (mil_low_altitude): σ_w/σ_given must equal MIL's
    σ_w/σ_u at every height and L_w must equal MIL's L_w = h (to round-off), while u and v
    keep the paper's σ = 2 m/s, L = 300 m; at and above 1000 ft the preset's own figures return.
    """
    from autoland.turbulence.mil import mil_low_altitude
    from autoland.turbulence.presets import load_turbulence_preset

    preset = load_turbulence_preset("paper-surface")
    assert preset.needs_height
    for height_m in (5.0, 15.0, 30.0, 100.0, 250.0):
        sigma, length = preset.parameters(height_m)
        mil_sigma, mil_length = mil_low_altitude(height_m, 7.7)
        assert sigma[2] / 2.0 == pytest.approx(mil_sigma[2] / mil_sigma[0], rel=1e-12)
        assert length[2] == pytest.approx(mil_length[2], rel=1e-12)
        assert tuple(sigma[:2]) == (2.0, 2.0) and tuple(length[:2]) == (300.0, 300.0)
    sigma, length = preset.parameters(400.0)
    assert sigma[2] == pytest.approx(2.0) and length[2] == pytest.approx(300.0)
    with pytest.raises(ValueError, match="needs height_m"):
        preset.parameters(None)
    # the generator built from it follows the height
    turbulence = preset.build(height_m=50.0, seed=1)
    turbulence.set_height(10.0)
    assert turbulence.sigma_m_s[2] == pytest.approx(preset.parameters(10.0)[0][2])


# Modules whose public API is being restructured by other work in progress (pending: their
# docstrings are checked once that lands). Private modules (a leading underscore) and click
# commands (documented by their --help) are not checked.
_DOC_PENDING: tuple[str, ...] = ()


def _package_callables():
    """(qualified name, object) of every public function, class and method of autoland."""
    import importlib
    import pkgutil

    import click

    import autoland

    for info in pkgutil.walk_packages(autoland.__path__, "autoland."):
        name = info.name
        if any(name == p or name.startswith(p + ".") for p in _DOC_PENDING):
            continue
        if any(part.startswith("_") for part in name.split(".")[1:]):
            continue
        mod = importlib.import_module(name)
        for attr, obj in vars(mod).items():
            if attr.startswith("_") or getattr(obj, "__module__", None) != name:
                continue
            if isinstance(obj, click.Command):
                continue
            if inspect.isclass(obj):
                if not getattr(obj, "_is_protocol", False):  # a Protocol is never constructed
                    yield f"{name}.{attr}", obj
                for meth, value in vars(obj).items():
                    if not meth.startswith("_") and (
                            inspect.isfunction(value)
                            or isinstance(value, (classmethod, staticmethod))):
                        yield f"{name}.{attr}.{meth}", getattr(obj, meth)
            elif inspect.isfunction(obj):
                yield f"{name}.{attr}", obj


def test_every_public_callable_of_the_package_documents_every_argument():
    checked = dict(_package_callables())
    missing = [m for q, obj in checked.items() for m in _undocumented(q, obj)]
    assert not missing, missing
    # The walk reaches every layer (a broken walk would check nothing).
    for q in ("autoland.frames.project_points", "autoland.layout.evaluate.evaluate",
              "autoland.pose.solver.solve", "autoland.sensor.camera.Camera.project",
              "autoland.nav.ekf.ErrorStateEkf.predict", "autoland.nav.sensors.Imu.read_values",
              "autoland.sim.video.render_video", "autoland.turbulence.dryden.DrydenTurbulence",
              "autoland.sim.loop.run", "autoland.sim.result.RunResult.write",
              "autoland.campaign.runner.run_campaign", "autoland.campaign.store.ResultStore",
              "autoland.report.write_report", "autoland.report.stats.wilson_interval",
              "autoland.flight.profile.load_profile", "autoland.vision.frame.CameraFrame",
              "autoland.control.controller.LandingController.update"):
        assert q in checked, q
