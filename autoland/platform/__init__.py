"""The cone-centring landing platform: four hollow cones that slide a landed vehicle home.

:mod:`autoland.platform.capture` holds the capture model (which touchdowns slide home) and the
tolerance curve of maximum heading error against position error.
"""

from autoland.platform.capture import (
    SEED_PLATFORM,
    SEED_TABLE_I,
    ConePlatform,
    tolerance_curve,
)

__all__ = ["SEED_PLATFORM", "SEED_TABLE_I", "ConePlatform", "tolerance_curve"]
