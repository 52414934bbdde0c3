//! FMI 2.0 Model Exchange in the generic FMI layer, driven through the `extern "C"` symbols
//! that `export_fmi2!(@without_no_mangle Model, model_exchange)` emits, as a C importer
//! would: raw pointers, a recording logger, the importer's own integrator.
//!
//! The test model is a bouncing ball (`h`, `v`; `der(h) = v`, `der(v) = -g`; event
//! indicator `h`; at the event `v := -e v`; parameters `g`, `e`), with both interfaces: Model
//! Exchange, and Co-Simulation with a fixed internal step and event detection. Its bounce
//! times have a closed form: dropped from rest at `h0`, the ball first hits the ground at
//! `t1 = sqrt(2 h0 / g)` with speed `v1 = g t1`, leaves bounce `k` with `e^k v1` and flies
//! `2 e^k v1 / g`, so `t_k = t1 + (2 v1 / g) (e + e^2 + ... + e^(k-1))`.
//!
//! A second model, a draining tank (`der(level) = -k sqrt(level)`), has a derivative that is
//! not finite for a negative level and no event indicators.
//!
//! Variables are looked up by name in the models' tables.

use std::ffi::CString;
use std::path::PathBuf;
use std::ptr::{null, null_mut};

use fmi2_export::description::{
    model_description_xml, model_description_xml_with, model_exchange_problems,
    try_model_description_xml_with,
};
use fmi2_export::guid::{interface_guid, interface_guid_with};
use fmi2_export::instance::Instance;
use fmi2_export::model_exchange::*;
use fmi2_export::slave::*;
use fmi2_export::state::State;
use fmi2_export::types::*;
use fmi_schema::fmi2 as schema;
use quick_xml::events::Event;

mod hardening_support;
use hardening_support::{callbacks, poisoned_event_info, resources_uri, rk4_step, Recorder};
use wheelrail_fmu::WheelRailSlave;

use fmi2Status::*;

// ---------------------------------------------------------------------------- the ball

/// A bounce slower than this leaves the ball at rest on the ground (as the `v_min` of
/// modelica/Reference-FMUs' BouncingBall), m/s.
const V_MIN: f64 = 0.1;
/// Internal step of the Co-Simulation `do_step`, s.
const CS_STEP: f64 = 1e-3;
/// Width to which the Co-Simulation step and the test's Model Exchange loop bracket a
/// ground contact by bisection, s.
const BISECTION_WIDTH: f64 = 1e-12;

const BALL_TIME: u32 = 0;
const BALL_H: u32 = 1;
const BALL_DER_H: u32 = 2;
const BALL_V: u32 = 3;
const BALL_DER_V: u32 = 4;
const BALL_G: u32 = 5;
const BALL_E: u32 = 6;

use Variability::*;

/// Getter and setter of a field of a test model.
macro_rules! field {
    ($model:ty, $f:ident) => {
        (
            |s: &$model| s.$f,
            |s: &mut $model, v| {
                s.$f = v;
                Ok(())
            },
        )
    };
}

const fn unit(name: &'static str, m: i32, s: i32) -> UnitDefinition {
    UnitDefinition {
        name,
        kg: 0,
        m,
        s,
        rad: 0,
        base_unit: true,
    }
}

const BALL_HEADER: ModelInfo = ModelInfo {
    model_name: "BouncingBall",
    model_identifier: "BouncingBall",
    description: "a ball bouncing on the ground",
    author: "test",
    version: "1.0",
    generation_tool: "test",
    variables: &[],
    units: &[
        unit("s", 0, 1),
        unit("m", 1, 0),
        unit("m/s", 1, -1),
        unit("m/s2", 1, -2),
    ],
    log_categories: &[],
    default_experiment: DefaultExperiment {
        start_time: 0.0,
        stop_time: 3.0,
        tolerance: 1e-6,
        step_size: 1e-3,
    },
    max_output_derivative_order: 0,
    can_interpolate_inputs: false,
    provides_directional_derivative: false,
};

static BALL_TABLE: Table<Ball> = Table::new(BALL_HEADER, ball_rows);

/// The ball's rows: the states `h` and `v` are outputs with exact start values (settable
/// before initialization), their derivatives locals.
#[rustfmt::skip]
fn ball_rows(t: &mut Rows<Ball>) {
    t.real(BALL_TIME, "time", "").independent().unit("s").source("test").get(|b| b.t);
    t.real(BALL_H, "h", "").output().initial(Initial::Exact).unit("m").source("test")
        .access(field!(Ball, h));
    t.real(BALL_DER_H, "der(h)", "").initial(Initial::Calculated).unit("m/s")
        .derivative_of(BALL_H).source("test").get(|b| b.rates()[0]);
    t.real(BALL_V, "v", "").output().initial(Initial::Exact).unit("m/s").source("test")
        .access(field!(Ball, v));
    t.real(BALL_DER_V, "der(v)", "").initial(Initial::Calculated).unit("m/s2")
        .derivative_of(BALL_V).source("test").get(|b| b.rates()[1]);
    t.real(BALL_G, "g", "").parameter().unit("m/s2").range(0.1, 100.0).source("test")
        .access(field!(Ball, g));
    t.real(BALL_E, "e", "").tunable().range(0.0, 1.0).source("test").access(field!(Ball, e));
    t.internal_real("t", |b| b.t, |b, x| b.t = x);
    t.internal_boolean("resting", |b| b.resting, |b, x| b.resting = x);
}

/// The ball's description, from its table.
fn ball_info() -> &'static ModelInfo {
    Ball::model_info()
}

static BALL_ME: ModelExchangeInfo = ModelExchangeInfo {
    dependencies: &[
        Dependencies {
            unknown: BALL_DER_H,
            knowns: &[BALL_V],
        },
        Dependencies {
            unknown: BALL_DER_V,
            knowns: &[],
        },
        Dependencies {
            unknown: BALL_H,
            knowns: &[BALL_H],
        },
        Dependencies {
            unknown: BALL_V,
            knowns: &[BALL_V],
        },
    ],
    ..ModelExchangeInfo::new(1)
};

#[derive(Debug, Clone, PartialEq)]
struct Ball {
    t: f64,
    h: f64,
    v: f64,
    g: f64,
    e: f64,
    /// On the ground for good (after a bounce slower than [`V_MIN`]).
    resting: bool,
}

impl Ball {
    /// Height and speed after a free flight of `dt` (exact: constant acceleration).
    fn flight(&self, dt: f64) -> (f64, f64) {
        if self.resting {
            (0.0, 0.0)
        } else {
            (
                self.h + self.v * dt - 0.5 * self.g * dt * dt,
                self.v - self.g * dt,
            )
        }
    }

    /// The event: a falling ball on or below the ground bounces (or comes to rest).
    /// Whether the states changed.
    fn bounce(&mut self) -> bool {
        if self.resting || self.h > 0.0 || self.v >= 0.0 {
            return false;
        }
        self.v *= -self.e;
        if self.v < V_MIN {
            self.resting = true;
            self.h = 0.0;
            self.v = 0.0;
        } else {
            // Just above the ground, so that the event indicator is positive again.
            self.h = f64::MIN_POSITIVE;
        }
        true
    }

    /// Co-Simulation: flies to `end`, bracketing a ground contact by bisection.
    fn advance_to(&mut self, end: f64) {
        loop {
            let dt = end - self.t;
            let (h1, v1) = self.flight(dt);
            if self.resting || h1 > 0.0 {
                (self.h, self.v, self.t) = (h1, v1, end);
                return;
            }
            let (mut lo, mut hi) = (0.0, dt);
            while hi - lo > BISECTION_WIDTH {
                let mid = 0.5 * (lo + hi);
                if self.flight(mid).0 > 0.0 {
                    lo = mid;
                } else {
                    hi = mid;
                }
            }
            (self.h, self.v) = self.flight(hi);
            self.t += hi;
            self.bounce();
            if hi >= dt {
                self.t = end;
                return;
            }
        }
    }

    fn rates(&self) -> [f64; 2] {
        if self.resting {
            [0.0, 0.0]
        } else {
            [self.v, -self.g]
        }
    }
}

impl CoSimSlave for Ball {
    fn table() -> &'static Table<Self> {
        &BALL_TABLE
    }
    fn instantiate(_: Option<PathBuf>) -> Result<Self, SlaveError> {
        Ok(Self {
            t: 0.0,
            h: 1.0,
            v: 0.0,
            g: 9.81,
            e: 0.7,
            resting: false,
        })
    }
    fn setup_experiment(
        &mut self,
        _: Option<f64>,
        start: f64,
        _: Option<f64>,
    ) -> Result<(), SlaveError> {
        self.t = start;
        Ok(())
    }
    fn time(&self) -> f64 {
        self.t
    }
    fn do_step(&mut self, target: f64, _: &mut dyn Log) -> Result<(), StepFailure> {
        while self.t < target {
            let end = if target - self.t <= CS_STEP {
                target
            } else {
                self.t + CS_STEP
            };
            self.advance_to(end);
        }
        Ok(())
    }
}

impl ModelExchange for Ball {
    fn model_exchange_info() -> &'static ModelExchangeInfo {
        &BALL_ME
    }
    fn set_time(&mut self, time: f64) -> Result<(), SlaveError> {
        self.t = time;
        Ok(())
    }
    // The state vector and the derivatives: the table's defaults (the rows of h, v,
    // der(h), der(v)).
    fn event_indicators(&mut self, z: &mut [f64]) -> Result<(), SlaveError> {
        z[0] = if self.resting { 1.0 } else { self.h };
        Ok(())
    }
    fn new_discrete_states(&mut self, _: &mut dyn Log) -> Result<EventInfo, SlaveError> {
        Ok(EventInfo {
            values_of_continuous_states_changed: self.bounce(),
            ..EventInfo::default()
        })
    }
}

// ---------------------------------------------------------------------------- the tank

const TANK_TIME: u32 = 0;
const TANK_LEVEL: u32 = 1;
const TANK_DER_LEVEL: u32 = 2;
const TANK_K: u32 = 3;

static TANK_TABLE: Table<Tank> = Table::new(
    ModelInfo {
        model_name: "Tank",
        model_identifier: "Tank",
        units: &[],
        ..BALL_HEADER
    },
    tank_rows,
);

#[rustfmt::skip]
fn tank_rows(t: &mut Rows<Tank>) {
    t.real(TANK_TIME, "time", "").independent().source("test").get(|s| s.t);
    t.real(TANK_LEVEL, "level", "").output().initial(Initial::Exact).source("test")
        .access(field!(Tank, level));
    t.real(TANK_DER_LEVEL, "der(level)", "").initial(Initial::Calculated)
        .derivative_of(TANK_LEVEL).source("test").get(|s| s.rate());
    t.real(TANK_K, "k", "").parameter().min(0.0).source("test").access(field!(Tank, k));
    t.internal_real("t", |s| s.t, |s, x| s.t = x);
}

