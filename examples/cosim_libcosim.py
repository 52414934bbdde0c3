"""The same coupled system in an off-the-shelf co-simulation engine: libcosim (Open
Simulation Platform) through its Python wrapper libcosimpy (PyPI), driven by the OSP system
structure file examples/osp/OspSystemStructure.xml.

The file names the two FMUs (relative URIs: target/fmu/*.fmu), connects the bogie's
upper-end motion (Vehicle -> WheelRail) and the primary suspension forces (WheelRail ->
Vehicle), sets the base step (2e-4 s), libcosim's fixed-step algorithm (Jacobi with
zero-order hold: every slave steps over [t_n, t_n + H] with the values exchanged at t_n)
and the initial values: coupling.mode = 1 and the coupled rest position. libcosim does not
run our initialization fixed point, so the rest position in the file was computed with FMPy
(`cosim_fmpy.rest_position`); `--write-rest` recomputes it and rewrites the file.

With other FMUs (`--wheelrail`, `--vehicle`) or another step (`--step`) the script writes a
copy of the file into a temporary directory, with the FMUs copied next to it and the base
step replaced, and runs that. `--api` builds the same system through libcosimpy's API
instead of the file.

    cargo fmu && cargo fmu --vehicle
    python examples/cosim_libcosim.py [--step 2e-4] [--stop 0.1] [--api]
        [--reference target/coupling/monolithic_contact_force.csv]
"""

import argparse
import importlib.util
import re
import shutil
import tempfile
from pathlib import Path

import numpy as np
from libcosimpy.CosimExecution import CosimExecution
from libcosimpy.CosimObserver import CosimObserver
from libcosimpy.CosimSlave import CosimLocalSlave

REPO = Path(__file__).resolve().parents[1]
OSP_FILE = REPO / "examples" / "osp" / "OspSystemStructure.xml"
DEFAULT_WHEELRAIL = REPO / "target" / "fmu" / "WheelRail.fmu"
DEFAULT_VEHICLE = REPO / "target" / "fmu" / "Vehicle.fmu"
# The rest position's entries in OSP_FILE: (simulator, variable) per side.
REST_ENTRIES = [("vehicle", "init.bogie.{}.z"), ("wheelrail", "bogie.{}.z")]


def _fmpy_master():
    spec = importlib.util.spec_from_file_location("cosim_fmpy", Path(__file__).with_name("cosim_fmpy.py"))
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def _initial_value_pattern(variable):
    return re.compile(r'(<InitialValue variable="' + re.escape(variable) + r'"><Real value=")([^"]+)(")')


def file_rest_position(path=OSP_FILE):
    """The bogie upper ends (m, left and right) written in the OSP file, per simulator:
    {"vehicle": [z_l, z_r], "wheelrail": [z_l, z_r]}."""
    text = Path(path).read_text()
    out = {}
    for simulator, template in REST_ENTRIES:
        values = []
        for side in ("left", "right"):
            m = _initial_value_pattern(template.format(side)).search(text)
            if m is None:
                raise ValueError(f"{path}: no Real initial value for {template.format(side)}")
            values.append(float(m.group(2)))
        out[simulator] = values
    return out


def write_rest_position(z_rest, path=OSP_FILE):
    """Rewrites the rest position (m, left and right) in the OSP file."""
    text = Path(path).read_text()
    for _, template in REST_ENTRIES:
        for side, z in zip(("left", "right"), z_rest):
            text, n = _initial_value_pattern(template.format(side)).subn(rf"\g<1>{z!r}\g<3>", text)
            if n != 1:
                raise ValueError(f"{path}: {template.format(side)} found {n} times")
    Path(path).write_text(text)


def _prepare_file(wheelrail_fmu, vehicle_fmu, step, workdir):
    """The OSP file to run: the committed one when it fits, else a copy in `workdir` with
    the FMUs copied next to it and the base step replaced."""
    text = OSP_FILE.read_text()
    base = float(re.search(r"<BaseStepSize>([^<]+)</BaseStepSize>", text).group(1))
    same_fmus = (Path(wheelrail_fmu).resolve() == DEFAULT_WHEELRAIL.resolve()
                 and Path(vehicle_fmu).resolve() == DEFAULT_VEHICLE.resolve())
    if same_fmus and abs(step - base) < 1e-15:
        return OSP_FILE
    for fmu, name in ((wheelrail_fmu, "WheelRail.fmu"), (vehicle_fmu, "Vehicle.fmu")):
        shutil.copy(fmu, Path(workdir) / name)
        text = text.replace(f'source="../../target/fmu/{name}"', f'source="{name}"')
    text = re.sub(r"<BaseStepSize>[^<]+</BaseStepSize>", f"<BaseStepSize>{step!r}</BaseStepSize>", text)
    path = Path(workdir) / "OspSystemStructure.xml"
    path.write_text(text)
    return path


