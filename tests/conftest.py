"""Shared test helpers."""

import pytest

from autoland.cli import main


@pytest.fixture
def run_cli(capsys):
    """Run the ``autoland`` console entry point on ``args``; (exit status, stdout, stderr)."""

    def _run(args):
        with pytest.raises(SystemExit) as exc:
            main(args)
        out = capsys.readouterr()
        return exc.value.code, out.out, out.err

    return _run
