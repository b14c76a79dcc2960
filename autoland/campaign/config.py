"""Campaign files: a base scenario, dispersions, sweep axes, run count and seed.

```toml
name = "figure4"
description = "..."
runs = 40                 # runs per sweep cell
seed = 2024
wall_limit_s = 120        # per run

[scenario]                # any of SCENARIO_KEYS
aircraft = "autoland-uav"
turbulence = "paper"
start_distance_m = 2000.0

[dispersions]             # parameter = {dist = "normal", mean = 0, sd = 3} | uniform low/high
height_offset_m = { dist = "normal", mean = 0.0, sd = 2.0 }

[sweep]                   # parameter = [values]; cells are the cartesian product
wind_speed_m_s = [0.0, 3.0, 6.0]

[[cell]]                  # optional explicit cells (each a table of scenario values), for
visibility_m = 800.0      # studies that need only some corners of a product; with [sweep]
beacon_power = "fixed"    # too, every explicit cell is crossed with the sweep's product
```

Validation names the file, the key and what is accepted; nothing is run or written before the
whole file is valid.
"""

from __future__ import annotations

import hashlib
import itertools
import json
import math
import tomllib
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from autoland.data import data_dir
from autoland.flight.model import ApproachStart
from autoland.flight.profile import load_profile
from autoland.flight.runway import Runway
from autoland.rng import module_rngs, run_seed_sequence
from autoland.sim.scenario import SCENARIO_DEFAULTS, Scenario, TurbulenceSpec
from autoland.sim.vision import VisionConfig


class CampaignError(ValueError):
    """A campaign file is malformed: the message names the file, the key and what is accepted."""


# Scenario parameters a campaign may set, disperse or sweep: name -> (type, check, help).
_NUM = (int, float)
SCENARIO_KEYS: dict[str, tuple[type | tuple, str]] = {
    "aircraft": (str, "an airframe profile name"),
    "navigator": (str, "truth, noisy, gps-ins, vision-ins or vision-gps-ins"),
    "illumination": (str, "day, dusk or night"),
    "beacon_power": ((str, int, float), "fixed, auto or a power in watts"),
    "vision_fidelity": (str, "pixels or analytic"),
    "constellation": (str, "a beacon constellation preset or file"),
    "turbulence": (str, "a turbulence preset name or 'none'"),
    "turbulence_sigma_m_s": (_NUM, "Dryden sigma >= 0 [m/s]"),
    "turbulence_length_m": (_NUM, "Dryden L > 0 [m]"),
    "start_distance_m": (_NUM, "100..20000 [m]"),
    "height_offset_m": (_NUM, "start height above the glide path [m]"),
    "lateral_offset_m": (_NUM, "start offset right of the centreline [m]"),
    "heading_error_deg": (_NUM, "start heading error [deg]"),
    "airspeed_m_s": (_NUM, "start true airspeed [m/s]"),
    "wind_speed_m_s": (_NUM, "0..40 [m/s]"),
    "wind_from_deg_true": (_NUM, "direction the wind blows from [deg true]"),
    "runway_heading_deg": (_NUM, "runway true heading [deg]"),
    "visibility_m": (_NUM, "meteorological visibility [m] (used by vision navigators)"),
    "camera_latency_s": (_NUM, "0..0.2 s from exposure to the fix reaching the navigator"),
    "max_time_s": (_NUM, "simulated time limit [s]"),
    "gps_fault": (str, "none, jam or spoof (needs gps-ins or vision-gps-ins)"),
    "gps_fault_time_s": (_NUM, "fault start time >= 0 [s]"),
    "gps_fault_height_m": (_NUM, "fault start when descending through this height >= 0 [m]"),
    "gps_fault_distance_m": (_NUM, "fault start within this distance of the threshold >= 0 [m]"),
    "gps_spoof_rate_m_s": (_NUM, "spoof walk rate >= 0 [m/s]"),
    "gps_spoof_direction": (str, "along, lateral or up"),
}
_GPS_NAVIGATORS = ("gps-ins", "vision-gps-ins")
_FAULT_START_KEYS = {"gps_fault_time_s": "time_s", "gps_fault_height_m": "height_m",
                     "gps_fault_distance_m": "distance_m"}