/// The tank's description, from its table.
fn tank_info() -> &'static ModelInfo {
    Tank::model_info()
}

static TANK_ME: ModelExchangeInfo = ModelExchangeInfo {
    completed_integrator_step_not_needed: false,
    ..ModelExchangeInfo::new(0)
};

/// A level at which the tank's derivative function panics (to test the panic guard).
const PANIC_LEVEL: f64 = 13.0;

#[derive(Debug, Clone, PartialEq)]
struct Tank {
    t: f64,
    level: f64,
    k: f64,
}

impl Tank {
    fn rate(&self) -> f64 {
        -self.k * self.level.sqrt()
    }
}

impl CoSimSlave for Tank {
    fn table() -> &'static Table<Self> {
        &TANK_TABLE
    }
    fn instantiate(_: Option<PathBuf>) -> Result<Self, SlaveError> {
        Ok(Self {
            t: 0.0,
            level: 1.0,
            k: 0.5,
        })
    }
    fn time(&self) -> f64 {
        self.t
    }
    fn do_step(&mut self, target: f64, _: &mut dyn Log) -> Result<(), StepFailure> {
        self.level += (target - self.t) * self.rate();
        self.t = target;
        Ok(())
    }
}

impl ModelExchange for Tank {
    fn model_exchange_info() -> &'static ModelExchangeInfo {
        &TANK_ME
    }
    fn set_time(&mut self, time: f64) -> Result<(), SlaveError> {
        self.t = time;
        Ok(())
    }
    fn continuous_states(&mut self, x: &mut [f64]) -> Result<(), SlaveError> {
        x[0] = self.level;
        Ok(())
    }
    fn set_continuous_states(&mut self, x: &[f64]) -> Result<(), SlaveError> {
        self.level = x[0];
        Ok(())
    }
    fn derivatives(&mut self, dx: &mut [f64]) -> Result<(), SlaveError> {
        if self.level == PANIC_LEVEL {
            panic!("injected panic at level {PANIC_LEVEL}");
        }
        dx[0] = self.rate();
        Ok(())
    }
    /// A time event when the tank runs empty: the level is `(sqrt(L) - k t / 2)^2`, zero
    /// after `2 sqrt(L) / k` (infinite for `k = 0`, which the layer refuses).
    fn new_discrete_states(&mut self, _: &mut dyn Log) -> Result<EventInfo, SlaveError> {
        Ok(EventInfo {
            next_event_time: (self.level != 0.0).then(|| self.t + 2.0 * self.level.sqrt() / self.k),
            ..EventInfo::default()
        })
    }
}

// ---------------------------------------------------------------------------- the symbols

#[allow(dead_code)]
mod ball_fmu {
    fmi2_export::export_fmi2!(@without_no_mangle super::Ball, model_exchange);
}

/// The same model exported for Co-Simulation only (a model that does not declare Model
/// Exchange).
#[allow(dead_code)]
mod ball_cs_only {
    fmi2_export::export_fmi2!(@without_no_mangle super::Ball);
}

#[allow(dead_code)]
mod tank_fmu {
    fmi2_export::export_fmi2!(@without_no_mangle super::Tank, model_exchange);
}

/// The common and Co-Simulation functions the tests call, with the types of
/// `fmi2FunctionTypes.h` (assigning the symbols checks their signatures).
struct Api {
    instantiate: fmi2InstantiateTYPE,
    free_instance: fmi2FreeInstanceTYPE,
    setup_experiment: fmi2SetupExperimentTYPE,
    enter_initialization_mode: fmi2EnterInitializationModeTYPE,
    exit_initialization_mode: fmi2ExitInitializationModeTYPE,
    terminate: fmi2TerminateTYPE,
    reset: fmi2ResetTYPE,
    get_real: fmi2GetRealTYPE,
    set_real: fmi2SetRealTYPE,
    set_boolean: fmi2SetBooleanTYPE,
    get_fmu_state: fmi2GetFMUstateTYPE,
    set_fmu_state: fmi2SetFMUstateTYPE,
    free_fmu_state: fmi2FreeFMUstateTYPE,
    serialized_size: fmi2SerializedFMUstateSizeTYPE,
    serialize: fmi2SerializeFMUstateTYPE,
    deserialize: fmi2DeSerializeFMUstateTYPE,
    do_step: fmi2DoStepTYPE,
    get_real_status: fmi2GetRealStatusTYPE,
    me: Option<MeApi>,
}

/// The ten Model Exchange functions.
struct MeApi {
    enter_event_mode: fmi2EnterEventModeTYPE,
    new_discrete_states: fmi2NewDiscreteStatesTYPE,
    enter_continuous_time_mode: fmi2EnterContinuousTimeModeTYPE,
    completed_integrator_step: fmi2CompletedIntegratorStepTYPE,
    set_time: fmi2SetTimeTYPE,
    set_continuous_states: fmi2SetContinuousStatesTYPE,
    get_event_indicators: fmi2GetEventIndicatorsTYPE,
    get_continuous_states: fmi2GetContinuousStatesTYPE,
    get_derivatives: fmi2GetDerivativesTYPE,
    get_nominals: fmi2GetNominalsOfContinuousStatesTYPE,
}

macro_rules! api {
    ($m:ident) => {
        api!(@common $m, None)
    };
    ($m:ident, model_exchange) => {
        api!(@common $m, Some(MeApi {
            enter_event_mode: $m::fmi2EnterEventMode,
            new_discrete_states: $m::fmi2NewDiscreteStates,
            enter_continuous_time_mode: $m::fmi2EnterContinuousTimeMode,
            completed_integrator_step: $m::fmi2CompletedIntegratorStep,
            set_time: $m::fmi2SetTime,
            set_continuous_states: $m::fmi2SetContinuousStates,
            get_event_indicators: $m::fmi2GetEventIndicators,
            get_continuous_states: $m::fmi2GetContinuousStates,
            get_derivatives: $m::fmi2GetDerivatives,
            get_nominals: $m::fmi2GetNominalsOfContinuousStates,
        }))
    };
    (@common $m:ident, $me:expr) => {
        Api {
            instantiate: $m::fmi2Instantiate,
            free_instance: $m::fmi2FreeInstance,
            setup_experiment: $m::fmi2SetupExperiment,
            enter_initialization_mode: $m::fmi2EnterInitializationMode,
            exit_initialization_mode: $m::fmi2ExitInitializationMode,
            terminate: $m::fmi2Terminate,
            reset: $m::fmi2Reset,
            get_real: $m::fmi2GetReal,
            set_real: $m::fmi2SetReal,
            set_boolean: $m::fmi2SetBoolean,
            get_fmu_state: $m::fmi2GetFMUstate,
            set_fmu_state: $m::fmi2SetFMUstate,
            free_fmu_state: $m::fmi2FreeFMUstate,
            serialized_size: $m::fmi2SerializedFMUstateSize,
            serialize: $m::fmi2SerializeFMUstate,
            deserialize: $m::fmi2DeSerializeFMUstate,
            do_step: $m::fmi2DoStep,
            get_real_status: $m::fmi2GetRealStatus,
            me: $me,
        }
    };
}

static BALL: Api = api!(ball_fmu, model_exchange);
/// WheelRail's 44 functions, the very code `WheelRail.so` exports.
use wheelrail_fmu::c_api as wheelrail_fmu_c;
static WHEELRAIL: Api = api!(wheelrail_fmu_c, model_exchange);
static BALL_CS_ONLY: Api = api!(ball_cs_only);
static TANK: Api = api!(tank_fmu, model_exchange);

// ---------------------------------------------------------------------------- harness

/// One instance behind the C symbols of `api`.
struct Fmu {
    api: &'static Api,
    info: &'static ModelInfo,
    c: fmi2Component,
    recorder: Box<Recorder>,
}

/// Instantiates `api`'s model as `fmu_type` with `guid`; `None` when fmi2Instantiate
/// returned null (the recorder with the log comes back either way).
fn try_instantiate(
    api: &'static Api,
    info: &'static ModelInfo,
    fmu_type: fmi2Type,
    guid: &str,
) -> (Option<Fmu>, Box<Recorder>) {
    try_instantiate_at(api, info, fmu_type, guid, None)
}

/// [`try_instantiate`] with `fmuResourceLocation` = `resources` (null when `None`).
fn try_instantiate_at(
    api: &'static Api,
    info: &'static ModelInfo,
    fmu_type: fmi2Type,
    guid: &str,
    resources: Option<&str>,
) -> (Option<Fmu>, Box<Recorder>) {
    let recorder = Box::<Recorder>::default();
    let guid = CString::new(guid).unwrap();
    let resources = resources.map(|r| CString::new(r).unwrap());
    let callbacks = callbacks(&recorder);
    let c = unsafe {
        (api.instantiate)(
            c"ball".as_ptr(),
            fmu_type,
            guid.as_ptr(),
            resources.as_ref().map_or(null(), |r| r.as_ptr()),
            &callbacks,
            fmi2False,
            fmi2True,
        )
    };
    if c.is_null() {
        return (None, recorder);
    }
    let fmu = Fmu {
        api,
        info,
        c,
        recorder,
    };
    (Some(fmu), Box::default())
}

fn ball(fmu_type: fmi2Type) -> Fmu {
    let guid = interface_guid_with(ball_info(), Some(&BALL_ME));
    let (fmu, recorder) = try_instantiate(&BALL, ball_info(), fmu_type, &guid);
    fmu.unwrap_or_else(|| panic!("fmi2Instantiate failed: {:?}", recorder.entries))
}

fn tank() -> Fmu {
    let guid = interface_guid_with(tank_info(), Some(&TANK_ME));
    let (fmu, recorder) = try_instantiate(&TANK, tank_info(), fmi2ModelExchange, &guid);
    fmu.unwrap_or_else(|| panic!("fmi2Instantiate failed: {:?}", recorder.entries))
}

impl Drop for Fmu {
    fn drop(&mut self) {
        unsafe { (self.api.free_instance)(self.c) };
        self.c = null_mut();
    }
}

