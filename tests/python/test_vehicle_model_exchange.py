"""Vehicle.fmu's Model Exchange interface seen by FMPy (docs/model_exchange.md, "Vehicle.fmu"):
the FMU validates with both interfaces and declares its six states, their derivatives'
dependencies and no event indicators; FMPy's CVode integrating it (Model Exchange) gives the
state histories of the Co-Simulation run (the FMU's RK4, 1e-5 s); an importer's own RK4
with that step, through the packaged binary's Model Exchange functions, gives them to
rounding.

Needs target/fmu/Vehicle.fmu (`cargo fmu --vehicle`; built here when missing). VEHICLE_FMU
overrides the path.

    python -m pytest tests/python/test_vehicle_model_exchange.py
"""

import os
import subprocess
from ctypes import POINTER, c_double
from pathlib import Path

import numpy as np
import pytest
from fmpy import extract, read_model_description, simulate_fmu
from fmpy.fmi2 import FMU2Model
from fmpy.validation import validate_fmu

REPO = Path(__file__).resolve().parents[2]

STATES = ["state.bogie.z", "state.bogie.phi", "state.coach.z",
          "state.bogie.v", "state.bogie.omega", "state.coach.v"]
# Off the static balance (about 45.6 kN a side): a net 0.7 kN up and a 4 kN difference, so
# the vehicle rises slowly and rolls (the bogie frame's roll on the secondary springs,
# 22 rad/s); the upper ends start at -30 mm.
SETTINGS = {"init.bogie.left.z": -0.03, "init.bogie.right.z": -0.03,
            "suspension.left.F": 4.8e4, "suspension.right.F": 4.4e4}
STOP, INTERVAL = 0.5, 1e-4
# CVode's relative tolerance (absolute: rtol x the nominals, 1.8e-11 m on the
# displacements, 1.3e-10 m/s on the velocities).
RTOL = 1e-10


@pytest.fixture(scope="module")
def vehicle():
    path = Path(os.environ.get("VEHICLE_FMU", REPO / "target" / "fmu" / "Vehicle.fmu"))
    if not path.is_file():
        subprocess.run(["cargo", "fmu", "--vehicle"], cwd=REPO, check=True)
    return str(path)


def test_validate_fmu_reports_no_problems_with_both_interfaces(vehicle):
    assert validate_fmu(vehicle) == []
    md = read_model_description(vehicle, validate=True)
    assert md.modelExchange is not None and md.coSimulation is not None
    assert md.modelExchange.modelIdentifier == md.coSimulation.modelIdentifier == "Vehicle"
    assert md.numberOfEventIndicators == 0
    assert [d.variable.derivative.name for d in md.derivatives] == STATES
    assert all(d.variable.name == f"der({s})" for d, s in zip(md.derivatives, STATES))
    deps = {d.variable.name: sorted(v.name for v in d.dependencies) for d in md.derivatives}
    assert deps["der(state.bogie.z)"] == ["state.bogie.v"]
    assert deps["der(state.bogie.omega)"] == sorted(
        ["state.bogie.phi", "state.bogie.omega", "suspension.left.F", "suspension.right.F"])
    assert deps["der(state.coach.v)"] == sorted(
        ["state.bogie.z", "state.coach.z", "state.bogie.v", "state.coach.v"])
    # No output depends on an input (no direct feed-through), each on states only.
    outputs = {o.variable.name: [v.name for v in o.dependencies] for o in md.outputs}
    assert len(outputs) == 11
    assert all(v in STATES for names in outputs.values() for v in names), outputs
    assert sorted(outputs["bogie.left.z"]) == ["state.bogie.phi", "state.bogie.z"]
    # The states and derivatives (initial calculated: the vehicle at rest) are initial
    # unknowns.
    initial = {u.variable.name for u in md.initialUnknowns}
    assert set(STATES) | {f"der({s})" for s in STATES} <= initial


def _histories(result):
    return np.column_stack([np.asarray(result[s], dtype=float) for s in STATES])


