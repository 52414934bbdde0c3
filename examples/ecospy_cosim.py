"""The coupled system in a second off-the-shelf engine from PyPI: Ecos (Vico, "easy
co-simulation") through ecospy, with the connections and initial values of the OSP file
examples/osp/OspSystemStructure.xml (ecospy reads SSP, not OSP-IS, so the system is built
through its API; the file is the single source of the initial values).

Ecos' `fixed_step_algorithm` steps every model over [t_n, t_n + H] with the values
exchanged at t_n (Jacobi, zero-order hold), like libcosim. The parameter set
"initialValues" (coupling.mode = 1 and the coupled rest position) is applied by
`EcosSimulation.init` before the models leave initialization mode.

    cargo fmu && cargo fmu --vehicle
    python examples/ecospy_cosim.py [--step 2e-4] [--stop 0.1]
        [--reference target/coupling/monolithic_contact_force.csv]
"""

import argparse
import ctypes
import importlib.util
import sys
from pathlib import Path

import numpy as np


def _preload_tbb():
    """ecospy 0.7.2's libecosc.so needs libtbb.so.12, which the wheel does not bundle. The
    pinned PyPI package `tbb` installs it into <prefix>/lib, which the dynamic loader does
    not search; loading it first (RTLD_GLOBAL) satisfies the dependency by its soname. A
    system libtbb12 (Debian's package) works as well."""
    for prefix in {sys.prefix, sys.base_prefix}:
        lib = Path(prefix) / "lib" / "libtbb.so.12"
        if lib.is_file():
            ctypes.CDLL(str(lib), mode=ctypes.RTLD_GLOBAL)
            return


_preload_tbb()

from ecospy import EcosLib  # noqa: E402  (after the preload)
from ecospy.EcosSimulation import EcosSimulation  # noqa: E402
from ecospy.EcosSimulationStructure import EcosSimulationStructure  # noqa: E402

REPO = Path(__file__).resolve().parents[1]


def _libcosim_example():
    spec = importlib.util.spec_from_file_location("cosim_libcosim", Path(__file__).with_name("cosim_libcosim.py"))
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def cosimulate(wheelrail_fmu, vehicle_fmu, step=2e-4, stop=0.1):
    """Runs the pair in Ecos; returns a dict of numpy arrays (t, N_left, N_right) at
    t = 0, H, 2H, ..., stop."""
    rest = _libcosim_example().file_rest_position()
    EcosLib.set_log_level("warn")
    with EcosSimulationStructure() as ss:
        ss.add_model("wheelrail", str(wheelrail_fmu))
        ss.add_model("vehicle", str(vehicle_fmu))
        for side in ("left", "right"):
            for q in ("z", "v"):
                ss.make_real_connection(f"vehicle::bogie.{side}.{q}", f"wheelrail::bogie.{side}.{q}")
            ss.make_real_connection(f"wheelrail::suspension.{side}.F", f"vehicle::suspension.{side}.F")
        # RK4 at the monolithic reference's 1e-5 s inside WheelRail (the default is automatic).
        initial = {"wheelrail::coupling.mode": 1, "wheelrail::solver.rk4_step": 1e-5}
        for i, side in enumerate(("left", "right")):
            initial[f"vehicle::init.bogie.{side}.z"] = float(rest["vehicle"][i])
            initial[f"wheelrail::bogie.{side}.z"] = float(rest["wheelrail"][i])
            initial[f"wheelrail::bogie.{side}.v"] = 0.0
        ss.add_parameter_set("initialValues", initial)
        with EcosSimulation(structure=ss, step_size=step) as sim:
            if sim.init(parameter_set="initialValues") is False:
                raise RuntimeError(f"ecos init failed: {EcosLib.get_last_error()}")
            if sim.get_integer("wheelrail::coupling.mode") != 1:
                raise RuntimeError("coupling.mode was not applied")
            out = {"t": [], "N_left": [], "N_right": []}

            def record():
                out["t"].append(sim.get_time())
                out["N_left"].append(sim.get_real("wheelrail::contact.left.N"))
                out["N_right"].append(sim.get_real("wheelrail::contact.right.N"))

            record()
            for _ in range(int(round(stop / step))):
                sim.step()
                record()
            sim.terminate()
    return {k: np.array(v) for k, v in out.items()}


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--wheelrail", default=REPO / "target/fmu/WheelRail.fmu")
    parser.add_argument("--vehicle", default=REPO / "target/fmu/Vehicle.fmu")
    parser.add_argument("--step", type=float, default=2e-4)
    parser.add_argument("--stop", type=float, default=0.1)
    parser.add_argument("--reference", help="monolithic CSV (target/coupling/monolithic_contact_force.csv)")
    args = parser.parse_args()
    r = cosimulate(args.wheelrail, args.vehicle, args.step, args.stop)
    print(f"ecos {EcosLib.version()}: N_left from {r['N_left'].min():.6e} to {r['N_left'].max():.6e} N "
          f"({len(r['t'])} points)")
    if args.reference:
        worst = _libcosim_example().error_against(r, args.reference)
        print(f"largest |N - N_monolithic| = {worst:.3e} N")


if __name__ == "__main__":
    main()