impl Fmu {
    fn me(&self) -> &MeApi {
        self.api.me.as_ref().expect("Model Exchange symbols")
    }
    /// Value reference of the variable `name` in the model's table.
    fn vr(&self, name: &str) -> u32 {
        self.info
            .variables
            .iter()
            .find(|v| v.name == name)
            .unwrap_or_else(|| panic!("{} has no variable {name:?}", self.info.model_name))
            .value_reference
    }
    fn log(&self) -> Vec<(fmi2Status, String, String)> {
        self.recorder.entries.lock().unwrap().clone()
    }
    /// The last message, which must have `status`.
    fn last(&self, status: fmi2Status) -> String {
        let log = self.log();
        let (s, _, message) = log.last().expect("a message was logged").clone();
        assert_eq!(s, status, "{message}");
        message
    }
    fn get(&self, name: &str) -> f64 {
        let vr = self.vr(name);
        let mut value = f64::NAN;
        let s = unsafe { (self.api.get_real)(self.c, &vr, 1, &mut value) };
        assert_eq!(s, fmi2OK, "fmi2GetReal({name}): {:?}", self.log());
        value
    }
    fn set(&self, name: &str, value: f64) -> fmi2Status {
        let vr = self.vr(name);
        unsafe { (self.api.set_real)(self.c, &vr, 1, &value) }
    }
    fn state(&self) -> State {
        // SAFETY: a live instance made by `fmi2Instantiate` of the same model, and no call
        // on it is running.
        match self.info.model_identifier {
            "BouncingBall" => unsafe { (*(self.c as *const Instance<Ball>)).state() },
            "WheelRail" => unsafe { (*(self.c as *const Instance<WheelRailSlave>)).state() },
            _ => unsafe { (*(self.c as *const Instance<Tank>)).state() },
        }
    }
    /// Setup (start 0, stop `stop`), enter and exit initialization, all fmi2OK.
    fn init(&self, stop: f64) {
        unsafe {
            assert_eq!(
                (self.api.setup_experiment)(self.c, fmi2False, 0.0, 0.0, fmi2True, stop),
                fmi2OK
            );
            assert_eq!((self.api.enter_initialization_mode)(self.c), fmi2OK);
            assert_eq!(
                (self.api.exit_initialization_mode)(self.c),
                fmi2OK,
                "{:?}",
                self.log()
            );
        }
    }
    /// `fmi2NewDiscreteStates` until no new iteration is needed: whether any changed the
    /// continuous states, and the next time event of the last one.
    fn event_iteration(&self) -> (bool, Option<f64>) {
        let mut changed = false;
        for _ in 0..100 {
            let mut info = poisoned_event_info();
            let s = unsafe { (self.me().new_discrete_states)(self.c, &mut info) };
            assert_eq!(s, fmi2OK, "{:?}", self.log());
            assert_eq!(info.terminateSimulation, fmi2False);
            assert_eq!(info.nominalsOfContinuousStatesChanged, fmi2False);
            changed |= info.valuesOfContinuousStatesChanged == fmi2True;
            if info.newDiscreteStatesNeeded == fmi2False {
                let next = (info.nextEventTimeDefined == fmi2True).then_some(info.nextEventTime);
                if next.is_none() {
                    assert_eq!(info.nextEventTime, 0.0, "written even when undefined");
                }
                return (changed, next);
            }
        }
        panic!("the event iteration did not converge");
    }
    /// Initialization, the initial event iteration and Continuous-Time Mode.
    fn start_model_exchange(&self, stop: f64) {
        self.init(stop);
        assert_eq!(self.state(), State::EventMode);
        assert!(!self.event_iteration().0);
        assert_eq!(
            unsafe { (self.me().enter_continuous_time_mode)(self.c) },
            fmi2OK
        );
        assert_eq!(self.state(), State::ContinuousTimeMode);
    }
    fn set_time(&self, t: f64) -> fmi2Status {
        unsafe { (self.me().set_time)(self.c, t) }
    }
    fn set_states(&self, x: &[f64]) -> fmi2Status {
        unsafe { (self.me().set_continuous_states)(self.c, x.as_ptr(), x.len()) }
    }
    /// One of the four `nx`/`ni` getters into a vector of length `n` (prefilled with
    /// `fill`), with its status.
    fn read(&self, f: fmi2GetDerivativesTYPE, n: usize, fill: f64) -> (fmi2Status, Vec<f64>) {
        let mut out = vec![fill; n];
        let s = unsafe { f(self.c, out.as_mut_ptr(), n) };
        (s, out)
    }
    fn ok_read(&self, f: fmi2GetDerivativesTYPE, n: usize) -> Vec<f64> {
        let (s, out) = self.read(f, n, f64::NAN);
        assert_eq!(s, fmi2OK, "{:?}", self.log());
        out
    }
    fn states(&self) -> Vec<f64> {
        self.ok_read(self.me().get_continuous_states, 2)
    }
    fn indicators(&self) -> Vec<f64> {
        self.ok_read(self.me().get_event_indicators, 1)
    }
    /// `der(x)` at `(t, x)`, through fmi2SetTime, fmi2SetContinuousStates,
    /// fmi2GetDerivatives.
    fn rhs(&self, t: f64, x: &[f64; 2]) -> [f64; 2] {
        assert_eq!(self.set_time(t), fmi2OK);
        assert_eq!(self.set_states(x), fmi2OK, "{:?}", self.log());
        let dx = self.ok_read(self.me().get_derivatives, 2);
        [dx[0], dx[1]]
    }
    /// One classic RK4 step (Hairer, Norsett, Wanner I, II.1 table 1.2) of `dt` from
    /// `(t, x)`, evaluated by the FMU; the FMU is left at `(t + dt, result)`.
    fn rk4(&self, t: f64, x: &[f64; 2], dt: f64) -> [f64; 2] {
        let add = |x: &[f64; 2], k: &[f64; 2], c: f64| [x[0] + c * k[0], x[1] + c * k[1]];
        let k1 = self.rhs(t, x);
        let k2 = self.rhs(t + dt / 2.0, &add(x, &k1, dt / 2.0));
        let k3 = self.rhs(t + dt / 2.0, &add(x, &k2, dt / 2.0));
        let k4 = self.rhs(t + dt, &add(x, &k3, dt));
        let y = [
            x[0] + dt / 6.0 * (k1[0] + 2.0 * k2[0] + 2.0 * k3[0] + k4[0]),
            x[1] + dt / 6.0 * (k1[1] + 2.0 * k2[1] + 2.0 * k3[1] + k4[1]),
        ];
        assert_eq!(self.set_time(t + dt), fmi2OK);
        assert_eq!(self.set_states(&y), fmi2OK);
        y
    }
}

/// A bounce seen by the importer: time, speed just before and just after.
#[derive(Debug, Clone, Copy)]
struct Bounce {
    t: f64,
    v_before: f64,
    v_after: f64,
}

/// The importer's own Model Exchange loop over the ball: RK4 steps of `dt` on the grid
/// `k dt` up to `stop`, a sign change of the event indicator from > 0 to <= 0 located by
/// bisection to [`BISECTION_WIDTH`], then fmi2EnterEventMode, the event iteration,
/// fmi2EnterContinuousTimeMode, and the rest of the step from the event. Returns the
/// bounces and `h` at every grid point.
fn model_exchange_run(fmu: &Fmu, dt: f64, stop: f64) -> (Vec<Bounce>, Vec<f64>) {
    fmu.start_model_exchange(stop);
    let mut bounces = Vec::new();
    let mut heights = vec![fmu.states()[0]];
    let n = (stop / dt).round() as usize;
    let x0 = fmu.states();
    let mut x = [x0[0], x0[1]];
    let mut t = 0.0;
    let mut z = fmu.indicators()[0];
    for k in 1..=n {
        let grid = k as f64 * dt;
        while t < grid {
            let step = grid - t;
            let y = fmu.rk4(t, &x, step);
            let z_end = fmu.indicators()[0];
            if !(z > 0.0 && z_end <= 0.0) {
                let (mut enter, mut terminate) = (fmi2True, fmi2True);
                let s = unsafe {
                    (fmu.me().completed_integrator_step)(
                        fmu.c,
                        fmi2True,
                        &mut enter,
                        &mut terminate,
                    )
                };
                assert_eq!((s, enter, terminate), (fmi2OK, fmi2False, fmi2False));
                (t, x, z) = (grid, y, z_end);
                continue;
            }
            // Bracket the contact: z(t + lo) > 0 >= z(t + hi).
            let (mut lo, mut hi) = (0.0, step);
            while hi - lo > BISECTION_WIDTH {
                let mid = 0.5 * (lo + hi);
                fmu.rk4(t, &x, mid);
                if fmu.indicators()[0] > 0.0 {
                    lo = mid;
                } else {
                    hi = mid;
                }
            }
            let at_event = fmu.rk4(t, &x, hi);
            assert_eq!(unsafe { (fmu.me().enter_event_mode)(fmu.c) }, fmi2OK);
            assert_eq!(fmu.state(), State::EventMode);
            assert_eq!(
                fmu.event_iteration(),
                (true, None),
                "a bounce changes the states"
            );
            assert_eq!(
                unsafe { (fmu.me().enter_continuous_time_mode)(fmu.c) },
                fmi2OK
            );
            let after = fmu.states();
            assert_eq!(fmu.get("v"), after[1], "fmi2GetReal agrees with the state");
            bounces.push(Bounce {
                t: t + hi,
                v_before: at_event[1],
                v_after: after[1],
            });
            t += hi;
            x = [after[0], after[1]];
            z = fmu.indicators()[0];
            assert!(z > 0.0, "the indicator is positive after the bounce: {z}");
        }
        heights.push(x[0]);
    }
    (bounces, heights)
}

/// The closed-form bounce times before `stop` and the speeds after each, for the ball
/// dropped from rest at `h0` (see the module documentation).
fn closed_form(h0: f64, g: f64, e: f64, stop: f64) -> Vec<(f64, f64)> {
    let t1 = (2.0 * h0 / g).sqrt();
    let v1 = g * t1;
    let mut out = Vec::new();
    let (mut t, mut speed) = (t1, v1);
    while t < stop {
        speed *= e;
        out.push((t, speed));
        t += 2.0 * speed / g;
    }
    out
}

/// Error bound of the bounce times of the RK4 + bisection loop, s. RK4 integrates the
/// ball's flight exactly (the solution is a quadratic in t, and RK4 is exact for
/// polynomials up to degree 4), so only the bisection width and rounding remain. Each RK4
/// step rounds `v` by a few ulp of `|v| <= 4.5 m/s` and `h` by a few ulp of `h <= 1 m`:
/// over n = 2200 steps at most 2200 * 4 * 2.2e-16 * 4.5 ~ 9e-12 m/s in `v`, which over the
/// 2.2 s run moves `h` by ~2e-11 m, i.e. ~2e-11 s at the slowest impact (> 1 m/s) of the
/// first five bounces; 1e-10 s leaves a margin of five (measured: < 1e-11 s).
const BOUNCE_TIME_TOLERANCE: f64 = 1e-10;

// ---------------------------------------------------------------------------- runs