def _execution_from_api(wheelrail_fmu, vehicle_fmu, step):
    """The same system as OSP_FILE, built through libcosimpy's API."""
    from fmpy import read_model_description
    rest = file_rest_position()
    vr_w = {v.name: v.valueReference for v in read_model_description(str(wheelrail_fmu)).modelVariables}
    vr_v = {v.name: v.valueReference for v in read_model_description(str(vehicle_fmu)).modelVariables}
    execution = CosimExecution.from_step_size(step_size=int(round(step * 1e9)))
    wr = execution.add_local_slave(CosimLocalSlave(fmu_path=str(wheelrail_fmu), instance_name="wheelrail"))
    ve = execution.add_local_slave(CosimLocalSlave(fmu_path=str(vehicle_fmu), instance_name="vehicle"))
    execution.integer_initial_value(wr, vr_w["coupling.mode"], 1)
    execution.real_initial_value(wr, vr_w["solver.rk4_step"], 1e-5)  # the reference's RK4 step
    for i, side in enumerate(("left", "right")):
        execution.real_initial_value(ve, vr_v[f"init.bogie.{side}.z"], rest["vehicle"][i])
        execution.real_initial_value(wr, vr_w[f"bogie.{side}.z"], rest["wheelrail"][i])
        execution.real_initial_value(wr, vr_w[f"bogie.{side}.v"], 0.0)
        for q in ("z", "v"):
            execution.connect_real_variables(ve, vr_v[f"bogie.{side}.{q}"], wr, vr_w[f"bogie.{side}.{q}"])
        execution.connect_real_variables(wr, vr_w[f"suspension.{side}.F"], ve, vr_v[f"suspension.{side}.F"])
    return execution


def cosimulate(wheelrail_fmu=DEFAULT_WHEELRAIL, vehicle_fmu=DEFAULT_VEHICLE, step=2e-4, stop=0.1, api=False):
    """Runs the pair in libcosim; returns a dict of numpy arrays (t, N_left, N_right) at
    t = H, 2H, ..., stop (libcosim initializes the slaves in its first step, so t = 0 is not
    observed) and the OSP file used ("osp_file", None with api=True)."""
    with tempfile.TemporaryDirectory(prefix="wheelrail_osp_") as workdir:
        if api:
            osp_file = None
            execution = _execution_from_api(wheelrail_fmu, vehicle_fmu, step)
        else:
            osp_file = _prepare_file(wheelrail_fmu, vehicle_fmu, step, workdir)
            execution = CosimExecution.from_osp_config_file(str(osp_file))
        wr = execution.slave_index_from_instance_name("wheelrail")
        names = {v.name.decode(): v.reference for v in execution.slave_variables(wr)}
        n_vr = [names["contact.left.N"], names["contact.right.N"]]
        observer = CosimObserver.create_last_value()
        execution.add_observer(observer=observer)
        out = {"t": [], "N_left": [], "N_right": []}
        for s in range(1, int(round(stop / step)) + 1):
            if not execution.step():
                raise RuntimeError(f"libcosim step {s} failed: {execution.status()}")
            n = observer.last_real_values(slave_index=wr, variable_references=n_vr)
            out["t"].append(s * step)
            out["N_left"].append(n[0])
            out["N_right"].append(n[1])
        result = {k: np.array(v) for k, v in out.items()}
        result["osp_file"] = None if osp_file is None else str(osp_file)
        return result


def error_against(result, reference_csv):
    """Largest |N - N_monolithic| (N, both sides) at the run's points, against the CSV that
    `cargo run --release --example monolithic_reference` writes (t_s, N_left_N, N_right_N
    every 1e-5 s): its samples at the same times, never interpolated between them
    (`cosim_fmpy.reference_at`; raises ValueError if the step is not a multiple of 1e-5 s)."""
    return _fmpy_master().error_against(result, reference_csv)


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--wheelrail", default=DEFAULT_WHEELRAIL)
    parser.add_argument("--vehicle", default=DEFAULT_VEHICLE)
    parser.add_argument("--step", type=float, default=2e-4)
    parser.add_argument("--stop", type=float, default=0.1)
    parser.add_argument("--api", action="store_true", help="build the system through the API, not the file")
    parser.add_argument("--reference", help="monolithic CSV (target/coupling/monolithic_contact_force.csv)")
    parser.add_argument("--write-rest", action="store_true",
                        help="recompute the rest position with FMPy and rewrite it in the OSP file")
    args = parser.parse_args()
    if args.write_rest:
        z = _fmpy_master().rest_position(args.wheelrail, args.vehicle)
        write_rest_position(z)
        print(f"wrote rest position {z} m to {OSP_FILE}")
    r = cosimulate(args.wheelrail, args.vehicle, args.step, args.stop, args.api)
    print(f"libcosim ({'API' if args.api else r['osp_file']}): N_left from {r['N_left'].min():.6e} "
          f"to {r['N_left'].max():.6e} N ({len(r['t'])} points)")
    if args.reference:
        print(f"largest |N - N_monolithic| = {error_against(r, args.reference):.3e} N")


if __name__ == "__main__":
    main()
