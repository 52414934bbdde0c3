"""Co-simulation of Vehicle.fmu and WheelRail.fmu with FMPy as the master.

Gauss-Seidel (the vehicle first), with input interpolation: WheelRail receives the
vehicle's outputs at t_n and, through fmi2SetRealInputDerivatives, the slope that takes them
to the vehicle's new values at t_{n+1}; the vehicle receives WheelRail's suspension forces
with their first derivatives (fmi2GetRealOutputDerivatives) to extrapolate over the step.
The interface is described in docs/coupling.md.

    cargo fmu && cargo fmu --vehicle
    python examples/cosim_fmpy.py [--step 2e-4] [--stop 0.1] [--csv out.csv]
        [--reference target/coupling/monolithic_contact_force.csv --plot fig.png]

`--reference` is the monolithic result that
`cargo run --release --example monolithic_reference` writes (every 1e-5 s); with
`--plot` the script draws coupled vs monolithic contact force (needs matplotlib).
`reference_at` and `error_against` compare a run with it at the run's own points, for every
master example (docs/coupling.md, section 7).
"""

import argparse
import shutil
from pathlib import Path

import numpy as np
from fmpy import extract, read_model_description
from fmpy.fmi2 import FMU2Slave

REPO = Path(__file__).resolve().parents[1]


class Fmu:
    """One FMU instance with its value references by name."""

    def __init__(self, path, name):
        self.md = read_model_description(str(path))
        self.dir = extract(str(path))
        self.vr = {v.name: v.valueReference for v in self.md.modelVariables}
        self.slave = FMU2Slave(
            guid=self.md.guid,
            unzipDirectory=self.dir,
            modelIdentifier=self.md.coSimulation.modelIdentifier,
            instanceName=name,
        )
        self.slave.instantiate()

    def get(self, *names):
        return self.slave.getReal([self.vr[n] for n in names])

    def set(self, names, values):
        self.slave.setReal([self.vr[n] for n in names], list(values))

    def set_derivatives(self, names, values):
        vrs = [self.vr[n] for n in names]
        self.slave.setRealInputDerivatives(vrs, [1] * len(vrs), list(values))

    def derivatives(self, *names):
        vrs = [self.vr[n] for n in names]
        return self.slave.getRealOutputDerivatives(vrs, [1] * len(vrs))

    def close(self):
        self.slave.terminate()
        self.slave.freeInstance()
        shutil.rmtree(self.dir, ignore_errors=True)


Z = ["bogie.left.z", "bogie.right.z"]
V = ["bogie.left.v", "bogie.right.v"]
F = ["suspension.left.F", "suspension.right.F"]
N = ["contact.left.N", "contact.right.N"]


def initialize(wr, ve):
    """Rest position of the coupled pair (docs/coupling.md, "Initialization"): move the
    bogie's upper ends by (F - F*)/k until WheelRail's suspension force F equals the force
    F* that holds the vehicle at rest. Returns the number of iterations."""
    k = wr.get("suspension.stiffness")[0]
    weight = sum(ve.get("static.left.F", "static.right.F"))
    z = np.full(2, -0.04)
    for iteration in range(50):
        ve.set(["init.bogie.left.z", "init.bogie.right.z"], z)
        wr.set(Z, ve.get(*Z))
        wr.set(V, ve.get(*V))
        f = np.array(wr.get(*F))
        target = np.array(ve.get("static.left.F", "static.right.F"))
        if np.max(np.abs(f - target)) < 1e-9 * weight:
            return iteration
        z += (f - target) / k
    raise RuntimeError("initialization did not converge")


