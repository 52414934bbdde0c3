#!/usr/bin/env python3
"""CPU cost of WheelRail.fmu through FMPy at 1 ms communication steps, and FMPy's own cost
per communication step measured with a trivial FMU (docs/performance.md, "Through FMPy").

Not a test: it prints measurements. CPU time of this process (time.process_time), not wall
time (the machine may be shared); every figure is the median of --repeat runs (default 3).

For each setting:
- simulate_fmu: `fmpy.simulate_fmu(..., output_interval=1e-3)` recording the two normal
  forces, over --span s (default 5 s) and over one communication step; the difference
  divided by the span is the cost of stepping (the set-up: unzip, instantiation, the
  model's initialization, is in the one-step run), and span / that cost is the real-time
  factor through FMPy.
- loop: FMPy's FMU2Slave driven directly (doStep + getReal of two outputs per step), the
  same span: the smallest Python master there is.

The trivial FMU is fmi2-export's bouncing ball (`cargo fmu --example bouncing_ball`): its
doStep of 1 ms is a few explicit Euler steps, so its CPU time per step is FMPy's floor.

Usage: .venv/bin/python scripts/fmpy_timing.py [--fmu target/fmu/WheelRail.fmu]
       [--ball target/fmu/BouncingBall.fmu] [--span 5.0] [--repeat 3]
"""

import argparse
import shutil
import statistics
import time

import fmpy
from fmpy import read_model_description, extract
from fmpy.fmi2 import FMU2Slave

STEP = 1e-3
OUTPUTS_WHEELRAIL = ["contact.left.N", "contact.right.N"]
OUTPUTS_BALL = ["h", "v"]

SETTINGS = [
    ("default (RK4, automatic step: 1.25e-4 s here)", {}),
    ("RK4, h = 1e-5 s (the seed's step)", {"solver.rk4_step": 1e-5}),
    ("RK4, h = 1e-4 s", {"solver.rk4_step": 1e-4}),
    ("RK4, h = 1.25e-4 s fixed (0.1 % on the peaks)", {"solver.rk4_step": 1.25e-4}),
    ("DOPRI5, rtol = 1e-4", {"solver.method": 2, "solver.relative_tolerance": 1e-4}),
    ("DOPRI5, rtol = 1e-3", {"solver.method": 2, "solver.relative_tolerance": 1e-3}),
]


def cpu_of(fn):
    start = time.process_time()
    result = fn()
    return time.process_time() - start, result


def median_cpu(fn, repeat):
    return statistics.median(cpu_of(fn)[0] for _ in range(repeat))


def simulate(fmu, stop, start_values, outputs):
    return fmpy.simulate_fmu(
        fmu,
        stop_time=stop,
        output_interval=STEP,
        start_values=start_values,
        output=outputs,
    )


def loop(unzipdir, md, span, start_values, outputs):
    """CPU time of the stepping alone: FMU2Slave, doStep + getReal per step."""
    vrs = {v.name: v for v in md.modelVariables}
    slave = FMU2Slave(
        guid=md.guid,
        unzipDirectory=unzipdir,
        modelIdentifier=md.coSimulation.modelIdentifier,
        instanceName="timing",
    )
    slave.instantiate()
    slave.setupExperiment(startTime=0.0)
    # Parameters set before fmi2EnterInitializationMode, as simulate_fmu does (FMI 2.0:
    # variables with initial = "exact" may be set in the Instantiated state).
    for name, value in start_values.items():
        v = vrs[name]
        if v.type == "Integer":
            slave.setInteger([v.valueReference], [int(value)])
        else:
            slave.setReal([v.valueReference], [float(value)])
    slave.enterInitializationMode()
    slave.exitInitializationMode()
    refs = [vrs[n].valueReference for n in outputs]
    n = round(span / STEP)
    start = time.process_time()
    for k in range(n):
        slave.doStep(currentCommunicationPoint=k * STEP, communicationStepSize=STEP)
        slave.getReal(refs)
    cpu = time.process_time() - start
    slave.terminate()
    slave.freeInstance()
    return cpu


def measure(fmu, name, start_values, outputs, span, repeat, unzipdir, md):
    full = median_cpu(lambda: simulate(fmu, span, start_values, outputs), repeat)
    setup = median_cpu(lambda: simulate(fmu, STEP, start_values, outputs), repeat)
    stepping = full - setup
    looped = statistics.median(
        loop(unzipdir, md, span, start_values, outputs) for _ in range(repeat)
    )
    steps = round(span / STEP)
    # The difference is meaningful only when the stepping outweighs the set-up's jitter
    # (the default span of 5 s does on a shared machine; 0.2 s may not).
    sim = (
        f"{1e6 * stepping / steps:.1f} | {span / stepping:.0f}"
        if stepping > 0.2 * setup
        else "- (span too short) | -"
    )
    print(
        f"| {name} | {sim} | {1e6 * looped / steps:.1f} | {span / looped:.0f} | "
        f"{setup:.3f} |"
    )


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--fmu", default="target/fmu/WheelRail.fmu")
    ap.add_argument("--ball", default="target/fmu/BouncingBall.fmu")
    ap.add_argument("--span", type=float, default=5.0)
    ap.add_argument("--repeat", type=int, default=3)
    args = ap.parse_args()

    print(
        f"FMPy {fmpy.__version__}; communication step {STEP} s, span {args.span} s, "
        f"CPU time, median of {args.repeat}"
    )
    print(
        "| FMU, setting | simulate_fmu: CPU us per step | simulate_fmu: real-time factor | "
        "FMU2Slave loop: CPU us per step | loop: real-time factor | set-up CPU s |"
    )
    print("|---|---|---|---|---|---|")
    for fmu, outputs, settings in [
        (args.ball, OUTPUTS_BALL, [("BouncingBall (trivial FMU)", {})]),
        (args.fmu, OUTPUTS_WHEELRAIL, SETTINGS),
    ]:
        md = read_model_description(fmu)
        unzipdir = extract(fmu)
        try:
            for name, start_values in settings:
                measure(
                    fmu, name, start_values, outputs, args.span, args.repeat, unzipdir, md
                )
        finally:
            shutil.rmtree(unzipdir, ignore_errors=True)


if __name__ == "__main__":
    main()
