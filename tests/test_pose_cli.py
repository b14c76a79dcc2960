"""`autoland pose study` through click's test runner, on a tiny sweep."""

import pytest
from click.testing import CliRunner

from autoland.pose.cli import cli


@pytest.mark.slow
def test_study_writes_table_and_plots(tmp_path):
    out = tmp_path / "study"
    res = CliRunner().invoke(cli, ["study", "--out", str(out), "--per-range", "3",
                                   "--trials", "2", "--max-range", "400", "--seed", "1"])
    assert res.exit_code == 0, res.output
    for name in ("pose_study.txt", "pose_study.csv", "pose_convergence.png",
                 "pose_efficiency.png"):
        assert (out / name).stat().st_size > 0
    lines = (out / "pose_study.csv").read_text().strip().splitlines()
    # ranges 50, 100, 200 and the acquisition range 400 m: a header and four rows
    assert len(lines) == 5 and lines[0].startswith("range_m,")


def test_study_other_layout(tmp_path):
    res = CliRunner().invoke(cli, ["study", "--layout", "runway-4", "--out", str(tmp_path),
                                   "--per-range", "2", "--trials", "1", "--max-range", "300"])
    assert res.exit_code == 0, res.output
    assert "runway-4" in (tmp_path / "pose_study.txt").read_text()


def test_bad_input_exits_2_with_one_line(tmp_path, capsys):
    # Through the installed entry point (autoland.cli.main), which owns the one-line format.
    from autoland.cli import main

    bad = tmp_path / "two.toml"
    bad.write_text('[[beacon]]\nid = "A"\nposition_m = [0, 0, 0]\n'
                   '[[beacon]]\nid = "B"\nposition_m = [1, 0, 0]\n')
    for args, where in (
            (["study", "--layout", "no-such-layout", "--out", str(tmp_path)], "no-such-layout"),
            (["study", "--noise-px", "-1", "--out", str(tmp_path)], "--noise-px"),
            (["study"], "--out"),
            (["study", "--aircraft", "no-such-aircraft", "--out", str(tmp_path)],
             "no-such-aircraft"),
            (["study", "--layout", str(bad), "--out", str(tmp_path / "o")], "3 or more")):
        with pytest.raises(SystemExit) as exc:
            main(["pose", *args])
        assert exc.value.code == 2, args
        err = capsys.readouterr().err
        lines = err.strip().splitlines()
        assert len(lines) == 1 and where in lines[0] and "Traceback" not in err, err