_NUMERIC = {k for k, (t, _) in SCENARIO_KEYS.items() if t == _NUM}
_TOP_KEYS = {
    "name",
    "description",
    "runs",
    "seed",
    "wall_limit_s",
    "scenario",
    "dispersions",
    "sweep",
    "cell",
}
_DISTS = {"normal": {"mean", "sd"}, "uniform": {"low", "high"}, "choice": {"values"}}


@dataclass(frozen=True)
class Dispersion:
    """One dispersed parameter."""

    dist: str
    params: dict[str, Any]

    def draw(self, rng: np.random.Generator):
        if self.dist == "normal":
            return float(rng.normal(self.params.get("mean", 0.0), self.params["sd"]))
        if self.dist == "uniform":
            return float(rng.uniform(self.params["low"], self.params["high"]))
        values = self.params["values"]
        return values[int(rng.integers(len(values)))]


@dataclass(frozen=True)
class Campaign:
    """A validated campaign."""

    name: str
    description: str
    runs_per_cell: int
    seed: int
    wall_limit_s: float
    base: dict[str, Any]
    dispersions: dict[str, Dispersion]
    sweep: dict[str, list]
    source: Path | None = None
    raw: dict[str, Any] = field(default_factory=dict, repr=False)
    explicit_cells: tuple[dict[str, Any], ...] = ()
    """The file's ``[[cell]]`` tables, in order."""

    @property
    def cells(self) -> list[dict[str, Any]]:
        """Sweep cells in a fixed order: each explicit cell (or none) crossed with the
        cartesian product of the sweep axes as written."""
        keys = list(self.sweep)
        product = [
            dict(zip(keys, combo, strict=True)) for combo in itertools.product(*self.sweep.values())
        ]
        return [dict(cell, **p) for cell in (self.explicit_cells or ({},)) for p in product]

    @property
    def total_runs(self) -> int:
        return self.runs_per_cell * len(self.cells)

    def input_kinds(self) -> dict[str, str]:
        """Scenario key -> stored kind (``float`` or ``str``) of every input this campaign sets
        (its base, sweep, cells and dispersions): the ``input_<key>`` columns of its rows."""
        values: dict[str, list] = {}
        for source in (self.base, *self.explicit_cells):
            for key, value in source.items():
                values.setdefault(key, []).append(value)
        for key, axis in self.sweep.items():
            values.setdefault(key, []).extend(axis)
        for key, disp in self.dispersions.items():
            drawn = disp.params["values"] if disp.dist == "choice" else [0.0]
            values.setdefault(key, []).extend(drawn)
        return {
            key: "str" if any(isinstance(v, str) for v in vals) else "float"
            for key, vals in values.items()
        }

    def with_runs(self, runs_per_cell: int) -> Campaign:
        return Campaign(
            self.name,
            self.description,
            runs_per_cell,
            self.seed,
            self.wall_limit_s,
            self.base,
            self.dispersions,
            self.sweep,
            self.source,
            self.raw,
            self.explicit_cells,
        )

    def digest(self) -> str:
        """Hash of everything that decides the runs' inputs (not the run count)."""
        body = {k: v for k, v in self.raw.items() if k != "runs"}
        return hashlib.sha256(json.dumps(body, sort_keys=True).encode()).hexdigest()[:16]

    def inputs(self, run: int) -> dict[str, Any]:
        """The drawn inputs of run ``run``: base, then its sweep cell, then dispersions.

        Run r belongs to cell ``r % len(cells)``.

        Drawn from the run's own dispersion stream, so a run's inputs depend on the seed and
        the run index only (not on the worker that flies it, nor on other runs).
        """
        if not 0 <= run < self.total_runs:
            raise IndexError(f"run {run}: the campaign has runs 0..{self.total_runs - 1}")
        # Cells interleave (run r is in cell r mod n_cells), so adding runs adds replicates
        # and never moves an existing run to another cell.
        cell_index = run % len(self.cells)
        values = dict(self.base)
        values.update(self.cells[cell_index])
        rng = module_rngs(run_seed_sequence(self.seed, run))["dispersion"]
        for key in sorted(self.dispersions):  # sorted: the draw order is fixed
            draw = self.dispersions[key].draw(rng)
            values[key] = values.get(key, 0.0) + draw if key in _NUMERIC else draw
        values["cell"] = cell_index
        return values

    def scenario(self, run: int) -> Scenario:
        return scenario_from_inputs(self.inputs(run), self.seed, run)


