"""`autoland sensor` CLI, through click's test runner on the group."""

import json

import numpy as np
import pytest
from click.testing import CliRunner

from autoland.sensor.cli import cli


@pytest.fixture
def run():
    runner = CliRunner()

    def _run(*args):
        return runner.invoke(cli, [str(a) for a in args])

    return _run


@pytest.mark.slow
def test_frame_json(run):
    res = run("frame", "--range", 1500, "--visibility", 5000, "--json")
    assert res.exit_code == 0, res.output
    out = json.loads(res.output)
    assert out["extinction_per_m"] > 0 and out["model"] == "kim"
    assert [b["id"] for b in out["beacons"]] == ["M1", "M2", "M3"]
    for b in out["beacons"]:
        assert set(b) == {"id", "range_m", "u_px", "v_px", "signal_e", "snr", "detected",
                          "centroid_u_px", "centroid_v_px"}
        assert b["detected"]
        assert abs(b["centroid_u_px"] - b["u_px"]) < 0.3
        assert abs(b["centroid_v_px"] - b["v_px"]) < 0.3
        assert b["range_m"] > 1500
    assert out["has_fix"]


def test_frame_auto_power_and_png(run, tmp_path):
    png = tmp_path / "f.png"
    res = run("frame", "--range", 2500, "--visibility", 2000, "--power", "auto", "--out", png,
              "--json")
    assert res.exit_code == 0, res.output
    out = json.loads(res.output)
    assert out["power_limited_by"] in ("required", "eye_safety", "max_power", "min_power")
    assert png.stat().st_size > 1000


def test_frame_text_and_height(run):
    res = run("frame", "--range", 800, "--height", 60, "--illumination", "night")
    assert res.exit_code == 0, res.output
    assert "M3" in res.output and ("fix" in res.output)


def test_frame_zero_visibility_is_a_result_not_an_error(run):
    res = run("frame", "--range", 800, "--visibility", 0, "--json")
    assert res.exit_code == 0
    out = json.loads(res.output)
    assert not out["has_fix"] and out["reason"]
    assert not any(b["detected"] for b in out["beacons"])


@pytest.mark.parametrize("args, where", [
    (["frame", "--range", "-1"], "--range"),
    (["frame", "--range", "100", "--power", "lots"], "--power"),
    (["frame", "--range", "100", "--power", "-2"], "--power"),
    (["frame", "--range", "100", "--height", "10", "--glide-deg", "3"], "not both"),
    (["frame", "--range", "100", "--glide-deg", "60"], "--glide-deg"),
    (["frame", "--range", "100", "--visibility", "-5"], "--visibility"),
    (["frame", "--range", "100", "--constellation", "nope"], "nope"),
    (["frame", "--range", "100", "--illumination", "noon"], "--illumination"),
    (["frame"], "--range"),
    (["range", "--sweep", "10:5:3"], "--sweep"),
    (["range", "--sweep", "abc"], "--sweep"),
    (["range", "--visibility", "1000", "--sweep", "100:1000:3"], "not both"),
])
def test_bad_input_exits_2_with_one_line(capsys, args, where):
    # Through the installed entry point (autoland.cli.main), which owns the one-line format.
    from autoland.cli import main

    with pytest.raises(SystemExit) as exc:
        main(["sensor", *args])
    assert exc.value.code == 2
    err = capsys.readouterr().err
    lines = err.strip().splitlines()
    assert len(lines) == 1 and where in lines[0] and "Traceback" not in err, err


@pytest.mark.slow
def test_range_fixed_and_adaptive(run, tmp_path):
    plot = tmp_path / "r.png"
    res = run("range", "--visibility", 5000, "--visibility", 1500, "--json", "--plot", plot)
    assert res.exit_code == 0, res.output
    out = json.loads(res.output)
    rows = out["rows"]
    assert [r["visibility_m"] for r in rows] == [5000, 1500]
    assert rows[0]["fixed_range_m"] > rows[1]["fixed_range_m"]
    assert rows[1]["adaptive_range_m"] > rows[1]["fixed_range_m"]
    assert plot.stat().st_size > 1000
    mm = out["meteorological_minimum_m"]
    assert mm["adaptive"] < mm["fixed"]


def test_range_text_sweep(run):
    res = run("range", "--sweep", "1000:10000:3", "--power", "auto")
    assert res.exit_code == 0, res.output
    lines = res.output.strip().splitlines()
    assert len(lines) >= 5 and "adaptive" in lines[1]
    assert np.isfinite(float(lines[2].split()[0]))
