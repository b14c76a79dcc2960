"""Turbulence presets: TOML files in the ``turbulence/`` data folder.

A preset file has a ``model`` key and the keys that model needs:

``model = "fixed"``
    ``sigma_m_s`` and ``length_m`` (a number or three numbers for u, v, w) — e.g. the paper's
    σ = 2 m/s, L = 300 m. Optional ``surface_layer = true``: below 1000 ft the vertical
    component takes the MIL-F-8785C low-altitude structure, L_w = min(L_w, h) and
    σ_w(h) = σ_w (0.177 + 0.000823 h[ft])^0.4 (equal to the given σ_w at 1000 ft), because the
    ground allows no sustained vertical gust at the surface; u and v keep their σ and L.
``model = "mil-low-altitude"``
    ``wind_speed_20ft_kt`` or ``wind_speed_20ft_m_s`` (W20; exactly one) and optionally
    ``severity`` (needed above 1000 ft, where the MIL blend and medium/high-altitude rules take
    over). σ and L are evaluated from the height at build time.
``model = "mil-medium-high-altitude"``
    ``severity`` (light, moderate, severe or a probability of exceedance).
``model = "none"``
    Calm: no turbulence.

Optional everywhere: ``spec`` (``"MIL-F-8785C"`` default, ``"MIL-HDBK-1797"``,
``"von-karman"``) and ``description``. Any other key is an error, reported with the file, the
key and what is accepted.

σ and L of a MIL preset are frozen at the height given to :meth:`TurbulencePreset.build`; the
returned generator has ``set_height(height_m)`` to re-evaluate them as the aircraft descends
(the gust stays continuous; see :meth:`DrydenTurbulence.set_parameters`).
"""

from __future__ import annotations

import math
import tomllib
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from autoland.data import resolve_preset
from autoland.turbulence.dryden import DrydenTurbulence, SeedLike
from autoland.turbulence.mil import (
    FT_M,
    KT_M_S,
    SPECS,
    mil_medium_high_altitude,
    mil_turbulence,
    probability_of_exceedance,
)

FloatArray = NDArray[np.float64]

MODELS = ("fixed", "mil-low-altitude", "mil-medium-high-altitude", "none")
_KEYS = {
    "fixed": {"sigma_m_s", "length_m", "surface_layer"},
    "mil-low-altitude": {"wind_speed_20ft_kt", "wind_speed_20ft_m_s", "severity"},
    "mil-medium-high-altitude": {"severity"},
    "none": set(),
}
_COMMON = {"model", "spec", "description"}


class PresetError(ValueError):
    """A turbulence preset file that does not follow the schema."""


