"""The simulation loop and its result: a run is a function of its scenario and seed, and the
result object carries the run's series, summary, verdict, events and vision log to disk."""

from __future__ import annotations

import json
import math
import pickle

import numpy as np
import pytest

from autoland.flight import ApproachStart
from autoland.sim import Scenario, TurbulenceSpec, run
from autoland.sim.result import VISION_COLUMNS, RunResult
from autoland.sim.summary_schema import SUMMARY_FIELDS
from autoland.sim.vision import VisionConfig

# Short seeded approaches in the "paper" turbulence, so that the seed reaches the dynamics:
# truth navigation flown to a stop from 700 m, and analytic vision fixes (beacons, camera and
# pose noise drawn from the seed) for the first 12 s of a 1200 m approach.
TRUTH = {"start": ApproachStart(distance_m=700.0), "turbulence": TurbulenceSpec("paper")}
VISION = {
    "start": ApproachStart(distance_m=1200.0),
    "turbulence": TurbulenceSpec("paper"),
    "navigator": "vision-ins",
    "vision": VisionConfig(visibility_m=2000.0, fidelity="analytic"),
    "max_time_s": 12.0,
}


def _fly(seed: int, **kw) -> RunResult:
    return run(Scenario(seed=seed, **kw))


def _measured(result: RunResult) -> dict:
    """The summary without its wall-clock time (the one value a machine's load changes)."""
    return {k: v for k, v in result.summary.items() if k != "wall_time_s"}


def _assert_same_run(a: RunResult, b: RunResult) -> None:
    assert list(a.series) == list(b.series)
    for k in a.series:
        np.testing.assert_array_equal(a.series[k], b.series[k], err_msg=k)  # bit for bit
    assert json.dumps(_measured(a), default=str) == json.dumps(_measured(b), default=str)
    assert a.verdict == b.verdict and a.events == b.events
    # JSON writes floats exactly (shortest round-trip repr) and NaN as NaN.
    assert json.dumps(a.vision.columns()) == json.dumps(b.vision.columns())


@pytest.mark.parametrize("kind", ["truth", "vision"])
def test_same_seed_same_run_other_seed_other_run(kind):
    kw = TRUTH if kind == "truth" else VISION
    a, b, c = _fly(3, **kw), _fly(3, **kw), _fly(4, **kw)
    assert a.summary["sim_time_s"] > 10.0, a.reason  # it flew
    if kind == "truth":
        assert a.success, a.reason
    else:
        assert a.summary["vision_fixes"] > 100, a.summary["vision_fixes"]  # 25 Hz fixes
    _assert_same_run(a, b)
    # Another seed draws another gust field (and other camera noise): the flight differs.
    assert not np.array_equal(a.series["gust_x_m_s"], c.series["gust_x_m_s"])
    n = min(len(a.series["y_m"]), len(c.series["y_m"]))
    assert not np.array_equal(a.series["y_m"][:n], c.series["y_m"][:n])
    if kind == "vision":
        ea = [f.fix_error_m for f in a.vision if f.has_fix]
        ec = [f.fix_error_m for f in c.vision if f.has_fix]
        assert ea[:10] != ec[:10]


@pytest.fixture(scope="module")
def vision_run() -> RunResult:
    return _fly(5, **VISION)


def test_the_vision_log_is_the_summary_counts_and_the_written_table(vision_run, tmp_path):
    import pyarrow.parquet as pq

    r = vision_run
    assert len(r.vision) == r.summary["vision_frames"] > 0
    assert r.vision.n_fixes == r.summary["vision_fixes"] > 0
    t = r.vision.times_s()
    assert np.all(np.diff(t) > 0)
    frame = r.vision.latest(t[3] + 0.01)  # before the next frame (25 Hz: 0.04 s apart)
    assert frame is r.vision[3] and r.vision.latest(t[0] - 0.01) is None
    fixed = next(f for f in r.vision if f.has_fix)
    assert fixed.uv_px.shape == (len(fixed.beacon_ids), 2) and fixed.reason == ""
    assert all(math.isfinite(e) for e in fixed.fix_error_m)
    paths = r.write(tmp_path, plot=False)
    assert set(paths) == {"summary", "series", "detections"}
    table = pq.read_table(paths["detections"])
    assert table.column_names == list(VISION_COLUMNS) and table.num_rows == len(r.vision)
    assert table.column("u_px").to_pylist()[r.vision.frames.index(fixed)] == list(fixed.u_px)
    series = pq.read_table(paths["series"])
    assert series.num_rows == len(r.series["t_s"])
    np.testing.assert_array_equal(series.column("x_m").to_numpy(), r.series["x_m"])
    summary = json.loads(paths["summary"].read_text())
    assert set(summary) == set(SUMMARY_FIELDS) and summary["vision_fixes"] == r.vision.n_fixes


def test_the_result_is_read_only_and_pickles(vision_run):
    r = vision_run
    with pytest.raises(TypeError):
        r.summary["success"] = True
    with pytest.raises(ValueError):
        r.series["x_m"][0] = 0.0
    back = pickle.loads(pickle.dumps(r))
    assert back.verdict == r.verdict and back.events == r.events
    assert len(back.vision) == len(r.vision) and back.vision[0].t_s == r.vision[0].t_s
    np.testing.assert_array_equal(back.series["z_m"], r.series["z_m"])


def test_events_are_the_mode_transitions_and_navigator_events_in_time_order():
    r = _fly(3, **TRUTH)
    modes = [e for e in r.events if e.source == "mode"]
    stages = r.summary["stages"]
    assert len(modes) == len(stages) >= 4
    for e, st in zip(modes, stages, strict=True):
        assert e.t_s == st["t_s"]
        assert e.text == f"{st['stage']}/{st['section']}/{st['phase']} ({st['guard']})"
    assert [e.t_s for e in r.events] == sorted(e.t_s for e in r.events)
    assert r.verdict.landed == r.summary["landed"] == r.success


def test_navigator_events_are_logged_as_in_the_summary(vision_run):
    nav = [e for e in vision_run.events if e.source == "nav"]
    assert nav, "the vision navigator logged no event; the test shows nothing"
    assert [f"{e.t_s:.2f} s: {e.text}" for e in nav] == vision_run.summary["nav_events"]
