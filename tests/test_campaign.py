"""Campaigns: reproducibility across workers and schedulers, resume after SIGKILL, failures
recorded, bad files refused, rerun of one run."""

import json
import os
import signal
import subprocess
import sys
import time

import numpy as np
import pytest

from autoland.campaign.config import load_campaign
from autoland.campaign.runner import run_campaign
from autoland.campaign.store import ResultStore
from autoland.cli import main


@pytest.fixture
def write_campaign(small_campaign):
    """``write_campaign(runs, name, extra)``: the shared small campaign with a lateral-offset
    dispersion, ``extra`` TOML, and a two-cell crosswind sweep."""

    def _write(runs=2, name="small", extra=""):
        rest = ('lateral_offset_m = { dist = "uniform", low = -5.0, high = 5.0 }\n'
                f"{extra}\n[sweep]\nwind_speed_m_s = [0.0, 4.0]\n")
        return small_campaign(name, runs, seed=5, height_sd_m=2.0, rest=rest)

    return _write


def _table(store):
    t = store.read()
    cols = [c for c in t.column_names if c not in ("wall_time_s",)]
    return {c: t.column(c).to_pylist() for c in cols}


def _assert_same(a, b):
    assert a.keys() == b.keys()
    for k in a:
        x, y = a[k], b[k]
        if k.startswith("profile_"):
            np.testing.assert_array_equal(np.array(x, float), np.array(y, float))
        else:
            assert [str(v) for v in x] == [str(v) for v in y], k


@pytest.mark.slow
def test_same_results_with_1_and_2_workers_and_dask(tmp_path, write_campaign):
    campaign = load_campaign(write_campaign())
    one = run_campaign(campaign, tmp_path / "w1", workers=1)
    two = run_campaign(campaign, tmp_path / "w2", workers=2)
    _assert_same(_table(one), _table(two))
    assert sorted(_table(one)["run"]) == list(range(4))
    pytest.importorskip("dask.distributed")
    dask = run_campaign(campaign, tmp_path / "dask", scheduler="local")
    _assert_same(_table(one), _table(dask))


def test_runs_interleave_cells_and_inputs_depend_on_index_only(tmp_path, write_campaign):
    c = load_campaign(write_campaign(runs=3))
    assert [c.inputs(r)["cell"] for r in range(6)] == [0, 1, 0, 1, 0, 1]
    assert c.inputs(2) == c.with_runs(10).inputs(2)  # more runs: same inputs for old runs
    assert c.inputs(2)["height_offset_m"] != c.inputs(4)["height_offset_m"]


@pytest.mark.slow
def test_failing_run_is_recorded_and_others_complete(tmp_path, write_campaign):
    # Some runs start below the stall speed: the flight model refuses them.
    extra = 'airspeed_m_s = { dist = "choice", values = [33.4, 10.0] }'
    c = load_campaign(write_campaign(runs=3, name="faulty", extra=extra))
    t = _table(run_campaign(c, tmp_path / "out", workers=2))
    assert sorted(t["run"]) == list(range(6))
    slow = [i for i, a in enumerate(t["input_airspeed_m_s"]) if a == 10.0]
    assert slow, "the draw should include a stall-speed start"
    for i in slow:
        assert t["status"][i] == "failed" and "stall" in t["reason"][i]
    fast = [i for i in range(6) if i not in slow]
    assert all(t["status"][i] == "ok" and t["success"][i] for i in fast)


