"""``summary.json`` has the run-summary schema's keys, the same as a campaign's store."""

from __future__ import annotations

import json
import math

import pytest

from autoland.cli import main
from autoland.flight.model import ApproachStart
from autoland.sim.loop import run
from autoland.sim.output import write_run
from autoland.sim.scenario import Scenario
from autoland.sim.summary_schema import SUMMARY_FIELDS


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
    missing = set(SUMMARY_FIELDS) - set(result.summary)
    assert missing, "the refused run measured every key; the test shows nothing"
    write_run(result, tmp_path, plot=False)
    summary = json.loads((tmp_path / "summary.json").read_text())
    assert set(summary) == set(SUMMARY_FIELDS)
    assert summary["success"] is False and summary["reason"] == result.summary["reason"]
    for key in missing:
        default = SUMMARY_FIELDS[key].default()
        expected = None if isinstance(default, float) and math.isnan(default) else default
        assert summary[key] == expected, key


def test_a_summary_key_without_a_schema_entry_is_refused(tmp_path):
    result = run(Scenario(aircraft="c172x",
                          start=ApproachStart(distance_m=700.0, airspeed_m_s=10.0)))
    result.summary["colour"] = "blue"
    with pytest.raises(KeyError, match="colour"):
        write_run(result, tmp_path, plot=False)
    assert list(tmp_path.iterdir()) == []
