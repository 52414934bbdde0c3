"""WheelRail.fmu's Model Exchange interface seen by FMPy: the FMU validates with both
interfaces, and FMPy's own CVode integrating the model (Model Exchange) gives the peak
normal forces of the Co-Simulation run (the model's RK4, internal step 1e-5 s) of the
default passage within 0.1 %.

Run after `cargo fmu`:

    python -m pytest tests/python/test_model_exchange.py

WHEELRAIL_FMU overrides the FMU path (default: target/fmu/WheelRail.fmu under the repo root;
the fixture `fmu` of conftest.py).
"""

import time

import numpy as np
import pytest
from fmpy import read_model_description, simulate_fmu
from fmpy.validation import validate_fmu

FORCES = ["contact.left.N", "contact.right.N"]
# The default passage: the model's DefaultExperiment (0.5 s), sampled every 1e-4 s (its
# stepSize, the communication step of `cargo fmu run`) in both interfaces.
INTERVAL = 1e-4
# CVode's relative tolerance; the absolute tolerances are rtol x the nominals (FMPy), i.e.
# ~1.5e-11 m on the displacements, ~1.4e-8 m/s on the velocities.
RTOL = 1e-8


def test_validate_fmu_reports_no_problems_with_both_interfaces(fmu):
    assert validate_fmu(fmu) == []
    md = read_model_description(fmu, validate=True)
    assert md.modelExchange is not None and md.coSimulation is not None
    assert md.modelExchange.modelIdentifier == "WheelRail"
    assert md.numberOfContinuousStates == 12
    assert md.numberOfEventIndicators == 2
    states = [d.variable.derivative.name for d in md.derivatives]
    assert states[:2] == ["state.wheelset.z", "state.wheelset.phi"]
    assert all(d.variable.name == f"der({s})" for d, s in zip(md.derivatives, states))


def _peaks(result):
    return {name: float(np.max(np.asarray(result[name], dtype=float))) for name in FORCES}


def test_model_exchange_cvode_agrees_with_co_simulation_rk4(fmu):
    start = time.process_time()
    # Co-Simulation at RK4 1e-5 s (the automatic default, 1.25e-4 s, is within 0.1 % on
    # the peaks but ~1e-3 of the peak on the whole history: more than this test allows).
    cs = simulate_fmu(fmu, fmi_type="CoSimulation", output_interval=INTERVAL, output=FORCES,
                      start_values={"solver.rk4_step": 1e-5})
    cs_cpu = time.process_time() - start
    start = time.process_time()
    me = simulate_fmu(fmu, fmi_type="ModelExchange", solver="CVode", relative_tolerance=RTOL,
                      output_interval=INTERVAL, output=FORCES)
    me_cpu = time.process_time() - start
    assert me["time"][-1] == pytest.approx(cs["time"][-1], abs=1e-12)
    cs_peak, me_peak = _peaks(cs), _peaks(me)
    for name in FORCES:
        rel = abs(me_peak[name] - cs_peak[name]) / cs_peak[name]
        print(f"{name}: peak {me_peak[name]:.3f} N (ME, CVode rtol {RTOL:g}) against "
              f"{cs_peak[name]:.3f} N (CS, RK4): {100 * rel:.2e} %")
        assert rel <= 1e-3, name
    print(f"CPU: Co-Simulation {cs_cpu:.2f} s, Model Exchange (CVode) {me_cpu:.2f} s")
    # The whole history, not only the peaks: on the Co-Simulation grid (Model Exchange adds
    # a sample before and after each event - the left wheel loses contact after the bridged
    # flat - between grid times; those are left out), the same forces to well within 0.1 %
    # of the static load.
    t_me, t_cs = np.asarray(me["time"], dtype=float), np.asarray(cs["time"], dtype=float)
    # The last Model Exchange sample at or before each grid time (event samples lie between).
    keep = np.searchsorted(t_me, t_cs + 1e-12, side="right") - 1
    assert np.allclose(t_me[keep], t_cs, rtol=0, atol=1e-12)
    for name in FORCES:
        a, b = np.asarray(me[name], dtype=float)[keep], np.asarray(cs[name], dtype=float)
        assert np.max(np.abs(a - b)) <= 1e-3 * b[0], name


def test_contact_loss_and_recovery_are_state_events(fmu):
    # A 1.5 mm flat at 20 m/s lifts the left wheel off twice in 0.1 s (default contact input).
    settings = {"wheel.left.flat.depth": 1.5e-3, "vehicle.speed": 20.0}
    outputs = ["contact.left.N", "contact.left.penetration"]
    cs = simulate_fmu(fmu, fmi_type="CoSimulation", stop_time=0.1, output_interval=1e-5,
                      start_values=settings, output=outputs)
    me = simulate_fmu(fmu, fmi_type="ModelExchange", solver="CVode", relative_tolerance=RTOL,
                      stop_time=0.1, output_interval=1e-5, start_values=settings,
                      output=outputs)
    # Co-Simulation: the sign changes of the penetration, interpolated linearly between the
    # 1e-5 s samples.
    t, p = np.asarray(cs["time"]), np.asarray(cs["contact.left.penetration"])
    k = np.where(np.sign(p[:-1]) != np.sign(p[1:]))[0]
    crossings = t[k] - p[k] * (t[k + 1] - t[k]) / (p[k + 1] - p[k])
    # Model Exchange: FMPy records every event twice (before and after the event update),
    # so each event is a repeated time.
    t_me = np.asarray(me["time"])
    events = t_me[1:][np.diff(t_me) == 0]
    print(f"events at {events} s; CS crossings at {crossings} s")
    # Each loss and each recovery is one crossing (4 with the default contact input).
    assert len(crossings) >= 4 and len(crossings) % 2 == 0, crossings
    assert len(events) >= len(crossings), events
    # Each crossing is an event: CVode locates the roots of the event indicator; the linear
    # interpolation of the CS samples is good to ~1e-7 s here (measured: 6e-8 s at most).
    nearest = np.array([np.min(np.abs(events - c)) for c in crossings])
    assert np.max(nearest) <= 1e-6, (events, crossings)
    # The other events are time events at the corners of the wheel-centre trajectory (the
    # pivots over the flat), announced by the FMU in advance: the wheel is in contact
    # there, the penetration far from its root.
    others = np.array([e for e in events if np.min(np.abs(crossings - e)) > 1e-6])
    assert len(others) == len(events) - len(crossings) >= 1, (events, crossings)
    assert np.min(np.abs(np.interp(others, t, p))) > 1e-7, others
    n_cs, n_me = np.max(cs["contact.left.N"]), np.max(me["contact.left.N"])
    assert abs(n_me - n_cs) <= 1e-3 * n_cs
    assert np.min(me["contact.left.N"]) == 0.0, "the wheel does lift off"
