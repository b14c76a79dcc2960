"""Bad target files to ``autoland marker check`` and ``marker render --target``: each exits 2
with one line on stderr naming the file and what is accepted, before anything is written."""

from __future__ import annotations

from pathlib import Path

import pytest

from autoland.cli import main

ROOT = Path(__file__).resolve().parents[1]
SOURCE = (ROOT / "autoland" / "marker" / "targets" / "seed-001.toml").read_text()

# name: (text replaced in the shipped target, replacement, words the message must contain)
MUTATIONS = {
    "not-nested.toml": ("ring_outer_radius_m = 0.034", "ring_outer_radius_m = 0.060",
                        "do not nest"),
    "solid-outer.toml": ("triangle_stroke_m = 0.015", "triangle_stroke_m = 0.0",
                         "do not nest"),
    "big-triangle.toml": ("triangle_circumradius_m = 0.135", "triangle_circumradius_m = 0.17",
                          "does not fit its ring"),
    "negative-width.toml": ("ring_width_m = 0.020", "ring_width_m = -0.020", "> 0"),
    "negative-radius.toml": ("ring_outer_radius_m = 0.180", "ring_outer_radius_m = -0.18",
                             "> 0"),
    "negative-stroke.toml": ("triangle_stroke_m = 0.015", "triangle_stroke_m = -0.01", ">= 0"),
    "nan-triangle.toml": ("triangle_circumradius_m = 0.021", "triangle_circumradius_m = nan",
                          "finite"),
    "wide-ring.toml": ("ring_width_m = 0.008", "ring_width_m = 0.040", "less than"),
    "equilateral.toml": ("triangle_apex_deg = 50.0", "triangle_apex_deg = 60.0", "deg"),
    "thick-outline.toml": ("triangle_stroke_m = 0.015", "triangle_stroke_m = 0.06", "less than"),
    "dark-light.toml": ("dark_reflectance = 0.05", "dark_reflectance = 0.9", "dark_reflectance"),
    "small-board.toml": ("board_half_size_m = 0.22", "board_half_size_m = 0.1", "board"),
    "typo-key.toml": ("ring_width_m = 0.020", "ring_widht_m = 0.020", "unknown key"),
}
WHOLE = {
    "not-toml.toml": ("[[pair]\nx = ", "not valid TOML"),
    "not-utf8.toml": (b'name = "\xff\xfe"\n', "UTF-8"),
    "no-pairs.toml": ('name = "x"\nboard_half_size_m = 0.2\n[print]\ndark_reflectance = 0.0\n'
                      'light_reflectance = 0.9\n', "[[pair]]"),
}


def _run(argv, capsys):
    with pytest.raises(SystemExit) as exc:
        main(argv)
    err = capsys.readouterr().err
    return exc.value.code, err.strip().splitlines(), err


def _files(tmp_path):
    files = {}
    for name, (old, new, words) in MUTATIONS.items():
        assert old in SOURCE, f"{name}: the shipped target changed"
        path = tmp_path / name
        path.write_text(SOURCE.replace(old, new, 1))
        files[name] = (path, words)
    for name, (text, words) in WHOLE.items():
        path = tmp_path / name
        if isinstance(text, bytes):
            path.write_bytes(text)
        else:
            path.write_text(text)
        files[name] = (path, words)
    return files


def test_the_shipped_target_is_valid(capsys):
    code, _lines, err = _run(["marker", "check", "seed-001"], capsys)
    assert code == 0, err


@pytest.mark.parametrize("command", ["check", "render"])
def test_every_bad_target_exits_2_with_one_line_naming_the_file(command, tmp_path, capsys):
    out = tmp_path / "out"
    out.mkdir()
    failures = []
    for name, (path, words) in _files(tmp_path).items():
        if command == "check":
            argv = ["marker", "check", str(path)]
        else:
            argv = ["marker", "render", "--target", str(path), "--out", str(out / "f.png")]
        code, lines, err = _run(argv, capsys)
        if not (code == 2 and len(lines) == 1 and name in lines[0] and words in lines[0]
                and "Traceback" not in err):
            failures.append((name, code, err[-300:]))
    assert not failures, failures
    assert list(out.iterdir()) == [], "a refused invocation wrote something"


@pytest.mark.parametrize("argv", [["--height", "nan"], ["--height", "0"], ["--tilt", "90"],
                                  ["--shadow", "2"], ["--seed", "-1"]])
def test_bad_render_options_exit_2_with_one_line(argv, tmp_path, capsys):
    code, lines, err = _run(["marker", "render", "--out", str(tmp_path / "f.png"), *argv],
                            capsys)
    assert code == 2 and len(lines) == 1 and argv[0] in lines[0] and "Traceback" not in err
    assert not (tmp_path / "f.png").exists()


@pytest.mark.parametrize("command", ["study", "peer"])
@pytest.mark.parametrize("argv", [["--frames", "0"], ["--frames", "x"], ["--seed", "-1"],
                                  ["--target", "no-such-target"]])
def test_bad_study_options_exit_2_with_one_line(command, argv, tmp_path, capsys):
    code, lines, err = _run(["marker", command, "--out", str(tmp_path / "o"), *argv], capsys)
    assert code == 2 and len(lines) == 1 and argv[0] in lines[0] and "Traceback" not in err
    assert not (tmp_path / "o").exists()