def scenario_from_inputs(v: dict[str, Any], seed: int, run: int | None) -> Scenario:
    """Build the Scenario a set of campaign inputs describes (unset keys take
    :data:`~autoland.sim.scenario.SCENARIO_DEFAULTS`)."""
    v = {**SCENARIO_DEFAULTS, **v}
    sigma = v.get("turbulence_sigma_m_s")
    if sigma is not None:
        turb = TurbulenceSpec(sigma_m_s=float(sigma), length_m=float(v["turbulence_length_m"]))
    else:
        turb = TurbulenceSpec(preset=v["turbulence"])
    heading = float(v["runway_heading_deg"])
    wind_from = v["wind_from_deg_true"]
    return Scenario(
        aircraft=v["aircraft"],
        runway=Runway(heading_deg=heading),
        start=ApproachStart(
            distance_m=float(v["start_distance_m"]),
            height_offset_m=float(v["height_offset_m"]),
            lateral_offset_m=float(v["lateral_offset_m"]),
            airspeed_m_s=v["airspeed_m_s"],
            heading_error_rad=math.radians(float(v["heading_error_deg"])),
        ),
        wind_speed_m_s=max(float(v["wind_speed_m_s"]), 0.0),
        wind_from_deg_true=None if wind_from is None else float(wind_from),
        turbulence=turb,
        navigator=v["navigator"],
        vision=VisionConfig(
            constellation=v["constellation"],
            visibility_m=float(v["visibility_m"]),
            illumination=v["illumination"],
            power=v["beacon_power"],
            fidelity=v["vision_fidelity"],
            latency_s=float(v["camera_latency_s"]),
        ),
        seed=seed,
        run_index=run,
        max_time_s=float(v["max_time_s"]),
        nav_options=_nav_options(v),
    )


def _nav_options(v: dict[str, Any]) -> dict[str, Any]:
    """The navigator options a campaign's inputs set: a GPS fault schedule (the dict form
    :func:`autoland.nav.faults.parse_gps_fault` reads), starting at t = 0 unless a time, a
    height or a distance is given (the first reached). ``v`` has every default set."""
    kind = v["gps_fault"]
    if kind == "none":
        return {}
    start = {field_: float(v[key]) for key, field_ in _FAULT_START_KEYS.items() if key in v}
    fault = {"gps_fault": kind, "start": start or {"time_s": 0.0},
             "rate_m_s": float(v["gps_spoof_rate_m_s"]),
             "direction": v["gps_spoof_direction"]}
    return {"faults": fault}


def _err(path, key, expected) -> CampaignError:
    return CampaignError(f"{path}: key {key!r}: expected {expected}")


