"""The ring + triangle landing target as data.

Target files are TOML (``autoland/marker/targets/NAME.toml`` for presets)::

    name = "seed-001"
    description = "..."
    board_half_size_m = 0.22     # the printed square board, half its side
    [print]
    dark_reflectance = 0.05
    light_reflectance = 0.85
    [[pair]]                     # outermost first
    ring_outer_radius_m = 0.180
    ring_width_m = 0.025
    triangle_circumradius_m = 0.135
    triangle_apex_deg = 50.0
    triangle_stroke_m = 0.015    # 0: a solid triangle

Marker frame: origin at the common centre, x to the right of the print, y up the print, z out
of the print (toward a camera above it). Each pair is a dark ring (annulus) with an isosceles
triangle inside it, its vertices on a circle of ``triangle_circumradius_m``, its apex (the
unique vertex, angle ``triangle_apex_deg``) pointing to −y. A pair inside another sits inside
the outer pair's triangle, whose outline leaves it room. Checked on load: every size finite and
positive, each triangle inside its ring's hole, each outline thinner than its triangle, each
inner pair clear of the outer triangle's inner edge, the board around the outer ring, dark
darker than light.
"""

from __future__ import annotations

import math
import tomllib
from dataclasses import dataclass
from functools import cached_property
from pathlib import Path

import numpy as np
from numpy.typing import NDArray

FloatArray = NDArray[np.float64]
TARGETS_DIR = Path(__file__).resolve().parent / "targets"

_TOP_KEYS = {"name", "description", "board_half_size_m", "print", "pair"}
_PRINT_KEYS = {"dark_reflectance", "light_reflectance"}
_PAIR_KEYS = {"ring_outer_radius_m", "ring_width_m", "triangle_circumradius_m",
              "triangle_apex_deg", "triangle_stroke_m"}
APEX_RANGE_DEG = (20.0, 55.0)  # apex clearly sharper than the two base angles (62.5-80°)


class TargetError(ValueError):
    """A target file is malformed; the message names the file, the key and what is accepted."""


@dataclass(frozen=True)
class Pair:
    """One ring and its triangle.

    Parameters
    ----------
    ring_outer_radius_m : float
        Ring's outer radius [m].
    ring_width_m : float
        Ring's radial width [m].
    triangle_circumradius_m : float
        Radius of the circle through the triangle's vertices, centred on the ring [m].
    triangle_apex_deg : float
        Apex angle of the isosceles triangle [deg].
    triangle_stroke_m : float
        Outline width, inward from the triangle's edges [m]; 0 for a solid triangle.
    """

    ring_outer_radius_m: float
    ring_width_m: float
    triangle_circumradius_m: float
    triangle_apex_deg: float
    triangle_stroke_m: float = 0.0

    @property
    def ring_inner_radius_m(self) -> float:
        """Radius of the ring's hole [m]."""
        return self.ring_outer_radius_m - self.ring_width_m

    @property
    def triangle_vertices_m(self) -> FloatArray:
        """Vertices (3, 2) in the marker plane [m]: the apex first (at −y), then the base
        vertices at +x and −x."""
        rho = self.triangle_circumradius_m
        th = math.radians(self.triangle_apex_deg)
        return np.array([[0.0, -rho], [rho * math.sin(th), rho * math.cos(th)],
                         [-rho * math.sin(th), rho * math.cos(th)]])

    @property
    def edge_distance_m(self) -> float:
        """Smallest distance from the centre to a triangle edge [m]: ρ sin(apex / 2) for the
        sides, ρ cos(apex) for the base."""
        th = math.radians(self.triangle_apex_deg)
        rho = self.triangle_circumradius_m
        return min(rho * math.sin(th / 2), rho * math.cos(th))

    @cached_property
    def triangle_halfplanes(self) -> tuple[FloatArray, FloatArray]:
        """Outward unit normals (3, 2) and offsets (3,) of the edges: inside is n·p ≤ d [m]."""
        v = self.triangle_vertices_m
        normals, offsets = [], []
        for i in range(3):
            a, b = v[i], v[(i + 1) % 3]
            e = b - a
            n = np.array([e[1], -e[0]]) / np.hypot(*e)
            if n @ (a - v.mean(axis=0)) < 0:
                n = -n
            normals.append(n)
            offsets.append(float(n @ a))
        return np.array(normals), np.array(offsets)

    @property
    def ring_ratio(self) -> float:
        """Outer over inner ring radius [-] (the image ellipses keep it closely)."""
        return self.ring_outer_radius_m / self.ring_inner_radius_m

    @property
    def triangle_area_m2(self) -> float:
        """Area enclosed by the triangle's outer edges [m²]."""
        v = self.triangle_vertices_m
        (ax, ay), (bx, by) = v[1] - v[0], v[2] - v[0]
        return 0.5 * abs(ax * by - ay * bx)


