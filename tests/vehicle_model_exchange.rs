//! Vehicle.fmu's FMI 2.0 Model Exchange (docs/model_exchange.md, "Vehicle.fmu"), driven
//! through `vehicle_fmu::c_api` (the very expansion `Vehicle.so` exports) as a C importer
//! would, and through the slave for the structure checks:
//!
//! - the declared dependencies of every derivative and output are those of the dynamics
//!   (each state and input perturbed alone), and `fmi2GetDirectionalDerivative` gives the
//!   exact Jacobian on states and inputs;
//! - an importer's own RK4 with the step Co-Simulation uses inside reproduces the
//!   Co-Simulation run to rounding, under primary forces that ramp (set as values and
//!   input derivatives in Co-Simulation, as functions of time in Model Exchange);
//! - each interface refuses the other one's functions, and Model Exchange's own rules
//!   hold (states not settable by `fmi2SetReal`, `nx` checked, nominals constant and
//!   physical).
//!
//! Variables are looked up by name in the table.

use std::ffi::CString;
use std::ptr::{null, null_mut};

use fmi2_export::guid::interface_guid_with;
use fmi2_export::model_exchange::{continuous_states, ModelExchange};
use fmi2_export::slave::{Causality, CoSimSlave, NoLog, VariableAccess, VariableKind};
use fmi2_export::types::*;
use vehicle_fmu::c_api as api;
use vehicle_fmu::{model_info, VehicleSlave, MODEL_EXCHANGE};

mod hardening_support;
use hardening_support::{callbacks, poisoned_event_info, rk4_step, Recorder};

use fmi2Status::*;

/// The vehicle's continuous states.
const NX: usize = 6;

/// Value reference of the vehicle's variable `name`.
fn vr(name: &str) -> u32 {
    model_info()
        .variables
        .iter()
        .find(|v| v.name == name)
        .unwrap_or_else(|| panic!("Vehicle has no variable named {name:?}"))
        .value_reference
}

fn name(vr: u32) -> &'static str {
    model_info().variable(vr).expect("declared").name
}

/// `(state, derivative)` value references, in the order of the state vector.
fn state_rows() -> Vec<(u32, u32)> {
    continuous_states(model_info())
        .map(|cs| (cs.state, cs.derivative))
        .collect()
}

/// The Real inputs (the primary forces).
fn inputs() -> Vec<u32> {
    model_info()
        .variables
        .iter()
        .filter(|v| v.causality == Causality::Input && matches!(v.kind, VariableKind::Real { .. }))
        .map(|v| v.value_reference)
        .collect()
}

// ---------------------------------------------------------------------------- structure

/// A vehicle initialized as a Model Exchange instance, off its rest: the upper ends at
/// -30/-31 mm, every velocity non-zero, the car body displaced, the forces not the static
/// ones.
fn moving_vehicle() -> (VehicleSlave, [f64; NX]) {
    let mut s = VehicleSlave::instantiate(None).unwrap();
    s.set_interface(fmi2_export::slave::Interface::ModelExchange);
    s.set_real(vr("init.bogie.left.z"), -0.03).unwrap();
    s.set_real(vr("init.bogie.right.z"), -0.031).unwrap();
    s.setup_experiment(None, 0.0, None).unwrap();
    s.enter_initialization_mode(&mut NoLog).unwrap();
    s.exit_initialization_mode(&mut NoLog).unwrap();
    s.set_time(0.01).unwrap();
    let mut x = [0.0; NX];
    s.continuous_states(&mut x).unwrap();
    x[2] += 2e-3;
    for (k, v) in x.iter_mut().enumerate().skip(3) {
        *v = 1e-2 * (k as f64 - 2.0);
    }
    s.set_continuous_states(&x).unwrap();
    for (f, value) in inputs().into_iter().zip([4.8e4, 4.3e4]) {
        s.set_real(f, value).unwrap();
    }
    (s, x)
}

/// Every unknown of the declaration (derivatives and outputs) with its row's getter.
fn unknowns() -> Vec<u32> {
    let outputs = model_info()
        .variables
        .iter()
        .filter(|v| v.causality == Causality::Output)
        .map(|v| v.value_reference);
    state_rows()
        .into_iter()
        .map(|r| r.1)
        .chain(outputs)
        .collect()
}