def _check_value(path, where, key, value) -> None:
    if key not in SCENARIO_KEYS:
        raise CampaignError(
            f"{path}: unknown key {where}.{key}; accepted: {', '.join(sorted(SCENARIO_KEYS))}"
        )
    kind, help_ = SCENARIO_KEYS[key]
    if isinstance(value, bool) or not isinstance(value, kind):
        raise _err(path, f"{where}.{key}", help_)
    if isinstance(value, float) and not math.isfinite(value):
        raise _err(path, f"{where}.{key}", help_)
    bad = (
        (key == "start_distance_m" and not 100.0 <= value <= 20000.0)
        or (key == "wind_speed_m_s" and not 0.0 <= value <= 40.0)
        or (key == "turbulence_sigma_m_s" and value < 0)
        or (key == "camera_latency_s" and not 0.0 <= value <= 0.2)
        or (key in ("turbulence_length_m", "visibility_m", "max_time_s") and value <= 0)
        or (key == "navigator"
            and value not in ("truth", "noisy", "gps-ins", "vision-ins", "vision-gps-ins"))
        or (key == "illumination" and value not in ("day", "dusk", "night"))
        or (key == "vision_fidelity" and value not in ("pixels", "analytic"))
        or (key == "beacon_power" and isinstance(value, str) and value not in ("fixed", "auto"))
        or (key == "beacon_power" and not isinstance(value, str) and value < 0)
        or (key == "gps_fault" and value not in ("none", "jam", "spoof"))
        or (key == "gps_spoof_direction" and value not in ("along", "lateral", "up"))
        or (key in _FAULT_START_KEYS or key == "gps_spoof_rate_m_s") and value < 0
    )
    if bad:
        raise _err(path, f"{where}.{key}", help_ + f", got {value!r}")


def resolve_campaign_path(name_or_path: str | Path) -> Path:
    path = Path(name_or_path)
    if path.is_file():
        return path
    candidate = data_dir("campaigns") / f"{name_or_path}.toml"
    if candidate.is_file():
        return candidate
    known = ", ".join(sorted(p.stem for p in data_dir("campaigns").glob("*.toml")))
    raise FileNotFoundError(f"no campaign file {str(name_or_path)!r}; shipped: {known}")


def load_campaign(name_or_path: str | Path) -> Campaign:
    """Load and validate a campaign file (path, or name of a shipped one)."""
    path = resolve_campaign_path(name_or_path)
    try:
        raw = tomllib.loads(path.read_text())
    except (OSError, UnicodeDecodeError) as exc:
        raise CampaignError(f"{path}: cannot read: {exc}") from exc
    except tomllib.TOMLDecodeError as exc:
        raise CampaignError(f"{path}: not valid TOML: {exc}") from exc
    return campaign_from_raw(raw, path)


def sweep_axes(raw: dict[str, Any]) -> dict[str, list]:
    """Every varied parameter of a campaign definition (as stored with its results) and its
    values in order of appearance: the ``[sweep]`` axes and the keys of its ``[[cell]]``
    tables. Explicit cells need not cover the product of these values."""
    axes: dict[str, list] = {}
    for cell in raw.get("cell", []):
        for key, value in cell.items():
            if value not in axes.setdefault(key, []):
                axes[key].append(value)
    for key, values in raw.get("sweep", {}).items():
        axes[key] = list(values)
    return axes