def rest_position(wheelrail_fmu, vehicle_fmu):
    """The bogie's upper ends (m, left and right) at the coupled rest, by `initialize`; for
    masters that cannot iterate in initialization mode (examples/cosim_libcosim.py)."""
    wr = Fmu(wheelrail_fmu, "wheelrail")
    ve = Fmu(vehicle_fmu, "vehicle")
    try:
        wr.slave.setInteger([wr.vr["coupling.mode"]], [1])
        # RK4 at the monolithic reference's 1e-5 s inside WheelRail (the default step is
        # automatic, 1.25e-4 s): the comparison then measures the coupling's error.
        wr.slave.setReal([wr.vr["solver.rk4_step"]], [1e-5])
        for f in (wr, ve):
            f.slave.setupExperiment(startTime=0.0)
            f.slave.enterInitializationMode()
        initialize(wr, ve)
        z = list(ve.get("init.bogie.left.z", "init.bogie.right.z"))
        for f in (wr, ve):
            f.slave.exitInitializationMode()
        return z
    finally:
        wr.close()
        ve.close()


# A run's time and a reference sample are the same point when closer than this (s): far
# below the reference's 1e-5 s spacing, far above the rounding of t = s * H.
SAME_TIME = 1e-9


def reference_at(reference_csv, t):
    """The monolithic reference's contact forces (N) at the times `t` (s): an array of rows
    (N_left, N_right), each the reference's own sample at that time, never a value
    interpolated between samples. The landing after the default wheel flat raises the force's
    rate from ~0.5 to ~5 kN per 1e-5 s within 3e-5 s (at t = 0.0486 s), so a straight line
    between two samples 1e-4 s apart misses the force there by up to 13.5 kN. Raises
    ValueError naming the first time the reference has no sample at."""
    ref = np.loadtxt(reference_csv, delimiter=",", skiprows=1)
    t = np.asarray(t, dtype=float)
    i = np.clip(np.searchsorted(ref[:, 0], t), 1, len(ref) - 1)
    i -= np.abs(ref[i - 1, 0] - t) < np.abs(ref[i, 0] - t)
    off = np.abs(ref[i, 0] - t) > SAME_TIME
    if np.any(off):
        spacing = np.min(np.diff(ref[:, 0]))
        first = float(t[off][0])
        raise ValueError(
            f"{reference_csv} has no sample at t = {first!r} s ({np.count_nonzero(off)} of "
            f"{len(t)} points; it is sampled every {spacing:.3g} s from {ref[0, 0]} to "
            f"{ref[-1, 0]} s): use a step that is a multiple of its spacing, or write one at "
            f"the run's step, `cargo run --release --example monolithic_reference -- OUT.csv H`")
    return ref[i, 1:]


def error_against(result, reference_csv):
    """Largest |N - N_monolithic| (N, both wheels) over the run's points (`result`: a dict
    with arrays t, N_left, N_right), against the reference's samples at the same times
    (`reference_at`)."""
    n_ref = reference_at(reference_csv, result["t"])
    got = np.column_stack([result["N_left"], result["N_right"]])
    return float(np.max(np.abs(got - n_ref)))


