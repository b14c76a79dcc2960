"""Beacon and tag constellations: where the beacons are and what they emit.

Constellation files are TOML in the ``beacons/`` data folder (see :mod:`autoland.data`)::

    name = "paper-3"
    description = "..."
    frame = "runway"            # runway frame (X along centreline, Y up, Z right), metres
    [[beacon]]
    id = "M1"
    position_m = [300.0, 0.5, -20.0]
    power_w = 2.0               # optional radiometric fields (see autoland.sensor)

Unknown keys and wrong types are errors naming the file, the key and what is accepted.
"""

from __future__ import annotations

import tomllib
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from autoland.data import resolve_preset

# Optional per-beacon fields and their accepted types; consumers (the sensor) interpret them.
_BEACON_OPTIONAL: dict[str, type | tuple[type, ...]] = {
    "power_w": (int, float),
    "wavelength_m": (int, float),
    "spectral_width_m": (int, float),
    "source": str,                       # "laser-diode" | "led"
    "pattern": str,                      # "lambertian" | "gaussian"
    "half_angle_deg": (int, float),
    "pointing_deg": list,                # [azimuth, elevation] of the beam axis, degrees
    "modulation_hz": (int, float),
    "note": str,
}
_TOP_KEYS = {"name", "description", "frame", "beacon"}


class ConstellationError(ValueError):
    """A constellation file is malformed; the message names the file and the key."""


@dataclass(frozen=True)
class Beacon:
    """One beacon.

    Parameters
    ----------
    id : str
        Label (M1, M2, ...).
    position_m : ndarray (3,)
        Position in the constellation's frame (runway frame for runway beacons) [m].
    properties : dict
        Optional radiometric fields (``power_w`` [W], ``wavelength_m`` [m], ...), as read.
    """

    id: str
    position_m: NDArray[np.float64]
    properties: dict[str, Any] = field(default_factory=dict)


@dataclass(frozen=True)
class Constellation:
    """A named set of beacons in one frame.

    Parameters
    ----------
    name : str
        Name (the preset's file stem).
    beacons : tuple of Beacon
        The beacons, positions in ``frame`` [m].
    description : str
        One line for tables and reports.
    frame : str
        Frame of the positions: ``runway`` or a moving body's (``drogue``, ``leader``).
    source : pathlib.Path, optional
        File it was read from.
    """

    name: str
    beacons: tuple[Beacon, ...]
    description: str = ""
    frame: str = "runway"
    source: Path | None = None

    @property
    def positions_m(self) -> NDArray[np.float64]:
        """Beacon positions, shape (n, 3) [m]."""
        return np.array([b.position_m for b in self.beacons], dtype=float)

    @property
    def ids(self) -> list[str]:
        return [b.id for b in self.beacons]

    def __len__(self) -> int:
        return len(self.beacons)


def _fail(path: Path, key: str, expected: str) -> ConstellationError:
    return ConstellationError(f"{path}: key {key!r}: expected {expected}")


def load_constellation(name_or_path: str | Path = "paper-3") -> Constellation:
    """Load a constellation by preset name (``paper-3``) or from a TOML file path.

    Parameters
    ----------
    name_or_path : str or pathlib.Path
        Preset name in ``beacons/`` or a path to a constellation TOML file.

    Raises
    ------
    FileNotFoundError
        No such preset or file (the message lists the presets).
    ConstellationError
        Malformed content.
    """
    path = resolve_preset("beacons", name_or_path)
    try:
        raw = tomllib.loads(path.read_text())
    except tomllib.TOMLDecodeError as exc:
        raise ConstellationError(f"{path}: not valid TOML: {exc}") from exc
    unknown = set(raw) - _TOP_KEYS
    if unknown:
        raise _fail(path, sorted(unknown)[0], f"one of {sorted(_TOP_KEYS)}")
    entries = raw.get("beacon")
    if not isinstance(entries, list) or not entries:
        raise _fail(path, "beacon", "a non-empty array of [[beacon]] tables")
    frame = raw.get("frame", "runway")
    if not isinstance(frame, str):
        raise _fail(path, "frame", "a string")
    beacons = []
    for i, entry in enumerate(entries):
        where = f"beacon[{i}]"
        bid = entry.get("id")
        if not isinstance(bid, str):
            raise _fail(path, f"{where}.id", "a string")
        pos = entry.get("position_m")
        if (
            not isinstance(pos, list)
            or len(pos) != 3
            or not all(isinstance(v, (int, float)) and np.isfinite(v) for v in pos)
        ):
            raise _fail(path, f"{where}.position_m", "three finite numbers [X, Y, Z] in metres")
        props = {}
        for key, value in entry.items():
            if key in ("id", "position_m"):
                continue
            if key not in _BEACON_OPTIONAL:
                accepted = sorted(["id", "position_m", *_BEACON_OPTIONAL])
                raise _fail(path, f"{where}.{key}", f"one of {accepted}")
            if not isinstance(value, _BEACON_OPTIONAL[key]) or isinstance(value, bool):
                raise _fail(path, f"{where}.{key}", f"type {_BEACON_OPTIONAL[key]}")
            props[key] = value
        beacons.append(Beacon(bid, np.array(pos, dtype=float), props))
    ids = [b.id for b in beacons]
    if len(set(ids)) != len(ids):
        raise _fail(path, "beacon.id", "unique ids")
    return Constellation(
        name=str(raw.get("name", path.stem)),
        beacons=tuple(beacons),
        description=str(raw.get("description", "")),
        frame=frame,
        source=path,
    )
