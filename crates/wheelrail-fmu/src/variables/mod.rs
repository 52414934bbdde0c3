//! WheelRail's variable table and its [`CoSimSlave`] implementation.
//!
//! The table ([`rows`]) is the single source of truth: each row holds the variable's
//! metadata (name, value reference, causality, variability, unit, range, description,
//! source) together with its getter, setter and derivative accessors. The start values are
//! *read through the getters from a default configuration*, so the defaults live only in
//! `Parameters::default()` and [`Config::default`]. `modelDescription.xml`, the
//! documentation page, get/set dispatch, the serialized state and the GUID all derive from
//! this table.
//!
//! Files: `rows.rs` (the table), this file (configuration and the slave), `parameter_sets.rs`
//! (the seed's parameter set, derived from the table), `stability.rs`
//! (the RK4 stability policy and the step-limit message), `state.rs` (the simulation
//! block of the serialized state), `errors.rs` (the model's errors named by the variables).

use std::path::PathBuf;

use fmi2_export::slave::*;
use wheelrail::model::hertz::HertzContact;
use wheelrail::model::outputs::Outputs;
use wheelrail::model::params::{Parameters, StaticLoads, TrackModelKind};
use wheelrail::model::system::{Inputs, STATES};
use wheelrail::simulation::{Integrator, Simulation, SolverSettings};
use wheelrail::solver::SolverError;

pub mod errors;
mod model_exchange;
pub mod parameter_sets;
mod rows;
mod stability;
mod state;

pub use model_exchange::{FIRST_DERIVATIVE, FIRST_STATE, MODEL_EXCHANGE};
pub use rows::TABLE;

/// The shipped synthetic profiles the default scenario uses (under `resources/`).
pub const DEFAULT_PROFILE_FILES: [&str; 2] = [
    "profiles/synthetic_left.csv",
    "profiles/synthetic_right.csv",
];

/// Value references of the inputs and the coupling outputs (the public coupling
/// contract); the table's rows use them, and a test checks each against its name.
pub mod vr {
    pub const BOGIE_LEFT_Z: u32 = 500;
    pub const BOGIE_RIGHT_Z: u32 = 501;
    pub const BOGIE_LEFT_V: u32 = 502;
    pub const BOGIE_RIGHT_V: u32 = 503;
    pub const SUSPENSION_LEFT_F_EXT: u32 = 504;
    pub const SUSPENSION_RIGHT_F_EXT: u32 = 505;
    pub const CONTACT_LEFT_N: u32 = 1000;
    pub const CONTACT_RIGHT_N: u32 = 1001;
    pub const SUSPENSION_LEFT_F: u32 = 1050;
    pub const SUSPENSION_RIGHT_F: u32 = 1051;
}

/// Everything a user can set: the model's parameters, the integrator settings, the
/// static-load choice and the Hertz overrides in their FMI form.
#[derive(Debug, Clone, PartialEq)]
pub struct Config {
    pub parameters: Parameters,
    pub solver: SolverSettings,
    /// Profile file per wheel as given ("" = none).
    pub profile_files: [String; 2],
    /// Hertz overrides as given (0 = computed).
    pub hertz_override: [[f64; 3]; 2],
    /// Static loads as given when `static_load_mode` = 1, N.
    pub given_static_loads: [f64; 2],
}

impl Default for Config {
    fn default() -> Self {
        Self {
            parameters: Parameters::default(),
            // The automatic RK4 step (docs/performance.md, "Steps that end on the kinks").
            solver: SolverSettings {
                rk4_step: 0.0,
                ..SolverSettings::default()
            },
            profile_files: DEFAULT_PROFILE_FILES.map(String::from),
            hertz_override: [[0.0; 3]; 2],
            given_static_loads: [0.0; 2],
        }
    }
}

impl Config {
    /// The model parameters with the FMI-form settings folded in.
    pub fn effective_parameters(&self) -> Parameters {
        let mut p = self.parameters.clone();
        for i in 0..2 {
            let w = p.wheel_mut(i);
            w.irregularity.profile_file =
                (!self.profile_files[i].is_empty()).then(|| PathBuf::from(&self.profile_files[i]));
            let [k_h, a1, b1] = self.hertz_override[i];
            w.hertz_override =
                (k_h > 0.0 && a1 > 0.0 && b1 > 0.0).then_some(HertzContact { k_h, a1, b1 });
        }
        if let StaticLoads::Given { .. } = p.static_loads {
            p.static_loads = StaticLoads::Given {
                left: self.given_static_loads[0],
                right: self.given_static_loads[1],
            };
        }
        p
    }
}

