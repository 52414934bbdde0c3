"""The FMI 3.0 FMUs (target/fmu/fmi3/WheelRail.fmu and Vehicle.fmu, the same binaries as
the FMI 2.0 ones, docs/fmi3.md) through FMPy: validation, the default passage equal to the
FMI 2.0 run, the coupled pair through an FMI 3.0 master equal to the FMI 2.0 coupling, and
FMPy's Model Exchange (CVode) of the FMI 3.0 FMUs equal to that of the FMI 2.0 ones.

Needs `cargo fmu` and `cargo fmu --vehicle` (each writes both FMUs; Vehicle's is built
here when missing). WHEELRAIL_FMU3 / VEHICLE_FMU3 override the FMI 3.0 paths.
"""

import importlib.util
import os
import shutil
import subprocess
from pathlib import Path

import numpy as np
import pytest
from fmpy import extract, read_model_description, simulate_fmu
from fmpy.fmi3 import FMU3Slave
from fmpy.validation import validate_fmu

REPO = Path(__file__).resolve().parents[2]
FMU_DIR = REPO / "target" / "fmu"


def _path(env, default, build):
    path = Path(os.environ.get(env, default))
    if not path.is_file() and build:
        subprocess.run(["cargo", "fmu", *build], cwd=REPO, check=True)
    if not path.is_file():
        pytest.fail(f"{path} does not exist: run `cargo fmu` (and `cargo fmu --vehicle`) first")
    return str(path)


@pytest.fixture(scope="module")
def pair():
    """(FMI 2.0, FMI 3.0) paths of WheelRail and Vehicle."""
    wr2 = _path("WHEELRAIL_FMU", FMU_DIR / "WheelRail.fmu", None)
    wr3 = _path("WHEELRAIL_FMU3", FMU_DIR / "fmi3" / "WheelRail.fmu", None)
    ve2 = _path("VEHICLE_FMU", FMU_DIR / "Vehicle.fmu", ["--vehicle"])
    ve3 = _path("VEHICLE_FMU3", FMU_DIR / "fmi3" / "Vehicle.fmu", ["--vehicle"])
    return {"wheelrail": (wr2, wr3), "vehicle": (ve2, ve3)}


@pytest.mark.parametrize("model", ["wheelrail", "vehicle"])
def test_fmpy_validates_the_fmi3_fmu(pair, model):
    fmu2, fmu3 = pair[model]
    assert validate_fmu(fmu3) == []
    md3 = read_model_description(fmu3)
    md2 = read_model_description(fmu2)
    assert md3.fmiVersion == "3.0"
    # Both interfaces, as in the FMI 2.0 FMU, with the same states and event indicators.
    assert md3.coSimulation is not None and md3.modelExchange is not None
    assert md2.modelExchange is not None
    assert md3.coSimulation.modelIdentifier == md2.coSimulation.modelIdentifier
    assert md3.modelExchange.modelIdentifier == md2.modelExchange.modelIdentifier
    assert md3.numberOfContinuousStates == md2.numberOfContinuousStates > 0
    assert md3.numberOfEventIndicators == md2.numberOfEventIndicators
    assert [d.variable.name for d in md3.derivatives] == [d.variable.name for d in md2.derivatives]
    # The same table: every FMI 2.0 variable with the same value reference and unit, plus
    # the independent variable FMI 3.0 requires and one variable per event indicator.
    v2 = {v.name: v for v in md2.modelVariables}
    v3 = {v.name: v for v in md3.modelVariables}
    assert set(v2) <= set(v3)
    extra = set(v3) - set(v2)
    indicators = {f"eventIndicator[{k + 1}]" for k in range(md2.numberOfEventIndicators)}
    assert extra - indicators in (set(), {"time"})
    assert indicators <= extra
    assert {e.variable.name for e in md3.eventIndicators} == indicators
    assert all(v3[n].causality == "local" for n in indicators)
    assert sum(v.causality == "independent" for v in md3.modelVariables) == 1
    types = {"Real": "Float64", "Integer": "Int32", "Boolean": "Boolean", "String": "String"}
    for name, v in v2.items():
        assert v3[name].valueReference == v.valueReference, name
        assert v3[name].type == types[v.type], name
        assert v3[name].unit == v.unit, name
        assert v3[name].causality == v.causality, name
    assert len(md3.outputs) == len(md2.outputs)
    # The binary under the FMI 3.0 platform tuple is the FMI 2.0 one.
    d2, d3 = extract(fmu2), extract(fmu3)
    try:
        ident = md3.coSimulation.modelIdentifier
        b2 = Path(d2, "binaries", "linux64", ident + ".so").read_bytes()
        b3 = Path(d3, "binaries", "x86_64-linux", ident + ".so").read_bytes()
        assert b2 == b3
        assert Path(d3, "documentation", "index.html").is_file()
    finally:
        shutil.rmtree(d2, ignore_errors=True)
        shutil.rmtree(d3, ignore_errors=True)


