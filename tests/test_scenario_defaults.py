"""One set of scenario defaults: ``Scenario()``, ``autoland fly`` without options and a
campaign that sets nothing fly the same approach."""

import pytest
from click.testing import CliRunner

from autoland.campaign.config import scenario_from_inputs
from autoland.sim.scenario import SCENARIO_DEFAULTS, Scenario, default_wind_from_deg


class _Stop(Exception):
    pass


def _fly_scenario(monkeypatch, tmp_path, *args) -> Scenario:
    import autoland.sim.loop
    from autoland.sim.cli import cli

    seen = []

    def capture(scenario, **_):
        seen.append(scenario)
        raise _Stop

    monkeypatch.setattr(autoland.sim.loop, "run", capture)
    result = CliRunner().invoke(cli, ["--out", str(tmp_path / "fly"), *args])
    assert isinstance(result.exception, _Stop), result.output
    return seen[0]


def test_fly_campaign_and_scenario_share_every_default(monkeypatch, tmp_path):
    fly = _fly_scenario(monkeypatch, tmp_path)
    campaign = scenario_from_inputs({}, seed=0, run=None)
    assert fly == Scenario() == campaign
    assert campaign.vision.fidelity == SCENARIO_DEFAULTS["vision_fidelity"]
    assert campaign.start.distance_m == SCENARIO_DEFAULTS["start_distance_m"]


@pytest.mark.parametrize("heading", [0.0, 90.0, 300.0])
def test_the_default_wind_is_across_the_runway_from_the_right(monkeypatch, tmp_path, heading):
    from autoland.flight.runway import Runway

    expected = default_wind_from_deg(heading)
    assert expected == pytest.approx((heading + 90.0) % 360.0)  # the right of the heading
    fly = _fly_scenario(monkeypatch, tmp_path, "--runway-heading", str(heading))
    campaign = scenario_from_inputs({"runway_heading_deg": heading}, seed=0, run=None)
    scenario = Scenario(runway=Runway(heading_deg=heading))
    assert fly.wind_from_deg_true == campaign.wind_from_deg_true == expected
    assert scenario.wind_from_deg_true == expected