@pytest.mark.slow
def test_resume_after_sigkill_keeps_every_run_exactly_once(tmp_path, write_campaign):
    path = write_campaign(runs=10, name="killme")
    out = tmp_path / "out"
    cmd = [sys.executable, "-m", "autoland.cli", "run", str(path), "--workers", "2",
           "--out", str(out), "--batch-size", "2", "--no-report"]
    proc = subprocess.Popen(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
                            start_new_session=True)
    parts = out / "runs.parquet"
    deadline = time.time() + 120
    while time.time() < deadline and len(list(parts.glob("part-*.parquet"))) < 2:
        time.sleep(0.05)
    os.killpg(proc.pid, signal.SIGKILL)
    proc.wait()
    stored = ResultStore(out).done_runs()
    assert 0 < len(stored) < 20, "the kill should land mid-campaign"
    done = subprocess.run(cmd, capture_output=True, text=True, timeout=600)
    assert done.returncode == 0, done.stderr
    runs = ResultStore(out).read(columns=["run"]).column("run").to_pylist()
    # Read raw parts too: no run written twice.
    import pyarrow.parquet as pq

    raw = [r for p in sorted(parts.glob("part-*.parquet"))
           for r in pq.read_table(p, columns=["run"]).column("run").to_pylist()]
    assert sorted(raw) == list(range(20)) and sorted(runs) == list(range(20))
    assert not list(parts.glob("*.tmp"))


@pytest.mark.parametrize(
    "body,needle",
    [
        ('runs = 0\n', "'runs'"),
        ('colour = "blue"\n', "unknown key 'colour'"),
        ('[scenario]\nwind_speed_m_s = "strong"\n', "scenario.wind_speed_m_s"),
        ('[scenario]\naircraft = "zeppelin"\n', "unknown aircraft 'zeppelin'"),
        ('[dispersions]\nheight_offset_m = { dist = "cauchy", scale = 1 }\n', "dispersions"),
        ('[sweep]\nwind_speed_m_s = []\n', "sweep.wind_speed_m_s"),
        ('[[cell]]\ncolour = "blue"\n', "cell[0].colour"),
        ('cell = [1, 2]\n', "'cell'"),
        ('[sweep]\nvisibility_m = [800.0]\n[[cell]]\nvisibility_m = 600.0\n',
         "cell[0].visibility_m"),
        ('[scenario]\ngps_fault = "jam"\n', "scenario.gps_fault"),          # truth navigator
        ('[scenario]\nnavigator = "gps-ins"\ngps_fault = "cut"\n', "scenario.gps_fault"),
        ('[scenario]\nnavigator = "gps-ins"\ngps_fault_distance_m = -5.0\n',
         "scenario.gps_fault_distance_m"),
        ('runs = [\n', "not valid TOML"),
    ],
)
def test_bad_campaign_files_exit_2_one_line_nothing_written(tmp_path, body, needle, capsys):
    path = tmp_path / "bad.toml"
    path.write_text(body)
    out = tmp_path / "results"
    with pytest.raises(SystemExit) as exc:
        main(["run", str(path), "--out", str(out)])
    err = capsys.readouterr().err
    assert exc.value.code == 2
    assert needle in err and "bad.toml" in err
    assert len(err.strip().splitlines()) == 1
    assert not out.exists()


@pytest.mark.slow
def test_rerun_reproduces_the_stored_run(tmp_path, capsys, write_campaign):
    c = load_campaign(write_campaign(runs=1, name="again"))
    out = tmp_path / "out"
    run_campaign(c, out, workers=1)
    row = {k: v[1] for k, v in _table(ResultStore(out)).items()}
    with pytest.raises(SystemExit) as exc:
        main(["rerun", str(out), "1"])
    assert exc.value.code == 0
    summary = json.loads((out / "rerun-1" / "summary.json").read_text())
    for key in ("touchdown_x_m", "touchdown_z_m", "touchdown_sink_rate_m_s", "sim_time_s"):
        assert summary[key] == pytest.approx(row[key], rel=0, abs=0)
    assert (out / "rerun-1" / "approach.png").is_file()
    with pytest.raises(SystemExit) as exc:
        main(["rerun", str(out), "99"])
    assert exc.value.code == 2


@pytest.mark.parametrize("name", ["figure4", "figure4-vision", "wind-sweep", "visibility-sweep",
                                  "visibility-minimum", "visibility-minimum-late-jam"])
def test_shipped_campaigns_are_valid(name):
    c = load_campaign(name)
    assert c.total_runs >= 100
    # Every cell's scenario builds.
    for run in range(len(c.cells)):
        assert c.scenario(run).aircraft == "autoland-uav"


