"""The packaged WheelRail.fmu seen by FMPy (the FMI project's reference Python importer).

Run after `cargo fmu`:

    python -m pytest tests/python

WHEELRAIL_FMU overrides the FMU path (default: target/fmu/WheelRail.fmu under the repo root).
"""

import ctypes
import math
import zipfile
from pathlib import Path

import numpy as np
import pytest
from fmpy import read_model_description, simulate_fmu
from fmpy.validation import validate_fmu

REPO = Path(__file__).resolve().parents[2]
COMMITTED_DESCRIPTION = REPO / "modelDescription" / "modelDescription.xml"

# FMI 2.0 common functions (25) and Co-Simulation functions (9): the 34 symbols a CS FMU
# binary must export (FMI 2.0.4 sections 2.1 and 4.2).
FMI2_CS_FUNCTIONS = [
    "fmi2GetTypesPlatform", "fmi2GetVersion", "fmi2SetDebugLogging", "fmi2Instantiate",
    "fmi2FreeInstance", "fmi2SetupExperiment", "fmi2EnterInitializationMode",
    "fmi2ExitInitializationMode", "fmi2Terminate", "fmi2Reset", "fmi2GetReal",
    "fmi2GetInteger", "fmi2GetBoolean", "fmi2GetString", "fmi2SetReal", "fmi2SetInteger",
    "fmi2SetBoolean", "fmi2SetString", "fmi2GetFMUstate", "fmi2SetFMUstate",
    "fmi2FreeFMUstate", "fmi2SerializedFMUstateSize", "fmi2SerializeFMUstate",
    "fmi2DeSerializeFMUstate", "fmi2GetDirectionalDerivative",
    "fmi2SetRealInputDerivatives", "fmi2GetRealOutputDerivatives", "fmi2DoStep",
    "fmi2CancelStep", "fmi2GetStatus", "fmi2GetRealStatus", "fmi2GetIntegerStatus",
    "fmi2GetBooleanStatus", "fmi2GetStringStatus",
]
# The ten Model Exchange functions (FMI 2.0.4 section 3.2): WheelRail.fmu offers both.
FMI2_ME_FUNCTIONS = [
    "fmi2EnterEventMode", "fmi2NewDiscreteStates", "fmi2EnterContinuousTimeMode",
    "fmi2CompletedIntegratorStep", "fmi2SetTime", "fmi2SetContinuousStates",
    "fmi2GetEventIndicators", "fmi2GetContinuousStates", "fmi2GetDerivatives",
    "fmi2GetNominalsOfContinuousStates",
]


@pytest.fixture(scope="module")
def md(fmu):
    return read_model_description(fmu, validate=True)


def test_committed_description_passes_fmpy_validation():
    # Needs no binary: validates modelDescription/ as an extracted FMU directory
    # (XSD schema, names, start values, causality/variability, units, ModelStructure).
    assert validate_fmu(str(COMMITTED_DESCRIPTION.parent)) == []


def test_validate_fmu_reports_no_problems(fmu):
    assert validate_fmu(fmu) == []


def test_fmu_carries_the_committed_description(fmu):
    with zipfile.ZipFile(fmu) as archive:
        packaged = archive.read("modelDescription.xml")
    assert packaged == COMMITTED_DESCRIPTION.read_bytes(), (
        "the FMU's modelDescription.xml differs from the committed copy: "
        "run `cargo fmu --write-description` and `cargo fmu`"
    )


def test_read_model_description(md):
    assert md.fmiVersion == "2.0"
    # Both interfaces (test_model_exchange.py checks Model Exchange).
    assert md.modelExchange is not None and md.modelExchange.modelIdentifier == "WheelRail"
    cs = md.coSimulation
    assert cs is not None and cs.modelIdentifier == "WheelRail"
    assert cs.canGetAndSetFMUstate and cs.canSerializeFMUstate
    assert not cs.needsExecutionTool
    assert md.guid.startswith("{") and md.guid.endswith("}") and len(md.guid) == 38
    names = [v.name for v in md.modelVariables]
    assert len(names) == len(set(names))
    vrs = [v.valueReference for v in md.modelVariables]
    assert vrs == sorted(set(vrs)), "value references unique and sorted"
    outputs = [v for v in md.modelVariables if v.causality == "output"]
    assert outputs, "the FMU has outputs"
    assert [u.variable for u in md.outputs] == outputs
    de = md.defaultExperiment
    assert de is not None and float(de.stopTime) > float(de.startTime)
    assert float(de.stepSize) > 0


def test_binary_exports_every_cs_and_me_function(fmu, tmp_path):
    with zipfile.ZipFile(fmu) as archive:
        archive.extract("binaries/linux64/WheelRail.so", tmp_path)
    library = ctypes.CDLL(str(tmp_path / "binaries" / "linux64" / "WheelRail.so"))
    missing = [name for name in FMI2_CS_FUNCTIONS + FMI2_ME_FUNCTIONS
               if not hasattr(library, name)]
    assert missing == [], f"missing exports: {missing}"