#[test]
fn model_exchange_bounce_times_match_the_closed_form() {
    let stop = 2.2;
    let expected = closed_form(1.0, 9.81, 0.7, stop);
    assert_eq!(expected.len(), 5, "five bounces before {stop} s");
    // The step does not matter for accuracy (the flight is integrated exactly); both
    // grids must give the same bounces.
    for dt in [1e-3, 0.05] {
        let fmu = ball(fmi2ModelExchange);
        let (bounces, _) = model_exchange_run(&fmu, dt, stop);
        assert_eq!(bounces.len(), expected.len(), "dt {dt}: {bounces:?}");
        let worst = bounces
            .iter()
            .zip(&expected)
            .map(|(b, (t_k, _))| (b.t - t_k).abs())
            .fold(0.0, f64::max);
        println!("dt {dt} s: largest bounce-time error {worst:e} s");
        for (k, (b, &(t_k, v_k))) in bounces.iter().zip(&expected).enumerate() {
            assert!(
                (b.t - t_k).abs() <= BOUNCE_TIME_TOLERANCE,
                "dt {dt}, bounce {}: t = {} s, closed form {t_k} s (tolerance {BOUNCE_TIME_TOLERANCE:e})",
                k + 1,
                b.t
            );
            assert!(b.v_before < 0.0 && b.v_after > 0.0, "{b:?}");
            // v := -e v, exactly as the model computes it.
            assert_eq!(b.v_after, -0.7 * b.v_before, "{b:?}");
            assert!((b.v_after - v_k).abs() <= 1e-9 * v_k, "{b:?} vs {v_k}");
        }
        // h at the stop time, from the last bounce: v5 (t - t5) - g (t - t5)^2 / 2.
        let (t5, v5) = expected[4];
        let h_stop = v5 * (stop - t5) - 0.5 * 9.81 * (stop - t5).powi(2);
        assert!(
            (fmu.get("h") - h_stop).abs() <= 1e-9,
            "h({stop}) = {}, closed form {h_stop}",
            fmu.get("h")
        );
        assert_eq!(unsafe { (fmu.api.terminate)(fmu.c) }, fmi2OK);
        assert_eq!(fmu.state(), State::Terminated);
    }
}

/// Co-Simulation: the bounce lies between the communication point before and the first
/// one at which `v` has jumped up; the closed-form time must be inside that interval.
fn co_simulation_run(fmu: &Fmu, dt: f64, stop: f64) -> (Vec<(f64, f64)>, Vec<f64>) {
    fmu.init(stop);
    assert_eq!(fmu.state(), State::StepComplete);
    let n = (stop / dt).round() as usize;
    let mut brackets = Vec::new();
    let mut heights = vec![fmu.get("h")];
    let mut v = fmu.get("v");
    for k in 0..n {
        let t = k as f64 * dt;
        let s = unsafe { (fmu.api.do_step)(fmu.c, t, dt, fmi2True) };
        assert_eq!(s, fmi2OK, "{:?}", fmu.log());
        let v_next = fmu.get("v");
        if v_next > v {
            brackets.push((t, t + dt));
        }
        v = v_next;
        heights.push(fmu.get("h"));
    }
    (brackets, heights)
}

#[test]
fn co_simulation_bounces_lie_within_one_communication_step() {
    let (stop, dt) = (2.2, 1e-3);
    let expected = closed_form(1.0, 9.81, 0.7, stop);
    let fmu = ball(fmi2CoSimulation);
    let (brackets, _) = co_simulation_run(&fmu, dt, stop);
    assert_eq!(brackets.len(), expected.len(), "{brackets:?}");
    for ((lo, hi), (t_k, _)) in brackets.iter().zip(&expected) {
        assert!(
            lo - BOUNCE_TIME_TOLERANCE < *t_k && *t_k <= hi + BOUNCE_TIME_TOLERANCE,
            "closed-form bounce {t_k} s outside the step ({lo}, {hi}]"
        );
    }
}

#[test]
fn model_exchange_and_co_simulation_agree() {
    let (stop, dt) = (2.2, 1e-3);
    let me = ball(fmi2ModelExchange);
    let cs = ball(fmi2CoSimulation);
    let (_, h_me) = model_exchange_run(&me, dt, stop);
    let (_, h_cs) = co_simulation_run(&cs, dt, stop);
    assert_eq!(h_me.len(), h_cs.len());
    let worst = h_me
        .iter()
        .zip(&h_cs)
        .map(|(a, b)| (a - b).abs())
        .fold(0.0, f64::max);
    // Both integrate the flight exactly and bracket contacts to 1e-12 s (< 1e-11 m at
    // < 5 m/s); rounding adds far less.
    println!("largest difference in h between Model Exchange and Co-Simulation: {worst:e} m");
    assert!(worst <= 1e-9, "largest difference in h: {worst:e} m");
    assert!(h_me.iter().any(|&h| h > 0.5) && h_me.iter().all(|&h| h >= 0.0));
}

// ---------------------------------------------------------------------------- refusals

#[test]
fn a_model_without_model_exchange_refuses_to_instantiate_for_it() {
    let (fmu, recorder) = try_instantiate(
        &BALL_CS_ONLY,
        ball_info(),
        fmi2ModelExchange,
        &interface_guid(ball_info()),
    );
    assert!(fmu.is_none(), "fmi2Instantiate must return NULL");
    let log = recorder.entries.lock().unwrap().clone();
    let (status, _, message) = log.last().expect("the refusal is logged").clone();
    assert_eq!(status, fmi2Error);
    assert!(
        message.contains("fmuType 0 is not supported") && message.contains("Co-Simulation only"),
        "{message}"
    );
    // The same model exported with Model Exchange accepts it, and Co-Simulation, and
    // refuses a type that is neither.
    let guid = interface_guid_with(ball_info(), Some(&BALL_ME));
    assert_ne!(
        guid,
        interface_guid(ball_info()),
        "Model Exchange is part of the GUID"
    );
    for fmu_type in [fmi2ModelExchange, fmi2CoSimulation] {
        assert!(try_instantiate(&BALL, ball_info(), fmu_type, &guid)
            .0
            .is_some());
    }
    let (fmu, recorder) = try_instantiate(&BALL, ball_info(), 7, &guid);
    assert!(fmu.is_none());
    let log = recorder.entries.lock().unwrap().clone();
    assert!(log.last().unwrap().2.contains("fmuType 7 is not supported"));
}

#[test]
fn each_interface_refuses_the_other_ones_functions() {
    let me = ball(fmi2ModelExchange);
    me.start_model_exchange(3.0);
    assert_eq!(
        unsafe { (me.api.do_step)(me.c, 0.0, 0.1, fmi2True) },
        fmi2Error
    );
    let m = me.last(fmi2Error);
    assert!(
        m.starts_with("fmi2DoStep:")
            && m.contains("Co-Simulation function")
            && m.contains("fmi2ModelExchange"),
        "{m}"
    );
    let mut t = f64::NAN;
    assert_eq!(
        unsafe { (me.api.get_real_status)(me.c, fmi2LastSuccessfulTime, &mut t) },
        fmi2Error
    );
    assert!(me.last(fmi2Error).starts_with("fmi2GetRealStatus:"));
    assert_eq!(
        me.state(),
        State::ContinuousTimeMode,
        "a refusal changes nothing"
    );

    let cs = ball(fmi2CoSimulation);
    cs.init(3.0);
    let me_api = BALL.me.as_ref().unwrap();
    assert_eq!(unsafe { (me_api.set_time)(cs.c, 0.5) }, fmi2Error);
    let m = cs.last(fmi2Error);
    assert!(
        m.starts_with("fmi2SetTime:")
            && m.contains("Model Exchange function")
            && m.contains("fmi2CoSimulation"),
        "{m}"
    );
    let mut dx = [f64::NAN; 2];
    assert_eq!(
        unsafe { (me_api.get_derivatives)(cs.c, dx.as_mut_ptr(), 2) },
        fmi2Error
    );
    assert!(dx.iter().all(|d| d.is_nan()), "nothing written");
    let mut info = std::mem::MaybeUninit::<fmi2EventInfo>::zeroed();
    assert_eq!(
        unsafe { (me_api.new_discrete_states)(cs.c, info.as_mut_ptr()) },
        fmi2Error
    );
    assert_eq!(cs.state(), State::StepComplete);
    // The Co-Simulation instance still steps.
    assert_eq!(
        unsafe { (cs.api.do_step)(cs.c, 0.0, 0.1, fmi2True) },
        fmi2OK
    );
}

#[test]
fn the_model_exchange_state_machine_is_enforced() {
    let fmu = ball(fmi2ModelExchange);
    let me = fmu.me();
    let (mut enter, mut terminate) = (fmi2False, fmi2False);
    let mut info = std::mem::MaybeUninit::<fmi2EventInfo>::zeroed();
    // Instantiated: nominals only.
    assert_eq!(fmu.state(), State::Instantiated);
    assert_eq!(fmu.ok_read(me.get_nominals, 2), vec![1.0, 1.0]);
    assert_eq!(fmu.set_time(0.0), fmi2Error);
    assert!(fmu
        .last(fmi2Error)
        .contains("fmi2SetTime: not allowed in state Instantiated"));
    assert_eq!(fmu.read(me.get_derivatives, 2, f64::NAN).0, fmi2Error);
    assert_eq!(unsafe { (me.enter_event_mode)(fmu.c) }, fmi2Error);
    assert_eq!(unsafe { (me.enter_continuous_time_mode)(fmu.c) }, fmi2Error);
    // Start values of the states can be set before initialization.
    assert_eq!(fmu.set("h", 1.5), fmi2OK);
    assert_eq!(fmu.set("v", -0.25), fmi2OK);

    unsafe {
        assert_eq!(
            (fmu.api.setup_experiment)(fmu.c, fmi2False, 0.0, 0.0, fmi2False, 0.0),
            fmi2OK
        );
        assert_eq!((fmu.api.enter_initialization_mode)(fmu.c), fmi2OK);
    }
    // Initialization Mode: states and indicators readable, not settable.
    assert_eq!(
        fmu.states(),
        vec![1.5, -0.25],
        "the order of Derivatives: h, v"
    );
    assert_eq!(fmu.indicators(), vec![1.5]);
    assert_eq!(fmu.set_states(&[1.0, 0.0]), fmi2Error);
    assert_eq!(fmu.read(me.get_derivatives, 2, 0.0).0, fmi2Error);

    unsafe { assert_eq!((fmu.api.exit_initialization_mode)(fmu.c), fmi2OK) };
    // Event Mode: no continuous states set, no integrator step; inputs and tunable
    // parameters settable.
    assert_eq!(fmu.state(), State::EventMode);
    assert_eq!(fmu.ok_read(me.get_derivatives, 2), vec![-0.25, -9.81]);
    assert_eq!(fmu.set_states(&[1.0, 0.0]), fmi2Error);
    assert!(fmu
        .last(fmi2Error)
        .contains("not allowed in state EventMode"));
    assert_eq!(
        unsafe { (me.completed_integrator_step)(fmu.c, fmi2True, &mut enter, &mut terminate) },
        fmi2Error
    );
    assert_eq!(fmu.set("e", 0.5), fmi2OK);
    assert_eq!(fmu.set("g", 9.0), fmi2Error, "a fixed parameter");
    assert_eq!(fmu.set("h", 1.0), fmi2Error, "an output");
    assert_eq!(fmu.set_time(0.0), fmi2OK);
    assert_eq!(
        fmu.event_iteration(),
        (false, None),
        "the ball has no time events"
    );
    assert_eq!(unsafe { (me.enter_continuous_time_mode)(fmu.c) }, fmi2OK);

    // Continuous-Time Mode: no event iteration, only continuous-time inputs settable.
    assert_eq!(fmu.state(), State::ContinuousTimeMode);
    assert_eq!(
        unsafe { (me.new_discrete_states)(fmu.c, info.as_mut_ptr()) },
        fmi2Error
    );
    assert!(fmu
        .last(fmi2Error)
        .contains("not allowed in state ContinuousTimeMode"));
    assert_eq!(unsafe { (me.enter_continuous_time_mode)(fmu.c) }, fmi2Error);
    assert_eq!(fmu.set("e", 0.6), fmi2Error);
    assert!(fmu.last(fmi2Error).contains("only continuous-time inputs"));
    assert_eq!(fmu.get("e"), 0.5);
    assert_eq!(fmu.set_states(&[0.5, 1.0]), fmi2OK);
    assert_eq!(fmu.get("h"), 0.5);
    assert_eq!(fmu.get("der(h)"), 1.0);
    assert_eq!(
        unsafe { (me.completed_integrator_step)(fmu.c, fmi2True, &mut enter, &mut terminate) },
        fmi2OK
    );
    assert_eq!((enter, terminate), (fmi2False, fmi2False));
    // Back to Event Mode and to the end.
    assert_eq!(unsafe { (me.enter_event_mode)(fmu.c) }, fmi2OK);
    assert_eq!(fmu.state(), State::EventMode);
    assert_eq!(unsafe { (fmu.api.terminate)(fmu.c) }, fmi2OK);
    assert_eq!(fmu.state(), State::Terminated);
    assert_eq!(fmu.set_time(1.0), fmi2Error);
    assert_eq!(fmu.states(), vec![0.5, 1.0], "states stay readable");
    assert_eq!(unsafe { (fmu.api.reset)(fmu.c) }, fmi2OK);
    assert_eq!(fmu.state(), State::Instantiated);
    fmu.start_model_exchange(1.0);
    assert_eq!(
        fmu.states(),
        vec![1.0, 0.0],
        "reset restores the start values"
    );
}