fn read(s: &mut VehicleSlave, unknowns: &[u32]) -> Vec<f64> {
    unknowns.iter().map(|&u| s.get_real(u).unwrap()).collect()
}

/// The unknowns with known `j` (state `x[j]` for `j < NX`, else the input `known`) moved
/// by `h`; the known is put back.
fn perturbed(
    s: &mut VehicleSlave,
    x: &[f64; NX],
    j: usize,
    known: u32,
    h: f64,
    unknowns: &[u32],
) -> Vec<f64> {
    if j < NX {
        let mut y = *x;
        y[j] += h;
        s.set_continuous_states(&y).unwrap();
        let changed = read(s, unknowns);
        s.set_continuous_states(x).unwrap();
        changed
    } else {
        let f = s.get_real(known).unwrap();
        s.set_real(known, f + h).unwrap();
        let changed = read(s, unknowns);
        s.set_real(known, f).unwrap();
        changed
    }
}

/// Every dependency `ModelStructure` declares (derivatives and outputs) is one of the
/// dynamics and no other: each known (state or input) moved alone changes exactly the
/// unknowns that declare it, with a wide gap between a dependency (>= 1e-6 in the
/// unknown's unit: `bogie.z` on its state moved by 1 um) and rounding (< 1e-11; measured
/// 9e-15).
#[test]
fn vehicle_dependencies_are_those_of_the_dynamics() {
    let (mut s, x) = moving_vehicle();
    let unknowns = unknowns();
    assert_eq!(unknowns.len(), NX + 11, "six derivatives, eleven outputs");
    for &u in &unknowns {
        assert!(
            MODEL_EXCHANGE.dependencies_of(u).is_some(),
            "{} declares its dependencies",
            name(u)
        );
    }
    let base = read(&mut s, &unknowns);
    let knowns: Vec<u32> = state_rows().iter().map(|r| r.0).chain(inputs()).collect();
    assert_eq!(knowns.len(), NX + 2);
    let (mut smallest_dependency, mut largest_other) = (f64::INFINITY, 0.0f64);
    for (j, &known) in knowns.iter().enumerate() {
        // 1 um or urad, 0.1 mm/s or mrad/s, 1 N.
        let h = [1e-6, 1e-4, 1.0][(j >= 3) as usize + (j >= NX) as usize];
        let changed = perturbed(&mut s, &x, j, known, h, &unknowns);
        for (k, &u) in unknowns.iter().enumerate() {
            let declared = MODEL_EXCHANGE.dependencies_of(u).unwrap().contains(&known);
            let change = (changed[k] - base[k]).abs();
            if declared {
                smallest_dependency = smallest_dependency.min(change);
            } else {
                largest_other = largest_other.max(change);
            }
            assert_eq!(
                change > 1e-7,
                declared,
                "{} on {}: changes by {change:e}, the description says it {}",
                name(u),
                name(known),
                if declared {
                    "depends"
                } else {
                    "does not depend"
                }
            );
        }
    }
    assert_eq!(read(&mut s, &unknowns), base, "everything is put back");
    println!(
        "smallest change of a dependency {smallest_dependency:e}, largest other {largest_other:e}"
    );
    assert!(smallest_dependency >= 0.99e-6 && largest_other < 1e-11);
}

