"""Layout optimiser: allowed areas, the search with a tiny budget, the written TOML, and the
shipped optimised layout against the paper's three beacons.

Each test seeds its own search (SearchBudget.seed). Tolerances say where they come from.
"""

import math
import re
from pathlib import Path

import numpy as np
import pytest

from autoland.constellation import load_constellation
from autoland.layout import (
    AreaError,
    Corridor,
    Objective,
    SearchBudget,
    acquisition_failures,
    approach_family,
    default_distances,
    design_family,
    evaluate,
    load_areas,
    optimize,
)
from autoland.layout.cli import search_progress_line

ROOT = Path(__file__).resolve().parents[1]
AREAS = ROOT / "layout-areas" / "uav-strip.toml"


def test_area_file_loads_and_keeps_off_the_runway(tmp_path):
    areas = load_areas(AREAS)
    assert len(areas.boxes) == 3 and areas.power.total_w == pytest.approx(6.0)
    for p in load_constellation("paper-3").positions_m:
        assert areas.contains(p) and not areas.on_runway(p)
    bad = tmp_path / "bad.toml"
    bad.write_text(AREAS.read_text().replace("z_m = [-60.0, -17.0]", "z_m = [-60.0, -10.0]"))
    with pytest.raises(AreaError, match=r"bad\.toml.*area\[0\].*clear of the paved runway"):
        load_areas(bad)
    bad.write_text(AREAS.read_text().replace("total_w = 6.0", "total = 6.0"))
    with pytest.raises(AreaError, match=r"bad\.toml.*power\.total"):
        load_areas(bad)


@pytest.mark.slow
def test_tiny_search_improves_paper_3_and_writes_a_loadable_layout(tmp_path):
    """A tiny budget (a few hundred evaluations on a 12-pose family): the search starts from
    paper-3 and must already beat it; the written file loads and re-evaluates to the same
    objective; every beacon is inside the allowed areas, off the runway, within the budget."""
    areas = load_areas(AREAS)
    family = approach_family(distances_m=default_distances(2000.0, 12))
    paper = load_constellation("paper-3")
    lines = []
    # The acquisition check (tested on its own below) is off here: random members of so small
    # a population rarely pass it, and with it on this budget only polishes paper-3 (1.7 %,
    # seeds 3-5 alike), which would not exercise the search.
    res = optimize(3, areas, atmosphere=2000.0, approach=family, initial=paper,
                   budget=SearchBudget(maxiter=2, popsize=2, polish_evaluations=40, seed=3,
                                       seed_initial=True),
                   progress=lines.append, acquisition_check=False)
    assert res.initial_objective == pytest.approx(Objective()(evaluate(
        paper, approach=family, atmosphere=2000.0)), rel=1e-12)
    # Seeded with paper-3 the search can only keep or improve it; 130 evaluations (two
    # generations and a 40-step Nelder–Mead polish) gave 8.5 % (seeds 3, 4) and 17 % (seed 5).
    assert res.improvement > 1.03
    assert [step.stage for step in lines] == ["initial", "generation", "generation", "polish"]
    assert lines[0].layout == "paper-3" and lines[0].best == res.initial_objective
    assert lines[-1].best == res.history[-1] and lines[-1].evaluations == res.evaluations
    assert search_progress_line(lines[0]).startswith("initial layout paper-3: objective ")
    assert search_progress_line(lines[1]).startswith("generation 1/2: best ")
    out = res.write_toml(tmp_path / "opt.toml", ["test layout"])
    loaded = load_constellation(out)
    assert loaded.ids == ["M1", "M2", "M3"] and loaded.frame == "runway"
    for b in loaded.beacons:
        assert areas.contains(b.position_m) and not areas.on_runway(b.position_m)
        assert b.properties["wavelength_m"] == pytest.approx(1.55e-6)
    powers = np.array([b.properties["power_w"] for b in loaded.beacons])
    # Shares of the 6 W budget, rounded to the mW in the file.
    assert powers.sum() == pytest.approx(areas.power.total_w, abs=2e-3)
    assert np.all(powers <= areas.power.max_per_beacon_w)
    # Positions are written to the mm: the objective moves by far less than the 2 % margin.
    again = Objective()(evaluate(loaded, approach=family, atmosphere=2000.0))
    assert again == pytest.approx(res.objective, rel=1e-3)
    text = out.read_text()
    assert text.startswith("# test layout") and "improvement" in text