#[test]
fn array_lengths_must_match_the_model() {
    let fmu = ball(fmi2ModelExchange);
    fmu.start_model_exchange(1.0);
    let me = fmu.me();
    for (name, f) in [
        ("fmi2GetContinuousStates", me.get_continuous_states),
        ("fmi2GetDerivatives", me.get_derivatives),
        ("fmi2GetNominalsOfContinuousStates", me.get_nominals),
    ] {
        for n in [0, 1, 3] {
            let (s, out) = fmu.read(f, n, 42.0);
            assert_eq!(s, fmi2Error, "{name} with nx = {n}");
            assert!(
                out.iter().all(|&x| x == 42.0),
                "{name} wrote into the array"
            );
            let m = fmu.last(fmi2Error);
            assert!(
                m.starts_with(name)
                    && m.contains(&format!("nx = {n}, but the model has 2 continuous states")),
                "{m}"
            );
        }
    }
    assert_eq!(fmu.set_states(&[0.5]), fmi2Error);
    assert!(fmu.last(fmi2Error).contains("nx = 1, but the model has 2"));
    assert_eq!(fmu.set_states(&[0.5, 0.0, 0.0]), fmi2Error);
    assert_eq!(fmu.states(), vec![1.0, 0.0], "nothing was set");
    let (s, out) = fmu.read(me.get_event_indicators, 2, 42.0);
    assert_eq!((s, out), (fmi2Error, vec![42.0, 42.0]));
    assert!(fmu
        .last(fmi2Error)
        .contains("ni = 2, but the model has 1 event indicators"));
    // A huge count is refused before anything is touched (and nothing is allocated).
    let s = unsafe { (me.get_derivatives)(fmu.c, null_mut(), usize::MAX) };
    assert_eq!(s, fmi2Error);
    assert!(fmu
        .last(fmi2Error)
        .contains(&format!("nx = {}", usize::MAX)));
    // Null arrays of the right length are refused too.
    let s = unsafe { (me.get_continuous_states)(fmu.c, null_mut(), 2) };
    assert_eq!(s, fmi2Error);
    assert!(fmu.last(fmi2Error).contains("x is a null pointer"));
    let s = unsafe { (me.set_continuous_states)(fmu.c, null(), 2) };
    assert_eq!(s, fmi2Error);
    let s = unsafe { (me.new_discrete_states)(fmu.c, null_mut()) };
    assert_eq!(s, fmi2Error, "(not allowed in Continuous-Time Mode either)");
    let (mut enter, mut terminate) = (fmi2False, fmi2False);
    let s = unsafe { (me.completed_integrator_step)(fmu.c, fmi2True, null_mut(), &mut terminate) };
    assert_eq!(s, fmi2Error);
    assert!(fmu
        .last(fmi2Error)
        .contains("enterEventMode is a null pointer"));
    let s = unsafe { (me.completed_integrator_step)(fmu.c, fmi2True, &mut enter, null_mut()) };
    assert_eq!(s, fmi2Error);
    assert_eq!(unsafe { (me.enter_event_mode)(fmu.c) }, fmi2OK);
    let s = unsafe { (me.new_discrete_states)(fmu.c, null_mut()) };
    assert_eq!(s, fmi2Error);
    assert!(fmu
        .last(fmi2Error)
        .contains("fmi2eventInfo is a null pointer"));
    // A model without event indicators takes ni = 0 with a null array.
    let tank = tank();
    tank.start_model_exchange(1.0);
    let s = unsafe { (tank.me().get_event_indicators)(tank.c, null_mut(), 0) };
    assert_eq!(s, fmi2OK, "{:?}", tank.log());
}

#[test]
fn non_finite_time_and_states_are_refused() {
    let fmu = ball(fmi2ModelExchange);
    fmu.start_model_exchange(1.0);
    assert_eq!(fmu.set_states(&[0.75, -1.0]), fmi2OK);
    for bad in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
        assert_eq!(fmu.set_states(&[bad, 0.0]), fmi2Error);
        let m = fmu.last(fmi2Error);
        assert!(
            m.contains("x[0] (state h)")
                && m.contains("not finite")
                && m.contains("no state was changed"),
            "{m}"
        );
        assert_eq!(fmu.set_states(&[0.0, bad]), fmi2Error);
        assert!(fmu.last(fmi2Error).contains("x[1] (state v)"));
        assert_eq!(fmu.states(), vec![0.75, -1.0], "nothing was set");
        assert_eq!(fmu.set_time(bad), fmi2Error);
        assert!(fmu.last(fmi2Error).contains("is not finite"));
    }
    assert_eq!(
        fmu.state(),
        State::ContinuousTimeMode,
        "refusals change no state"
    );
    assert_eq!(fmu.ok_read(fmu.me().get_derivatives, 2), vec![-1.0, -9.81]);
}

#[test]
fn a_non_finite_derivative_is_discarded_naming_the_state() {
    let fmu = tank();
    fmu.start_model_exchange(10.0);
    let me = fmu.me();
    assert_eq!(fmu.ok_read(me.get_derivatives, 1), vec![-0.5]);
    // An integrator overshooting below an empty tank: sqrt of a negative level.
    assert_eq!(fmu.set_states(&[-0.01]), fmi2OK);
    let (s, _) = fmu.read(me.get_derivatives, 1, 0.0);
    assert_eq!(s, fmi2Discard);
    let m = fmu.last(fmi2Discard);
    assert!(
        m.starts_with("fmi2GetDerivatives:")
            && m.contains("der(level)")
            && m.contains("state level")
            && m.contains("NaN"),
        "{m}"
    );
    // Discard leaves the instance usable: a smaller step is fine.
    assert_eq!(fmu.state(), State::ContinuousTimeMode);
    assert_eq!(fmu.set_states(&[0.25]), fmi2OK);
    assert_eq!(fmu.ok_read(me.get_derivatives, 1), vec![-0.25]);
}

#[test]
fn time_events_are_announced_and_impossible_ones_refused() {
    let fmu = tank();
    fmu.start_model_exchange(10.0);
    assert_eq!(unsafe { (fmu.me().enter_event_mode)(fmu.c) }, fmi2OK);
    // Level 1, k = 0.5: empty at 2 sqrt(1) / 0.5 = 4 s.
    assert_eq!(fmu.event_iteration(), (false, Some(4.0)));
    // With k = 0 the model gives an infinite next event time: the model's error.
    let fmu = tank();
    assert_eq!(fmu.set("k", 0.0), fmi2OK);
    fmu.init(10.0);
    let mut info = std::mem::MaybeUninit::<fmi2EventInfo>::zeroed();
    let s = unsafe { (fmu.me().new_discrete_states)(fmu.c, info.as_mut_ptr()) };
    assert_eq!(s, fmi2Error);
    let m = fmu.last(fmi2Error);
    assert!(
        m.contains("nextEventTime = inf s") && m.contains("must be finite"),
        "{m}"
    );
    assert_eq!(fmu.state(), State::Error);
    assert_eq!(unsafe { (fmu.api.reset)(fmu.c) }, fmi2OK);
    assert_eq!(fmu.state(), State::Instantiated);
}

#[test]
fn a_panicking_model_exchange_call_is_contained() {
    let fmu = tank();
    fmu.start_model_exchange(10.0);
    assert_eq!(fmu.set_states(&[PANIC_LEVEL]), fmi2OK);
    let (s, _) = fmu.read(fmu.me().get_derivatives, 1, 0.0);
    assert_eq!(s, fmi2Error);
    let m = fmu.last(fmi2Error);
    assert!(
        m.starts_with("fmi2GetDerivatives: the model panicked") && m.contains("injected panic"),
        "{m}"
    );
    assert_eq!(fmu.state(), State::Error);
    // In Error the states stay readable; reset recovers.
    assert_eq!(
        fmu.ok_read(fmu.me().get_continuous_states, 1),
        vec![PANIC_LEVEL]
    );
    assert_eq!(fmu.set_time(1.0), fmi2Error);
    assert_eq!(unsafe { (fmu.api.reset)(fmu.c) }, fmi2OK);
    fmu.start_model_exchange(10.0);
    assert_eq!(fmu.ok_read(fmu.me().get_derivatives, 1), vec![-0.5]);
}