/// `fmi2GetDirectionalDerivative` (through the C API, in Continuous-Time Mode) with every
/// state and input as known: the columns are the forward differences of the unknowns
/// (exact for this affine model, up to rounding), and zero exactly where no dependency is
/// declared.
#[test]
fn vehicle_directional_derivatives_are_the_exact_jacobian() {
    let (mut s, x) = moving_vehicle();
    let unknowns = unknowns();
    let base = read(&mut s, &unknowns);
    let fmu = Fmu::new(fmi2ModelExchange);
    fmu.set("init.bogie.left.z", -0.03);
    fmu.set("init.bogie.right.z", -0.031);
    fmu.start_model_exchange();
    assert_eq!(fmu.set_time(0.01), fmi2OK);
    assert_eq!(fmu.set_states(&x), fmi2OK);
    for (f, value) in inputs().into_iter().zip([4.8e4, 4.3e4]) {
        assert_eq!(fmu.set_vr(f, value), fmi2OK);
    }
    assert_eq!(fmu.ok_read(api::fmi2GetDerivatives, NX), base[..NX]);
    let knowns: Vec<u32> = state_rows().iter().map(|r| r.0).chain(inputs()).collect();
    for (j, &known) in knowns.iter().enumerate() {
        let mut column = vec![f64::NAN; unknowns.len()];
        let seed = 1.0;
        let status = unsafe {
            api::fmi2GetDirectionalDerivative(
                fmu.c,
                unknowns.as_ptr(),
                unknowns.len(),
                &known,
                1,
                &seed,
                column.as_mut_ptr(),
            )
        };
        assert_eq!(status, fmi2OK, "{:?}", fmu.log());
        let h = if j < NX { 1e-6 } else { 1.0 };
        let changed = perturbed(&mut s, &x, j, known, h, &unknowns);
        for (k, &u) in unknowns.iter().enumerate() {
            let difference = (changed[k] - base[k]) / h;
            let declared = MODEL_EXCHANGE.dependencies_of(u).unwrap().contains(&known);
            // The difference quotient's rounding: ~1e-16 of the unknown's value over h.
            let rounding = 1e-14 * base[k].abs().max(1.0) / h;
            assert!(
                (column[k] - difference).abs() <= 1e-9 * difference.abs() + rounding,
                "d {} / d {}: {} against the difference {difference}",
                name(u),
                name(known),
                column[k]
            );
            assert_eq!(
                column[k] != 0.0,
                declared,
                "d {} / d {}",
                name(u),
                name(known)
            );
        }
    }
    // A known that is neither a state nor an input is refused, naming it.
    let (known, seed, mut out) = (vr("bogie.z"), 1.0, [f64::NAN]);
    let status = unsafe {
        api::fmi2GetDirectionalDerivative(fmu.c, &known, 1, &known, 1, &seed, out.as_mut_ptr())
    };
    assert_eq!(status, fmi2Error);
    assert!(
        fmu.last(fmi2Error).contains("known bogie.z"),
        "{:?}",
        fmu.log()
    );
}

// ---------------------------------------------------------------------------- C harness

/// One Vehicle instance behind `vehicle_fmu::c_api`.
struct Fmu {
    c: fmi2Component,
    recorder: Box<Recorder>,
}

