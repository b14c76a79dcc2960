"""Generated bad input to ``layout``, ``sensor``, ``pose`` and ``turbulence``: every numeric
option out of range or not finite, every seed negative, every constellation argument given a
broken beacon file. Each must exit 2 with one line on stderr naming the option (and the file),
before anything is computed or written."""

from __future__ import annotations

import math
from pathlib import Path

import click
import pytest

from autoland.cli import cli, main
from autoland.cli_types import SEED, Ranged

ROOT = Path(__file__).resolve().parents[1]

# Commands and the arguments that make the rest of their command line valid; "{out}" is a
# directory (or file) that a refused invocation must not create.
BASES = {
    ("layout", "evaluate"): ["paper-3", "--out", "{out}"],
    ("layout", "compare"): ["paper-3", "runway-4", "--out", "{out}"],
    ("layout", "optimize"): ["--beacons", "3", "--area", str(ROOT / "layout-areas" /
                             "uav-strip.toml"), "--visibility", "2000", "--out", "{out}.toml"],
    ("sensor", "frame"): ["--range", "1000", "--out", "{out}.png"],
    ("sensor", "range"): ["--plot", "{out}.png"],
    ("pose", "study"): ["--out", "{out}"],
    ("turbulence", "plot"): ["mil-light", "--airspeed", "30", "--height", "50", "--out", "{out}"],
}
# Where each command takes a constellation: an option, or the position of an argument.
CONSTELLATION_PARAMS = {
    ("layout", "evaluate"): ("CONSTELLATION", 0),
    ("layout", "compare"): ("CONSTELLATIONS", 1),
    ("layout", "optimize"): ("--initial", None),
    ("sensor", "frame"): ("--constellation", None),
    ("sensor", "range"): ("--constellation", None),
    ("pose", "study"): ("--layout", None),
}


def _command(group: str, name: str) -> click.Command:
    ctx = click.Context(cli)
    return cli.get_command(ctx, group).get_command(ctx, name)


def _bad_values(kind: click.ParamType) -> list[str]:
    """Values a numeric option must refuse, generated from its own stated range."""
    values = ["nan", "inf", "-inf", "1e300", "-1e300", "lots"]
    if isinstance(kind, Ranged) and kind.range is not None:
        low, high, _unit = kind.range
        values += [repr(low) if kind.low_open else repr(low - max(1.0, abs(low))),
                   repr(high + max(1.0, abs(high)))]
    return values


def _option_cases() -> list[tuple[list[str], str, str]]:
    cases = []
    for (group, name), base in BASES.items():
        for param in _command(group, name).params:
            if not isinstance(param, click.Option):
                continue
            flag = param.opts[0]
            if isinstance(param.type, Ranged):
                for value in _bad_values(param.type):
                    cases.append(([group, name, *base, flag, value], flag, param.type.describe()))
            elif param.type is SEED:
                for value in ("-1", "nan", "1.5", str(2**64)):
                    cases.append(([group, name, *base, flag, value], flag, SEED.accepted))
    return cases


OPTION_CASES = _option_cases()


def _beacon(i: int, position: str, extra: str = "") -> str:
    return f'[[beacon]]\nid = "B{i}"\nposition_m = {position}\n{extra}'


BAD_CONSTELLATIONS = {
    "negative-power.toml": "\n".join([
        _beacon(1, "[300.0, 0.5, -20.0]", "power_w = -1.0\n"),
        _beacon(2, "[300.0, 0.5, 20.0]"), _beacon(3, "[620.0, 4.0, 0.0]")]),
    "far-beacon.toml": "\n".join([
        _beacon(1, "[1e300, 0.5, -20.0]"),
        _beacon(2, "[300.0, 0.5, 20.0]"), _beacon(3, "[620.0, 4.0, 0.0]")]),
    "nan-beacon.toml": "\n".join([
        _beacon(1, "[nan, 0.5, -20.0]"),
        _beacon(2, "[300.0, 0.5, 20.0]"), _beacon(3, "[620.0, 4.0, 0.0]")]),
    "two-beacons.toml": "\n".join([
        _beacon(1, "[300.0, 0.5, -20.0]"), _beacon(2, "[300.0, 0.5, 20.0]")]),
    "huge-power.toml": "\n".join([
        _beacon(1, "[300.0, 0.5, -20.0]", "power_w = 1e300\n"),
        _beacon(2, "[300.0, 0.5, 20.0]"), _beacon(3, "[620.0, 4.0, 0.0]")]),
    "wide-beam.toml": "\n".join([
        _beacon(1, "[300.0, 0.5, -20.0]", 'pattern = "gaussian"\nhalf_angle_deg = 100.0\n'),
        _beacon(2, "[300.0, 0.5, 20.0]"), _beacon(3, "[620.0, 4.0, 0.0]")]),
    "not-toml.toml": "[[beacon]\nid = ",
    "not-utf8.toml": b"name = \"\xff\xfe\"\n",
}


def _run(argv: list[str], capsys) -> tuple[int, list[str], str]:
    with pytest.raises(SystemExit) as exc:
        main(argv)
    err = capsys.readouterr().err
    return exc.value.code, err.strip().splitlines(), err