@dataclass(frozen=True)
class TurbulencePreset:
    """A loaded turbulence preset.

    Parameters
    ----------
    name : str
        Preset name (the file stem).
    path : pathlib.Path
        File it was read from.
    model : str
        One of ``MODELS``.
    spec : str
        Turbulence specification for the generator.
    sigma_m_s : tuple of 3 float or None
        σ_u, σ_v, σ_w for ``model = "fixed"`` [m/s].
    length_m : tuple of 3 float or None
        L_u, L_v, L_w for ``model = "fixed"`` [m].
    wind_speed_20ft_m_s : float or None
        W20, mean wind at 20 ft, for the MIL low-altitude model [m/s]; also the reference speed
        for :func:`autoland.turbulence.log_wind_shear`.
    severity : str, float or None
        Severity name or probability of exceedance for the MIL rules.
    description : str
        Free text from the file.
    surface_layer : bool
        For ``model = "fixed"``: the vertical component follows the MIL low-altitude
        structure below 1000 ft (see :func:`surface_layer_w`).
    """

    name: str
    path: Path
    model: str
    spec: str = "MIL-F-8785C"
    sigma_m_s: tuple[float, float, float] | None = None
    length_m: tuple[float, float, float] | None = None
    wind_speed_20ft_m_s: float | None = None
    severity: str | float | None = None
    description: str = ""
    surface_layer: bool = False

    @property
    def needs_height(self) -> bool:
        """True when σ and L depend on the height (MIL models, or a surface layer)."""
        return self.model in ("mil-low-altitude", "mil-medium-high-altitude") or (
            self.model == "fixed" and self.surface_layer
        )

    def parameters(self, height_m: float | None = None) -> tuple[FloatArray, FloatArray]:
        """σ and L of this preset at a height.

        Parameters
        ----------
        height_m : float, optional
            Height above ground [m]; required for the MIL models.

        Returns
        -------
        sigma_m_s : ndarray (3,)
            σ_u, σ_v, σ_w [m/s].
        length_m : ndarray (3,)
            L_u, L_v, L_w [m].
        """
        if self.model == "none":
            return np.zeros(3), np.full(3, 300.0)
        if self.model == "fixed":
            sigma = np.array(self.sigma_m_s, dtype=float)
            length = np.array(self.length_m, dtype=float)
            if self.surface_layer:
                if height_m is None:
                    raise ValueError(f"turbulence preset {self.name!r} ({self.path}) has a "
                                     "surface layer: it needs height_m")
                sigma[2], length[2] = surface_layer_w(sigma[2], length[2], height_m)
            return sigma, length
        if height_m is None:
            raise ValueError(f"turbulence preset {self.name!r} ({self.path}) is a {self.model} "
                             "model: it needs height_m")
        if self.model == "mil-medium-high-altitude":
            return mil_medium_high_altitude(height_m, self.severity, self.spec)
        return mil_turbulence(height_m, self.wind_speed_20ft_m_s, self.severity, self.spec)

    def build(self, height_m: float | None = None, span_m: float | None = None,
              seed: SeedLike = 0) -> DrydenTurbulence:
        """A turbulence generator for this preset.

        Airspeed is not needed here: the generator takes it at every step.

        Parameters
        ----------
        height_m : float, optional
            Height above ground at which σ and L are evaluated [m]; required for MIL models.
            They are frozen there; the generator of a MIL preset re-evaluates them with
            ``set_height(height_m)`` (continuous gust, ~0.4 ms a call).
        span_m : float, optional
            Wing span [m]; enables the p, q, r gust rates.
        seed : int, numpy.random.Generator or numpy.random.SeedSequence
            Source of randomness.

        Returns
        -------
        DrydenTurbulence
            (calm presets give one with σ = 0, whose output is exactly zero).
        """
        if self.model == "mil-low-altitude":
            if height_m is None:
                self.parameters(None)  # raises the message naming the preset
            return DrydenTurbulence.from_mil(height_m, self.wind_speed_20ft_m_s, self.severity,
                                             spec=self.spec, span_m=span_m, seed=seed)
        sigma, length = self.parameters(height_m)
        turbulence = DrydenTurbulence(sigma, length, spec=self.spec, span_m=span_m, seed=seed)
        if self.needs_height:
            turbulence.set_height_rule(self.parameters)
        return turbulence


def surface_layer_w(sigma_w_m_s: float, length_w_m: float, height_m: float) -> tuple[float, float]:
    """σ_w and L_w of the vertical gust at a height under the MIL-F-8785C low-altitude
    structure, scaled to equal the given figures at 1000 ft: L_w = min(L, h) and
    σ_w (0.177 + 0.000823 h)^0.4 with h in ft, clamped to 10–1000 ft as the rules are.

    Parameters
    ----------
    sigma_w_m_s : float
        σ_w of the preset (its value at and above 1000 ft) [m/s].
    length_w_m : float
        L_w of the preset [m].
    height_m : float
        Height above ground [m].

    Returns
    -------
    tuple of float
        σ_w [m/s] and L_w [m] at that height.
    """
    h_ft = min(max(height_m / FT_M, 10.0), 1000.0)
    k = 0.177 + 0.000823 * h_ft
    return sigma_w_m_s * k**0.4, min(length_w_m, h_ft * FT_M)


def _fail(path: Path, key: str, expected: str, got: Any) -> PresetError:
    return PresetError(f"{path}: key {key!r} must be {expected}; got {got!r}")


def _number(path: Path, key: str, value: Any, minimum: float, strict: bool) -> float:
    ok = isinstance(value, int | float) and not isinstance(value, bool)
    x = float(value) if ok else math.nan
    if not (math.isfinite(x) and (x > minimum if strict else x >= minimum)):
        raise _fail(path, key, f"a number {'>' if strict else '>='} {minimum:g}", value)
    return x