impl Fmu {
    fn new(fmu_type: fmi2Type) -> Self {
        let recorder = Box::<Recorder>::default();
        let guid = CString::new(interface_guid_with(model_info(), Some(&MODEL_EXCHANGE))).unwrap();
        let callbacks = callbacks(&recorder);
        let c = unsafe {
            api::fmi2Instantiate(
                c"vehicle".as_ptr(),
                fmu_type,
                guid.as_ptr(),
                null(),
                &callbacks,
                fmi2False,
                fmi2True,
            )
        };
        assert!(!c.is_null(), "fmi2Instantiate: {:?}", recorder.entries);
        Self { c, recorder }
    }
    fn log(&self) -> Vec<(fmi2Status, String, String)> {
        self.recorder.entries.lock().unwrap().clone()
    }
    /// The last message, which must have `status`.
    fn last(&self, status: fmi2Status) -> String {
        let (s, _, message) = self.log().last().expect("a message was logged").clone();
        assert_eq!(s, status, "{message}");
        message
    }
    fn set_vr(&self, vr: u32, value: f64) -> fmi2Status {
        unsafe { api::fmi2SetReal(self.c, &vr, 1, &value) }
    }
    fn set(&self, name: &str, value: f64) -> fmi2Status {
        self.set_vr(vr(name), value)
    }
    fn get(&self, name: &str) -> f64 {
        let (vr, mut value) = (vr(name), f64::NAN);
        let s = unsafe { api::fmi2GetReal(self.c, &vr, 1, &mut value) };
        assert_eq!(s, fmi2OK, "fmi2GetReal({name}): {:?}", self.log());
        value
    }
    /// Setup (start 0), enter and exit initialization, all fmi2OK.
    fn init(&self) {
        unsafe {
            assert_eq!(
                api::fmi2SetupExperiment(self.c, fmi2False, 0.0, 0.0, fmi2False, 0.0),
                fmi2OK
            );
            assert_eq!(api::fmi2EnterInitializationMode(self.c), fmi2OK);
            assert_eq!(
                api::fmi2ExitInitializationMode(self.c),
                fmi2OK,
                "{:?}",
                self.log()
            );
        }
    }
    /// Initialization, the initial event iteration (nothing discrete, no time event) and
    /// Continuous-Time Mode.
    fn start_model_exchange(&self) {
        self.init();
        let mut info = poisoned_event_info();
        assert_eq!(
            unsafe { api::fmi2NewDiscreteStates(self.c, &mut info) },
            fmi2OK
        );
        assert_eq!(
            [
                info.newDiscreteStatesNeeded,
                info.terminateSimulation,
                info.nominalsOfContinuousStatesChanged,
                info.valuesOfContinuousStatesChanged,
                info.nextEventTimeDefined,
            ],
            [fmi2False; 5]
        );
        assert_eq!(unsafe { api::fmi2EnterContinuousTimeMode(self.c) }, fmi2OK);
    }
    fn set_time(&self, t: f64) -> fmi2Status {
        unsafe { api::fmi2SetTime(self.c, t) }
    }
    fn set_states(&self, x: &[f64]) -> fmi2Status {
        unsafe { api::fmi2SetContinuousStates(self.c, x.as_ptr(), x.len()) }
    }
    /// One of the `nx` getters into a vector of length `n` (prefilled with NaN), with its
    /// status.
    fn read(&self, f: fmi2GetDerivativesTYPE, n: usize) -> (fmi2Status, Vec<f64>) {
        let mut out = vec![f64::NAN; n];
        let s = unsafe { f(self.c, out.as_mut_ptr(), n) };
        (s, out)
    }
    fn ok_read(&self, f: fmi2GetDerivativesTYPE, n: usize) -> Vec<f64> {
        let (s, out) = self.read(f, n);
        assert_eq!(s, fmi2OK, "{:?}", self.log());
        out
    }
}

impl Drop for Fmu {
    fn drop(&mut self) {
        unsafe { api::fmi2FreeInstance(self.c) };
        self.c = null_mut();
    }
}

// ---------------------------------------------------------------------------- RK4

/// The primary forces of the runs: the static share of the weight plus 2 kN (left) and
/// -1 kN (right), ramping by +40 kN/s and -20 kN/s (bounce and roll excited at once);
/// linear in time, so that Co-Simulation's linear extrapolation of the inputs over a step
/// is exact and both interfaces integrate the same right-hand side.
fn forces(rest: [f64; 2], t: f64) -> ([f64; 2], [f64; 2]) {
    let slope = [4e4, -2e4];
    (
        [rest[0] + 2e3 + slope[0] * t, rest[1] - 1e3 + slope[1] * t],
        slope,
    )
}

