"""Shared test helpers."""

import os

import pytest

from autoland.cli import main


def in_ci() -> bool:
    """Whether the suite runs in CI (environment variable ``CI`` set to true, 1 or yes)."""
    return os.environ.get("CI", "").strip().lower() in {"1", "true", "yes"}


@pytest.fixture(scope="session")
def need():
    """``need(ok, what)``: a test's external dependency (pyrender, chromium, pdftoppm, ...).

    Missing on a bare machine, the test skips with ``what`` as the reason; missing in CI
    (``CI=true``, set by ``.ci/run``, which installs them all), the test fails, so that the
    rendered-scene, browser and PDF tests cannot silently stop running there.
    """

    def _need(ok: bool, what: str) -> None:
        if ok:
            return
        if in_ci():
            pytest.fail(f"{what} (required in CI: .ci/run installs it)")
        pytest.skip(what)

    return _need


@pytest.fixture
def run_cli(capsys):
    """Run the ``autoland`` console entry point on ``args``; (exit status, stdout, stderr)."""

    def _run(args):
        with pytest.raises(SystemExit) as exc:
            main(args)
        out = capsys.readouterr()
        return exc.value.code, out.out, out.err

    return _run


# A small campaign that flies in seconds: the c172x 700 m out on noisy navigation, with a
# normal height-offset dispersion. Each test module adds its own dispersions, cells or sweep.
_SMALL_CAMPAIGN = """
name = "{name}"
runs = {runs}
seed = {seed}
wall_limit_s = 120
[scenario]
aircraft = "c172x"
navigator = "noisy"
start_distance_m = 700.0
[dispersions]
height_offset_m = {{ dist = "normal", sd = {height_sd_m} }}
"""


@pytest.fixture
def small_campaign(tmp_path):
    """``small_campaign(name, runs, seed, height_sd_m, rest)``: write ``tmp_path/NAME.toml``, a
    small campaign (see ``_SMALL_CAMPAIGN``) followed by the TOML text ``rest``; its path."""

    def _write(name: str, runs: int, seed: int, height_sd_m: float, rest: str = ""):
        path = tmp_path / f"{name}.toml"
        path.write_text(_SMALL_CAMPAIGN.format(name=name, runs=runs, seed=seed,
                                               height_sd_m=height_sd_m) + rest)
        return path

    return _write