def test_objective_penalises_blind_and_merging_layouts():
    family = approach_family(distances_m=default_distances(2000.0, 8))
    obj = Objective()
    good = obj(evaluate("paper-3", approach=family, atmosphere=2000.0))
    assert good < 10.0
    # 2 km visibility is too hazy for paper-3 from 4 km: blind at the start, penalised.
    far = approach_family(distances_m=default_distances(4000.0, 8))
    assert obj(evaluate("paper-3", approach=far, atmosphere=2000.0)) > obj.blind_penalty_m
    with pytest.raises(ValueError, match="quantities"):
        Objective(quantities=("dy", "roll"))


def _half_unit_4g(text: str) -> float:
    """Half a unit in the last digit of a number printed with ``{:.4g}`` [same unit]."""
    return 0.5 * 10.0 ** (math.floor(math.log10(abs(float(text)))) - 3)


def _measured_against_header(path, family, design_v):
    """Evaluate a shipped layout and paper-3 on ``family`` at visibility ``design_v`` and
    check the objectives the file's header records, to their printed precision.

    The header is the record of what the layout was designed to achieve; the computation is
    deterministic (noise-free CRLB), so the only admissible difference is the rounding of the
    4-significant-digit print. A model change that moves either value makes this fail: the
    layout is then due for re-optimising (command in its header). Returns (measured factor,
    the layout's evaluation).
    """
    m = re.search(r"paper-3: ([0-9.]+) m; this layout: ([0-9.]+) m", path.read_text())
    obj = Objective()
    ev_opt = evaluate(load_constellation(path), approach=family, atmosphere=design_v)
    ev_paper = evaluate("paper-3", approach=family, atmosphere=design_v)
    for printed, measured in ((m.group(1), obj(ev_paper)), (m.group(2), obj(ev_opt))):
        assert abs(measured - float(printed)) <= _half_unit_4g(printed) * (1 + 1e-9), \
            (path.name, printed, measured)
    return obj(ev_paper) / obj(ev_opt), ev_opt


@pytest.mark.skipif(not (ROOT / "beacons" / "optimised-3.toml").is_file(),
                    reason="optimised layout not generated")
def test_shipped_optimised_layout_beats_paper_3_by_the_documented_factor():
    """beacons/optimised-3.toml against paper-3 on the design family at the design visibility:
    the improvement stated in its header (measured when it was written) holds."""
    path = ROOT / "beacons" / "optimised-3.toml"
    design_v = float(re.search(r"V=([0-9.]+) m", path.read_text()).group(1))
    factor, ev_opt = _measured_against_header(path, design_family(), design_v)
    # Its purpose, independent of the header: a clearly lower worst-case bound than paper-3
    # (floor 1.5x; docs/layout.md reports 1.95x).
    assert factor > 1.5
    assert not any(ev_opt.flags().values())
    # The layout stays usable: on the full 48-pose family too, and it is better at every gate
    # in ΔY and ΔZ above 15 m.
    full = approach_family()
    opt_full = evaluate(load_constellation(path), approach=full, atmosphere=design_v)
    paper_full = evaluate("paper-3", approach=full, atmosphere=design_v)
    assert not opt_full.flags()["blind"]
    for gate in ("100 m", "30 m"):
        for q in ("dy", "dz"):
            assert opt_full.gate_bounds()[gate][q] < paper_full.gate_bounds()[gate][q]


GUST = ROOT / "beacons" / "optimised-3-gust.toml"


def _three(tmp_path, name, positions_m, powers_w):
    """A three-beacon runway layout with paper-3's radiometric fields, through a TOML file."""
    lines = [f'name = "{name}"', 'frame = "runway"']
    for k, (pos, w) in enumerate(zip(positions_m, powers_w, strict=True)):
        lines += ["[[beacon]]", f'id = "M{k + 1}"', f"position_m = {list(pos)}",
                  f"power_w = {w}", "wavelength_m = 1.55e-06", "spectral_width_m = 3e-09",
                  'source = "laser-diode"', 'pattern = "gaussian"', "half_angle_deg = 20.0",
                  "pointing_deg = [0.0, 3.0]"]
    path = tmp_path / f"{name}.toml"
    path.write_text("\n".join(lines) + "\n")
    return load_constellation(path)