#[test]
fn fmu_states_keep_the_mode_and_stay_within_their_interface() {
    let fmu = ball(fmi2ModelExchange);
    fmu.start_model_exchange(3.0);
    assert_eq!(fmu.set_states(&[0.4, 2.0]), fmi2OK);
    let mut saved: fmi2FMUstate = null_mut();
    assert_eq!(
        unsafe { (fmu.api.get_fmu_state)(fmu.c, &mut saved) },
        fmi2OK
    );
    // Move on: an event, a new state.
    assert_eq!(unsafe { (fmu.me().enter_event_mode)(fmu.c) }, fmi2OK);
    assert_eq!(fmu.set("e", 0.2), fmi2OK);
    assert_eq!(unsafe { (fmu.api.set_fmu_state)(fmu.c, saved) }, fmi2OK);
    assert_eq!(fmu.state(), State::ContinuousTimeMode);
    assert_eq!(fmu.states(), vec![0.4, 2.0]);
    assert_eq!(fmu.get("e"), 0.7);
    assert_eq!(
        fmu.set_states(&[0.3, 1.0]),
        fmi2OK,
        "Continuous-Time Mode again"
    );

    // Serialized, it restores into another Model Exchange instance ...
    let mut size = 0usize;
    assert_eq!(
        unsafe { (fmu.api.serialized_size)(fmu.c, saved, &mut size) },
        fmi2OK
    );
    let mut bytes = vec![0u8; size];
    assert_eq!(
        unsafe { (fmu.api.serialize)(fmu.c, saved, bytes.as_mut_ptr().cast(), size) },
        fmi2OK
    );
    let other = ball(fmi2ModelExchange);
    let mut restored: fmi2FMUstate = null_mut();
    unsafe {
        assert_eq!(
            (other.api.deserialize)(other.c, bytes.as_ptr().cast(), size, &mut restored),
            fmi2OK
        );
        assert_eq!((other.api.set_fmu_state)(other.c, restored), fmi2OK);
    }
    assert_eq!(other.state(), State::ContinuousTimeMode);
    assert_eq!(other.states(), vec![0.4, 2.0]);
    // ... but not into a Co-Simulation instance, which never is in Continuous-Time Mode.
    let cs = ball(fmi2CoSimulation);
    cs.init(3.0);
    let mut foreign: fmi2FMUstate = null_mut();
    let s = unsafe { (cs.api.deserialize)(cs.c, bytes.as_ptr().cast(), size, &mut foreign) };
    assert_eq!(s, fmi2Error);
    let m = cs.last(fmi2Error);
    assert!(
        m.contains("saved in state ContinuousTimeMode") && m.contains("Co-Simulation instance"),
        "{m}"
    );
    assert!(foreign.is_null());
    assert_eq!(cs.state(), State::StepComplete);
    // And a Co-Simulation state (StepComplete) does not restore into Model Exchange.
    let mut cs_state: fmi2FMUstate = null_mut();
    assert_eq!(
        unsafe { (cs.api.get_fmu_state)(cs.c, &mut cs_state) },
        fmi2OK
    );
    assert_eq!(
        unsafe { (cs.api.serialized_size)(cs.c, cs_state, &mut size) },
        fmi2OK
    );
    let mut cs_bytes = vec![0u8; size];
    assert_eq!(
        unsafe { (cs.api.serialize)(cs.c, cs_state, cs_bytes.as_mut_ptr().cast(), size) },
        fmi2OK
    );
    let mut into_me: fmi2FMUstate = null_mut();
    let s =
        unsafe { (other.api.deserialize)(other.c, cs_bytes.as_ptr().cast(), size, &mut into_me) };
    assert_eq!(s, fmi2Error);
    assert!(other
        .last(fmi2Error)
        .contains("saved in state StepComplete"));
    unsafe {
        assert_eq!((fmu.api.free_fmu_state)(fmu.c, &mut saved), fmi2OK);
    }
}

// ---------------------------------------------------------------------------- description

fn parse(xml: &str) -> schema::Fmi2ModelDescription {
    use std::str::FromStr;
    schema::Fmi2ModelDescription::from_str(xml).unwrap_or_else(|e| panic!("{e:?}\n{xml}"))
}

/// `(index, dependencies attribute)` of every `Unknown` under `section` (`None`: the
/// attribute is absent), read with quick-xml (fmi-schema reads an absent list as empty).
fn unknowns(xml: &str, section: &str) -> Vec<(u32, Option<String>)> {
    let mut reader = quick_xml::Reader::from_str(xml);
    let mut inside = false;
    let mut out = Vec::new();
    loop {
        match reader.read_event().unwrap() {
            Event::Start(e) if e.name().as_ref() == section => inside = true,
            Event::End(e) if e.name().as_ref() == section => inside = false,
            Event::Empty(e) if inside && e.name().as_ref() == "Unknown" => {
                let attribute = |key: &str| {
                    e.try_get_attribute(key).unwrap().map(|a| {
                        a.normalized_value(quick_xml::XmlVersion::Implicit1_0)
                            .unwrap()
                            .into_owned()
                    })
                };
                let index = attribute("index").unwrap().parse().unwrap();
                out.push((index, attribute("dependencies")));
            }
            Event::Eof => break,
            _ => {}
        }
    }
    out
}

#[test]
fn the_description_declares_model_exchange_consistently() {
    let xml = try_model_description_xml_with(ball_info(), Some(&BALL_ME)).expect("valid");
    let md = parse(&xml);
    assert_eq!(md.guid, interface_guid_with(ball_info(), Some(&BALL_ME)));
    let me = md.model_exchange.as_ref().expect("ModelExchange element");
    assert_eq!(me.model_identifier, "BouncingBall");
    assert_eq!(me.can_get_and_set_fmu_state, Some(true));
    assert_eq!(me.can_serialize_fmu_state, Some(true));
    assert_eq!(me.completed_integrator_step_not_needed, Some(true));
    assert_eq!(me.needs_execution_tool, Some(false));
    assert!(md.co_simulation.is_some(), "both interfaces");
    assert_eq!(md.number_of_event_indicators, Some(1));
    assert!(xml.find("<ModelExchange").unwrap() < xml.find("<CoSimulation").unwrap());

    let variables = &md.model_variables.variables;
    let index_of = |name: &str| 1 + variables.iter().position(|v| v.name == name).unwrap() as u32;
    let derivative_attribute = |i: u32| match &variables[i as usize - 1].elem {
        schema::ScalarVariableElement::Real(r) => r.derivative,
        _ => None,
    };
    // Derivatives: der(h), der(v), in that order; their `derivative` attributes name h, v,
    // which is the order fmi2GetContinuousStates uses (see the state-machine test).
    let derivatives: Vec<u32> = md
        .model_structure
        .derivatives
        .unknowns
        .iter()
        .map(|u| u.index)
        .collect();
    assert_eq!(derivatives, vec![index_of("der(h)"), index_of("der(v)")]);
    let states: Vec<u32> = derivatives
        .iter()
        .map(|&i| derivative_attribute(i).unwrap())
        .collect();
    assert_eq!(states, vec![index_of("h"), index_of("v")]);
    let layer_order: Vec<u32> = continuous_states(ball_info())
        .map(|cs| index_of(ball_info().variable(cs.state).unwrap().name))
        .collect();
    assert_eq!(layer_order, states);
    // Every variable with a `derivative` attribute is listed, and nothing else.
    let with_attribute: Vec<u32> = (1..=variables.len() as u32)
        .filter(|&i| derivative_attribute(i).is_some())
        .collect();
    assert_eq!(with_attribute, derivatives);
    assert_eq!(
        unknowns(&xml, "Derivatives"),
        vec![
            (index_of("der(h)"), Some(index_of("v").to_string())),
            (index_of("der(v)"), Some(String::new())),
        ]
    );
    // Outputs depend on the states they are.
    assert_eq!(
        unknowns(&xml, "Outputs"),
        vec![
            (index_of("h"), Some(index_of("h").to_string())),
            (index_of("v"), Some(index_of("v").to_string())),
        ]
    );
    // InitialUnknowns: the rule of FMI 2.0.4 section 2.2.8, evaluated on the parsed XML:
    // outputs and states/derivatives with initial approx or calculated, calculated
    // parameters; ascending, without dependencies.
    let approx_or_calculated = |i: u32| {
        matches!(
            variables[i as usize - 1].initial,
            Some(schema::Initial::Approx | schema::Initial::Calculated)
        )
    };
    let mut expected: Vec<u32> = (1..=variables.len() as u32)
        .filter(|&i| {
            let v = &variables[i as usize - 1];
            (v.causality == schema::Causality::Output && approx_or_calculated(i))
                || v.causality == schema::Causality::CalculatedParameter
        })
        .chain(
            derivatives
                .iter()
                .chain(&states)
                .copied()
                .filter(|&i| approx_or_calculated(i)),
        )
        .collect();
    expected.sort_unstable();
    expected.dedup();
    assert_eq!(expected, vec![index_of("der(h)"), index_of("der(v)")]);
    assert_eq!(
        unknowns(&xml, "InitialUnknowns"),
        expected.iter().map(|&i| (i, None)).collect::<Vec<_>>()
    );
}

#[test]
fn without_model_exchange_the_description_is_the_co_simulation_one() {
    let xml = model_description_xml(ball_info());
    assert_eq!(model_description_xml_with(ball_info(), None), xml);
    assert!(!xml.contains("<ModelExchange") && !xml.contains("<Derivatives"));
    assert!(xml.contains("numberOfEventIndicators=\"0\""));
    let md = parse(&xml);
    assert_eq!(md.guid, interface_guid(ball_info()));
    // The tank: Model Exchange with no event indicators and no declared dependencies.
    let tank = try_model_description_xml_with(tank_info(), Some(&TANK_ME)).expect("valid");
    let md = parse(&tank);
    assert_eq!(md.number_of_event_indicators, Some(0));
    assert_eq!(unknowns(&tank, "Derivatives"), vec![(3, None)]);
    assert_eq!(
        unknowns(&tank, "Outputs"),
        vec![(2, None)],
        "may depend on every Known"
    );
    assert_eq!(unknowns(&tank, "InitialUnknowns"), vec![(3, None)]);
}

/// A copy of the ball's table with `edit` applied to the variable named `name`.
fn edited(name: &str, edit: impl Fn(&mut ScalarVariable)) -> ModelInfo {
    let mut variables = ball_info().variables.to_vec();
    edit(variables.iter_mut().find(|v| v.name == name).unwrap());
    ModelInfo {
        variables: Box::leak(variables.into_boxed_slice()),
        ..*ball_info()
    }
}

fn set_derivative_of(v: &mut ScalarVariable, of: u32) {
    if let VariableKind::Real { derivative_of, .. } = &mut v.kind {
        *derivative_of = Some(of);
    }
}