def campaign_from_raw(raw: dict[str, Any], path: Path) -> Campaign:
    """Validate a parsed campaign definition (``path`` names it in messages)."""
    unknown = sorted(set(raw) - _TOP_KEYS)
    if unknown:
        raise CampaignError(
            f"{path}: unknown key {unknown[0]!r}; accepted: {', '.join(sorted(_TOP_KEYS))}"
        )
    name = raw.get("name", path.stem)
    if not isinstance(name, str) or not name or "/" in name:
        raise _err(path, "name", "a non-empty name without '/'")
    runs = raw.get("runs", 10)
    if isinstance(runs, bool) or not isinstance(runs, int) or runs < 1:
        raise _err(path, "runs", "a positive integer (runs per sweep cell)")
    seed = raw.get("seed", 0)
    if isinstance(seed, bool) or not isinstance(seed, int) or seed < 0:
        raise _err(path, "seed", "a non-negative integer")
    wall = raw.get("wall_limit_s", 300.0)
    if isinstance(wall, bool) or not isinstance(wall, _NUM) or wall <= 0:
        raise _err(path, "wall_limit_s", "a positive number of seconds")
    base = raw.get("scenario", {})
    if not isinstance(base, dict):
        raise _err(path, "scenario", "a table")
    for key, value in base.items():
        _check_value(path, "scenario", key, value)
    dispersions = {}
    for key, spec in raw.get("dispersions", {}).items():
        where = f"dispersions.{key}"
        if key not in SCENARIO_KEYS:
            raise CampaignError(
                f"{path}: unknown key {where}; accepted: {', '.join(sorted(SCENARIO_KEYS))}"
            )
        if not isinstance(spec, dict) or spec.get("dist") not in _DISTS:
            raise _err(path, where, f"a table with dist = one of {sorted(_DISTS)}")
        params = {k: v for k, v in spec.items() if k != "dist"}
        need = _DISTS[spec["dist"]]
        extra = set(params) - need - ({"mean"} if spec["dist"] == "normal" else set())
        missing = need - set(params) - ({"mean"} if spec["dist"] == "normal" else set())
        if extra or missing:
            raise _err(path, where, f"{spec['dist']} takes {sorted(need)}")
        if spec["dist"] == "normal" and not (isinstance(params["sd"], _NUM) and params["sd"] >= 0):
            raise _err(path, f"{where}.sd", "a standard deviation >= 0")
        if spec["dist"] == "uniform" and not (
            isinstance(params["low"], _NUM)
            and isinstance(params["high"], _NUM)
            and params["low"] <= params["high"]
        ):
            raise _err(path, where, "numbers with low <= high")
        if spec["dist"] == "choice":
            if not isinstance(params["values"], list) or not params["values"]:
                raise _err(path, f"{where}.values", "a non-empty list")
            for v in params["values"]:
                _check_value(path, where, key, v)
        dispersions[key] = Dispersion(spec["dist"], params)
    sweep = {}
    for key, values in raw.get("sweep", {}).items():
        where = f"sweep.{key}"
        if not isinstance(values, list) or not values:
            raise _err(path, where, "a non-empty list of values")
        for v in values:
            _check_value(path, "sweep", key, v)
        sweep[key] = values
    cells = raw.get("cell", [])
    if not isinstance(cells, list) or not all(isinstance(c, dict) and c for c in cells):
        raise _err(path, "cell", "an array of non-empty tables ([[cell]] in TOML)")
    for i, cell in enumerate(cells):
        for key, value in cell.items():
            _check_value(path, f"cell[{i}]", key, value)
            if key in sweep:
                raise _err(path, f"cell[{i}].{key}", f"not also a sweep axis ({key} is swept)")
    for i, cell in enumerate(cells or [{}]):
        v = {**base, **cell}
        navigators = [v.get("navigator", "truth")] + list(sweep.get("navigator", []))
        faults = [v.get("gps_fault", "none")] + list(sweep.get("gps_fault", []))
        if any(f != "none" for f in faults) and any(n not in _GPS_NAVIGATORS for n in navigators):
            where = f"cell[{i}]" if cells else "scenario"
            raise _err(path, f"{where}.gps_fault",
                       f"a GPS navigator ({' or '.join(_GPS_NAVIGATORS)}) for a GPS fault")
    campaign = Campaign(
        name=name,
        description=str(raw.get("description", "")),
        runs_per_cell=runs,
        seed=seed,
        wall_limit_s=float(wall),
        base=base,
        dispersions=dispersions,
        sweep=sweep,
        source=path,
        raw=raw,
        explicit_cells=tuple(dict(c) for c in cells),
    )
    # Referenced presets and airframes must exist before anything runs.
    aircraft = {campaign.base.get("aircraft", "autoland-uav")}
    axes = sweep_axes(raw)
    aircraft |= set(axes.get("aircraft", []))
    for name_ in aircraft:
        try:
            load_profile(name_)
        except (FileNotFoundError, ValueError) as exc:
            raise CampaignError(f"{path}: key 'aircraft': {exc}") from None
    presets = {campaign.base.get("turbulence")} | set(axes.get("turbulence", []))
    presets -= {None, "none"}
    if presets:
        from autoland.turbulence import load_turbulence_preset

        for preset in presets:
            try:
                load_turbulence_preset(preset)
            except (FileNotFoundError, ValueError) as exc:
                raise CampaignError(f"{path}: key 'turbulence': {exc}") from None
    return campaign
