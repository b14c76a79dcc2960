"""Closed-loop speed against bare JSBSim stepping of the same model, in CPU time.

Bare: the same FlightModel, trimmed at the same start, stepped with fixed controls and
nothing else for as many simulated seconds as the closed loop flew (the floor any loop pays).
Closed loop: ``autoland.sim.run`` on the approach (navigation, controller, recorder, contact
judging; turbulence and vision as asked). Both are timed with ``time.process_time`` (CPU time
of this process: on a shared machine wall-clock ratios move with the other users' load), in
the same process, and each repeat runs every case and then its bare stepping, so that load
and CPU-cache conditions fall on both alike. Reported per case: the median over repeats of
simulated seconds per CPU second, closed and bare, and the median of the per-repeat ratios
closed / bare. Usage:

    python benchmarks/bench_loop.py [--aircraft autoland-uav] [--repeats 5]
        [--case truth:none --case truth:paper-surface --case vision-ins:paper-surface]
        [--vision-fidelity analytic|pixels]

A case is ``NAVIGATOR:TURBULENCE`` (``none`` for calm air). For cases with turbulence one more
(untimed) run counts the turbulence model's discretisations, i.e. its step-length cache
misses, per simulated second. Campaign lockstep figures (several approaches per process) are
not measured here: the loop flies one approach per call. Appends to
``benchmarks/results/loop.txt``.
"""

from __future__ import annotations

import argparse
import statistics
import time

from _results import machine_line, publish

from autoland.flight import ApproachStart, FlightModel, Runway, load_profile
from autoland.sim import Scenario, TurbulenceSpec, run
from autoland.sim.vision import VisionConfig
from autoland.turbulence import dryden

START = ApproachStart(distance_m=1500.0)
DEFAULT_CASES = ("truth:none", "truth:paper-surface", "vision-ins:paper-surface")


def bare(profile_name: str, sim_seconds: float) -> float:
    """Simulated seconds per CPU second of bare stepping [-]."""
    model = FlightModel(load_profile(profile_name), Runway())
    model.reset(START)
    model.apply(model.trim_controls)
    n = int(sim_seconds / model.dt_s)
    t0 = time.process_time()
    model.step(n)
    return n * model.dt_s / (time.process_time() - t0)


def _scenario(profile_name: str, case: str, fidelity: str) -> Scenario:
    navigator, turbulence = case.split(":")
    return Scenario(aircraft=profile_name, start=START,
                    turbulence=TurbulenceSpec(preset=None if turbulence == "none"
                                              else turbulence),
                    navigator=navigator,
                    vision=VisionConfig(visibility_m=2000.0, fidelity=fidelity))


def closed(profile_name: str, case: str, fidelity: str) -> tuple[float, float]:
    """(simulated seconds per CPU second [-], simulated seconds flown [s]) of one run."""
    sc = _scenario(profile_name, case, fidelity)
    t0 = time.process_time()
    result = run(sc, record=True)
    cpu = time.process_time() - t0
    return result.summary["sim_time_s"] / cpu, result.summary["sim_time_s"]


def discretisations_per_second(profile_name: str, case: str, fidelity: str) -> float:
    """Step-length cache misses of the turbulence model per simulated second [1/s]."""
    made = [0]
    original = dryden.DrydenTurbulence._discretisation

    def counting(self, ds):
        if ds not in self._cache:
            made[0] += 1
        return original(self, ds)

    dryden.DrydenTurbulence._discretisation = counting
    try:
        result = run(_scenario(profile_name, case, fidelity), record=False)
    finally:
        dryden.DrydenTurbulence._discretisation = original
    return made[0] / result.summary["sim_time_s"]


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--aircraft", default="autoland-uav")
    ap.add_argument("--repeats", type=int, default=5)
    ap.add_argument("--case", action="append", default=None,
                    help=f"NAVIGATOR:TURBULENCE, repeatable (default: {', '.join(DEFAULT_CASES)})")
    ap.add_argument("--vision-fidelity", default="analytic", choices=("analytic", "pixels"))
    args = ap.parse_args()
    cases = args.case or list(DEFAULT_CASES)
    rows: dict[str, list[tuple[float, float]]] = {c: [] for c in cases}
    for _ in range(args.repeats):  # interleaved: every case and its bare stepping per repeat
        for case in cases:
            rate_closed, sim_s = closed(args.aircraft, case, args.vision_fidelity)
            rows[case].append((bare(args.aircraft, sim_s), rate_closed))
    lines = [f"closed-loop benchmark ({machine_line()}), aircraft {args.aircraft}, from "
             f"{START.distance_m:g} m, CPU time, {args.repeats} interleaved repeats, median "
             f"(vision: {args.vision_fidelity}, 25 Hz)\n",
             "  case (navigator:turbulence)     bare [sim s/CPU s]  closed [sim s/CPU s]  "
             "closed/bare  discretisations/sim s\n"]
    for case in cases:
        r = rows[case]
        b = statistics.median(x[0] for x in r)
        c = statistics.median(x[1] for x in r)
        ratio = statistics.median(x[1] / x[0] for x in r)
        misses = ("-" if case.endswith(":none") else
                  f"{discretisations_per_second(args.aircraft, case, args.vision_fidelity):.1f}")
        lines.append(f"  {case:32s} {b:18.0f}  {c:20.0f}  {ratio:11.3f}  {misses:>21s}\n")
    publish("loop", "".join(lines))


if __name__ == "__main__":
    main()
