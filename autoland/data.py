"""Locate the project's data folders (aircraft/, beacons/, turbulence/, campaigns/).

They sit at the repository top level in a source checkout or editable install, and inside the
package under ``autoland/_data`` in a wheel. Either way the result does not depend on the
current working directory.
"""

from __future__ import annotations

from pathlib import Path

DATA_FOLDERS = ("aircraft", "beacons", "turbulence", "campaigns")

_PACKAGE_DIR = Path(__file__).resolve().parent


def data_dir(name: str) -> Path:
    """Return the directory of one data folder.

    Parameters
    ----------
    name : str
        One of ``DATA_FOLDERS``.

    Raises
    ------
    ValueError
        If ``name`` is not a known data folder.
    FileNotFoundError
        If the folder is found neither in the wheel layout nor in the source layout.
    """
    if name not in DATA_FOLDERS:
        raise ValueError(f"unknown data folder {name!r}; expected one of {', '.join(DATA_FOLDERS)}")
    for candidate in (_PACKAGE_DIR / "_data" / name, _PACKAGE_DIR.parent / name):
        if candidate.is_dir():
            return candidate
    raise FileNotFoundError(f"data folder {name!r} not found beside the autoland package")


def preset_names(folder: str, suffix: str = ".toml") -> list[str]:
    """Names (file stems) of the presets in a data folder, sorted.

    Parameters
    ----------
    folder : str
        Data folder name (``aircraft``, ``beacons``, ``turbulence``, ``campaigns``).
    suffix : str
        File suffix of the presets.
    """
    return sorted(p.stem for p in data_dir(folder).glob(f"*{suffix}"))


def resolve_preset(folder: str, name_or_path: str | Path, suffix: str = ".toml") -> Path:
    """Resolve a preset given by name (``paper``) or by a path to a file.

    Parameters
    ----------
    folder : str
        Data folder name (``aircraft``, ``beacons``, ``turbulence``, ``campaigns``).
    name_or_path : str or pathlib.Path
        Preset name (file stem in the folder) or a path to a file.
    suffix : str
        File suffix of the presets.

    Raises
    ------
    FileNotFoundError
        With a message listing the presets that exist.
    """
    path = Path(name_or_path)
    if path.suffix == suffix and path.is_file():
        return path
    candidate = data_dir(folder) / f"{name_or_path}{suffix}"
    if candidate.is_file():
        return candidate
    names = ", ".join(preset_names(folder, suffix)) or "(none)"
    raise FileNotFoundError(f"no {folder} preset or file {str(name_or_path)!r}; known: {names}")