def test_model_exchange_cvode_agrees_with_co_simulation_rk4(vehicle):
    cs = simulate_fmu(vehicle, fmi_type="CoSimulation", stop_time=STOP,
                      output_interval=INTERVAL, start_values=SETTINGS, output=STATES)
    me = simulate_fmu(vehicle, fmi_type="ModelExchange", solver="CVode",
                      relative_tolerance=RTOL, stop_time=STOP, output_interval=INTERVAL,
                      start_values=SETTINGS, output=STATES)
    # No events: the same grid.
    assert len(me["time"]) == len(cs["time"])
    assert np.allclose(me["time"], cs["time"], rtol=0, atol=1e-12)
    x_cs, x_me = _histories(cs), _histories(me)
    scale = np.max(np.abs(x_cs), axis=0)
    error = np.max(np.abs(x_me - x_cs), axis=0) / scale
    for name, s, e in zip(STATES, scale, error):
        print(f"{name}: largest |x| {s:.3e}, largest difference / |x| {e:.2e}")
    # RK4 at 1e-5 s on modes of at most 22 rad/s is exact to ~(22 x 1e-5)^4 ~ 1e-14
    # relative per period, so the difference is CVode's global error, a small multiple of
    # its tolerance over 0.5 s: 1e-6 of each state's magnitude leaves a wide margin.
    assert np.all(error <= 1e-6), error
    # The run moved: the bogie rose and rolled.
    assert x_cs[-1, 0] - x_cs[0, 0] > 1e-3
    assert scale[4] > 1e-2


def test_importer_rk4_through_the_binary_reproduces_co_simulation(vehicle):
    stop, dt = 0.05, 1e-5
    cs = simulate_fmu(vehicle, fmi_type="CoSimulation", stop_time=stop,
                      output_interval=INTERVAL, start_values=SETTINGS, output=STATES)
    md = read_model_description(vehicle)
    vr = {v.name: v.valueReference for v in md.modelVariables}
    assert md.defaultExperiment is not None
    unzipdir = extract(vehicle)
    fmu = FMU2Model(guid=md.guid, unzipDirectory=unzipdir,
                    modelIdentifier=md.modelExchange.modelIdentifier, instanceName="rk4")
    fmu.instantiate()
    try:
        fmu.setReal([vr[k] for k in SETTINGS], list(SETTINGS.values()))
        fmu.setupExperiment(startTime=0.0)
        fmu.enterInitializationMode()
        assert fmu.getReal([vr["solver.rk4_step"]]) == [dt], "Co-Simulation's step"
        fmu.exitInitializationMode()
        flags = fmu.newDiscreteStates()
        assert not flags[0], "no further event iteration needed"
        fmu.enterContinuousTimeMode()
        nx = len(md.derivatives)
        x, dx, y_in = np.zeros(nx), np.zeros(nx), np.zeros(nx)

        def pointer(a):
            return a.ctypes.data_as(POINTER(c_double))

        def rhs(t, y):
            fmu.setTime(t)
            y_in[:] = y
            fmu.setContinuousStates(pointer(y_in), nx)
            fmu.getDerivatives(pointer(dx), nx)
            return dx.copy()

        fmu.getContinuousStates(pointer(x), nx)
        history = [x.copy()]
        substeps = round(INTERVAL / dt)
        for k in range(round(stop / INTERVAL)):
            for j in range(substeps):
                t = k * INTERVAL + j * dt
                k1 = rhs(t, x)
                k2 = rhs(t + dt / 2, x + dt / 2 * k1)
                k3 = rhs(t + dt / 2, x + dt / 2 * k2)
                k4 = rhs(t + dt, x + dt * k3)
                x = x + dt / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
            history.append(x.copy())
        fmu.terminate()
    finally:
        fmu.freeInstance()
    x_me, x_cs = np.array(history), _histories(cs)
    assert x_me.shape == x_cs.shape
    scale = np.max(np.abs(x_cs), axis=0)
    error = np.max(np.abs(x_me - x_cs), axis=0) / scale
    print(f"importer RK4 against Co-Simulation, largest difference / |x|: {error}")
    # The same scheme, step and right-hand side: rounding only (the update's summation
    # order differs: numpy's against the FMU's).
    assert np.all(error <= 1e-11), error
