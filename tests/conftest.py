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
