"""``summary.json`` has the run-summary schema's keys, the same as a campaign's store."""

from __future__ import annotations

import json
import math

import pytest

from autoland.cli import main
from autoland.flight.model import ApproachStart
from autoland.sim.criteria import TouchdownVerdict
from autoland.sim.loop import run
from autoland.sim.result import RunResult
from autoland.sim.scenario import Scenario
from autoland.sim.summary_schema import APPROACH, NAVIGATION, SUMMARY_FIELDS, TOUCHDOWN


def test_a_flown_run_writes_every_schema_key(tmp_path, capsys):
    # A short approach (300 m out, analytic vision fixes) flown through the CLI.
    out = tmp_path / "run"
    with pytest.raises(SystemExit) as exc:
        main(["fly", "--start-distance", "300", "--nav", "vision-ins", "--vision-fidelity",
              "analytic", "--no-plot", "--quiet", "--out", str(out)])
    assert exc.value.code in (0, 1), capsys.readouterr().err
    summary = json.loads((out / "summary.json").read_text())
    assert summary["sim_time_s"] > 5.0  # it flew
    # A flown run measures every key; the refused run below is the one that needs filling.
    assert set(summary) == set(SUMMARY_FIELDS)


def test_a_run_refused_before_flying_writes_every_schema_key_with_defaults(tmp_path):
    result = run(Scenario(aircraft="c172x",
                          start=ApproachStart(distance_m=700.0, airspeed_m_s=10.0)))
    assert result.reason.startswith("exception") and not result.series
    result.write(tmp_path, plot=False)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["summary.json"]
    summary = json.loads((tmp_path / "summary.json").read_text())
    assert set(summary) == set(SUMMARY_FIELDS)
    assert summary["success"] is False and summary["reason"] == result.reason
    assert summary["aircraft"] == "c172x" and summary["sim_time_s"] == 0.0
    # It never flew: every touchdown, approach and navigation value is the schema's default.
    unmeasured = {*TOUCHDOWN, *APPROACH, *NAVIGATION}
    for key in unmeasured:
        default = SUMMARY_FIELDS[key].default()
        expected = None if isinstance(default, float) and math.isnan(default) else default
        assert summary[key] == expected, key


def test_a_summary_key_without_a_schema_entry_is_refused():
    refused = run(Scenario(aircraft="c172x",
                           start=ApproachStart(distance_m=700.0, airspeed_m_s=10.0)))
    with pytest.raises(KeyError, match="colour"):
        RunResult(summary={**refused.summary, "colour": "blue"})
    with pytest.raises(TypeError):
        refused.summary["reason"] = "rewritten"  # the result is read-only


def test_the_verdict_and_the_summary_agree():
    verdict = TouchdownVerdict(True, False, ("zone",), ())
    result = RunResult(summary={"success": True, "landed": False}, verdict=verdict)
    assert (result.summary["landed"], result.summary["performance_failed"]) == (True, ["zone"])
    read = RunResult(summary=dict(result.summary))
    assert read.verdict == verdict