def test_acquisition_check_refuses_a_layout_whose_pairs_are_all_oblique(tmp_path):
    """A near pair 18 m apart along the runway and a far beacon on the centreline: the layout
    a gust-corridor search without the acquisition check returned (designed for a -4° camera
    mount; here its pair stands 10 m further down the runway, so that the crabbed members of
    the family keep it in view with the airframe's 0° mount). Its bound is under half
    paper-3's, but the zero approximation's equal-range assumption is 14 % off for the oblique
    pair, one Newton step does not converge and the residual test refuses every fix (40 of 40
    closed-loop runs with the searched layout never acquired). Noise-free and deterministic, so
    the fractions are exact: all poses fail for it, none for paper-3 or optimised-3; moving the
    near left beacon abeam the right one (same X) makes it acquire everywhere."""
    from autoland.sensor.camera import camera_preset

    cam = camera_preset("swir-640")
    family = design_family(start_m=1300.0, corridor=Corridor(0.3, 0.5, 5, 5, 5))
    powers = (0.967, 1.256, 3.778)
    far = (673.342, 1.719, 8.121)
    layouts = {
        "oblique": _three(tmp_path, "oblique", [(194.169, 6.468, -17.013),
                                                (212.393, 3.905, 18.817), far], powers),
        "abeam": _three(tmp_path, "abeam", [(212.393, 6.468, -17.013),
                                            (212.393, 3.905, 18.817), far], powers),
        "paper-3": load_constellation("paper-3"),
        "optimised-3": load_constellation("optimised-3"),
    }
    ev = {k: evaluate(c, approach=family, atmosphere=1200.0) for k, c in layouts.items()}
    # The bound alone accepts the oblique layout, and rates it better than paper-3.
    assert Objective()(ev["oblique"]) < 0.5 * Objective()(ev["paper-3"])
    assert acquisition_failures(ev["oblique"], cam) == 1.0
    for k in ("abeam", "paper-3", "optimised-3"):
        assert acquisition_failures(ev[k], cam) == 0.0, k


@pytest.mark.skipif(not GUST.is_file(), reason="gust-corridor layout not generated")
def test_gust_corridor_layout_beats_paper_3_on_its_design_family():
    """beacons/optimised-3-gust.toml was designed at a lower visibility, from a shorter start
    and with pitch/roll excursions in the corridor; its header says which. On that design
    family the improvement over paper-3 stated in the header holds, it sees three beacons
    everywhere, and its bound there is lower than that of optimised-3 (designed at 2 km without
    the excursions, 7 % higher: deterministic, so any margin is exact)."""
    from autoland.sensor.camera import camera_preset

    header = GUST.read_text()
    design_v = float(re.search(r"V=([0-9.]+) m", header).group(1))
    start = float(re.search(r"--start-distance ([0-9.]+)", header).group(1))
    corridor = Corridor(*(float(v) for v in
                          re.search(r"--corridor ([0-9.,]+)", header).group(1).split(",")))
    assert corridor.pitch_deg > 0 and corridor.roll_deg > 0
    family = design_family(start_m=start, corridor=corridor)
    factor, ev_gust = _measured_against_header(GUST, family, design_v)
    # Its purpose, independent of the header: a lower worst-case bound than paper-3 on its
    # design family (floor 1.2x; docs/layout.md reports 2.09x).
    assert factor > 1.2
    assert not any(ev_gust.flags().values())
    assert acquisition_failures(ev_gust, camera_preset("swir-640")) == 0.0
    # On the denser 48-pose family too (the optimiser checks 200 poses geometrically).
    dense = design_family(start_m=start, points=48, corridor=corridor)
    assert not evaluate(load_constellation(GUST), approach=dense,
                        atmosphere=design_v).flags()["blind"]
    other = evaluate(load_constellation(ROOT / "beacons" / "optimised-3.toml"),
                     approach=family, atmosphere=design_v)
    assert Objective()(ev_gust) < Objective()(other)