/// WheelRail's single model description.
pub fn model_info() -> &'static ModelInfo {
    TABLE.info()
}

/// WheelRail's `modelDescription.xml`: Co-Simulation and Model Exchange (what
/// `WheelRail.fmu` ships and `modelDescription/` holds).
pub fn model_description_xml() -> String {
    fmi2_export::description::model_description_xml_with(model_info(), Some(&MODEL_EXCHANGE))
}

/// WheelRail's GUID (of the interface with Model Exchange, as in its model description):
/// what `fmi2Instantiate` of `WheelRail.so` and of [`crate::c_api`] expects.
pub fn guid() -> String {
    fmi2_export::guid::interface_guid_with(model_info(), Some(&MODEL_EXCHANGE))
}

const LEFT_RIGHT: [&str; 2] = ["left", "right"];

/// Why Model Exchange refuses the discrete track.
const TRACK_MODEL_EXCHANGE: &str = "track.model = 1 (the discretely supported track) is not \
    available in Model Exchange: FMI 2.0 fixes the number of continuous states, and Model \
    Exchange carries the lumped track's 12 (docs/model_exchange.md); use track.model = 0, or \
    Co-Simulation for the discrete track";

/// The WheelRail FMU instance's model side.
#[derive(Debug, Clone)]
pub struct WheelRailSlave {
    config: Config,
    resource_dir: Option<PathBuf>,
    start_time: f64,
    inputs: Inputs,
    /// Built from `config` on demand in initialization mode, kept after.
    simulation: Option<Simulation>,
    initialized: bool,
    /// Outputs at the current time (invalidated by any change).
    cached: Option<Outputs>,
    /// Their first time derivatives, computed on the first fmi2GetRealOutputDerivatives
    /// after `cached` was refreshed (cleared with every refresh).
    rates: Option<Outputs>,
    /// Contact flags at the last communication point, for contact-loss messages.
    last_contact: [bool; 2],
    /// Speed at which the RK4 step was last found stable (docs/model.md, section 6.1);
    /// `None`: check before the next step.
    rk4_stable_at_speed: Option<f64>,
    /// Outputs at the end of initialization or of the last completed step: what a
    /// getter reads after a step that was undone because it would have made an output
    /// non-finite.
    last_good: Option<Outputs>,
    /// The interface the instance serves (Model Exchange: the importer integrates).
    interface: Interface,
}

impl WheelRailSlave {
    fn with_config(config: Config, resource_dir: Option<PathBuf>) -> Self {
        Self {
            config,
            resource_dir,
            start_time: 0.0,
            inputs: Inputs::default(),
            simulation: None,
            initialized: false,
            cached: None,
            rates: None,
            last_contact: [true; 2],
            rk4_stable_at_speed: None,
            last_good: None,
            interface: Interface::CoSimulation,
        }
    }

    /// The configuration (parameters and solver settings) as set so far.
    pub fn config(&self) -> &Config {
        &self.config
    }

    /// The running simulation, once built.
    pub fn simulation(&self) -> Option<&Simulation> {
        self.simulation.as_ref()
    }

    /// The outputs at the current time (what the output rows read, after
    /// [`CoSimSlave::prepare`] refreshed them).
    fn out(&self) -> Outputs {
        self.cached.unwrap_or_default()
    }

    /// Their time derivatives (what the output rows' rates read).
    fn rates(&self) -> Outputs {
        self.rates.unwrap_or_default()
    }

    fn invalidate(&mut self) {
        if !self.initialized {
            self.simulation = None;
        }
        self.cached = None;
    }

    /// Setter of a fixed parameter: changes the configuration with `f`, drops what was
    /// built from it.
    fn set_fixed<F: FnOnce(&mut Config)>(&mut self, f: F) -> Result<(), String> {
        f(&mut self.config);
        self.invalidate();
        Ok(())
    }