#[test]
fn inconsistent_model_exchange_declarations_are_refused() {
    assert_eq!(
        model_exchange_problems(ball_info(), &BALL_ME),
        Vec::<String>::new()
    );
    let expect = |info: &ModelInfo, me: &ModelExchangeInfo, needle: &str| {
        let problems = model_exchange_problems(info, me);
        assert!(
            problems.iter().any(|p| p.contains(needle)),
            "{needle:?} not in {problems:?}"
        );
        let error = try_model_description_xml_with(info, Some(me)).unwrap_err();
        assert!(error.to_string().contains(needle), "{error}");
    };
    // der(v) made the derivative of the parameter g.
    let info = edited("der(v)", |v| set_derivative_of(v, BALL_G));
    expect(
        &info,
        &BALL_ME,
        "\"der(v)\": is the derivative of \"g\", which is not a continuous Real",
    );
    // der(v) made a second derivative of h.
    let info = edited("der(v)", |v| set_derivative_of(v, BALL_H));
    expect(&info, &BALL_ME, "state \"h\" has more than one derivative");
    // A derivative that is not continuous.
    let info = edited("der(h)", |v| v.variability = Discrete);
    expect(
        &info,
        &BALL_ME,
        "\"der(h)\": must have variability=\"continuous\"",
    );
    // Dependencies on a parameter, of a parameter, twice, and output inputs that differ.
    let deps = |dependencies: &'static [Dependencies]| ModelExchangeInfo {
        dependencies,
        ..BALL_ME
    };
    expect(
        ball_info(),
        &deps(&[Dependencies { unknown: BALL_DER_V, knowns: &[BALL_G] }]),
        "\"der(v)\": depends on \"g\" (value reference 5), which is neither a continuous state nor an input",
    );
    expect(
        ball_info(),
        &deps(&[Dependencies {
            unknown: BALL_E,
            knowns: &[],
        }]),
        "dependencies of \"e\", which is neither a state derivative nor an output",
    );
    expect(
        ball_info(),
        &deps(&[
            Dependencies {
                unknown: BALL_H,
                knowns: &[BALL_H],
            },
            Dependencies {
                unknown: BALL_H,
                knowns: &[BALL_V],
            },
        ]),
        "dependencies of \"h\" are declared twice",
    );
    expect(
        ball_info(),
        &deps(&[Dependencies {
            unknown: BALL_H,
            knowns: &[BALL_H, BALL_H],
        }]),
        "\"h\": depends on value reference 1 twice",
    );
    expect(
        ball_info(),
        &deps(&[Dependencies {
            unknown: 99,
            knowns: &[],
        }]),
        "dependencies of unknown value reference 99",
    );
}

// ---------------------------------------------------------------------------- WheelRail

/// WheelRail's continuous states and event indicators.
const WR_STATES: usize = 12;
const WR_INDICATORS: usize = 2;

/// A WheelRail instance behind `wheelrail_fmu::c_api` with the shipped resources.
fn wheelrail(fmu_type: fmi2Type) -> Fmu {
    let uri = resources_uri();
    let (fmu, recorder) = try_instantiate_at(
        &WHEELRAIL,
        wheelrail_fmu::model_info(),
        fmu_type,
        &wheelrail_fmu::guid(),
        Some(&uri),
    );
    fmu.unwrap_or_else(|| panic!("fmi2Instantiate failed: {:?}", recorder.entries))
}

/// Value references of the state rows, in the order of the state vector.
fn wheelrail_state_rows() -> Vec<(u32, u32)> {
    continuous_states(wheelrail_fmu::model_info())
        .map(|cs| (cs.state, cs.derivative))
        .collect()
}

#[test]
fn wheelrail_declares_the_models_twelve_states_and_two_indicators() {
    let info = wheelrail_fmu::model_info();
    let me = <WheelRailSlave as ModelExchange>::model_exchange_info();
    assert_eq!(me.number_of_event_indicators, WR_INDICATORS);
    let xml = wheelrail_fmu::model_description_xml();
    assert_eq!(
        model_exchange_problems(info, me),
        Vec::<String>::new(),
        "the declaration is consistent"
    );
    let md = parse(&xml);
    assert_eq!(md.guid, wheelrail_fmu::guid());
    assert_eq!(md.number_of_event_indicators, Some(2));
    assert!(md.model_exchange.is_some() && md.co_simulation.is_some());
    let names: Vec<&str> = md
        .model_variables
        .variables
        .iter()
        .map(|v| v.name.as_str())
        .collect();
    let index_of = |name: &str| 1 + names.iter().position(|n| *n == name).unwrap();
    // The state vector, in Derivatives order: x of src/model/system.rs.
    let states: Vec<&str> = wheelrail_state_rows()
        .iter()
        .map(|&(x, _)| info.variable(x).unwrap().name)
        .collect();
    assert_eq!(
        states,
        [
            "state.wheelset.z",
            "state.wheelset.phi",
            "state.rail.left.z",
            "state.rail.right.z",
            "state.sleeper.z",
            "state.sleeper.phi",
            "state.wheelset.v",
            "state.wheelset.omega",
            "state.rail.left.v",
            "state.rail.right.v",
            "state.sleeper.v",
            "state.sleeper.omega",
        ]
    );
    let derivatives = unknowns(&xml, "Derivatives");
    assert_eq!(derivatives.len(), WR_STATES);
    for ((index, deps), name) in derivatives.iter().zip(&states) {
        assert_eq!(names[*index as usize - 1], format!("der({name})"));
        assert!(deps.is_some(), "der({name}) declares its dependencies");
    }
    // der(z_w) = v_w.
    assert_eq!(
        derivatives[0].1.as_deref(),
        Some(index_of("state.wheelset.v").to_string().as_str())
    );
    // Outputs: every state, plus the inputs they feed through directly in Co-Simulation
    // (suspension.*.F on bogie.*.z/v), none else: the feed-through a CS master reads.
    let state_indices: Vec<usize> = states.iter().map(|n| index_of(n)).collect();
    for (index, deps) in unknowns(&xml, "Outputs") {
        let deps: Vec<usize> = deps
            .expect("declared")
            .split_whitespace()
            .map(|d| d.parse().unwrap())
            .collect();
        let output = &info.variables[index as usize - 1];
        let mut expected: Vec<usize> = state_indices
            .iter()
            .copied()
            .chain(
                output
                    .depends_on_inputs
                    .iter()
                    .map(|&vr| index_of(info.variable(vr).unwrap().name)),
            )
            .collect();
        expected.sort_unstable();
        assert_eq!(deps, expected, "{}", output.name);
    }
    let n = &info.variables[index_of("contact.left.N") - 1];
    assert!(
        n.depends_on_inputs.is_empty(),
        "contact.left.N: no direct feed-through"
    );
    // InitialUnknowns: the states and derivatives (initial calculated) are among them.
    let initial: Vec<u32> = unknowns(&xml, "InitialUnknowns")
        .into_iter()
        .map(|(i, _)| i)
        .collect();
    for (x, dx) in wheelrail_state_rows() {
        for vr in [x, dx] {
            let index = index_of(info.variable(vr).unwrap().name) as u32;
            assert!(initial.contains(&index), "{vr} in InitialUnknowns");
        }
    }
    // The committed description is this one.
    let committed = std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/modelDescription/modelDescription.xml"
    ))
    .unwrap();
    assert!(
        committed == xml,
        "modelDescription/ is stale: cargo fmu --write-description"
    );
}

/// Every dependency `ModelStructure/Derivatives` declares is one of the right-hand side,
/// and no other: each known (state or Real input) perturbed alone at a state in contact
/// with all velocities non-zero changes exactly the derivatives that declare it.
#[test]
fn wheelrail_derivative_dependencies_are_those_of_the_right_hand_side() {
    let info = wheelrail_fmu::model_info();
    let me = <WheelRailSlave as ModelExchange>::model_exchange_info();
    let resources = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("resources");
    let mut s = WheelRailSlave::instantiate(Some(resources)).unwrap();
    s.set_interface(Interface::ModelExchange);
    s.setup_experiment(None, 0.0, None).unwrap();
    s.enter_initialization_mode(&mut NoLog).unwrap();
    s.exit_initialization_mode(&mut NoLog).unwrap();
    s.set_time(0.013).unwrap();
    let mut x = [0.0; WR_STATES];
    s.continuous_states(&mut x).unwrap();
    for (k, v) in x.iter_mut().enumerate().skip(6) {
        *v = 1e-3 * (k as f64 - 5.0); // every velocity non-zero, small
    }
    let inputs: Vec<(u32, f64)> = info
        .variables
        .iter()
        .filter(|v| v.causality == Causality::Input && matches!(v.kind, VariableKind::Real { .. }))
        .map(|v| (v.value_reference, 1e-4))
        .collect();
    assert!(inputs.len() >= 6, "the six coupling inputs at least");
    for &(vr, value) in &inputs {
        s.set_real(vr, value).unwrap();
    }
    let rhs = |s: &mut WheelRailSlave, x: &[f64]| {
        s.set_continuous_states(x).unwrap();
        let mut dx = [0.0; WR_STATES];
        s.derivatives(&mut dx).unwrap();
        dx
    };
    let base = rhs(&mut s, &x);
    let mut indicators = [0.0; WR_INDICATORS];
    s.event_indicators(&mut indicators).unwrap();
    assert!(
        indicators.iter().all(|&d| d > 0.0),
        "in contact: {indicators:?}"
    );
    let rows = wheelrail_state_rows();
    // Knowns: the states, then the inputs.
    let knowns: Vec<u32> = rows
        .iter()
        .map(|r| r.0)
        .chain(inputs.iter().map(|i| i.0))
        .collect();
    let mut checked = 0;
    for (j, &known) in knowns.iter().enumerate() {
        // 1 um or urad, 0.1 mm/s or mrad/s, 1 mm, mm/s or mN of an input: changes of the
        // derivatives of 1e-3 (m/s2 or rad/s2) and more where they depend, rounding
        // (~1e-13: forces ~1e5 N over masses ~100 kg) where they do not.
        let changed = if j < WR_STATES {
            let mut y = x;
            y[j] += if j < 6 { 1e-6 } else { 1e-4 };
            rhs(&mut s, &y)
        } else {
            let (vr, value) = inputs[j - WR_STATES];
            s.set_real(vr, value + 1e-3).unwrap();
            let dx = rhs(&mut s, &x);
            s.set_real(vr, value).unwrap();
            dx
        };
        for (k, &(_, der)) in rows.iter().enumerate() {
            let declared = me.dependencies_of(der).expect("declared").contains(&known);
            let depends = (changed[k] - base[k]).abs() > 1e-8;
            assert_eq!(
                depends,
                declared,
                "{} on {}: the right-hand side {} but the description {}",
                info.variable(der).unwrap().name,
                info.variable(known).unwrap().name,
                if depends {
                    "depends"
                } else {
                    "does not depend"
                },
                if declared {
                    "says so"
                } else {
                    "does not say so"
                },
            );
            checked += 1;
        }
    }
    assert_eq!(checked, WR_STATES * knowns.len());

    // fmi2GetDirectionalDerivative with states as knowns (Model Exchange): a column of
    // the Jacobian d der(x) / d x, against a central difference of the derivatives.
    s.set_continuous_states(&x).unwrap();
    let ders: Vec<u32> = rows.iter().map(|r| r.1).collect();
    for (j, step) in [(2, 1e-9), (1, 1e-9), (7, 1e-6)] {
        let mut column = vec![f64::NAN; WR_STATES];
        s.directional_derivative(&ders, &[rows[j].0], &[1.0], &mut column)
            .unwrap();
        let (mut up, mut down) = (x, x);
        up[j] += step;
        down[j] -= step;
        let (plus, minus) = (rhs(&mut s, &up), rhs(&mut s, &down));
        s.set_continuous_states(&x).unwrap();
        for k in 0..WR_STATES {
            let expected = (plus[k] - minus[k]) / (2.0 * step);
            assert!(
                (column[k] - expected).abs() <= 1e-4 * expected.abs() + 1e-6,
                "d der(x[{k}]) / d x[{j}]: {} against {expected}",
                column[k]
            );
        }
        assert_eq!(rhs(&mut s, &x), base, "the state is put back");
    }
}

