"""Benchmark of the turbulence generator (run on demand, not by pytest).

    /opt/venv/bin/python benchmarks/bench_turbulence.py

Measures batch throughput of ``sample()`` and the per-call cost of ``step()`` (constant
airspeed, airspeed changing every step with exact re-discretisation, and with the
``step_length_rtol`` shortcut), plus ``set_height`` and construction; each figure is the
median of several repeats. Writes ``benchmarks/results/turbulence.txt``.

    python benchmarks/bench_turbulence.py --set-height [--repeats 7]

Only ``set_height`` along a descent (MIL rules with rates, as the loop's ``paper-surface``
and MIL presets use it once a second), against the full rebuild on every call (the reference
path of ``tests/test_turbulence_bookkeeping.py``, which gives the same numbers bit for bit):
CPU time (``time.process_time``), the two interleaved in each repeat, median. Appends to
``benchmarks/results/turbulence-set-height.txt``.

    python benchmarks/bench_turbulence.py --step-length [--repeats 7]

Only ``step()`` with an airspeed jittering by 1 % (σ) about a slow drift, 120 Hz, 50 s, MIL
rules with rates: the step-length band ``step_length_rtol = 5e-3`` (the loop's) against the
opt-in ``step_length_grid = 5e-3``; discretisations made and CPU µs per step, the two
interleaved in each repeat, median. Appends to
``benchmarks/results/turbulence-step-length.txt``.
"""

from __future__ import annotations

import datetime
import os
import platform
import statistics
import time
from pathlib import Path

import numpy as np
import scipy

from autoland.turbulence import DrydenTurbulence

V, DT = 60.0, 1.0 / 120.0
REPEATS = 5
CASES = (
    ("Dryden 8785C, u v w", {"spec": "MIL-F-8785C"}),
    ("Dryden 8785C, u v w p q r (b = 10 m)", {"spec": "MIL-F-8785C", "span_m": 10.0}),
    ("von Karman, u v w p q r (b = 10 m)", {"spec": "von-karman", "span_m": 10.0}),
)


def _median(fn, repeats: int = REPEATS) -> float:
    times = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t0)
    return statistics.median(times)


def set_height_comparison(repeats: int) -> str:
    """set_height per call [µs] against the full-rebuild reference, CPU time, interleaved."""
    import importlib.util
    import sys

    from _results import machine_line

    path = Path(__file__).resolve().parents[1] / "tests" / "test_turbulence_bookkeeping.py"
    spec = importlib.util.spec_from_file_location("_bookkeeping_reference", path)
    ref_mod = importlib.util.module_from_spec(spec)
    sys.modules[spec.name] = ref_mod
    spec.loader.exec_module(ref_mod)
    heights = np.linspace(300.0, 3.0, 300).tolist()     # a descent at ~3 m/s, once a second
    rows = []
    for _ in range(repeats):
        out = []
        for cls in (DrydenTurbulence, ref_mod.ReferenceDryden):
            turb = cls.from_mil(300.0, wind_speed_20ft_m_s=7.7, span_m=3.0, seed=1)
            t0 = time.process_time()
            for h in heights:
                turb.set_height(h)
            out.append((time.process_time() - t0) / len(heights) * 1e6)
        rows.append(out)
    fast = statistics.median(r[0] for r in rows)
    full = statistics.median(r[1] for r in rows)
    ratio = statistics.median(r[1] / r[0] for r in rows)
    return (f"set_height, MIL low altitude with rates (b = 3 m), 300 -> 3 m ({machine_line()}), "
            f"CPU time, {repeats} interleaved repeats, median\n"
            f"  set_height:             {fast:7.0f} us/call\n"
            f"  full rebuild reference: {full:7.0f} us/call (same numbers bit for bit)\n"
            f"  speed-up:               {ratio:7.2f}x\n")