    /// Setter of `vehicle.speed` (tunable: a running simulation changes speed now).
    fn set_speed(&mut self, v: f64) -> Result<(), String> {
        self.config.parameters.speed = v;
        if let Some(sim) = self.simulation.as_mut() {
            sim.set_speed(v)
                .map_err(|e| errors::model_error_message(&e))?;
        }
        self.cached = None;
        Ok(())
    }

    fn sim_value(&self, f: fn(&Simulation) -> f64) -> f64 {
        self.simulation.as_ref().map(f).unwrap_or(f64::NAN)
    }

    /// Setter of an input: changes the inputs with `f`.
    fn set_input(&mut self, f: impl FnOnce(&mut Inputs)) -> Result<(), String> {
        f(&mut self.inputs);
        if !self.initialized {
            self.simulation = None; // the equilibrium depends on the inputs at initialization
        }
        self.cached = None;
        Ok(())
    }

    /// Input-rate setter of an input: changes its slope with `f`.
    fn set_input_rate(&mut self, f: impl FnOnce(&mut Inputs)) -> Result<(), String> {
        f(&mut self.inputs);
        self.cached = None; // output derivatives depend on the input derivatives
        Ok(())
    }

    /// Builds the simulation from the configuration if it is not built yet (only before
    /// the end of initialization), and refreshes the cached outputs.
    fn ensure_simulation(&mut self) -> Result<&mut Simulation, SlaveError> {
        if self.simulation.is_none() {
            self.check_profile_paths()?;
            self.check_track_interface().map_err(SlaveError::new)?;
            let sim = Simulation::with_inputs(
                self.config.effective_parameters(),
                &self.config.solver,
                self.resource_dir.as_deref(),
                self.start_time,
                self.inputs,
            )
            .map_err(|e| SlaveError::new(errors::model_error_message(&e)))?;
            self.simulation = Some(sim);
            self.cached = None;
        }
        let sim = self.simulation.as_mut().expect("built above");
        Ok(sim)
    }

    /// Model Exchange fixes the lumped track's 12 states (FMI 2.0 fixes the number of
    /// continuous states in the model description): the discrete track is refused there,
    /// naming track.model (docs/model_exchange.md).
    fn check_track_interface(&self) -> Result<(), String> {
        if self.is_model_exchange() && self.config.parameters.track_model != TrackModelKind::Lumped
        {
            return Err(TRACK_MODEL_EXCHANGE.to_string());
        }
        Ok(())
    }

    /// Setter of `track.model`: 0 lumped, 1 discrete; refused in Model Exchange for 1.
    fn set_track_model(&mut self, code: i32) -> Result<(), String> {
        let kind = TrackModelKind::from_code(code)
            .ok_or_else(|| format!("track.model = {code}: must be 0 (lumped) or 1 (discrete)"))?;
        if kind != TrackModelKind::Lumped && self.is_model_exchange() {
            return Err(TRACK_MODEL_EXCHANGE.to_string());
        }
        self.set_fixed(|c| c.parameters.track_model = kind)
    }

    /// Force of rail `i` on the sleeper nearest the wheel through its pad, N, positive in
    /// compression (downward on the sleeper); the lumped track's one sleeper. NaN before
    /// the simulation is built.
    fn support_force(&self, i: usize) -> f64 {
        let Some(sim) = self.simulation.as_ref() else {
            return f64::NAN;
        };
        match &sim.track {
            Some(coupling) => coupling.sleeper().rail_seat_loads[i],
            None => -sim.model.pad_on_sleeper(i, sim.state()),
        }
    }

    /// Rail `i`'s displacement at the observation point `track.observation_position`, m;
    /// the lumped track's rail (it has no extent along the track). NaN before the
    /// simulation is built.
    fn rail_observation(&self, i: usize) -> f64 {
        let Some(sim) = self.simulation.as_ref() else {
            return f64::NAN;
        };
        match &sim.track {
            Some(coupling) => coupling.track.observation()[i].displacement,
            None => sim.state()[wheelrail::model::system::Z_RL + i],
        }
    }