/// The importer's own RK4 over Model Exchange, with the step Co-Simulation uses inside
/// (1e-5 s), reproduces the Co-Simulation run of the default passage across the first
/// flat impact (0.049 s).
#[test]
fn wheelrail_model_exchange_with_rk4_reproduces_co_simulation() {
    let (stop, h, dt) = (0.06, 1e-4, 1e-5);
    let n_left = "contact.left.N";
    // Equal RK4 steps straight through the contact changes and corners on both sides
    // (`solver.locate_events = false`: Co-Simulation does not end steps there, Model
    // Exchange announces no time events); the time events are checked on their own below.
    let equal_steps = |fmu: &Fmu| {
        let vr = fmu.vr("solver.locate_events");
        assert_eq!(
            unsafe { (fmu.api.set_boolean)(fmu.c, &vr, 1, &fmi2False) },
            fmi2OK
        );
    };
    let cs = wheelrail(fmi2CoSimulation);
    // The importer's RK4 step inside Co-Simulation too (the default is automatic).
    let step = cs.vr("solver.rk4_step");
    assert_eq!(unsafe { (cs.api.set_real)(cs.c, &step, 1, &dt) }, fmi2OK);
    equal_steps(&cs);
    cs.init(stop);
    let steps = (stop / h).round() as usize;
    let mut n_cs = vec![cs.get(n_left)];
    for k in 0..steps {
        let s = unsafe { (cs.api.do_step)(cs.c, k as f64 * h, h, fmi2True) };
        assert_eq!(s, fmi2OK, "{:?}", cs.log());
        n_cs.push(cs.get(n_left));
    }

    let me = wheelrail(fmi2ModelExchange);
    equal_steps(&me);
    me.init(stop);
    let (_, next_event) = me.event_iteration();
    assert_eq!(
        next_event, None,
        "no time events with solver.locate_events = false"
    );
    assert_eq!(
        unsafe { (me.me().enter_continuous_time_mode)(me.c) },
        fmi2OK
    );
    let api = me.me();
    let mut x = me.ok_read(api.get_continuous_states, WR_STATES);
    assert_eq!(me.get(n_left), n_cs[0], "the same initial equilibrium");
    let rhs = |t: f64, x: &[f64]| {
        assert_eq!(me.set_time(t), fmi2OK);
        assert_eq!(me.set_states(x), fmi2OK);
        me.ok_read(api.get_derivatives, WR_STATES)
    };
    let mut n_me = vec![me.get(n_left)];
    let substeps = (h / dt).round() as usize;
    let mut worst: f64 = 0.0;
    for k in 0..steps {
        for j in 0..substeps {
            rk4_step(&rhs, k as f64 * h + j as f64 * dt, &mut x, dt);
        }
        let t = (k + 1) as f64 * h;
        assert_eq!(me.set_time(t), fmi2OK);
        assert_eq!(me.set_states(&x), fmi2OK);
        // The indicators are read (the left wheel may lose contact after the flat: both
        // runs step through it with the same fixed steps, without locating the event).
        let z = me.ok_read(api.get_event_indicators, WR_INDICATORS);
        assert!(z.iter().all(|d| d.is_finite()), "{z:?}");
        let (mut enter, mut terminate) = (fmi2True, fmi2True);
        let s =
            unsafe { (api.completed_integrator_step)(me.c, fmi2True, &mut enter, &mut terminate) };
        assert_eq!((s, enter, terminate), (fmi2OK, fmi2False, fmi2False));
        let n = me.get(n_left);
        // Relative to the static load (N may be 0 while the wheel is off the rail).
        worst = worst.max((n - n_cs[k + 1]).abs() / n_cs[0]);
        n_me.push(n);
    }
    let peak = |v: &[f64]| v.iter().copied().fold(f64::MIN, f64::max);
    let (peak_me, peak_cs) = (peak(&n_me), peak(&n_cs));
    println!(
        "peak N left: ME (importer RK4) {peak_me} N, CS {peak_cs} N; largest difference \
         of N at the communication points, relative to the static load, {worst:e}"
    );
    // The same RK4 on the same right-hand side with the same steps: they differ by the
    // rounding of the times and of the update's summation order only.
    assert!(worst <= 1e-9, "largest relative difference {worst:e}");
    assert!(
        peak_cs > 1.5 * n_cs[0],
        "the flat's impact is in the window: {peak_cs} N"
    );
    // The outputs read in Model Exchange are those of the states last set.
    let penetration = me.get("contact.left.penetration");
    assert_eq!(
        me.ok_read(api.get_event_indicators, WR_INDICATORS)[0],
        penetration
    );
}

#[test]
fn wheelrail_model_exchange_needs_no_rk4_settings_and_has_physical_nominals() {
    // The largest RK4 step at the lowest speed, beyond the stability limit (which shrinks
    // with the speed): Co-Simulation refuses it at initialization, Model Exchange (which
    // does not use it) does not.
    let range = |name: &str| {
        let v = wheelrail_fmu::model_info()
            .variables
            .iter()
            .find(|v| v.name == name);
        match v.unwrap().kind {
            VariableKind::Real { min, max, .. } => (min.unwrap(), max.unwrap()),
            _ => unreachable!(),
        }
    };
    let (step, speed) = (range("solver.rk4_step").1, range("vehicle.speed").0);
    let cs = wheelrail(fmi2CoSimulation);
    assert_eq!(cs.set("solver.rk4_step", step), fmi2OK);
    assert_eq!(cs.set("vehicle.speed", speed), fmi2OK);
    unsafe {
        assert_eq!(
            (cs.api.setup_experiment)(cs.c, fmi2False, 0.0, 0.0, fmi2False, 0.0),
            fmi2OK
        );
        assert_eq!((cs.api.enter_initialization_mode)(cs.c), fmi2OK);
        assert_eq!((cs.api.exit_initialization_mode)(cs.c), fmi2Error);
    }
    assert!(cs.last(fmi2Error).contains("unstable"), "{:?}", cs.log());
    let me = wheelrail(fmi2ModelExchange);
    assert_eq!(me.set("solver.rk4_step", step), fmi2OK);
    assert_eq!(me.set("vehicle.speed", speed), fmi2OK);
    // Nominals before initialization already.
    let nominals = me.ok_read(me.me().get_nominals, WR_STATES);
    me.start_model_exchange(0.1);
    let x = me.ok_read(me.me().get_continuous_states, WR_STATES);
    assert_eq!(
        me.ok_read(me.me().get_nominals, WR_STATES),
        nominals,
        "constant"
    );
    // The displacements' scale is the rail's static deflection (docs/model_exchange.md).
    let rail = x[2].abs();
    assert!(
        nominals[2] > 0.5 * rail && nominals[2] < 2.0 * rail,
        "rail nominal {} m against its static deflection {rail} m",
        nominals[2]
    );
    assert!(
        nominals.iter().all(|n| n.is_finite() && *n > 0.0),
        "{nominals:?}"
    );
    // A lifted wheelset: both indicators negative, no normal force.
    let mut lifted = x.clone();
    lifted[0] += 0.01;
    assert_eq!(me.set_states(&lifted), fmi2OK);
    let z = me.ok_read(me.me().get_event_indicators, WR_INDICATORS);
    assert!(z.iter().all(|&d| d < 0.0), "{z:?}");
    assert_eq!(me.get("contact.left.N"), 0.0);
    assert_eq!(me.get("state.wheelset.z"), lifted[0]);
    // Non-finite states are refused, nothing changes.
    let mut bad = lifted.clone();
    bad[5] = f64::NAN;
    assert_eq!(me.set_states(&bad), fmi2Error);
    assert!(me
        .last(fmi2Error)
        .contains("x[5] (state state.sleeper.phi)"));
    assert_eq!(me.ok_read(me.me().get_continuous_states, WR_STATES), lifted);
}

/// Model Exchange announces the corners of the wheel-centre trajectory as time events
/// (`nextEventTime`), the same times at which Co-Simulation ends an internal step: each
/// event iteration gives the next corner after the current time, as the library's
/// simulation computes it from the stored curves and the speed.
#[test]
fn wheelrail_announces_the_trajectory_corners_as_time_events() {
    let p = wheelrail_fmu::variables::Config::default().effective_parameters();
    let resources = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("resources");
    let mut sim = wheelrail::simulation::Simulation::new(
        p,
        &wheelrail::simulation::SolverSettings::default(),
        Some(&resources),
        0.0,
    )
    .unwrap();
    let mut expected = Vec::new();
    while let Some(t) = sim.next_corner_time().filter(|&t| t < 0.5) {
        expected.push(t);
        let x = *sim.state();
        sim.set_time_and_state(t, x);
    }
    assert!(expected.len() >= 3, "{expected:?}");
    let me = wheelrail(fmi2ModelExchange);
    me.init(0.5);
    let mut announced = Vec::new();
    let (_, mut next) = me.event_iteration();
    let api = me.me();
    assert_eq!(unsafe { (api.enter_continuous_time_mode)(me.c) }, fmi2OK);
    let x = me.ok_read(api.get_continuous_states, WR_STATES);
    while let Some(t) = next.filter(|&t| t < 0.5) {
        announced.push(t);
        // The importer reaches the event (states kept: only the time matters here).
        assert_eq!(me.set_time(t), fmi2OK);
        assert_eq!(me.set_states(&x), fmi2OK);
        assert_eq!(unsafe { (api.enter_event_mode)(me.c) }, fmi2OK);
        let (changed, n) = me.event_iteration();
        assert!(!changed);
        assert!(n.map_or(true, |n| n > t), "{n:?} after {t}");
        next = n;
        assert_eq!(unsafe { (api.enter_continuous_time_mode)(me.c) }, fmi2OK);
    }
    assert_eq!(announced, expected);
}
