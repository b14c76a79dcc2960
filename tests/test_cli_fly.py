"""The `autoland fly` command: outputs on success, exit status 2 and one line on bad input."""

import json
import subprocess
import sys

import pytest


@pytest.mark.parametrize(
    "args,needle",
    [
        (["fly", "--aircraft", "no-such-plane"], "unknown aircraft 'no-such-plane'; known:"),
        (["fly", "--aircraft", "c172x", "--start-distance", "-50"], "--start-distance"),
        (["fly", "--aircraft", "c172x", "--wind-speed", "-3"], "--wind-speed"),
        (["fly", "--aircraft", "c172x", "--sigma", "2"], "--sigma and --length go together"),
        (["fly", "--aircraft", "c172x", "--sigma", "-1", "--length", "300"], "0 to 15 m/s"),
    ],
)
def test_bad_input_exits_2_with_one_line(args, needle, run_cli):
    code, out, err = run_cli(args)
    assert code == 2
    assert needle in err
    assert len(err.strip().splitlines()) == 1
    assert "Traceback" not in err + out


def test_profile_missing_gains_is_refused(tmp_path, run_cli):
    from autoland.data import data_dir

    text = (data_dir("aircraft") / "profiles" / "c172x.toml").read_text()
    bad = tmp_path / "nogains.toml"
    bad.write_text(text.replace("k_roll = ", "k_roll_typo = "))
    code, _, err = run_cli(["fly", "--aircraft", str(bad)])
    assert code == 2 and "lacks k_roll" in err


def test_unreadable_profile(tmp_path, run_cli):
    bad = tmp_path / "broken.toml"
    bad.write_text("name = [unclosed\n")
    code, _, err = run_cli(["fly", "--aircraft", str(bad)])
    assert code == 2 and "broken.toml" in err and "not valid TOML" in err


@pytest.mark.slow
def test_fly_writes_summary_series_and_plot(tmp_path):
    out = tmp_path / "run"
    proc = subprocess.run(
        [sys.executable, "-m", "autoland.cli", "fly", "--aircraft", "c172x",
         "--start-distance", "1200", "--out", "run"],
        capture_output=True, text=True, timeout=300, cwd=tmp_path,
    )
    assert proc.returncode == 0, proc.stderr
    assert "JSBSim" not in proc.stdout  # the C++ banner is silenced
    summary = json.loads((out / "summary.json").read_text())
    for key in ["success", "reason", "aircraft", "runway_heading_deg", "touchdown_x_m",
                "touchdown_z_m", "touchdown_sink_rate_m_s", "touchdown_airspeed_m_s",
                "touchdown_bank_deg", "touchdown_pitch_deg", "touchdown_heading_error_deg",
                "aim_point_x_m", "gate_height_m", "gate_dy_m", "gate_dz_m", "max_abs_dy_m",
                "max_abs_dz_m", "stop_x_m", "go_around", "bounces", "sim_time_s",
                "wall_time_s", "stages"]:
        assert key in summary, key
    assert summary["success"] is True
    assert (out / "approach.png").stat().st_size > 10_000
    # Nothing but the requested folder appears in the working directory (c172x declares a
    # CSV output that JSBSim would otherwise write there).
    assert sorted(p.name for p in tmp_path.iterdir()) == ["run"]
    import pyarrow.parquet as pq

    table = pq.read_table(out / "timeseries.parquet")
    assert table.num_rows > 100 and "dy_m" in table.column_names