@pytest.mark.slow
def test_decimated_series_are_kept_when_asked(tmp_path, write_campaign):
    c = load_campaign(write_campaign(runs=1, name="series"))
    store = run_campaign(c, tmp_path / "out", workers=2, series_hz=2.0)
    import pyarrow.parquet as pq

    files = sorted((tmp_path / "out" / "series").glob("run-*.parquet"))
    assert [f.name for f in files] == ["run-000000.parquet", "run-000001.parquet"]
    t = pq.read_table(files[0]).to_pydict()
    dt = np.diff(t["t_s"])
    assert np.allclose(dt, 0.5, atol=0.02)  # 2 Hz from the 60 Hz controller rate
    assert "series" not in store.read().column_names


@pytest.mark.slow
def test_reading_some_columns_keeps_the_run_key(tmp_path, write_campaign):
    c = load_campaign(write_campaign(runs=1, name="cols"))
    store = run_campaign(c, tmp_path / "out", workers=1)
    t = store.read(columns=["success"])
    assert t.column_names == ["run", "success"] and t.column("run").to_pylist() == [0, 1]


def test_reading_a_column_only_some_parts_have(tmp_path):
    # Parts written by code that had fewer summary fields lack the newer columns.
    import pyarrow as pa
    import pyarrow.parquet as pq

    store = ResultStore(tmp_path / "s")
    store.parts.mkdir(parents=True)
    pq.write_table(pa.table({"run": [0], "a": [1.0]}), store.parts / "part-000000.parquet")
    pq.write_table(pa.table({"run": [1], "a": [2.0], "b": [5.0]}),
                   store.parts / "part-000001.parquet")
    t = store.read(columns=["b"]).to_pydict()
    assert t == {"run": [0, 1], "b": [None, 5.0]}


@pytest.mark.slow
def test_run_cli_keeps_series_at_the_asked_rate(tmp_path, write_campaign):
    """`autoland run --series-hz` reaches the runner (it once stopped at the CLI)."""
    import pyarrow.parquet as pq

    path = write_campaign(runs=1, name="cliseries")
    with pytest.raises(SystemExit) as exc:
        main(["run", str(path), "--workers", "1", "--out", str(tmp_path / "o"), "--no-report",
              "--series-hz", "2"])
    assert exc.value.code == 0
    files = sorted((tmp_path / "o" / "series").glob("run-*.parquet"))
    assert len(files) == 2
    dt = np.diff(pq.read_table(files[0]).column("t_s").to_numpy())
    assert np.allclose(dt, 0.5, atol=0.02)  # 2 Hz from the 60 Hz controller rate


def test_explicit_cells_cross_the_sweep_and_feed_the_minimum_study(tmp_path, write_campaign):
    """[[cell]] tables are cells in file order, each crossed with the sweep's product; the
    report's axes (sweep_axes) list every varied key, and the minimum study groups explicit
    cells that do not cover the product (absent combinations are absent groups)."""
    from autoland.campaign.config import sweep_axes
    from autoland.report.minimum import minimum_study

    extra = ('[[cell]]\nvisibility_m = 800.0\nbeacon_power = "fixed"\n'
             '[[cell]]\nvisibility_m = 600.0\nbeacon_power = "auto"\n')
    c = load_campaign(write_campaign(extra=extra))
    assert c.cells == [
        {"visibility_m": 800.0, "beacon_power": "fixed", "wind_speed_m_s": 0.0},
        {"visibility_m": 800.0, "beacon_power": "fixed", "wind_speed_m_s": 4.0},
        {"visibility_m": 600.0, "beacon_power": "auto", "wind_speed_m_s": 0.0},
        {"visibility_m": 600.0, "beacon_power": "auto", "wind_speed_m_s": 4.0},
    ]
    assert c.total_runs == 8 and c.inputs(6)["beacon_power"] == "auto"
    axes = sweep_axes(c.raw)
    assert axes == {"visibility_m": [800.0, 600.0], "beacon_power": ["fixed", "auto"],
                    "wind_speed_m_s": [0.0, 4.0]}
    cols = {"input_visibility_m": [800.0] * 3 + [600.0] * 3,
            "input_beacon_power": ["fixed"] * 3 + ["auto"] * 3,
            "input_wind_speed_m_s": [0.0] * 6,
            "success": [True] * 5 + [False], "status": ["ok"] * 6}
    study = minimum_study(cols, {k: v for k, v in axes.items() if k != "wind_speed_m_s"})
    groups = {g.group: g for g in study.groups}
    assert set(groups) == {(("beacon_power", "fixed"),), (("beacon_power", "auto"),)}
    (point,) = groups[(("beacon_power", "auto"),)].points
    assert (point.visibility_m, point.n, point.successes) == (600.0, 3, 2)


