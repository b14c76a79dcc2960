"""Reading the layout library's TOML inputs (allowed areas, relative paths) with errors that
name the file."""

from __future__ import annotations

import tomllib
from pathlib import Path
from typing import Any


def read_toml(path: Path, error: type[ValueError], allowed_keys: set[str]) -> dict[str, Any]:
    """The document at ``path``; ``error`` (naming the file) when it cannot be read, is not
    TOML, or has a top-level key outside ``allowed_keys``."""
    try:
        raw = tomllib.loads(path.read_text())
    except OSError as exc:
        raise error(f"{path}: cannot read: {exc}") from exc
    except tomllib.TOMLDecodeError as exc:
        raise error(f"{path}: not valid TOML: {exc}") from exc
    unknown = sorted(set(raw) - allowed_keys)
    if unknown:
        raise error(f"{path}: key {unknown[0]!r}: expected one of {sorted(allowed_keys)}")
    return raw