    /// Rate of [`Self::support_force`] on the lumped track (the discrete track refuses
    /// output derivatives before this is read), N/s: `-(k_rz (v_r - v_seat) + c_rz (a_r -
    /// a_seat))` from the right-hand side.
    fn support_force_rate(&self, i: usize) -> f64 {
        use wheelrail::model::system::{DOF, PHI_S, Z_RL, Z_S};
        let Some(sim) = self.simulation.as_ref() else {
            return f64::NAN;
        };
        let p = &sim.model.parameters;
        let (x, dx) = (sim.state(), sim.model.derivative(sim.time(), sim.state()));
        let side = 1.0 - 2.0 * i as f64;
        let seat_v = x[DOF + Z_S] + side * p.rail_seat_half_distance * x[DOF + PHI_S];
        let seat_a = dx[DOF + Z_S] + side * p.rail_seat_half_distance * dx[DOF + PHI_S];
        -(p.pad_stiffness * (x[DOF + Z_RL + i] - seat_v)
            + p.pad_damping * (dx[DOF + Z_RL + i] - seat_a))
    }

    /// Rate of [`Self::rail_observation`] on the lumped track: the rail's velocity, m/s.
    fn rail_observation_rate(&self, i: usize) -> f64 {
        self.simulation.as_ref().map_or(f64::NAN, |sim| {
            sim.state()[wheelrail::model::system::DOF + wheelrail::model::system::Z_RL + i]
        })
    }

    /// A relative profile file name resolves against the FMU's resources directory only:
    /// without one (fmuResourceLocation null, empty, not a `file:` URI) it is an error,
    /// never a path against the process's working directory.
    fn check_profile_paths(&self) -> Result<(), SlaveError> {
        if self.resource_dir.is_some() {
            return Ok(());
        }
        for (file, side) in self.config.profile_files.iter().zip(LEFT_RIGHT) {
            if !file.is_empty() && !std::path::Path::new(file).is_absolute() {
                return Err(SlaveError::new(format!(
                    "wheel.{side}.profile_file = '{file}' is a relative path, but this \
                     instance has no resources directory to resolve it against \
                     (fmuResourceLocation was null, empty, not a file: URI or not UTF-8); \
                     give a valid fmuResourceLocation or an absolute path"
                )));
            }
        }
        Ok(())
    }

    /// The first output (by name) or state that is not finite at the current time and
    /// inputs, refreshing the cached outputs first; `None` when all are finite.
    fn first_non_finite(&mut self) -> Option<String> {
        if let Err(e) = self.refresh_outputs() {
            return Some(format!("the outputs (not computable: {e})"));
        }
        let sim = self.simulation.as_ref()?;
        if let Some(k) = sim.state().iter().position(|v| !v.is_finite()) {
            return Some(format!("state variable x[{k}] = {}", sim.state()[k]));
        }
        // The outputs outside `Outputs` too (the sleeper's support forces, the rail at the
        // observation point): a linear combination of finite states can still overflow.
        let extra_finite = (0..2)
            .all(|i| self.support_force(i).is_finite() && self.rail_observation(i).is_finite());
        if outputs_finite(&self.out()) && extra_finite {
            return None;
        }
        TABLE.rows().iter().find_map(|r| match r.real_getter() {
            Some(get) if r.meta.causality == Causality::Output => {
                let v = get(self);
                (!v.is_finite()).then(|| format!("output {} = {v}", r.meta.name))
            }
            _ => None,
        })
    }

    /// Logs (category logContact) each wheel whose contact differs from the last recorded
    /// one, `when` saying when ("by t = 0.1 s", formatted only for a message: doStep
    /// allocates nothing otherwise), and records `contact`.
    fn record_contact(&mut self, contact: [bool; 2], when: impl Fn() -> String, log: &mut dyn Log) {
        for (i, side) in LEFT_RIGHT.iter().enumerate() {
            let now = contact[i];
            if now != self.last_contact[i] && log.enabled("logContact") {
                let what = if now { "regained" } else { "lost" };
                log.log(
                    Severity::Info,
                    "logContact",
                    &format!("{side} wheel {what} contact {}", when()),
                );
            }
            self.last_contact[i] = now;
        }
    }

    fn refresh_outputs(&mut self) -> Result<(), SlaveError> {
        if self.cached.is_none() {
            let inputs = self.inputs;
            let sim = self.ensure_simulation()?;
            sim.model.inputs = Inputs {
                reference_time: sim.time(),
                ..inputs
            };
            let o = sim.outputs();
            self.cached = Some(o);
            self.rates = None;
        }
        Ok(())
    }
}