def _outputs(md):
    return [v.name for v in md.modelVariables
            if v.causality == "output" and v.type in ("Real", "Float64")]


def _assert_same_runs(r2, r3, names):
    """The FMI 3.0 run `r3` equals the FMI 2.0 run `r2`: the same output times, and every
    output in `names` finite and equal to rounding (1e-12 relative; the same binary and
    the same calls, in practice bit for bit)."""
    assert len(r2) == len(r3) > 100
    np.testing.assert_array_equal(r3["time"], r2["time"])
    for name in names:
        a = np.asarray(r3[name], dtype=float)
        b = np.asarray(r2[name], dtype=float)
        assert np.all(np.isfinite(a)), name
        np.testing.assert_allclose(a, b, rtol=1e-12, atol=1e-12 * max(1.0, np.max(np.abs(b))),
                                   err_msg=name)


def test_the_default_passage_through_fmi3_equals_fmi2(pair):
    fmu2, fmu3 = pair["wheelrail"]
    md2 = read_model_description(fmu2)
    names = _outputs(md2)
    r2 = simulate_fmu(fmu2, fmi_type="CoSimulation", output=names)
    r3 = simulate_fmu(fmu3, fmi_type="CoSimulation", output=names)
    _assert_same_runs(r2, r3, names)
    assert np.ptp(np.asarray(r3["contact.left.N"], dtype=float)) > 1e3


# FMPy's Model Exchange of both FMI versions with the same solver settings (CVode, the
# relative tolerance of test_model_exchange.py, output every 1e-4 s over 0.1 s): the same
# binary and the same model code behind both, so the runs agree to rounding; measured: bit
# for bit.
ME_SETTINGS = dict(fmi_type="ModelExchange", solver="CVode", relative_tolerance=1e-8,
                   stop_time=0.1, output_interval=1e-4)


@pytest.mark.parametrize("model", ["wheelrail", "vehicle"])
def test_fmi3_model_exchange_through_fmpy_equals_fmi2(pair, model):
    fmu2, fmu3 = pair[model]
    names = _outputs(read_model_description(fmu2))
    r2 = simulate_fmu(fmu2, output=names, **ME_SETTINGS)
    r3 = simulate_fmu(fmu3, output=names, **ME_SETTINGS)
    _assert_same_runs(r2, r3, names)
    # The states move: the wheel rolls over the track, the vehicle settles on its springs.
    moving = "contact.left.N" if model == "wheelrail" else "bogie.left.z"
    assert np.ptp(np.asarray(r3[moving], dtype=float)) > 0