def step_length_comparison(repeats: int) -> str:
    """Discretisations and µs per step: step-length band against grid, CPU time."""
    from _results import machine_line

    rng = np.random.default_rng(2)
    speeds = (25.0 + np.linspace(0.0, -2.0, 6000) + rng.normal(0.0, 0.25, 6000)).tolist()
    rows = []
    made = {}
    for _ in range(repeats):
        out = []
        for attr in ("step_length_rtol", "step_length_grid"):
            turb = DrydenTurbulence.from_mil(60.0, wind_speed_20ft_m_s=7.7, span_m=3.0, seed=1)
            setattr(turb, attr, 5e-3)
            count = [0]
            original = turb._discretisation

            def counting(ds, t=turb, c=count, f=original):
                if ds not in t._cache:
                    c[0] += 1
                return f(ds)

            turb._discretisation = counting
            t0 = time.process_time()
            for v in speeds:
                turb.step(v, DT)
            out.append((time.process_time() - t0) / len(speeds) * 1e6)
            made[attr] = count[0]
        rows.append(out)
    band = statistics.median(r[0] for r in rows)
    grid = statistics.median(r[1] for r in rows)
    return (f"step(), airspeed 25 -> 23 m/s with 0.25 m/s jitter, 120 Hz, 50 s, MIL with rates "
            f"({machine_line()}), CPU time, {repeats} interleaved repeats, median\n"
            f"  step_length_rtol 5e-3: {made['step_length_rtol']:5d} discretisations, "
            f"{band:6.2f} us/step\n"
            f"  step_length_grid 5e-3: {made['step_length_grid']:5d} discretisations, "
            f"{grid:6.2f} us/step\n")


def main() -> None:
    import argparse

    ap = argparse.ArgumentParser()
    ap.add_argument("--set-height", action="store_true")
    ap.add_argument("--step-length", action="store_true")
    ap.add_argument("--repeats", type=int, default=7)
    args = ap.parse_args()
    if args.step_length:
        from _results import publish

        publish("turbulence-step-length", step_length_comparison(args.repeats))
        return
    if args.set_height:
        from _results import publish

        publish("turbulence-set-height", set_height_comparison(args.repeats))
        return
    lines = [
        "autoland turbulence benchmark (benchmarks/bench_turbulence.py)",
        f"date: {datetime.datetime.now().isoformat(timespec='seconds')}",
        f"machine: {platform.machine()}, {os.cpu_count()} CPUs, {platform.processor() or '-'}; "
        f"Python {platform.python_version()}, numpy {np.__version__}, scipy {scipy.__version__}",
        f"conditions: V = {V} m/s, dt = 1/120 s, sigma = 2 m/s, L = 300 m; "
        f"median of {REPEATS} repeats",
        "",
    ]
    for label, kwargs in CASES:
        turb = DrydenTurbulence(seed=1, **kwargs)
        n_batch = 2_000_000
        t_batch = _median(lambda t=turb, n=n_batch: t.sample(V, DT, n))
        n_step = 50_000

        def steps_const(t=turb, n=n_step):
            for _ in range(n):
                t.step(V, DT)

        t_const = _median(steps_const) / n_step
        speeds = (55.0 + 5.0 * np.sin(np.arange(n_step) / 500.0)).tolist()

        def steps_varying(t=turb, vs=speeds):
            for v in vs:
                t.step(v, DT)

        t_vary = _median(steps_varying) / n_step
        turb.step_length_rtol = 1e-3
        t_vary_tol = _median(steps_varying) / n_step
        turb.step_length_rtol = 0.0
        t_build = _median(lambda kw=kwargs: DrydenTurbulence(seed=1, **kw), repeats=21)
        lines += [
            label,
            f"  sample() batch:                      {n_batch / t_batch / 1e6:7.2f} M samples/s "
            f"({t_batch / n_batch * 1e9:.0f} ns/sample, n = {n_batch})",
            f"  step(), constant V:                  {t_const * 1e6:7.2f} us/step "
            f"({t_const * 120 * 1e3:.2f} ms per simulated second at 120 Hz)",
            f"  step(), V changing every step:       {t_vary * 1e6:7.2f} us/step "
            "(exact re-discretisation each step)",
            f"  step(), V changing, rtol = 1e-3:     {t_vary_tol * 1e6:7.2f} us/step "
            "(step_length_rtol shortcut)",
            f"  construction:                        {t_build * 1e3:7.2f} ms",
        ]
        if kwargs.get("spec") == "MIL-F-8785C" and "span_m" in kwargs:
            mil = DrydenTurbulence.from_mil(100.0, severity="moderate", span_m=10.0, seed=1)
            heights = np.linspace(100.0, 20.0, 200).tolist()

            def descend(m=mil, hs=heights):
                for h in hs:
                    m.set_height(h)

            t_height = _median(descend) / len(heights)
            lines.append(f"  set_height() (MIL, with rates):      {t_height * 1e6:7.1f} us/call")
        lines.append("")
    text = "\n".join(lines)
    print(text)
    out = Path(__file__).resolve().parent / "results" / "turbulence.txt"
    out.parent.mkdir(parents=True, exist_ok=True)
    out.write_text(text)
    print(f"wrote {out}")


if __name__ == "__main__":
    main()