@dataclass(frozen=True)
class Target:
    """A ring + triangle target.

    Parameters
    ----------
    name : str
        Name (the preset's file stem).
    pairs : tuple of Pair
        Outermost first.
    dark_reflectance, light_reflectance : float
        Diffuse reflectance of the print's dark and light parts [-].
    board_half_size_m : float
        Half the side of the printed square board [m].
    description : str
        One line for tables.
    """

    name: str
    pairs: tuple[Pair, ...]
    dark_reflectance: float
    light_reflectance: float
    board_half_size_m: float
    description: str = ""

    @property
    def contrast(self) -> float:
        """Michelson contrast of the print [-]."""
        return ((self.light_reflectance - self.dark_reflectance)
                / (self.light_reflectance + self.dark_reflectance))

    def reflectance(self, xy_m: FloatArray) -> NDArray[np.float32]:
        """Reflectance of the board at marker-plane points (..., 2) [-]; NaN off the board.

        Parameters
        ----------
        xy_m : array (..., 2)
            Points in the marker plane [m].
        """
        x, y = xy_m[..., 0], xy_m[..., 1]
        r2 = x * x + y * y
        dark = np.zeros(x.shape, bool)
        for p in self.pairs:
            dark |= (r2 <= p.ring_outer_radius_m ** 2) & (r2 >= p.ring_inner_radius_m ** 2)
            n, d = p.triangle_halfplanes
            n = n.astype(x.dtype)
            # the largest signed edge distance: inside the triangle where it is <= 0, inside
            # the outline's hole where it is <= −stroke
            s = np.maximum(np.maximum(n[0, 0] * x + n[0, 1] * y - d[0],
                                      n[1, 0] * x + n[1, 1] * y - d[1]),
                           n[2, 0] * x + n[2, 1] * y - d[2])
            if p.triangle_stroke_m > 0:
                dark |= (s <= 0) & (s > -p.triangle_stroke_m)
            else:
                dark |= s <= 0
        out = np.where(dark, self.dark_reflectance, self.light_reflectance).astype(np.float32)
        off = (np.abs(x) > self.board_half_size_m) | (np.abs(y) > self.board_half_size_m)
        out[off] = np.nan
        return out


def _number(data: dict, key: str, where: str, positive: bool = True) -> float:
    if key not in data:
        raise TargetError(f"{where}: missing key {key!r}")
    value = data[key]
    if isinstance(value, bool) or not isinstance(value, int | float) or not math.isfinite(value):
        raise TargetError(f"{where}.{key}: expected a finite number, got {value!r}")
    if positive and not value > 0:
        raise TargetError(f"{where}.{key}: expected a number > 0, got {value!r}")
    if not positive and value < 0:
        raise TargetError(f"{where}.{key}: expected a number >= 0, got {value!r}")
    return float(value)


def _unknown(data: dict, allowed: set[str], where: str) -> None:
    extra = sorted(set(data) - allowed)
    if extra:
        raise TargetError(f"{where}: unknown key {extra[0]!r} (accepted: {sorted(allowed)})")


