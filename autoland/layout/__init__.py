"""Beacon-layout design: how well a layout lets the aircraft know its pose along the
approach, in a given visibility, and better layouts.

Stable API::

    from autoland.layout import evaluate, coverage_map, optimize, load_areas
    ev = evaluate("paper-3", camera="swir-640", atmosphere=2000.0)   # LayoutEvaluation
    ev.table(); ev.gate_bounds(); ev.flags(); ev.write("out/")
    cmap = coverage_map("paper-3", "vertical", atmosphere=2000.0)
    res = optimize(3, load_areas("layout-areas/uav-strip.toml"), atmosphere=2000.0,
                   initial=load_constellation("paper-3"))
    res.write_toml("beacons/optimised-3.toml")

The bounds are the Cramér–Rao bounds of the pose solver's measurement model with each
beacon's pixel noise from the photomatrix's SNR; see ``docs/layout.md``.
"""

from autoland.layout.area import AllowedAreas, AreaError, Box, PowerBudget, load_areas
from autoland.layout.bounds import (
    QUANTITIES,
    Gate,
    PathBounds,
    bounds_along,
    distance_gates,
    height_gates,
    pixel_jacobian,
    quantity_rows,
)
from autoland.layout.compare import compare_table, write_comparison
from autoland.layout.coverage import CoverageMap, coverage_map
from autoland.layout.evaluate import LayoutEvaluation, evaluate
from autoland.layout.geometry import (
    DangerCylinder,
    LayoutShape,
    danger_cylinder,
    layout_shape,
    p3p_margin,
)
from autoland.layout.noise import BeaconVisibility, PixelNoise, beacon_visibility
from autoland.layout.optimize import (
    Objective,
    OptimizationResult,
    SearchBudget,
    SearchProgress,
    acquisition_failures,
    design_family,
    optimize,
)
from autoland.layout.path import (
    ApproachPath,
    Corridor,
    GlideGeometry,
    PathError,
    PathFile,
    approach_family,
    default_distances,
    glide_geometry,
    glide_path,
    load_path,
    relative_path,
)

__all__ = [
    "QUANTITIES", "AllowedAreas", "ApproachPath", "AreaError", "BeaconVisibility", "Box",
    "Corridor", "CoverageMap", "DangerCylinder", "Gate", "GlideGeometry", "LayoutEvaluation",
    "LayoutShape", "Objective", "OptimizationResult", "PathBounds", "PathError", "PathFile",
    "PixelNoise", "PowerBudget", "SearchBudget", "SearchProgress", "acquisition_failures",
    "approach_family",
    "beacon_visibility",
    "bounds_along", "compare_table", "coverage_map", "danger_cylinder", "default_distances",
    "design_family", "distance_gates", "evaluate", "glide_geometry", "glide_path",
    "height_gates", "layout_shape", "load_areas", "load_path", "optimize", "p3p_margin",
    "pixel_jacobian", "quantity_rows", "relative_path", "write_comparison",
]
