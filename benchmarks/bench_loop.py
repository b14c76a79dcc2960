"""Closed-loop speed against bare JSBSim stepping of the same model, side by side.

Bare: the same FlightModel, trimmed at the same start, stepped with fixed controls and
nothing else (the floor any loop pays). Closed loop: `autoland.sim.run` on the same approach
(navigation, controller, recorder, contact judging; turbulence when asked). Both report
simulated seconds per wall second; the ratio is what the loop costs. Several repeats,
median reported. Usage:

    python benchmarks/bench_loop.py [--aircraft c172x] [--repeats 5] [--turbulence paper]
                                    [--nav vision-ins [--vision-fidelity analytic|pixels]]

With a vision navigator the loop also renders (or, analytic, radiometrically evaluates) a
camera frame at 25 Hz, solves the pose and runs the error-state EKF on an IMU at the FDM rate
(the vision issue's benchmark: its aim is >= 0.25 of bare JSBSim).
"""

from __future__ import annotations

import argparse
import statistics
import time

from _results import machine_line, publish

from autoland.flight import ApproachStart, FlightModel, Runway, load_profile
from autoland.sim import Scenario, TurbulenceSpec, run
from autoland.sim.vision import VisionConfig


def bare(profile_name: str, sim_seconds: float) -> float:
    model = FlightModel(load_profile(profile_name), Runway())
    model.reset(ApproachStart(distance_m=1500.0))
    model.apply(model.trim_controls)
    n = int(sim_seconds / model.dt_s)
    t0 = time.perf_counter()
    model.step(n)
    return n * model.dt_s / (time.perf_counter() - t0)


def closed(profile_name: str, turbulence: str | None, navigator: str = "truth",
           fidelity: str = "analytic") -> tuple[float, float]:
    sc = Scenario(aircraft=profile_name, start=ApproachStart(distance_m=1500.0),
                  turbulence=TurbulenceSpec(preset=turbulence), navigator=navigator,
                  vision=VisionConfig(visibility_m=2000.0, fidelity=fidelity))
    t0 = time.perf_counter()
    result = run(sc, record=True)
    wall = time.perf_counter() - t0
    return result.summary["sim_time_s"] / wall, result.summary["sim_time_s"]


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--aircraft", default="c172x")
    ap.add_argument("--repeats", type=int, default=5)
    ap.add_argument("--turbulence", default=None)
    ap.add_argument("--nav", default="truth")
    ap.add_argument("--vision-fidelity", default="analytic", choices=("analytic", "pixels"))
    args = ap.parse_args()
    rows = []
    for _ in range(args.repeats):  # interleaved so that machine load affects both alike
        rate_closed, sim_s = closed(args.aircraft, args.turbulence, args.nav,
                                    args.vision_fidelity)
        rate_bare = bare(args.aircraft, sim_s)
        rows.append((rate_bare, rate_closed))
    b = statistics.median(r[0] for r in rows)
    c = statistics.median(r[1] for r in rows)
    ratio = statistics.median(r[1] / r[0] for r in rows)
    text = (
        f"closed-loop benchmark ({machine_line()}), aircraft {args.aircraft}, turbulence "
        f"{args.turbulence or 'none'}, navigator {args.nav}"
        + (f" ({args.vision_fidelity} vision, 25 Hz)" if args.nav.startswith("vision") else "")
        + f", {args.repeats} repeats, median\n"
        f"  bare JSBSim stepping : {b:8.0f} simulated s per wall s\n"
        f"  closed loop          : {c:8.0f} simulated s per wall s\n"
        f"  ratio closed / bare  : {ratio:8.2f}\n"
    )
    publish("loop", text)


if __name__ == "__main__":
    main()