/// The importer's own classic RK4 through fmi2SetTime / fmi2SetContinuousStates /
/// fmi2SetReal (the inputs at each stage's time) / fmi2GetDerivatives, with Co-Simulation's
/// internal step (solver.rk4_step, 1e-5 s), over 0.2 s of communication steps of 1e-4 s,
/// reproduces Co-Simulation (value and input derivative set at each communication point,
/// fmi2DoStep): the same scheme, step and right-hand side, so the states at every
/// communication point agree to rounding.
#[test]
fn vehicle_model_exchange_with_rk4_reproduces_co_simulation() {
    let (stop, h): (f64, f64) = (0.2, 1e-4);
    let steps = (stop / h).round() as usize;
    let states: Vec<&str> = state_rows().iter().map(|r| name(r.0)).collect();
    let force = inputs();
    let init = |fmu: &Fmu| {
        assert_eq!(fmu.set("init.bogie.left.z", -0.03), fmi2OK);
        assert_eq!(fmu.set("init.bogie.right.z", -0.031), fmi2OK);
    };

    let cs = Fmu::new(fmi2CoSimulation);
    init(&cs);
    cs.init();
    let dt = cs.get("solver.rk4_step");
    let rest = [cs.get("static.left.F"), cs.get("static.right.F")];
    let sample = |fmu: &Fmu| -> Vec<f64> { states.iter().map(|n| fmu.get(n)).collect() };
    let mut x_cs = vec![sample(&cs)];
    for k in 0..steps {
        let t = k as f64 * h;
        let (u, du) = forces(rest, t);
        let order = [1, 1];
        unsafe {
            assert_eq!(
                api::fmi2SetReal(cs.c, force.as_ptr(), 2, u.as_ptr()),
                fmi2OK
            );
            let s = api::fmi2SetRealInputDerivatives(
                cs.c,
                force.as_ptr(),
                2,
                order.as_ptr(),
                du.as_ptr(),
            );
            assert_eq!(s, fmi2OK, "{:?}", cs.log());
            assert_eq!(
                api::fmi2DoStep(cs.c, t, h, fmi2True),
                fmi2OK,
                "{:?}",
                cs.log()
            );
        }
        x_cs.push(sample(&cs));
    }

    let me = Fmu::new(fmi2ModelExchange);
    init(&me);
    me.start_model_exchange();
    let mut x = me.ok_read(api::fmi2GetContinuousStates, NX);
    assert_eq!(x, x_cs[0], "the same rest state");
    let rhs = &|t: f64, x: &[f64]| {
        assert_eq!(me.set_time(t), fmi2OK);
        assert_eq!(me.set_states(x), fmi2OK);
        let (u, _) = forces(rest, t);
        for (&f, u) in force.iter().zip(u) {
            assert_eq!(me.set_vr(f, u), fmi2OK, "{:?}", me.log());
        }
        me.ok_read(api::fmi2GetDerivatives, NX)
    };
    let substeps = (h / dt).round() as usize;
    assert_eq!(substeps, 10);
    let scale: Vec<f64> = (0..NX)
        .map(|i| x_cs.iter().map(|x| x[i].abs()).fold(0.0, f64::max))
        .collect();
    let mut worst = [0.0f64; NX];
    for k in 0..steps {
        for j in 0..substeps {
            rk4_step(rhs, k as f64 * h + j as f64 * dt, &mut x, dt);
        }
        let t = (k + 1) as f64 * h;
        assert_eq!(me.set_time(t), fmi2OK);
        assert_eq!(me.set_states(&x), fmi2OK);
        let (mut enter, mut terminate) = (fmi2True, fmi2True);
        let s =
            unsafe { api::fmi2CompletedIntegratorStep(me.c, fmi2True, &mut enter, &mut terminate) };
        assert_eq!((s, enter, terminate), (fmi2OK, fmi2False, fmi2False));
        for i in 0..NX {
            worst[i] = worst[i].max((x[i] - x_cs[k + 1][i]).abs() / scale[i]);
        }
    }
    println!("largest difference of each state, relative to its largest magnitude: {worst:?}");
    // Same scheme, step and right-hand side: rounding of the stage times and of the
    // update's summation order only (measured: docs/model_exchange.md).
    for (i, w) in worst.iter().enumerate() {
        assert!(*w <= 1e-12, "{}: {w:e}", states[i]);
    }
    // The run moved: the bogie rose (the forces exceed the weight) and rolled.
    let last = x_cs.last().unwrap();
    assert!(last[0] - x_cs[0][0] > 1e-3, "{last:?}");
    assert!(scale[4] > 1e-3, "roll rate {}", scale[4]);
    // The outputs read in Model Exchange are those of the states last set.
    assert_eq!(me.get("bogie.z"), x[0]);
    assert_eq!(me.get("bogie.left.z"), x[0] + me.get("primary.d_s") * x[1]);
}

// ---------------------------------------------------------------------------- refusals