def parse_target(data: dict, source: str, name: str) -> Target:
    """A :class:`Target` from parsed TOML, checked (see the module docstring).

    Parameters
    ----------
    data : dict
        The parsed file.
    source : str
        The file name, for messages.
    name : str
        Default name (the file stem).
    """
    _unknown(data, _TOP_KEYS, source)
    printed = data.get("print")
    if not isinstance(printed, dict):
        raise TargetError(f"{source}: missing table [print] (keys {sorted(_PRINT_KEYS)})")
    _unknown(printed, _PRINT_KEYS, f"{source}: print")
    dark = _number(printed, "dark_reflectance", f"{source}: print", positive=False)
    light = _number(printed, "light_reflectance", f"{source}: print")
    if not (0 <= dark < light <= 1):
        raise TargetError(f"{source}: print: expected 0 <= dark_reflectance < light_reflectance"
                          f" <= 1, got {dark:g} and {light:g}")
    raw_pairs = data.get("pair")
    if not isinstance(raw_pairs, list) or not raw_pairs or not all(
            isinstance(p, dict) for p in raw_pairs):
        raise TargetError(f"{source}: expected one or more [[pair]] tables")
    pairs = []
    for i, raw in enumerate(raw_pairs):
        where = f"{source}: pair[{i}]"
        _unknown(raw, _PAIR_KEYS, where)
        p = Pair(
            ring_outer_radius_m=_number(raw, "ring_outer_radius_m", where),
            ring_width_m=_number(raw, "ring_width_m", where),
            triangle_circumradius_m=_number(raw, "triangle_circumradius_m", where),
            triangle_apex_deg=_number(raw, "triangle_apex_deg", where),
            triangle_stroke_m=_number(raw, "triangle_stroke_m", where, positive=False)
            if "triangle_stroke_m" in raw else 0.0,
        )
        lo, hi = APEX_RANGE_DEG
        if not lo <= p.triangle_apex_deg <= hi:
            raise TargetError(f"{where}.triangle_apex_deg: expected {lo:g} to {hi:g} deg, got "
                              f"{p.triangle_apex_deg:g}")
        if p.ring_width_m >= p.ring_outer_radius_m:
            raise TargetError(f"{where}.ring_width_m: expected less than ring_outer_radius_m "
                              f"({p.ring_outer_radius_m:g} m), got {p.ring_width_m:g}")
        if p.triangle_circumradius_m >= p.ring_inner_radius_m:
            raise TargetError(f"{where}.triangle_circumradius_m: the triangle does not fit its "
                              f"ring: expected less than the ring's inner radius "
                              f"{p.ring_inner_radius_m:g} m, got {p.triangle_circumradius_m:g}")
        if p.triangle_stroke_m >= p.edge_distance_m:
            raise TargetError(f"{where}.triangle_stroke_m: expected less than the triangle's "
                              f"edge distance {p.edge_distance_m:g} m, got "
                              f"{p.triangle_stroke_m:g}")
        if pairs:
            outer = pairs[-1]
            room = outer.edge_distance_m - outer.triangle_stroke_m
            if outer.triangle_stroke_m == 0:
                raise TargetError(f"{where}: rings do not nest: pair[{i - 1}]'s triangle is "
                                  "solid (triangle_stroke_m = 0) and cannot hold another pair")
            if p.ring_outer_radius_m >= room:
                raise TargetError(f"{where}.ring_outer_radius_m: rings do not nest: expected "
                                  f"less than {room:g} m (inside pair[{i - 1}]'s triangle "
                                  f"outline), got {p.ring_outer_radius_m:g}")
        pairs.append(p)
    board = _number(data, "board_half_size_m", source)
    if board <= pairs[0].ring_outer_radius_m:
        raise TargetError(f"{source}.board_half_size_m: expected more than the outer ring's "
                          f"radius {pairs[0].ring_outer_radius_m:g} m, got {board:g}")
    label = data.get("name", name)
    if not isinstance(label, str) or not label:
        raise TargetError(f"{source}.name: expected a non-empty string")
    description = data.get("description", "")
    if not isinstance(description, str):
        raise TargetError(f"{source}.description: expected a string")
    return Target(name=label, pairs=tuple(pairs), dark_reflectance=dark,
                  light_reflectance=light, board_half_size_m=board, description=description)


def load_target(name_or_path: str | Path) -> Target:
    """A target by preset name (``seed-001``) or TOML file path, checked.

    Parameters
    ----------
    name_or_path : str or Path
        Preset name (``autoland/marker/targets/NAME.toml``) or a file path.
    """
    path = Path(name_or_path)
    if not path.suffix and not path.exists():
        path = TARGETS_DIR / f"{name_or_path}.toml"
        if not path.exists():
            presets = sorted(p.stem for p in TARGETS_DIR.glob("*.toml"))
            raise TargetError(f"{name_or_path}: no such target file or preset "
                              f"(presets: {presets})")
    try:
        text = path.read_bytes().decode("utf-8")
    except OSError as exc:
        raise TargetError(f"{path.name}: cannot read: {exc.strerror or exc}") from None
    except UnicodeDecodeError:
        raise TargetError(f"{path.name}: not UTF-8 text") from None
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise TargetError(f"{path.name}: not valid TOML: {str(exc).splitlines()[0]}") from None
    return parse_target(data, path.name, path.stem)