def test_progress_in_a_log_comes_every_tenth_of_the_runs_or_every_minute():
    """Not on a terminal: a line at every 10 % of the runs, and at least once a minute
    between them (an hour-long study would otherwise be silent for minutes)."""
    import io

    from autoland.campaign.cli import ProgressPrinter
    from autoland.campaign.runner import CampaignProgress

    clock = [1000.0]
    log = io.StringIO()  # not a terminal
    show = ProgressPrinter(log_every_s=60.0, stream=log, clock=lambda: clock[0])
    for done in range(1, 41):  # 1000 runs, one every 10 s: no 10 % step in these 40
        clock[0] += 10.0
        show(CampaignProgress(1000, done, 0, 0.0))
    # the first run, then one every 60 s of the 400 s: 1 + 6
    assert len(log.getvalue().splitlines()) == 7
    show(CampaignProgress(1000, 100, 0, 0.0))  # a 10 % step, 30 s after the last line
    assert len(log.getvalue().splitlines()) == 8
    assert log.getvalue().splitlines()[-1].startswith("[###.")
    assert "100/1000 runs" in log.getvalue().splitlines()[-1]


def test_progress_eta_on_resume_counts_only_this_sessions_runs(monkeypatch):
    """Resumed at 900 of 1000 runs, 10 done in 20 s: 2 s a run, so 90 left take 180 s (not
    the 2 s that 910 runs in 20 s would suggest)."""
    from autoland.campaign import runner

    monkeypatch.setattr(runner.time, "perf_counter", lambda: 120.0)
    line = runner.CampaignProgress(1000, 910, 3, 100.0, resumed_from=900,
                                   outside_performance=5, limit_exceeded=1).line()
    assert ("910/1000 runs, 3 not landed, 5 outside the performance criteria, "
            "1 with a limit exceeded, ETA   180 s") in line


def test_gps_fault_schedules_reach_the_navigator(tmp_path, write_campaign):
    """A campaign's GPS fault keys become the navigator's fault schedule: a jam from a
    distance, and a spoof from t = 0 (no start given) walking up at the given rate."""
    from autoland.nav import make_navigator
    from autoland.nav.faults import parse_gps_fault

    extra = ('[[cell]]\ngps_fault = "jam"\ngps_fault_distance_m = 800.0\n'
             '[[cell]]\ngps_fault = "spoof"\ngps_spoof_rate_m_s = 3.0\n'
             'gps_spoof_direction = "up"\n')
    path = write_campaign(extra=extra)
    path.write_text(path.read_text().replace('navigator = "noisy"', 'navigator = "gps-ins"'))
    c = load_campaign(path)
    jam = parse_gps_fault(c.scenario(0).nav_options["faults"])
    assert jam.kind == "jam" and jam.start.distance_m == 800.0 and jam.start.time_s is None
    spoof = parse_gps_fault(c.scenario(2).nav_options["faults"])
    assert spoof.kind == "spoof" and spoof.start.time_s == 0.0 and spoof.rate_m_s == 3.0
    assert spoof.direction == (0.0, 1.0, 0.0)
    sc = c.scenario(2)
    nav = make_navigator(sc.navigator, np.random.default_rng(0), **sc.nav_options)
    assert nav.fault == spoof
    assert load_campaign(write_campaign(name="plain")).scenario(0).nav_options == {}