def test_the_generated_cases_cover_every_command():
    """Each command contributes option cases (a command whose options all lost their
    range check would drop out of this list)."""
    covered = {tuple(argv[:2]) for argv, _flag, _accepted in OPTION_CASES}
    assert covered == set(BASES)
    assert len(OPTION_CASES) >= 150


def test_every_bad_numeric_option_exits_2_with_one_line(tmp_path, capsys):
    out = tmp_path / "out"
    failures = []
    for argv, flag, accepted in OPTION_CASES:
        argv = [a.replace("{out}", str(out)) for a in argv]
        code, lines, err = _run(argv, capsys)
        ok = (code == 2 and len(lines) == 1 and flag in lines[0] and accepted in lines[0]
              and "Traceback" not in err)
        if not ok:
            failures.append((argv[:2] + argv[-2:], code, err[-300:]))
    assert not failures, f"{len(failures)} of {len(OPTION_CASES)}: {failures[:5]}"
    assert list(tmp_path.iterdir()) == [], "a refused invocation wrote something"


def test_every_bad_constellation_exits_2_with_one_line_naming_the_file(tmp_path, capsys):
    files = {}
    for name, text in BAD_CONSTELLATIONS.items():
        files[name] = tmp_path / name
        if isinstance(text, bytes):
            files[name].write_bytes(text)
        else:
            files[name].write_text(text)
    out = tmp_path / "out"
    failures = []
    n = 0
    for (group, command), (param, position) in CONSTELLATION_PARAMS.items():
        for name, path in files.items():
            argv = [a.replace("{out}", str(out)) for a in BASES[(group, command)]]
            if position is None:
                argv += [param, str(path)]
            else:
                argv[position] = str(path)
            code, lines, err = _run([group, command, *argv], capsys)
            n += 1
            ok = (code == 2 and len(lines) == 1 and param in lines[0] and name in lines[0]
                  and "Traceback" not in err)
            if not ok:
                failures.append((group, command, name, code, err[-300:]))
    assert not failures, f"{len(failures)} of {n}: {failures[:5]}"
    assert sorted(p.name for p in tmp_path.iterdir()) == sorted(BAD_CONSTELLATIONS)


def test_the_ranges_are_stated_and_finite():
    """Every ranged option states finite ends and a unit, so its message says what is
    accepted."""
    for argv, flag, _accepted in OPTION_CASES:
        param = next(p for p in _command(*argv[:2]).params if flag in getattr(p, "opts", ()))
        if isinstance(param.type, Ranged):
            low, high, unit = param.type.range
            assert math.isfinite(low) and math.isfinite(high) and low < high and unit, flag


# Mutations of the shipped layout files: (text replaced, replacement); None: the whole file.
AREA_MUTATIONS = {
    "area-nan-budget": ("total_w = 6.0", "total_w = nan"),
    "area-huge-power": ("max_per_beacon_w = 5.0", "max_per_beacon_w = 1e9"),
    "area-far": ("z_m = [-60.0, -17.0]", "z_m = [-1e300, -17.0]"),
    "area-negative-beam": ("half_angle_deg = 20.0", "half_angle_deg = -5.0"),
    "area-wide-beam": ("half_angle_deg = 20.0", "half_angle_deg = 100.0"),
    "area-nan-pointing": ("pointing_deg = [0.0, 3.0]", "pointing_deg = [nan, 3.0]"),
    "area-not-a-table": (None, 'name = "x"\narea = [1]\n'),  # a whole file
}
PATH_MUTATIONS = {
    "path-far": ("position_m = [-40.0, -1.5, 0.5]", "position_m = [-1e300, -1.5, 0.5]"),
    "path-nan-altitude": ("frame_altitude_m = 1500.0", "frame_altitude_m = nan"),
    "path-nan-mount": ("pitch_deg = 0.0", "pitch_deg = nan"),
    "path-points": ("points = 40", "points = 100000000"),
}


@pytest.mark.parametrize("kind", ["area", "path"])
def test_every_bad_layout_file_exits_2_with_one_line_naming_the_file(kind, tmp_path, capsys):
    if kind == "area":
        source = (ROOT / "layout-areas" / "uav-strip.toml").read_text()
        mutations, option = AREA_MUTATIONS, "--area"
    else:
        source = (ROOT / "layout-paths" / "drogue-contact.toml").read_text()
        mutations, option = PATH_MUTATIONS, "--path"
    out = tmp_path / "out"
    failures = []
    for name, (old, new) in mutations.items():
        assert old is None or old in source, f"{name}: the shipped file changed"
        path = tmp_path / f"{name}.toml"
        path.write_text(new if old is None else source.replace(old, new, 1))
        if kind == "area":
            argv = ["layout", "optimize", "--beacons", "3", "--area", str(path),
                    "--visibility", "2000", "--out", f"{out}.toml"]
        else:
            argv = ["layout", "evaluate", "drogue-8", "--path", str(path), "--out", str(out)]
        code, lines, err = _run(argv, capsys)
        if not (code == 2 and len(lines) == 1 and option in lines[0] and path.name in lines[0]
                and "Traceback" not in err):
            failures.append((name, code, err[-300:]))
    assert not failures, failures
    assert sorted(p.name for p in tmp_path.iterdir()) == sorted(f"{m}.toml" for m in mutations)