/// A Model Exchange instance refuses the Co-Simulation functions and a Co-Simulation one
/// the Model Exchange functions, each refusal logged with the function's name and changing
/// nothing; Model Exchange's own rules: the states are set only through
/// fmi2SetContinuousStates (and only in Continuous-Time Mode), `nx` is checked, the
/// nominals exist before initialization and do not change.
#[test]
fn each_vehicle_interface_refuses_the_other_ones_functions() {
    let me = Fmu::new(fmi2ModelExchange);
    let nominals = me.ok_read(api::fmi2GetNominalsOfContinuousStates, NX);
    me.start_model_exchange();
    let force = vr("suspension.left.F");
    let (one, order, mut out) = (1.0, 1, [f64::NAN]);
    let refusals: [(&str, fmi2Status); 4] = unsafe {
        [
            ("fmi2DoStep", api::fmi2DoStep(me.c, 0.0, 1e-3, fmi2True)),
            (
                "fmi2SetRealInputDerivatives",
                api::fmi2SetRealInputDerivatives(me.c, &force, 1, &order, &one),
            ),
            (
                "fmi2GetRealOutputDerivatives",
                api::fmi2GetRealOutputDerivatives(
                    me.c,
                    &vr("bogie.z"),
                    1,
                    &order,
                    out.as_mut_ptr(),
                ),
            ),
            ("fmi2GetRealStatus", {
                let mut t = f64::NAN;
                api::fmi2GetRealStatus(me.c, fmi2LastSuccessfulTime, &mut t)
            }),
        ]
    };
    for (function, status) in refusals {
        assert_eq!(status, fmi2Error, "{function}");
    }
    let log = me.log();
    for (function, _) in refusals {
        assert!(
            log.iter().any(|(s, _, m)| *s == fmi2Error
                && m.starts_with(&format!("{function}:"))
                && m.contains("Co-Simulation function")),
            "{function}: {log:?}"
        );
    }
    assert!(out[0].is_nan(), "nothing written");
    // The instance goes on: at rest, under no primary force, the car body is carried by
    // the secondary springs and the bogie frame falls under both weights.
    let dx = me.ok_read(api::fmi2GetDerivatives, NX);
    let g = me.get("gravity");
    let falling = -(1.0 + me.get("coach.mass") / me.get("bogie.mass")) * g;
    assert_eq!(dx[..3], [0.0; 3], "at rest: {dx:?}");
    assert!((dx[3] - falling).abs() <= 1e-12 * falling.abs(), "{dx:?}");
    assert!(dx[4].abs() <= 1e-12 && dx[5].abs() <= 1e-12, "{dx:?}");
    // A state is no settable variable (a local, initial calculated); fmi2SetContinuousStates
    // with the wrong nx is refused before anything is read.
    assert_eq!(me.set("state.bogie.z", 0.1), fmi2Error);
    let x = me.ok_read(api::fmi2GetContinuousStates, NX);
    assert_eq!(me.set_states(&x[..5]), fmi2Error);
    assert!(me.last(fmi2Error).contains("nx = 5"), "{:?}", me.log());
    assert_eq!(me.read(api::fmi2GetDerivatives, NX + 1).0, fmi2Error);
    assert_eq!(me.ok_read(api::fmi2GetContinuousStates, NX), x);
    // No event indicators: ni = 0 is the only accepted length.
    let mut z = [f64::NAN; 1];
    assert_eq!(
        unsafe { api::fmi2GetEventIndicators(me.c, z.as_mut_ptr(), 0) },
        fmi2OK
    );
    assert_eq!(me.read(api::fmi2GetEventIndicators, 1).0, fmi2Error);
    // Event Mode: the states cannot be set there.
    assert_eq!(unsafe { api::fmi2EnterEventMode(me.c) }, fmi2OK);
    assert_eq!(me.set_states(&x), fmi2Error);
    assert!(me
        .last(fmi2Error)
        .contains("not allowed in state EventMode"));
    // The nominals: constant, from the parameters (docs/model_exchange.md).
    assert_eq!(
        me.ok_read(api::fmi2GetNominalsOfContinuousStates, NX),
        nominals
    );
    let deflection = me.get("coach.mass") * g / (2.0 * me.get("secondary.stiffness"));
    let omega = (2.0 * me.get("secondary.stiffness") / me.get("coach.mass")).sqrt();
    let roll = deflection / me.get("secondary.d_2");
    let expected = [
        deflection,
        roll,
        deflection,
        deflection * omega,
        roll * omega,
        deflection * omega,
    ];
    for (n, e) in nominals.iter().zip(expected) {
        assert!(
            (n - e).abs() <= 1e-15 * e,
            "{nominals:?} against {expected:?}"
        );
    }
    // The car body sits the secondary deflection below the bogie at rest.
    assert!((x[0] - x[2] - deflection).abs() <= 1e-12, "{x:?}");

    let cs = Fmu::new(fmi2CoSimulation);
    cs.init();
    let mut info = std::mem::MaybeUninit::<fmi2EventInfo>::zeroed();
    let (mut enter, mut terminate) = (fmi2False, fmi2False);
    let mut v = [f64::NAN; NX];
    let refusals: [(&str, fmi2Status); 8] = unsafe {
        [
            ("fmi2SetTime", api::fmi2SetTime(cs.c, 0.5)),
            (
                "fmi2SetContinuousStates",
                api::fmi2SetContinuousStates(cs.c, x.as_ptr(), NX),
            ),
            (
                "fmi2GetContinuousStates",
                api::fmi2GetContinuousStates(cs.c, v.as_mut_ptr(), NX),
            ),
            (
                "fmi2GetDerivatives",
                api::fmi2GetDerivatives(cs.c, v.as_mut_ptr(), NX),
            ),
            (
                "fmi2GetNominalsOfContinuousStates",
                api::fmi2GetNominalsOfContinuousStates(cs.c, v.as_mut_ptr(), NX),
            ),
            (
                "fmi2GetEventIndicators",
                api::fmi2GetEventIndicators(cs.c, v.as_mut_ptr(), 0),
            ),
            (
                "fmi2NewDiscreteStates",
                api::fmi2NewDiscreteStates(cs.c, info.as_mut_ptr()),
            ),
            (
                "fmi2CompletedIntegratorStep",
                api::fmi2CompletedIntegratorStep(cs.c, fmi2True, &mut enter, &mut terminate),
            ),
        ]
    };
    let log = cs.log();
    for (function, status) in refusals {
        assert_eq!(status, fmi2Error, "{function}");
        assert!(
            log.iter().any(|(s, _, m)| *s == fmi2Error
                && m.starts_with(&format!("{function}:"))
                && m.contains("Model Exchange function")
                && m.contains("fmi2CoSimulation")),
            "{function}: {log:?}"
        );
    }
    assert!(v.iter().all(|d| d.is_nan()), "nothing written");
    assert_eq!(unsafe { api::fmi2EnterEventMode(cs.c) }, fmi2Error);
    // The Co-Simulation instance still steps, from its own time.
    assert_eq!(
        unsafe { api::fmi2DoStep(cs.c, 0.0, 1e-3, fmi2True) },
        fmi2OK
    );
    assert_eq!(cs.get("time"), 1e-3);
    // A Model Exchange FMU state does not restore into the Co-Simulation instance.
    let mut state: fmi2FMUstate = null_mut();
    assert_eq!(unsafe { api::fmi2GetFMUstate(me.c, &mut state) }, fmi2OK);
    let mut size = 0;
    assert_eq!(
        unsafe { api::fmi2SerializedFMUstateSize(me.c, state, &mut size) },
        fmi2OK
    );
    let mut bytes = vec![0u8; size];
    assert_eq!(
        unsafe { api::fmi2SerializeFMUstate(me.c, state, bytes.as_mut_ptr().cast(), size) },
        fmi2OK
    );
    let mut into_cs: fmi2FMUstate = null_mut();
    let s =
        unsafe { api::fmi2DeSerializeFMUstate(cs.c, bytes.as_ptr().cast(), size, &mut into_cs) };
    if s == fmi2OK {
        assert_eq!(unsafe { api::fmi2SetFMUstate(cs.c, into_cs) }, fmi2Error);
        unsafe { api::fmi2FreeFMUstate(cs.c, &mut into_cs) };
    } else {
        assert_eq!(s, fmi2Error);
    }
    assert!(
        cs.last(fmi2Error).contains("other interface"),
        "{:?}",
        cs.log()
    );
    assert_eq!(cs.get("time"), 1e-3, "nothing changed");
    unsafe { api::fmi2FreeFMUstate(me.c, &mut state) };
}
