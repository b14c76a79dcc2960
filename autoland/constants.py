"""Physical constants shared by the whole package (SI units).

Each is defined here once and imported where it is used; its source is in
``docs/references.md``, "Physical constants".
"""

from __future__ import annotations

#: Standard acceleration of gravity g₀ [m/s²] (exact by definition: 3rd CGPM, 1901).
G0 = 9.80665
