"""Take-off and route figures of the mission controller over seeded runs (truth navigation).

- Take-off in a steady crosswind (default 6 m/s straight across from the right) with
  ``mil-light`` turbulence, on each airframe's short mission: the lift-off's lateral offset
  from the centreline (truth CG), and the lateral offset along the climb-out (lift-off to the
  climb-out height): its 3σ across runs at the climb-out's end and over every climb-out
  sample of every run, and the largest |ΔZ| of any run. Each run stops at the climb-out
  height.
- Route flight in ``mil-light`` with a 5 m/s wind: the cross-track RMS on straight route legs
  (from 10 s after a turn's roll-out to the next turn) and each 90° turn's overshoot beyond
  the new leg on the outside. Each run stops over the final approach fix.

Usage:

    python benchmarks/mission_figures.py [--runs 20] [--crosswind 6] [--route-runs 6]

(``--route-runs 0``: the take-off figures only.)

Appends to ``benchmarks/results/missions.txt``.
"""

from __future__ import annotations

import argparse
import dataclasses
import sys
from pathlib import Path

import numpy as np
from _results import machine_line, publish

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from autoland.flight.profile import load_profile  # noqa: E402
from autoland.mission.config import load_mission  # noqa: E402
from autoland.sim.mission_loop import _MissionFlight, mission_scenario  # noqa: E402

MISSIONS = {"autoland-uav": ROOT / "missions" / "short.toml",
            "c172x": ROOT / "missions" / "short-c172x.toml"}


def fly(mission, seed: int, until: str) -> dict:
    """Fly ``mission`` with ``seed`` until the route starts (``takeoff``) or the hand-over at
    the final approach fix (``route``); the mission watch's figures."""
    scenario = mission_scenario(mission, seed)
    profile = load_profile(scenario.aircraft)
    flight = _MissionFlight(scenario, profile, mission, record=False)
    c = flight.controller
    while True:
        flight.step()
        if flight.outcome() is not None or flight.state.t_s > mission.max_time_s:
            raise RuntimeError(f"seed {seed}: {flight.outcome()} in {c.modes.mode}")
        if until == "takeoff" and c.modes.stage == "route":
            break
        if until == "route" and c.landing is not None:
            break
    return flight.mission_watch.figures()


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--runs", type=int, default=20)
    ap.add_argument("--route-runs", type=int, default=6)
    ap.add_argument("--crosswind", type=float, default=6.0)
    args = ap.parse_args()
    lines = [f"\n# mission figures ({machine_line()}), truth navigation, mil-light\n"]
    for name, path in MISSIONS.items():
        base = load_mission(path)
        m = dataclasses.replace(base, wind_speed_m_s=args.crosswind, turbulence="mil-light")
        runs = [fly(m, seed, "takeoff") for seed in range(args.runs)]
        lo = np.array([r["liftoff_dz_m"] for r in runs])
        end = np.array([r["climb_out_end_dz_m"] for r in runs])
        mx = np.array([r["climb_out_max_abs_dz_m"] for r in runs])
        pooled = np.concatenate([r["climb_out_dz_m"] for r in runs])
        lines.append(
            f"{name}: take-off, {args.crosswind:g} m/s crosswind, {args.runs} seeds: lift-off "
            f"|dZ| max {np.max(np.abs(lo)):.2f} m (mean {np.mean(lo):+.2f}, sd {np.std(lo):.2f});"
            f" climb-out end dZ mean {np.mean(end):+.2f} m, 3 sd {3 * np.std(end):.2f} m; "
            f"all climb-out samples dZ mean {np.mean(pooled):+.2f} m, 3 sd "
            f"{3 * np.std(pooled):.2f} m; climb-out max |dZ| over runs {np.max(mx):.2f} m\n")
        if args.route_runs == 0:
            print(lines[-1], end="", flush=True)
            continue
        m = dataclasses.replace(base, wind_speed_m_s=5.0, turbulence="mil-light")
        routes = [fly(m, seed, "route") for seed in range(args.route_runs)]
        rms = np.array([r["straight_leg_xt_rms_m"] for r in routes])
        turns = [t for r in routes for t in r["turns"] if abs(abs(t["turn_deg"]) - 90) < 5]
        over = np.array([t["overshoot_m"] for t in turns])
        lines.append(
            f"{name}: route, 5 m/s wind, {args.route_runs} seeds: straight-leg cross-track RMS "
            f"max {np.max(rms):.2f} m (mean {np.mean(rms):.2f}); 90-deg turns: {over.size}, "
            f"overshoot max {np.max(over):.1f} m (mean {np.mean(over):.1f})\n")
        print(lines[-2], lines[-1], end="", flush=True)
    publish("missions", "".join(lines))


if __name__ == "__main__":
    main()
    sys.exit(0)
