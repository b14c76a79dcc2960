"""Find better layouts: scipy's differential evolution over the allowed areas, then a local
polish, minimising the worst-case bound along the approach family at a design visibility.

Variables per beacon: which allowed area (an integer, when there are several), the position
inside it (fractions of its X and Z ranges), the mast height, and a power weight (the budget
is shared in proportion to the weights, each beacon clipped to the per-emitter limits).

Objective: the worst, over the family of approaches and all their poses, of the one-sigma
CRLB of the chosen quantities (ΔY and ΔZ by default) [m]. A layout that leaves the camera
with fewer than three beacons somewhere (field of view, behind, below the detection
threshold), whose bound is infinite (collinear), or that images two beacons closer than the
merging distance is penalised: ``blind_penalty_m`` × (1 + the fraction of such poses), so that
the search is pulled toward feasible layouts. If the search finds nothing better than the
given initial layout, the initial layout is returned.

Global search: :func:`scipy.optimize.differential_evolution` (Latin-hypercube start,
``best1bin``, immediate updating, integer area choice through ``integrality``). Local polish:
Nelder–Mead (adaptive, bounded) on the continuous variables with the areas of the best member
fixed: the objective is a maximum over poses, so its optimum sits on a kink where a gradient
or coordinate-wise (Powell) polish stalls -- measured: Powell found nothing in 200-400
evaluations from the search's best, Nelder-Mead took 0.645 m to 0.557 m in 1000.

The bounds are computed on the design family (24 poses per path by default); a beacon could
leave the field of view between those poses, so every candidate is also checked geometrically
(field of view and image separation, no radiometry) on the family resampled at 200 poses per
path (:func:`geometric_violations`) -- measured: without it, the best layout of a 12-pose
search was blind at 0.6 % of the poses of a 24-pose one, and a 24-pose optimum at 1.2 % of the
48-pose family's (in the crab just above the decrab height).
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from autoland import frames
from autoland.constellation import Beacon, Constellation
from autoland.layout.area import AllowedAreas
from autoland.layout.bounds import MIN_SEPARATION_PX, QUANTITIES, _as_atmosphere, _min_separation
from autoland.layout.evaluate import LayoutEvaluation, evaluate
from autoland.layout.noise import PixelNoise, beacon_visibility
from autoland.layout.path import ApproachPath, approach_family, default_distances
from autoland.pose import solve_batch
from autoland.pose.solver import OK, RESIDUAL, residual_gate
from autoland.sensor.atmosphere import AtmosphereOptics
from autoland.sensor.camera import Camera, camera_preset


@dataclass(frozen=True)
class Objective:
    """What the optimiser minimises.

    Parameters
    ----------
    quantities : tuple of str
        Bounds whose worst case counts (of :data:`autoland.layout.evaluate.QUANTITIES`); they
        must share a unit (metres for range/dy/dz, radians for the angles).
    min_separation_px : float
        Smallest image distance allowed between two visible beacons [px].
    blind_penalty_m : float
        Penalty scale for infeasible layouts [m].
    """

    quantities: tuple[str, ...] = ("dy", "dz")
    min_separation_px: float = MIN_SEPARATION_PX
    blind_penalty_m: float = 1e3

    def __post_init__(self) -> None:
        bad = [q for q in self.quantities if q not in QUANTITIES]
        if bad or not self.quantities:
            raise ValueError(f"quantities {self.quantities}: expected some of {QUANTITIES}")
        kinds = {QUANTITIES.index(q) < 3 for q in self.quantities}
        if len(kinds) > 1:
            raise ValueError("quantities: mix of lengths and angles")

    def __call__(self, ev: LayoutEvaluation, geometric_bad: float = 0.0) -> float:
        """The objective of an evaluation [m or rad].

        ``geometric_bad`` is the fraction of the poses of a denser geometric check
        (:func:`geometric_violations`) that fail; any makes the layout infeasible.
        """
        idx = [QUANTITIES.index(q) for q in self.quantities]
        allv = np.concatenate([pb.sigma[:, idx] for pb in ev.paths])
        sep = np.concatenate([pb.min_separation_px for pb in ev.paths])
        bad = ~np.all(np.isfinite(allv), axis=1) | (sep < self.min_separation_px)
        if bad.any() or geometric_bad > 0:
            return float(self.blind_penalty_m * (1.0 + max(bad.mean(), geometric_bad)))
        return float(np.max(allv))


def geometric_violations(constellation: Constellation, paths: Sequence[ApproachPath],
                         camera: Camera, mount: frames.CameraMount, edge_margin_px: float,
                         min_separation_px: float) -> float:
    """Fraction of the poses of ``paths`` at which fewer than three beacons are in the field of
    view, or two images merge -- geometry only (no radiometry), so it is cheap on a dense
    family and catches a beacon that leaves the view between the poses of the (sparser)
    family the bounds are computed on.

    Parameters
    ----------
    constellation : Constellation
        The layout.
    paths : sequence of ApproachPath
        The (dense) approach family.
    camera : Camera
        The camera.
    mount : frames.CameraMount
        Camera position on the body [m] and its attitude [rad].
    edge_margin_px : float
        Margin inside the image edge a beacon must keep [px].
    min_separation_px : float
        Image distance below which two beacons merge [px].
    """

    geometric = PixelNoise(fixed_px=1.0, edge_margin_px=edge_margin_px)
    bad, total = 0, 0
    for p in paths:
        vis = beacon_visibility(constellation, camera, p.camera_params(mount),
                                AtmosphereOptics(), geometric, mount=mount)
        fail = (vis.visible.sum(axis=1) < 3) | (_min_separation(vis) < min_separation_px)
        bad += int(fail.sum())
        total += len(fail)
    return bad / max(total, 1)


# Floor of the pixel noise the acquisition check's residual test assumes [px]: the vision
# loop's (``autoland.sim.vision.VisionConfig.noise_floor_px``).
ACQUISITION_NOISE_FLOOR_PX = 0.005


def acquisition_failures(ev: LayoutEvaluation, camera: Camera,
                         noise_floor_px: float = ACQUISITION_NOISE_FLOOR_PX) -> float:
    """Fraction of the poses of an evaluation at which the project's pose solver, started
    from its image-only zero approximation (:mod:`autoland.pose.zero`, no prior) with one
    Newton step, does not return a valid fix from the noise-free images of the visible
    beacons.

    The residual test is the solver's (Σ (r/σ)² against its χ² gate) with σ as the vision
    loop sets it: the largest centroid noise of the visible beacons at that pose, floored at
    ``noise_floor_px``. With three beacons the system is square, so at convergence the residual
    is zero whatever the noise: what is left after the step is the zero approximation's
    non-convergence, which this measures.

    Why: the bound assumes an estimator that reaches it; the loop's solver acquires (and
    re-acquires after a loss) from the zero approximation, whose equal-range assumption needs
    a beacon pair seen nearly square-on. A layout whose pairs are all oblique (measured: a near
    pair 18 m apart along the runway, 1/cos α = 1.15) gets a zero approximation 14 % off in
    range, one step does not converge, the residual test refuses every fix and the aircraft
    never acquires -- however good its bound. Poses with fewer than three visible beacons are
    left to the bound (it is infinite there).

    Parameters
    ----------
    ev : LayoutEvaluation
        Evaluation of the layout on the approach family to check (its poses, visible beacons,
        ideal image positions and centroid noise are used).
    camera : Camera
        The camera of the evaluation (its intrinsic matrix).
    noise_floor_px : float
        Floor of the residual test's pixel noise [px].

    Returns
    -------
    float
        Fraction of the poses with three or more visible beacons that fail [-].
    """
    k = camera.camera_matrix()
    bad, total = 0, 0
    for pb in ev.paths:
        vis = pb.visibility.visible
        uv = pb.visibility.uv_px
        for mask in np.unique(vis, axis=0):
            n = int(mask.sum())
            if n < 3:
                continue
            rows = np.flatnonzero(np.all(vis == mask, axis=1))
            fix = solve_batch(uv[rows][:, mask], ev.constellation.positions_m[mask], k,
                              noise_px=1.0)
            sigma = np.maximum(noise_floor_px, pb.visibility.noise_px[rows][:, mask].max(axis=1))
            gate = residual_gate(n)
            ok = ((fix.reason == OK) | (fix.reason == RESIDUAL)) & (fix.chi2 / sigma**2 <= gate)
            bad += int((~ok).sum())
            total += len(rows)
    return bad / max(total, 1)


@dataclass(frozen=True)
class SearchBudget:
    """How hard to search.

    Parameters
    ----------
    maxiter : int
        Differential-evolution generations.
    popsize : int
        Population size multiplier (members = popsize × variables).
    polish_evaluations : int
        Objective evaluations of the local polish (0: none).
    seed : int
        Seed of the search's numpy Generator.
    tol : float
        Differential evolution's relative convergence tolerance.
    strategy : str
        Differential-evolution strategy (scipy's names: ``best1bin``, ``rand1bin``, ...).
    recombination : float
        Crossover probability [-].
    seed_initial : bool
        Put the initial layout into the first population (when it fits the areas). Off by
        default: it holds ``best1bin`` in the initial layout's basin (measured on the
        uav-strip areas: a seeded run ended at 0.79 m where unseeded ones went below
        0.65 m). Either way the initial layout is returned if nothing better was found.
    """

    maxiter: int = 30
    popsize: int = 8
    polish_evaluations: int = 300
    seed: int = 0
    tol: float = 1e-3
    strategy: str = "best1bin"
    recombination: float = 0.7
    seed_initial: bool = False


@dataclass(frozen=True)
class SearchProgress:
    """One step of :func:`optimize`, as it passes them to its ``progress``.

    Parameters
    ----------
    stage : {"initial", "generation", "polish", "kept initial"}
        The initial layout evaluated, a generation of the global search done, the local
        polish done, or the initial layout kept because nothing better was found.
    best : float
        Objective of the best layout so far (of the initial layout at "initial") [m].
    evaluations : int
        Objective evaluations so far.
    generation, generations : int
        The generation done and the generations of the search (``generation`` 0 outside the
        "generation" stage).
    layout : str
        Name of the initial layout ('' when there is none).
    fits : {"", "does not fit the areas", "seeds the search", "fits the areas"}
        At "initial": how the initial layout stands to the allowed areas.
    """

    stage: str
    best: float
    evaluations: int
    generation: int = 0
    generations: int = 0
    layout: str = ""
    fits: str = ""


@dataclass(eq=False)
class OptimizationResult:
    """The best layout found and how it was found.

    Attributes
    ----------
    constellation : Constellation
    objective : float
        Its objective [m or rad].
    evaluation : LayoutEvaluation
        Its evaluation on the design family.
    initial : Constellation or None
    initial_objective : float or None
    initial_evaluation : LayoutEvaluation or None
    history : list of float
        Best objective after each generation, then after the polish.
    evaluations : int
        Objective evaluations spent.
    settings : dict
        What was searched (for the written file's header).
    """

    constellation: Constellation
    objective: float
    evaluation: LayoutEvaluation
    initial: Constellation | None
    initial_objective: float | None
    initial_evaluation: LayoutEvaluation | None
    history: list[float]
    evaluations: int
    settings: dict = field(default_factory=dict)

    @property
    def improvement(self) -> float:
        """Initial objective / optimised objective [-] (NaN without an initial layout)."""
        if self.initial_objective is None or not self.objective > 0:
            return math.nan
        return float(self.initial_objective / self.objective)

    def write_toml(self, path: str | Path, header: Sequence[str] = ()) -> Path:
        """Write the layout as a constellation TOML (loadable by ``load_constellation``),
        with ``header`` lines and the search figures as leading comments.

        Parameters
        ----------
        path : str or pathlib.Path
            The ``.toml`` file to write.
        header : sequence of str
            Comment lines written first.
        """
        out = Path(path)
        lines = [f"# {h}" if h else "#" for h in header]
        unit = "m" if QUANTITIES.index(self.settings.get("quantities", ("dy",))[0]) < 3 \
            else "rad"
        lines += [
            f"# Objective: worst-case CRLB of {', '.join(self.settings.get('quantities', ()))} "
            f"over {self.settings.get('paths', '?')} approach paths, "
            f"{self.settings.get('atmosphere', '')}.",
        ]
        if self.initial_objective is not None:
            lines.append(f"# Initial layout {self.initial.name}: {self.initial_objective:.4g} "
                         f"{unit}; this layout: {self.objective:.4g} {unit} (improvement "
                         f"{self.improvement:.2f}x).")
        else:
            lines.append(f"# This layout: {self.objective:.4g} {unit}.")
        lines.append(f"# Search: {self.evaluations} evaluations, "
                     f"{self.settings.get('search', '')}; acquisition check "
                     f"{self.settings.get('acquisition check', 'off')}.")
        c = self.constellation
        lines += ["", f"name = {_toml(c.name)}", f"description = {_toml(c.description)}",
                  f"frame = {_toml(c.frame)}"]
        for b in c.beacons:
            lines += ["", "[[beacon]]", f"id = {_toml(b.id)}",
                      f"position_m = {_toml([round(float(v), 3) for v in b.position_m])}"]
            lines += [f"{k} = {_toml(v)}" for k, v in b.properties.items()]
        out.parent.mkdir(parents=True, exist_ok=True)
        out.write_text("\n".join(lines) + "\n")
        return out


def _toml(value) -> str:
    """A TOML literal for the simple values a constellation holds."""
    if isinstance(value, str):
        return '"' + value.replace("\\", "\\\\").replace('"', '\\"') + '"'
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, int):
        return str(value)
    if isinstance(value, float):
        return repr(value)
    if isinstance(value, (list, tuple)):
        return "[" + ", ".join(_toml(v) for v in value) + "]"
    raise TypeError(f"cannot write {value!r} to TOML")


class _Encoding:
    """Map between the search vector and a constellation."""

    def __init__(self, n: int, areas: AllowedAreas, name: str, description: str):
        self.n = n
        self.areas = areas
        self.name = name
        self.description = description
        self.multi = len(areas.boxes) > 1
        self.per = 5 if self.multi else 4
        bounds, integer = [], []
        for _ in range(n):
            if self.multi:
                bounds.append((0, len(areas.boxes) - 1))
                integer.append(True)
            bounds += [(0.0, 1.0), (0.0, 1.0), (0.0, 1.0), (0.1, 1.0)]
            integer += [False] * 4
        self.bounds = bounds
        self.integrality = np.array(integer)

    def decode(self, x) -> Constellation:
        x = np.asarray(x, dtype=float)
        pos, weights = [], []
        for i in range(self.n):
            v = x[i * self.per:(i + 1) * self.per]
            box = self.areas.boxes[int(round(v[0]))] if self.multi else self.areas.boxes[0]
            u, w, hf, pw = v[-4:]
            h = box.height_m[0] + hf * (box.height_m[1] - box.height_m[0])
            pos.append(box.point(u, w, h))
            weights.append(pw)
        powers = self.areas.power.split(weights)
        beacons = []
        for i in range(self.n):
            props = {"power_w": round(float(powers[i]), 3), **{
                k: v for k, v in self.areas.beacon_template.items() if k != "power_w"}}
            beacons.append(Beacon(f"M{i + 1}", pos[i], props))
        return Constellation(self.name, tuple(beacons), self.description, self.areas.frame)

    def encode(self, const: Constellation) -> np.ndarray | None:
        """The search vector of a layout that fits the areas (None if it does not)."""
        if len(const) != self.n:
            return None
        x = []
        powers = np.array([float(b.properties.get("power_w", 1.0)) for b in const.beacons])
        weights = np.clip(powers / max(powers.max(), 1e-12), 0.1, 1.0)
        for b, wgt in zip(const.beacons, weights, strict=True):
            k = next((k for k, box in enumerate(self.areas.boxes) if box.contains(b.position_m)),
                     None)
            if k is None:
                return None
            box = self.areas.boxes[k]
            px, py, pz = b.position_m

            def frac(v, lo_hi):
                lo, hi = lo_hi
                return 0.0 if hi == lo else (v - lo) / (hi - lo)

            v = [frac(px, box.x_m), frac(pz, box.z_m), frac(py, box.height_m), float(wgt)]
            x += ([k] if self.multi else []) + v
        return np.array(x, dtype=float)


def design_family(start_m: float = 2000.0, points: int = 24, **kwargs) -> list[ApproachPath]:
    """The approach family the optimiser uses by default: the ``autoland-uav`` family with
    ``points`` poses per path from ``start_m`` to touchdown.

    Parameters
    ----------
    start_m : float
        Distance to go of the first pose [m].
    points : int
        Poses per path [-].
    **kwargs
        Passed to :func:`autoland.layout.path.approach_family` (``corridor``, ``geometry``).
    """
    return approach_family(distances_m=default_distances(start_m, points), **kwargs)


def optimize(
    n_beacons: int,
    areas: AllowedAreas,
    *,
    atmosphere: AtmosphereOptics | float = 2000.0,
    camera: Camera | str = "swir-640",
    mount: frames.CameraMount | None = None,
    approach: Sequence[ApproachPath] | None = None,
    noise: PixelNoise | None = None,
    objective: Objective | None = None,
    budget: SearchBudget | None = None,
    initial: Constellation | None = None,
    name: str | None = None,
    description: str = "",
    progress: Callable[[SearchProgress], None] | None = None,
    dense_check: Sequence[ApproachPath] | None = None,
    acquisition_check: bool = True,
) -> OptimizationResult:
    """Search beacon positions, mast heights and power shares for the smallest worst-case
    bound.

    Parameters
    ----------
    n_beacons : int
        Beacon count (≥ 3).
    areas : AllowedAreas
        Where they may go and the power budget (:func:`autoland.layout.area.load_areas`).
    atmosphere : AtmosphereOptics or float
        Design atmosphere, or a design visibility [m].
    camera, mount, noise
        As for :func:`autoland.layout.evaluate`.
    approach : sequence of ApproachPath, optional
        Design family; :func:`design_family` by default.
    objective : Objective, optional
    budget : SearchBudget, optional
    initial : Constellation, optional
        Reference layout: its objective is reported, and it seeds the search if it fits the
        areas.
    name, description : str
        Of the layout written.
    progress : callable, optional
        Receives a :class:`SearchProgress` for the initial layout, each generation, the
        polish and the end.
    dense_check : sequence of ApproachPath, optional
        Paths for the geometric field-of-view and merging check
        (:func:`geometric_violations`); by default the design family resampled at 200 poses
        per path.
    acquisition_check : bool
        Also require the solver to acquire from its zero approximation, noise-free, at every
        pose of the design family with three or more beacons in view
        (:func:`acquisition_failures`); a layout failing anywhere is infeasible. On by default.
    camera : Camera or str
        The camera, or a preset name (``swir-640``).
    mount : frames.CameraMount, optional
        Camera mount; the default airframe's when omitted.
    noise : PixelNoise, optional
        How image-centre noise is derived (photomatrix SNR by default).

    Returns
    -------
    OptimizationResult
    """
    from scipy.optimize import differential_evolution, minimize

    if n_beacons < 3:
        raise ValueError("n_beacons: the pose needs at least 3")
    obj = objective or Objective()
    bud = budget or SearchBudget()
    fam = list(approach) if approach is not None else design_family()
    for p in fam:
        if p.frame != areas.frame:
            raise ValueError(f"path {p.name!r} is in frame {p.frame!r}, the areas in "
                             f"{areas.frame!r}")
    atm = _as_atmosphere(atmosphere)
    cam = camera_preset(camera) if isinstance(camera, str) else camera
    nz = noise or PixelNoise()
    enc = _Encoding(n_beacons, areas, name or f"optimised-{n_beacons}", description)
    say = progress or (lambda step: None)
    count = [0]
    dense = list(dense_check) if dense_check is not None else _densified(fam)

    def run(const: Constellation) -> LayoutEvaluation:
        return evaluate(const, cam, mount, fam, atm, nz)

    def score(const: Constellation, ev: LayoutEvaluation) -> float:
        mnt = ev.mount
        geo = geometric_violations(const, dense, cam, mnt, nz.edge_margin_px,
                                   obj.min_separation_px)
        value = obj(ev, geo)
        if acquisition_check and value < obj.blind_penalty_m:
            acq = acquisition_failures(ev, cam)
            if acq > 0:
                value = obj(ev, acq)
        return value

    def f(x) -> float:
        count[0] += 1
        const = enc.decode(x)
        return score(const, run(const))

    init_obj = init_ev = None
    x0 = None
    if initial is not None:
        init_ev = run(initial)
        init_obj = score(initial, init_ev)
        x0 = enc.encode(initial)
        fits = ("does not fit the areas" if x0 is None else
                "seeds the search" if bud.seed_initial else "fits the areas")
        say(SearchProgress("initial", init_obj, count[0], generations=bud.maxiter,
                           layout=initial.name, fits=fits))
    history: list[float] = []
    rng = np.random.default_rng(bud.seed)

    def callback(intermediate_result) -> None:
        history.append(float(intermediate_result.fun))
        say(SearchProgress("generation", float(intermediate_result.fun), count[0],
                           generation=len(history), generations=bud.maxiter))

    res = differential_evolution(
        f, enc.bounds, maxiter=bud.maxiter, popsize=bud.popsize, tol=bud.tol, rng=rng,
        callback=callback, polish=False, init="latinhypercube", updating="immediate",
        strategy=bud.strategy, recombination=bud.recombination,
        x0=x0 if bud.seed_initial else None,
        integrality=enc.integrality if enc.multi else None,
    )
    best_x, best_f = np.asarray(res.x, dtype=float), float(res.fun)
    if bud.polish_evaluations > 0:
        cont = ~enc.integrality
        fixed = best_x.copy()

        def g(y) -> float:
            z = fixed.copy()
            z[cont] = y
            return f(z)

        bounds = [b for b, c in zip(enc.bounds, cont, strict=True) if c]
        pol = minimize(g, best_x[cont], method="Nelder-Mead", bounds=bounds,
                       options={"maxfev": bud.polish_evaluations, "xatol": 1e-4,
                                "fatol": 1e-5, "adaptive": True})
        if float(pol.fun) < best_f:
            best_x = fixed.copy()
            best_x[cont] = pol.x
            best_f = float(pol.fun)
        history.append(best_f)
        say(SearchProgress("polish", best_f, count[0], generations=bud.maxiter))
    best = enc.decode(best_x)
    ev = run(best)
    best_f = score(best, ev)
    if init_obj is not None and init_obj <= best_f:
        say(SearchProgress("kept initial", init_obj, count[0], generations=bud.maxiter,
                           layout=initial.name))
        best, ev, best_f = initial, init_ev, init_obj
    settings = {
        "quantities": obj.quantities, "paths": len(fam), "atmosphere": atm.describe(),
        "acquisition check": "on" if acquisition_check else "off",
        "search": (f"differential evolution {bud.maxiter} generations x popsize "
                   f"{bud.popsize} ({bud.strategy}), seed {bud.seed}"
                   f"{', initial layout in the first population' if bud.seed_initial else ''}, "
                   f"Nelder-Mead polish {bud.polish_evaluations} evaluations"),
    }
    return OptimizationResult(best, best_f, ev, initial, init_obj, init_ev, history,
                              count[0], settings)


def _densified(family: Sequence[ApproachPath], poses: int = 200) -> list[ApproachPath]:
    """The family's paths at ``poses`` distances each (:meth:`ApproachPath.resampled`: rebuilt
    from the glide-path geometry, so a crab held down to the decrab height is not smoothed
    away by interpolating between sparse poses)."""
    return [p.resampled(poses) for p in family]