def _load_cosim_fmpy():
    spec = importlib.util.spec_from_file_location("cosim_fmpy", REPO / "examples" / "cosim_fmpy.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


COSIM = _load_cosim_fmpy()


class Fmu3(COSIM.Fmu):
    """examples/cosim_fmpy.py's FMU wrapper on FMPy's FMU3Slave (Float64 by name)."""

    def __init__(self, path, name):
        self.md = read_model_description(str(path))
        self.dir = extract(str(path))
        self.vr = {v.name: v.valueReference for v in self.md.modelVariables}
        self.slave = FMU3Slave(guid=self.md.guid, unzipDirectory=self.dir,
                               modelIdentifier=self.md.coSimulation.modelIdentifier,
                               instanceName=name)
        self.slave.instantiate()

    def get(self, *names):
        return self.slave.getFloat64([self.vr[n] for n in names])

    def set(self, names, values):
        self.slave.setFloat64([self.vr[n] for n in names], list(values))


def cosimulate3(wheelrail_fmu, vehicle_fmu, step, stop):
    """examples/cosim_fmpy.py's Gauss-Seidel master without input interpolation (FMI 3.0
    has no fmi3SetRealInputDerivatives) through FMPy's FMI 3.0 API."""
    cosim = COSIM
    wr = Fmu3(wheelrail_fmu, "wheelrail")
    ve = Fmu3(vehicle_fmu, "vehicle")
    try:
        wr.slave.setInt32([wr.vr["coupling.mode"]], [1])
        # The same RK4 step as cosim_fmpy's master (the monolithic reference's 1e-5 s).
        wr.slave.setFloat64([wr.vr["solver.rk4_step"]], [1e-5])
        for f in (wr, ve):
            f.slave.enterInitializationMode(startTime=0.0)
        iterations = cosim.initialize(wr, ve)
        for f in (wr, ve):
            f.slave.exitInitializationMode()
        out = {"t": [], "N_left": [], "N_right": [], "bogie_left_z": []}

        def record(t):
            n = wr.get(*cosim.N)
            out["t"].append(t)
            out["N_left"].append(n[0])
            out["N_right"].append(n[1])
            out["bogie_left_z"].append(ve.get(cosim.Z[0])[0])

        n_steps = int(round(stop / step))
        for s in range(n_steps):
            t = s * step
            wr.set(cosim.Z, ve.get(*cosim.Z))
            wr.set(cosim.V, ve.get(*cosim.V))
            ve.set(cosim.F, wr.get(*cosim.F))
            record(t)
            ve.slave.doStep(currentCommunicationPoint=t, communicationStepSize=step)
            wr.set(cosim.Z, ve.get(*cosim.Z))
            wr.set(cosim.V, ve.get(*cosim.V))
            wr.slave.doStep(currentCommunicationPoint=t, communicationStepSize=step)
        record(n_steps * step)
        result = {k: np.array(v) for k, v in out.items()}
        result["init_iterations"] = iterations
        return result
    finally:
        wr.close()
        ve.close()


def test_the_coupled_pair_through_an_fmi3_master_matches_the_fmi2_coupling(pair):
    (wr2, wr3), (ve2, ve3) = pair["wheelrail"], pair["vehicle"]
    step, stop = 2e-4, 0.02
    r2 = COSIM.cosimulate(wr2, ve2, step=step, stop=stop, interpolate=False)
    r3 = cosimulate3(wr3, ve3, step=step, stop=stop)
    assert r3["init_iterations"] == r2["init_iterations"] < 10
    np.testing.assert_array_equal(r3["t"], r2["t"])
    for key in ("N_left", "N_right", "bogie_left_z"):
        scale = max(1.0, np.max(np.abs(r2[key])))
        np.testing.assert_allclose(r3[key], r2[key], rtol=1e-12, atol=1e-12 * scale, err_msg=key)
    # A real coupled run: the pair carries the vehicle and the contact is excited.
    assert np.min(r3["N_left"]) > 0
    assert np.ptp(r3["N_left"]) > 1e2


def test_fmi3_fmu_state_round_trip_through_fmpy(pair):
    _, wr3 = pair["wheelrail"]
    f = Fmu3(wr3, "state")
    try:
        f.slave.enterInitializationMode(startTime=0.0)
        f.slave.exitInitializationMode()
        h = 1e-4
        for k in range(10):
            f.slave.doStep(currentCommunicationPoint=k * h, communicationStepSize=h)
        state = f.slave.getFMUState()
        blob = f.slave.serializeFMUState(state)
        for k in range(10, 20):
            f.slave.doStep(currentCommunicationPoint=k * h, communicationStepSize=h)
        reference = f.get("contact.left.N", "wheel.left.z")
        restored = f.slave.deserializeFMUState(blob)
        f.slave.setFMUState(restored)
        for k in range(10, 20):
            f.slave.doStep(currentCommunicationPoint=k * h, communicationStepSize=h)
        assert f.get("contact.left.N", "wheel.left.z") == reference
        f.slave.freeFMUState(state)
        f.slave.freeFMUState(restored)
    finally:
        f.close()


def test_bouncing_ball_from_one_definition_as_fmi2_and_fmi3():
    """fmi2-export's example, exported by both macros from one table (its README)."""
    fmu2 = _path("BOUNCING_BALL_FMU", FMU_DIR / "BouncingBall.fmu", ["--example", "bouncing_ball"])
    fmu3 = _path("BOUNCING_BALL_FMU3", FMU_DIR / "fmi3" / "BouncingBall.fmu",
                 ["--example", "bouncing_ball"])
    assert validate_fmu(fmu3) == []
    r2 = simulate_fmu(fmu2, fmi_type="CoSimulation", stop_time=3.0, output_interval=1e-2)
    r3 = simulate_fmu(fmu3, stop_time=3.0, output_interval=1e-2)
    np.testing.assert_array_equal(r3["time"], r2["time"])
    np.testing.assert_array_equal(r3["h"], r2["h"])
    # It bounces: back up after the first impact at t1 = sqrt(2 h0 / g) = 0.4515 s.
    h = np.asarray(r3["h"])
    t = np.asarray(r3["time"])
    assert h[0] == 1.0 and np.min(h) >= 0.0
    assert np.max(h[(t > 0.5) & (t < 1.5)]) > 0.3
    # Model Exchange with its state event (the bounce, found by FMPy from the event
    # indicator, re-initialized in fmi3UpdateDiscreteStates): equal to FMI 2.0's.
    me = dict(fmi_type="ModelExchange", stop_time=3.0, output_interval=1e-2)
    m2 = simulate_fmu(fmu2, **me)
    m3 = simulate_fmu(fmu3, **me)
    np.testing.assert_array_equal(m3["time"], m2["time"])
    np.testing.assert_array_equal(m3["h"], m2["h"])
    assert len(m3) > len(r3), "the event instants are extra output rows"
    assert np.max(np.asarray(m3["h"])[(m3["time"] > 0.5) & (m3["time"] < 1.5)]) > 0.3