def _triple(path: Path, key: str, value: Any, strict: bool) -> tuple[float, float, float]:
    items = value if isinstance(value, list) else [value]
    if len(items) == 1:
        items = items * 3
    what = f"a number {'>' if strict else '>='} 0 or a list of three (u, v, w)"
    if len(items) != 3:
        raise _fail(path, key, what, value)
    try:
        out = tuple(_number(path, key, v, 0.0, strict) for v in items)
    except PresetError:
        raise _fail(path, key, what, value) from None
    return out  # type: ignore[return-value]


def load_turbulence_preset(name_or_path: str | Path) -> TurbulencePreset:
    """Load and validate a turbulence preset by name (``"paper"``) or path.

    Parameters
    ----------
    name_or_path : str or pathlib.Path
        Preset name in the ``turbulence/`` data folder, or a path to a ``.toml`` file.

    Returns
    -------
    TurbulencePreset

    Raises
    ------
    FileNotFoundError
        No such preset (the message lists the known ones).
    PresetError
        (a ValueError) the file is not valid TOML or breaks the schema; the message names the
        file, the key and what is accepted.
    """
    path = resolve_preset("turbulence", name_or_path)
    try:
        with path.open("rb") as fh:
            doc = tomllib.load(fh)
    except tomllib.TOMLDecodeError as exc:
        raise PresetError(f"{path}: not valid TOML ({exc})") from None
    model = doc.get("model")
    if model not in MODELS:
        raise _fail(path, "model", "one of " + ", ".join(MODELS), model)
    allowed = _COMMON | _KEYS[model]
    for key in doc:
        if key not in allowed:
            raise PresetError(f"{path}: unknown key {key!r} for model {model!r}; accepted: "
                              + ", ".join(sorted(allowed)))
    spec = doc.get("spec", "MIL-F-8785C")
    if spec not in SPECS:
        raise _fail(path, "spec", "one of " + ", ".join(SPECS), spec)
    description = doc.get("description", "")
    if not isinstance(description, str):
        raise _fail(path, "description", "a string", description)
    return TurbulencePreset(name=path.stem, path=path, model=model, spec=spec,
                            description=description, **_model_fields(path, model, doc))


def _model_fields(path: Path, model: str, doc: dict[str, Any]) -> dict[str, Any]:
    """The model-specific fields of a preset file, validated.

    Parameters
    ----------
    path : pathlib.Path
        The file (for the messages).
    model : str
        Its ``model`` key, one of ``MODELS``.
    doc : dict
        The parsed TOML.

    Returns
    -------
    dict
        Keyword arguments of :class:`TurbulencePreset` beyond name, path, model, spec and
        description (σ [m/s], L [m], W20 [m/s], severity).
    """
    fields: dict[str, Any] = {}
    if model == "fixed":
        for key, strict in (("sigma_m_s", False), ("length_m", True)):
            if key not in doc:
                raise PresetError(f"{path}: model 'fixed' needs key {key!r}")
            fields[key] = _triple(path, key, doc[key], strict)
        if "surface_layer" in doc:
            if not isinstance(doc["surface_layer"], bool):
                raise _fail(path, "surface_layer", "true or false", doc["surface_layer"])
            fields["surface_layer"] = doc["surface_layer"]
    if "severity" in doc:
        sev = doc["severity"]
        try:
            probability_of_exceedance(sev)
        except ValueError:
            raise _fail(path, "severity", "light, moderate, severe or a tabulated probability of "
                        "exceedance (0.1, 0.02, 0.01, 0.001, 1e-4, 1e-5, 1e-6)", sev) from None
        fields["severity"] = sev.strip().lower() if isinstance(sev, str) else float(sev)
    if model == "mil-medium-high-altitude" and "severity" not in fields:
        raise PresetError(f"{path}: model 'mil-medium-high-altitude' needs key 'severity'")
    if model == "mil-low-altitude":
        given = [k for k in ("wind_speed_20ft_kt", "wind_speed_20ft_m_s") if k in doc]
        if len(given) != 1:
            raise PresetError(f"{path}: model 'mil-low-altitude' needs exactly one of "
                              f"'wind_speed_20ft_kt', 'wind_speed_20ft_m_s'; got {given or 'none'}")
        w20 = _number(path, given[0], doc[given[0]], 0.0, strict=False)
        fields["wind_speed_20ft_m_s"] = w20 * KT_M_S if given[0].endswith("_kt") else w20
    return fields