/// Whether every Real field of `o` is finite (the fast check after each step; the
/// variable table names the culprit when it fails).
fn outputs_finite(o: &Outputs) -> bool {
    let wheels = o.wheels.iter().all(|w| {
        [
            w.normal_force,
            w.longitudinal_force,
            w.lateral_force,
            w.penetration,
            w.semi_axis_a,
            w.semi_axis_b,
            w.creepage_longitudinal,
            w.creepage_lateral,
            w.creepage_spin,
            w.wheel_z,
            w.wheel_v,
            w.rail_z,
            w.rail_v,
            w.sleeper_z,
            w.irregularity,
            w.trajectory,
            w.suspension_force_on_bogie,
        ]
        .iter()
        .all(|v| v.is_finite())
    });
    wheels
        && [
            o.time,
            o.distance,
            o.wheelset_z,
            o.wheelset_phi,
            o.wheelset_v,
            o.wheelset_omega,
            o.sleeper_z,
            o.sleeper_phi,
        ]
        .iter()
        .all(|v| v.is_finite())
}

impl CoSimSlave for WheelRailSlave {
    fn table() -> &'static Table<Self> {
        &TABLE
    }

    fn instantiate(resource_dir: Option<PathBuf>) -> Result<Self, SlaveError> {
        Ok(Self::with_config(Config::default(), resource_dir))
    }

    fn set_interface(&mut self, interface: Interface) {
        self.interface = interface;
    }

    /// Outputs, calculated parameters and the locals (the states and their derivatives)
    /// read the results at the current time: computed (and the simulation built, before
    /// initialization ends) on the first read after a change; their rates on the first
    /// rate read after that.
    fn prepare(&mut self, row: &'static Variable<Self>, purpose: Purpose) -> Result<(), String> {
        if !matches!(
            row.meta.causality,
            Causality::Output | Causality::CalculatedParameter | Causality::Local
        ) {
            return Ok(());
        }
        self.refresh_outputs().map_err(|e| e.message)?;
        if purpose == Purpose::Rate && self.rates.is_none() {
            let sim = self.simulation.as_ref().expect("refreshed");
            if sim.track.is_some() {
                return Err(format!(
                    "output derivatives of {} are not available with track.model = 1 (the \
                     discrete track is stepped, not an ODE right-hand side)",
                    row.meta.name
                ));
            }
            // docs/model.md section 6.3: the outputs' first time derivatives.
            self.rates = Some(sim.model.output_rates(sim.time(), sim.state()));
        }
        Ok(())
    }

    fn setup_experiment(
        &mut self,
        _tolerance: Option<f64>,
        start_time: f64,
        _stop_time: Option<f64>,
    ) -> Result<(), SlaveError> {
        if !start_time.is_finite() {
            return Err(SlaveError::new(format!(
                "start time {start_time} is not finite"
            )));
        }
        self.start_time = start_time;
        self.invalidate();
        Ok(())
    }

    fn exit_initialization_mode(&mut self, log: &mut dyn Log) -> Result<(), SlaveError> {
        // In Model Exchange the importer integrates: the RK4 settings are not used.
        if !self.is_model_exchange() {
            self.check_rk4_at_initialization(log)?;
        }
        self.initialized = true;
        if let Some(what) = self.first_non_finite() {
            self.initialized = false;
            return Err(SlaveError::new(format!(
                "the initial state is not usable: {what} is not finite (check the inputs \
                 and parameters)"
            )));
        }
        let o = self.out();
        self.last_good = self.cached;
        self.last_contact = [o.wheels[0].in_contact, o.wheels[1].in_contact];
        if log.enabled("logParameters") {
            let sim = self.simulation.as_ref().expect("built");
            let m = &sim.model;
            log.log(
                Severity::Info,
                "logParameters",
                &format!(
                    "static loads F_A = {:.6e} N, F_B = {:.6e} N; K_H = {:.6e} / {:.6e} N/m^1.5; static N = {:.6e} / {:.6e} N",
                    m.static_loads[0], m.static_loads[1], m.wheels[0].hertz.k_h, m.wheels[1].hertz.k_h,
                    o.wheels[0].normal_force, o.wheels[1].normal_force
                ),
            );
        }
        Ok(())
    }

    fn time(&self) -> f64 {
        self.simulation
            .as_ref()
            .map(|s| s.time())
            .unwrap_or(self.start_time)
    }

    fn do_step(&mut self, target_time: f64, log: &mut dyn Log) -> Result<(), StepFailure> {
        let inputs = self.inputs;
        let sim = self
            .ensure_simulation()
            .map_err(|e| StepFailure::Error { message: e.message })?;
        sim.model.inputs = Inputs {
            reference_time: sim.time(),
            ..inputs
        };
        self.recheck_rk4_before_step()?;
        let sim = self.simulation.as_mut().expect("built above");
        // The point to come back to when the step would report a non-finite value: what
        // `advance_to` changes (time, state, integrator counters; no heap data) and the
        // inputs, which the step extrapolates.
        let rollback = (
            sim.time(),
            *sim.state(),
            sim.integrator.clone(),
            self.inputs,
        );
        if let Some(coupling) = sim.track.as_mut() {
            // Into its preallocated buffer: no allocation per step.
            coupling.checkpoint();
        }
        let start = sim.time();
        let before = sim.rhs_evaluations();
        let result = sim.advance_to(target_time);
        let evaluations = sim.rhs_evaluations() - before;
        let reached = sim.time();
        let used = sim.model.inputs;
        // The inputs now hold at the reached time (the extrapolated values the step used);
        // input derivatives apply only to the step they were given for.
        let dt = reached - used.reference_time;
        for i in 0..2 {
            self.inputs.bogie_z[i] += used.bogie_z_slope[i] * dt;
            self.inputs.bogie_v[i] += used.bogie_v_slope[i] * dt;
            self.inputs.force_ext[i] += used.force_ext_slope[i] * dt;
        }
        self.inputs.bogie_z_slope = [0.0; 2];
        self.inputs.bogie_v_slope = [0.0; 2];
        self.inputs.force_ext_slope = [0.0; 2];
        self.cached = None;
        if let Some(what) = self.first_non_finite() {
            let reached_note = if result.is_err() {
                format!(" (the integration itself stopped at t = {reached} s)")
            } else {
                String::new()
            };
            let (time, state, integrator, inputs) = rollback;
            if let Some(sim) = self.simulation.as_mut() {
                sim.set_time_and_state(time, state);
                sim.integrator = integrator;
                if let Some(coupling) = sim.track.as_mut() {
                    // The saved words come from this track: restoring cannot fail.
                    let _ = coupling.rollback();
                }
                sim.model.inputs = Inputs {
                    reference_time: time,
                    ..inputs
                };
            }
            self.inputs = inputs;
            self.cached = self.last_good;
            return Err(StepFailure::Discard {
                last_successful_time: start,
                message: format!(
                    "{what} is not finite at t = {reached} s{reached_note}: the step is \
                     undone, the state stays at t = {start} s and the outputs read are those \
                     of the last completed step; reduce the step or restore a saved FMU \
                     state, and check the inputs' physical range"
                ),
            });
        }
        if let Err(e) = result {
            let message = match e {
                SolverError::TooManySteps { max_steps, target } => {
                    // The step in use (the automatic one is chosen at initialization).
                    let mut settings = self.config.solver;
                    if let Some(Integrator::Rk4(rk4)) =
                        self.simulation.as_ref().map(|s| &s.integrator)
                    {
                        settings.rk4_step = rk4.step_size();
                    }
                    stability::too_many_steps_message(&settings, max_steps, start, target, reached)
                }
                e => format!("integration stopped at t = {reached} s: {e}"),
            };
            return Err(StepFailure::Discard {
                last_successful_time: reached,
                message,
            });
        }
        if log.enabled("logSolver") {
            log.log(
                Severity::Info,
                "logSolver",
                &format!("step to t = {reached} s: {evaluations} right-hand-side evaluations"),
            );
        }
        self.last_good = self.cached;
        let o = self.out();
        let contact = [o.wheels[0].in_contact, o.wheels[1].in_contact];
        self.record_contact(contact, || format!("by t = {reached} s"), log);
        Ok(())
    }

    /// `J dv` by central differences at the current state. Knowns: inputs (the outputs
    /// depend on them algebraically through the suspension only, and linearly there, so the
    /// difference is exact up to rounding) and, for Model Exchange, the continuous states
    /// `state.*`; unknowns: any Real (outputs, state derivatives).
    fn directional_derivative(
        &mut self,
        unknowns: &[u32],
        knowns: &[u32],
        dv_known: &[f64],
        dv_unknown: &mut [f64],
    ) -> Result<(), SlaveError> {
        let row = |vr: u32| TABLE.row(vr).map_err(|e| SlaveError::new(e.to_string()));
        /// A known: an input (its getter and setter) or state `x[k]`.
        enum Known {
            Input(
                fn(&WheelRailSlave) -> f64,
                fmi2_export::table::Setter<WheelRailSlave, f64>,
            ),
            State(usize),
        }
        let mut known_of = Vec::with_capacity(knowns.len().min(32));
        for &k in knowns {
            let r = row(k)?;
            match (r.real_getter(), r.real_setter()) {
                (Some(get), Some(set)) if r.meta.causality == Causality::Input => {
                    known_of.push(Known::Input(get, set))
                }
                _ if (FIRST_STATE..FIRST_STATE + STATES as u32).contains(&k) => {
                    known_of.push(Known::State((k - FIRST_STATE) as usize))
                }
                _ => {
                    return Err(SlaveError::new(format!(
                        "known {} (value reference {k}) is neither an input nor a continuous \
                         state",
                        r.meta.name
                    )))
                }
            }
        }
        let mut outputs = Vec::with_capacity(unknowns.len().min(64));
        for &u in unknowns {
            let r = row(u)?;
            let get = r
                .real_getter()
                .ok_or_else(|| SlaveError::new(format!("unknown {} is not a Real", r.meta.name)))?;
            outputs.push(get);
        }
        // The step: 1e-3 for inputs alone (linear); with states, each state moves by at
        // most 1e-6 of its nominal (1.5 nm, 1.4 um/s with the defaults): the contact's
        // K_H delta^(3/2) is not linear, and the central difference's error is then
        // ~(1e-6 L / delta)^2 ~ 4e-10 relative, its rounding ~1e-11.
        let mut nominal = [0.0; STATES];
        model_exchange::nominals(self, &mut nominal);
        let state_steps = known_of.iter().zip(dv_known).filter_map(|(k, dv)| match k {
            Known::State(i) => Some(dv.abs() / nominal[*i]),
            Known::Input(..) => None,
        });
        let largest = state_steps.fold(0.0, f64::max);
        let h = if largest > 0.0 { 1e-6 / largest } else { 1e-3 };
        // At the current state, built from the inputs as they are (before initialization
        // ends the equilibrium is solved once, for them); the perturbed inputs below keep
        // that simulation (`initialized` set while they are in place).
        self.refresh_outputs()?;
        let (saved_inputs, initialized) = (self.inputs, self.initialized);
        let saved_state = *self.simulation.as_ref().expect("refreshed").state();
        self.initialized = true;
        let evaluate = |slave: &mut Self, scale: f64| -> Result<Vec<f64>, SlaveError> {
            slave.inputs = saved_inputs;
            let mut state = saved_state;
            for (known, &dv) in known_of.iter().zip(dv_known) {
                match known {
                    Known::Input(get, set) => {
                        let value = get(slave) + scale * dv;
                        set(slave, value).map_err(SlaveError::new)?;
                    }
                    Known::State(i) => state[*i] += scale * dv,
                }
            }
            if let Some(sim) = slave.simulation.as_mut() {
                let t = sim.time();
                sim.set_time_and_state(t, state);
            }
            slave.cached = None;
            slave.refresh_outputs()?;
            Ok(outputs.iter().map(|get| get(slave)).collect())
        };
        let result = evaluate(self, h).and_then(|plus| Ok((plus, evaluate(self, -h)?)));
        self.inputs = saved_inputs;
        self.initialized = initialized;
        if let Some(sim) = self.simulation.as_mut() {
            let t = sim.time();
            sim.set_time_and_state(t, saved_state);
        }
        self.cached = None;
        let (plus, minus) = result?;
        for (k, out) in dv_unknown.iter_mut().enumerate() {
            *out = (plus[k] - minus[k]) / (2.0 * h);
        }
        Ok(())
    }

    fn save_extra(&self, out: &mut StateWriter) {
        state::save(self, out);
    }

    fn restore_extra(&mut self, bytes: &mut StateReader<'_>) -> Result<(), String> {
        state::restore(self, bytes)
    }
}

#[cfg(test)]
mod tests;