def cosimulate(wheelrail_fmu, vehicle_fmu, step=2e-4, stop=0.1, interpolate=True):
    """Runs the pair; returns a dict of numpy arrays (t, N_left, N_right, bogie_left_z)."""
    wr = Fmu(wheelrail_fmu, "wheelrail")
    ve = Fmu(vehicle_fmu, "vehicle")
    try:
        wr.slave.setInteger([wr.vr["coupling.mode"]], [1])
        # RK4 at the monolithic reference's 1e-5 s inside WheelRail (the default step is
        # automatic, 1.25e-4 s): the comparison then measures the coupling's error.
        wr.slave.setReal([wr.vr["solver.rk4_step"]], [1e-5])
        for f in (wr, ve):
            f.slave.setupExperiment(startTime=0.0)
            f.slave.enterInitializationMode()
        iterations = initialize(wr, ve)
        for f in (wr, ve):
            f.slave.exitInitializationMode()
        n_steps = int(round(stop / step))
        out = {"t": [], "N_left": [], "N_right": [], "bogie_left_z": []}

        def record(t):
            n = wr.get(*N)
            out["t"].append(t)
            out["N_left"].append(n[0])
            out["N_right"].append(n[1])
            out["bogie_left_z"].append(ve.get(Z[0])[0])

        for s in range(n_steps):
            t = s * step
            # Exchange at t_n: the vehicle's outputs depend on its state only, WheelRail's
            # forces depend directly on its bogie inputs (feed-through), so in this order.
            z0, v0 = ve.get(*Z), ve.get(*V)
            wr.set(Z, z0)
            wr.set(V, v0)
            ve.set(F, wr.get(*F))
            if interpolate:
                # The vehicle's accelerations need the forces at t_n (set just above);
                # WheelRail's dF/dt needs the bogie accelerations.
                wr.set_derivatives(Z, ve.derivatives(*Z))
                wr.set_derivatives(V, ve.derivatives(*V))
                ve.set_derivatives(F, wr.derivatives(*F))
            record(t)
            # Gauss-Seidel: the vehicle first ...
            ve.slave.doStep(currentCommunicationPoint=t, communicationStepSize=step)
            z1, v1 = ve.get(*Z), ve.get(*V)
            # ... then WheelRail, its inputs interpolated from t_n to the vehicle's t_{n+1}.
            if interpolate:
                wr.set_derivatives(Z, [(b - a) / step for a, b in zip(z0, z1)])
                wr.set_derivatives(V, [(b - a) / step for a, b in zip(v0, v1)])
            else:
                wr.set(Z, z1)
                wr.set(V, v1)
            wr.slave.doStep(currentCommunicationPoint=t, communicationStepSize=step)
        record(n_steps * step)
        result = {k: np.array(v) for k, v in out.items()}
        result["init_iterations"] = iterations
        return result
    finally:
        wr.close()
        ve.close()


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--wheelrail", default=REPO / "target/fmu/WheelRail.fmu")
    parser.add_argument("--vehicle", default=REPO / "target/fmu/Vehicle.fmu")
    parser.add_argument("--step", type=float, default=2e-4)
    parser.add_argument("--stop", type=float, default=0.1)
    parser.add_argument("--no-interpolation", action="store_true")
    parser.add_argument("--csv")
    parser.add_argument("--reference")
    parser.add_argument("--plot")
    args = parser.parse_args()
    r = cosimulate(args.wheelrail, args.vehicle, args.step, args.stop, not args.no_interpolation)
    print(f"initialized in {r['init_iterations']} iterations; "
          f"N_left from {r['N_left'].min():.6e} to {r['N_left'].max():.6e} N")
    if args.csv:
        np.savetxt(args.csv, np.column_stack([r["t"], r["N_left"], r["N_right"], r["bogie_left_z"]]),
                   delimiter=",", header="t_s,N_left_N,N_right_N,bogie_left_z_m", comments="")
    if args.reference:
        ref = np.loadtxt(args.reference, delimiter=",", skiprows=1)
        n_ref = reference_at(args.reference, r["t"])[:, 0]
        print(f"largest |N - N_monolithic| = {error_against(r, args.reference):.3e} N")
        if args.plot:
            import matplotlib
            matplotlib.use("Agg")
            import matplotlib.pyplot as plt
            fig, (a, b) = plt.subplots(2, 1, sharex=True, figsize=(7, 5))
            a.plot(ref[:, 0], ref[:, 1] / 1e3, "k-", lw=2.5, label="monolithic (one ODE)")
            a.plot(r["t"], r["N_left"] / 1e3, "C1--", lw=1.2,
                   label=f"co-simulation FMPy, Gauss-Seidel + interpolation, H = {args.step:g} s")
            a.set_ylabel("left contact force N (kN)")
            a.legend(fontsize=8)
            b.semilogy(r["t"], np.abs(r["N_left"] - n_ref) + 1e-9, "C1")
            b.set_ylabel("|difference| (N)")
            b.set_xlabel("time (s)")
            fig.tight_layout()
            fig.savefig(args.plot, dpi=120)
            print(f"wrote {args.plot}")


if __name__ == "__main__":
    main()