def test_simulate_default_experiment(fmu, md):
    de = md.defaultExperiment
    start, stop, step = float(de.startTime), float(de.stopTime), float(de.stepSize)
    result = simulate_fmu(fmu, fmi_type="CoSimulation")
    time = result["time"]
    assert time[0] == pytest.approx(start, abs=1e-12)
    assert time[-1] == pytest.approx(stop, rel=1e-9, abs=1e-12)
    # FMPy 0.3 steps a CS FMU with output_interval = the default experiment's stepSize,
    # doubled until there are at most 1000 steps, and records one row per communication point.
    interval = step
    while (stop - start) / interval > 1000:
        interval *= 2
    expected_rows = round((stop - start) / interval) + 1
    assert abs(len(time) - expected_rows) <= 1, (len(time), expected_rows)
    assert np.all(np.diff(time) > 0)
    real_outputs = [v.name for v in md.modelVariables
                    if v.causality == "output" and v.type == "Real"]
    for name in real_outputs:
        values = np.asarray(result[name], dtype=float)
        assert np.all(np.isfinite(values)), f"{name} is not finite"
    assert not math.isnan(float(np.asarray(result[real_outputs[0]])[-1]))


SMOOTH = {"wheel.left.profile_file": "", "wheel.right.profile_file": ""}


def test_without_irregularity_normal_forces_stay_static(fmu):
    result = simulate_fmu(fmu, fmi_type="CoSimulation", stop_time=0.05, output_interval=1e-3,
                          start_values=SMOOTH, output=["contact.left.N", "contact.right.N"])
    for name in ("contact.left.N", "contact.right.N"):
        n = result[name]
        assert n[0] > 30e3
        assert np.max(np.abs(n - n[0])) <= 1e-9 * n[0], name
    # Below the balance speed the inner (left) wheel carries more.
    assert result["contact.left.N"][0] > result["contact.right.N"][0]


def _step_manually(fmu_path, md, times, start_values):
    """Steps the FMU through the communication points `times` with FMPy's FMU2Slave."""
    from fmpy import extract
    from fmpy.fmi2 import FMU2Slave
    vr = {v.name: v.valueReference for v in md.modelVariables}
    unzipdir = extract(fmu_path)
    slave = FMU2Slave(guid=md.guid, unzipDirectory=unzipdir,
                      modelIdentifier=md.coSimulation.modelIdentifier, instanceName="manual")
    slave.instantiate()
    try:
        for name, value in start_values.items():
            if isinstance(value, str):
                slave.setString([vr[name]], [value])
            elif isinstance(value, int):
                slave.setInteger([vr[name]], [value])
            else:
                slave.setReal([vr[name]], [value])
        slave.setupExperiment(startTime=times[0])
        slave.enterInitializationMode()
        slave.exitInitializationMode()
        out = []
        for t0, t1 in zip(times[:-1], times[1:]):
            slave.doStep(currentCommunicationPoint=t0, communicationStepSize=t1 - t0)
            out.append(slave.getReal([vr["contact.left.N"]])[0])
        slave.terminate()
    finally:
        slave.freeInstance()
    return np.array(out)


def test_variable_communication_steps_match_fixed_steps(fmu, md):
    # DOPRI5 with a tight tolerance: the communication grid must not change the solution
    # beyond the integrator tolerance. Compare on the common points of both grids.
    start = {"solver.method": 2, "solver.relative_tolerance": 1e-9,
             "solver.absolute_tolerance": 1e-13, "wheel.left.flat.depth": 0.2e-3}
    fixed = np.linspace(0.0, 0.04, 401)
    rng = np.random.default_rng(7)
    steps = rng.uniform(0.5e-4, 1.5e-4, 600)
    variable = np.concatenate([[0.0], np.cumsum(steps)])
    variable = variable[variable < 0.04]
    # Include every 10th fixed point so both runs report there.
    variable = np.unique(np.concatenate([variable, fixed[::10], [0.04]]))
    n_fixed = _step_manually(fmu, md, list(fixed), start)
    n_variable = _step_manually(fmu, md, list(variable), start)
    common = fixed[::10][1:]
    a = n_fixed[[int(round(t / 1e-4)) - 1 for t in common]]
    idx = {round(t, 12): k for k, t in enumerate(variable[1:])}
    b = n_variable[[idx[round(t, 12)] for t in common]]
    scale = np.max(np.abs(a))
    assert np.max(np.abs(a - b)) <= 1e-6 * scale, np.max(np.abs(a - b)) / scale


def test_discrete_track_simulates_in_fmpy(fmu, md):
    """track.model = 1 through FMPy: every Real output finite, the support force of the
    nearest sleeper positive (compression) and its share of the wheel load, and the rail
    under the wheel deflected more than at the distant observation point."""
    result = simulate_fmu(fmu, fmi_type="CoSimulation", stop_time=0.05, output_interval=1e-3,
                          start_values={"track.model": 1})
    real_outputs = [v.name for v in md.modelVariables
                    if v.causality == "output" and v.type == "Real"]
    for name in real_outputs:
        assert np.all(np.isfinite(np.asarray(result[name], dtype=float))), f"{name}"
    n = np.asarray(result["contact.left.N"], dtype=float)
    support = np.asarray(result["sleeper.left.support_force"], dtype=float)
    assert np.all(support > 0.05 * n) and np.all(support < n), (support.min(), support.max())
    under = np.asarray(result["rail.left.z"], dtype=float)
    far = np.asarray(result["rail.left.z_observation"], dtype=float)
    assert np.all(under < 0) and np.all(np.abs(far) < 0.1 * np.abs(under))
