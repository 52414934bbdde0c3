//! Vehicle.fmu's variable table and [`CoSimSlave`] implementation.
//!
//! An ordinary library item (no C symbols here): the workspace's integration tests use it
//! next to `WheelRailSlave` (`tests/coupling.rs`).
//!
//! One declaration per variable in [`declare`] (see `fmi2_export::table`); the
//! start values are read from [`VehicleSlave::instantiate`], the serialized state is the
//! settable rows (the parameters, the inputs, the time and the six continuous states) plus
//! the internal fields declared at the end (the primary forces' values and slopes, the
//! input time, the initialization flag). The rows `time`, `state.*` and `der(state.*)` are
//! all Model Exchange needs from the table (`model_exchange.rs`, docs/model_exchange.md).

use std::path::PathBuf;

use fmi2_export::model_exchange::continuous_states;
use fmi2_export::slave::*;
use wheelrail::coupled::{
    VehicleDynamics, VehicleParamId, VehicleParameters, VehicleState, PHI_B, Z_B, Z_C,
};
use wheelrail::solver::Rk4;

use crate::model_exchange::{FIRST_DERIVATIVE, FIRST_STATE};

/// Value references the Model Exchange declaration names (`model_exchange.rs`).
pub(crate) mod vr {
    pub const F_LEFT: u32 = 500;
    pub const F_RIGHT: u32 = 501;
    pub const BOGIE_LEFT_Z: u32 = 1000;
    pub const BOGIE_RIGHT_Z: u32 = 1001;
    pub const BOGIE_LEFT_V: u32 = 1002;
    pub const BOGIE_RIGHT_V: u32 = 1003;
    pub const BOGIE_Z: u32 = 1010;
    pub const BOGIE_PHI: u32 = 1011;
    pub const COACH_Z: u32 = 1012;
    pub const SECONDARY_LEFT_F: u32 = 1020;
    pub const SECONDARY_RIGHT_F: u32 = 1021;
    pub const STATIC_LEFT_F: u32 = 1030;
    pub const STATIC_RIGHT_F: u32 = 1031;
}

const MANCHESTER: &str =
    "Iwnicki, Manchester benchmarks for rail vehicle simulation, VSD 30 (1998)";

static TABLE: Table<VehicleSlave> = Table::new(
    ModelInfo {
        model_name: "Vehicle",
        model_identifier: "Vehicle",
        description: "Bogie frame (bounce, roll) and car body share (bounce) above one wheelset's primary suspension, Manchester benchmark vehicle; partner of WheelRail.fmu",
        author: "WheelRail team",
        version: env!("CARGO_PKG_VERSION"),
        generation_tool: concat!("wheelrail vehicle ", env!("CARGO_PKG_VERSION"), " (Rust)"),
        variables: &[],
        // Derived from the rows' unit names (kg, m, s, rad exponents).
        units: &[],
        log_categories: &[],
        default_experiment: DefaultExperiment {
            start_time: 0.0,
            stop_time: 0.5,
            tolerance: 1e-6,
            step_size: 1e-4,
        },
        max_output_derivative_order: 1,
        can_interpolate_inputs: true,
        provides_directional_derivative: true,
    },
    declare,
);

/// Getter and setter of a parameter at `<path>` of the slave (the setter puts the
/// vehicle at rest for the new value).
macro_rules! parameter {
    ($($path:tt)+) => {
        (
            |s: &VehicleSlave| s.$($path)+,
            |s: &mut VehicleSlave, v| {
                s.$($path)+ = v;
                s.rest();
                Ok(())
            },
        )
    };
}

/// Getter and rate of an output that is component `i` of an affine function `f` of the
/// state (see [`VehicleSlave::rate_of`]).
macro_rules! affine {
    ($f:ident, $i:literal) => {
        (
            |s: &VehicleSlave| s.dynamics().$f(&s.state)[$i],
            |s: &VehicleSlave| s.rate_of(VehicleDynamics::$f)[$i],
        )
    };
}

/// Getter and rate of state component `k`.
macro_rules! state {
    ($k:ident) => {
        (
            |s: &VehicleSlave| s.state[$k],
            |s: &VehicleSlave| s.state_rate()[$k],
        )
    };
}

/// The rows of state `x[$k]` (`state.<name>`, a continuous local: the vehicle at rest at
/// `fmi2ExitInitializationMode`) and of its derivative `der(state.<name>)`.
macro_rules! state_rows {
    ($t:ident, $k:literal, $name:literal, $what:literal, $unit:literal, $rate_unit:literal) => {
        $t.real(
            FIRST_STATE + $k,
            concat!("state.", $name),
            concat!(
                $what,
                ": the continuous state x[",
                stringify!($k),
                "] (Model Exchange, docs/model_exchange.md)."
            ),
        )
        .unit($unit)
        .source("docs/coupling.md")
        .get(|s| s.state[$k])
        .set(|s, v| {
            s.state[$k] = v;
            Ok(())
        });
        $t.real(
            FIRST_DERIVATIVE + $k,
            concat!("der(state.", $name, ")"),
            concat!(
                "Time derivative of state.",
                $name,
                " under the primary forces as set."
            ),
        )
        .unit($rate_unit)
        .derivative_of(FIRST_STATE + $k)
        .source("docs/coupling.md")
        .get(|s| s.state_rate()[$k]);
    };
}

#[rustfmt::skip]
fn declare(t: &mut Rows<VehicleSlave>) {
    t.real(0, "time", "Simulation time.").independent().unit("s")
        .get(|s| s.time).set(|s, v| { s.time = v; Ok(()) });
    t.real(1, "coach.mass", "Car body share m_c carried by this wheelset (a quarter of 32 000 kg).")
        .parameter().tag(VehicleParamId::CoachMass.key()).unit("kg").range(10.0, 100000.0).source(MANCHESTER)
        .access(parameter!(parameters.coach_mass));
    t.real(2, "bogie.mass", "Bogie frame share m_b (half of 2615 kg).")
        .parameter().tag(VehicleParamId::BogieMass.key()).unit("kg").range(10.0, 100000.0).source(MANCHESTER)
        .access(parameter!(parameters.bogie_mass));
    t.real(3, "bogie.roll_inertia", "Bogie frame share roll inertia I_b (half of 1722 kg m^2).")
        .parameter().tag(VehicleParamId::BogieRollInertia.key()).unit("kg.m2").range(1.0, 100000.0).source(MANCHESTER)
        .access(parameter!(parameters.bogie_roll_inertia));
    t.real(4, "secondary.stiffness", "Secondary vertical stiffness k_2 per side (half of 430 kN/m).")
        .parameter().tag(VehicleParamId::SecondaryStiffness.key()).unit("N/m").range(1000.0, 100000000.0).source(MANCHESTER)
        .access(parameter!(parameters.secondary_stiffness));
    t.real(5, "secondary.damping", "Secondary vertical damping c_2 per side (half of 20 kN s/m).")
        .parameter().tag(VehicleParamId::SecondaryDamping.key()).unit("N.s/m").range(0.0, 100000.0).source(MANCHESTER)
        .access(parameter!(parameters.secondary_damping));
    t.real(6, "secondary.d_2", "Half distance between the secondary springs.")
        .parameter().tag(VehicleParamId::SecondaryHalfDistance.key()).unit("m").range(0.1, 3.0)
        .source("assumed: a typical passenger bogie's secondary spring half-spacing (not in the vertical data of Iwnicki 1998 used here)")
        .access(parameter!(parameters.secondary_half_distance));
    t.real(7, "primary.d_s", "Half distance between the primary suspensions: must equal WheelRail's geometry.d_s.")
        .parameter().tag(VehicleParamId::PrimaryHalfDistance.key()).unit("m").range(0.1, 3.0).source("seed Table 1 (WheelRail)")
        .access(parameter!(parameters.primary_half_distance));
    t.real(8, "gravity", "Gravitational acceleration on the vehicle.")
        .parameter().tag(VehicleParamId::Gravity.key()).unit("m/s2").range(0.1, 100.0).source("ISO 80000-3")
        .access(parameter!(parameters.gravity));
    t.real(9, "solver.rk4_step", "RK4 internal step; the last step before a communication point is shortened.")
        .parameter().unit("s").range(1e-07, 0.001).source("WheelRail's default")
        .access(parameter!(rk4_step));
    t.real(20, "init.bogie.left.z", "Initial position of the left primary suspension's upper end (vehicle at rest there).")
        .parameter().unit("m").range(-1.0, 1.0).source("set by the master's initialization (docs/coupling.md)")
        .access(parameter!(init_z[0]));
    t.real(21, "init.bogie.right.z", "Initial position of the right primary suspension's upper end.")
        .parameter().unit("m").range(-1.0, 1.0).source("set by the master's initialization (docs/coupling.md)")
        .access(parameter!(init_z[1]));

    t.real(vr::F_LEFT, "suspension.left.F", "Force of the left primary suspension on the bogie frame, upward (WheelRail's suspension.left.F).")
        .input().unit("N").range(-10000000.0, 10000000.0).source("coupling interface")
        .get(|s| s.forces_now()[0]).set(|s, v| s.set_force(0, v))
        .input_rate(|s, d| s.set_force_slope(0, d));
    t.real(vr::F_RIGHT, "suspension.right.F", "Force of the right primary suspension on the bogie frame, upward.")
        .input().unit("N").range(-10000000.0, 10000000.0).source("coupling interface")
        .get(|s| s.forces_now()[1]).set(|s, v| s.set_force(1, v))
        .input_rate(|s, d| s.set_force_slope(1, d));

    // Every output is an affine function of the state (no feed-through from the inputs).
    t.real(vr::BOGIE_LEFT_Z, "bogie.left.z", "Left primary suspension's upper end z_b + d_s phi_b (to WheelRail's bogie.left.z).")
        .output().unit("m").get_rate(affine!(upper_ends, 0));
    t.real(vr::BOGIE_RIGHT_Z, "bogie.right.z", "Right upper end z_b - d_s phi_b.")
        .output().unit("m").get_rate(affine!(upper_ends, 1));
    t.real(vr::BOGIE_LEFT_V, "bogie.left.v", "Velocity of the left upper end (to WheelRail's bogie.left.v).")
        .output().unit("m/s").get_rate(affine!(upper_end_velocities, 0));
    t.real(vr::BOGIE_RIGHT_V, "bogie.right.v", "Velocity of the right upper end.")
        .output().unit("m/s").get_rate(affine!(upper_end_velocities, 1));
    t.real(vr::BOGIE_Z, "bogie.z", "Bogie frame bounce z_b.")
        .output().unit("m").get_rate(state!(Z_B));
    t.real(vr::BOGIE_PHI, "bogie.phi", "Bogie frame roll phi_b, left side up positive.")
        .output().unit("rad").get_rate(state!(PHI_B));
    t.real(vr::COACH_Z, "coach.z", "Car body bounce z_c.")
        .output().unit("m").get_rate(state!(Z_C));
    t.real(vr::SECONDARY_LEFT_F, "secondary.left.F", "Left secondary force on the car body, upward.")
        .output().unit("N").get_rate(affine!(secondary_forces, 0));
    t.real(vr::SECONDARY_RIGHT_F, "secondary.right.F", "Right secondary force on the car body, upward.")
        .output().unit("N").get_rate(affine!(secondary_forces, 1));
    t.real(vr::STATIC_LEFT_F, "static.left.F", "Left primary force that holds the vehicle at rest in its current position (initialization target).")
        .output().unit("N").get_rate(affine!(static_primary_forces, 0));
    t.real(vr::STATIC_RIGHT_F, "static.right.F", "Right primary force that holds the vehicle at rest in its current position.")
        .output().unit("N").get_rate(affine!(static_primary_forces, 1));

    // The continuous state vector [z_b, phi_b, z_c, v_b, omega_b, v_c] of
    // wheelrail::coupled::VehicleDynamics, in its order, and its derivative.
    state_rows!(t, 0, "bogie.z", "Bogie frame bounce z_b", "m", "m/s");
    state_rows!(t, 1, "bogie.phi", "Bogie frame roll phi_b", "rad", "rad/s");
    state_rows!(t, 2, "coach.z", "Car body bounce z_c", "m", "m/s");
    state_rows!(t, 3, "bogie.v", "Bogie frame bounce velocity", "m/s", "m/s2");
    state_rows!(t, 4, "bogie.omega", "Bogie frame roll rate", "rad/s", "rad/s2");
    state_rows!(t, 5, "coach.v", "Car body bounce velocity", "m/s", "m/s2");

    t.internal_real("force.left", |s| s.force[0], |s, v| s.force[0] = v);
    t.internal_real("force.right", |s| s.force[1], |s, v| s.force[1] = v);
    t.internal_real("force_slope.left", |s| s.force_slope[0], |s, v| s.force_slope[0] = v);
    t.internal_real("force_slope.right", |s| s.force_slope[1], |s, v| s.force_slope[1] = v);
    t.internal_real("input_time", |s| s.input_time, |s, v| s.input_time = v);
    t.internal_boolean("initialized", |s| s.initialized, |s, v| s.initialized = v);
}

/// Vehicle.fmu's single model description.
pub fn model_info() -> &'static ModelInfo {
    TABLE.info()
}

/// The Vehicle FMU instance's model side.
#[derive(Debug, Clone)]
pub struct VehicleSlave {
    parameters: VehicleParameters,
    rk4_step: f64,
    init_z: [f64; 2],
    time: f64,
    state: VehicleState,
    /// Primary forces (value at `input_time`, first derivative).
    force: [f64; 2],
    force_slope: [f64; 2],
    input_time: f64,
    initialized: bool,
}

/// The vehicle ODE with the primary forces extrapolated linearly from `input_time`.
struct Driven<'a> {
    dynamics: &'a VehicleDynamics,
    force: [f64; 2],
    slope: [f64; 2],
    input_time: f64,
}

impl wheelrail::solver::OdeSystem<6> for Driven<'_> {
    fn rhs(&self, t: f64, y: &VehicleState) -> VehicleState {
        let dt = t - self.input_time;
        let f = [0, 1].map(|i| self.force[i] + self.slope[i] * dt);
        self.dynamics.derivative(y, f)
    }
}

impl VehicleSlave {
    fn dynamics(&self) -> VehicleDynamics {
        VehicleDynamics {
            parameters: self.parameters,
        }
    }

    /// Forces at the current time (the inputs, extrapolated to it).
    fn forces_now(&self) -> [f64; 2] {
        let dt = self.time - self.input_time;
        [0, 1].map(|i| self.force[i] + self.force_slope[i] * dt)
    }

    /// Setter of primary force `i`: holds from now; the other side keeps its
    /// extrapolated value.
    fn set_force(&mut self, i: usize, value: f64) -> Result<(), String> {
        self.force = self.forces_now();
        self.force[i] = value;
        self.input_time = self.time;
        Ok(())
    }

    /// Input-rate setter of primary force `i`.
    fn set_force_slope(&mut self, i: usize, slope: f64) -> Result<(), String> {
        self.force = self.forces_now();
        self.input_time = self.time;
        self.force_slope[i] = slope;
        Ok(())
    }

    fn rest(&mut self) {
        self.state = self.dynamics().rest_state(self.init_z);
    }

    /// y' = f(y, F(t)) under the primary forces extrapolated to now.
    fn state_rate(&self) -> VehicleState {
        self.dynamics().derivative(&self.state, self.forces_now())
    }

    /// Rate of an output `f(y) = A y + c`: `A y'` = `f(y') - f(0)`.
    fn rate_of(&self, f: fn(&VehicleDynamics, &VehicleState) -> [f64; 2]) -> [f64; 2] {
        let d = self.dynamics();
        let dy = self.state_rate();
        let zero = VehicleState::zeros();
        let (at_rate, at_zero) = (f(&d, &dy), f(&d, &zero));
        [at_rate[0] - at_zero[0], at_rate[1] - at_zero[1]]
    }

    /// The vehicle's parameters.
    pub fn parameters(&self) -> &VehicleParameters {
        &self.parameters
    }

    /// The state `[z_b, phi_b, z_c, v_b, omega_b, v_c]` at the current time.
    pub fn state(&self) -> &VehicleState {
        &self.state
    }
}

impl CoSimSlave for VehicleSlave {
    fn table() -> &'static Table<Self> {
        &TABLE
    }

    fn instantiate(_resource_dir: Option<PathBuf>) -> Result<Self, SlaveError> {
        let mut s = Self {
            parameters: VehicleParameters::default(),
            rk4_step: 1e-5,
            init_z: [0.0; 2],
            time: 0.0,
            state: VehicleState::zeros(),
            force: [0.0; 2],
            force_slope: [0.0; 2],
            input_time: 0.0,
            initialized: false,
        };
        s.rest();
        Ok(s)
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
        self.time = start_time;
        self.input_time = start_time;
        Ok(())
    }

    fn exit_initialization_mode(&mut self, _log: &mut dyn Log) -> Result<(), SlaveError> {
        self.parameters
            .validate()
            .map_err(|e| SlaveError::new(e.describe(&variable_name)))?;
        Rk4::new(self.rk4_step).map_err(|e| SlaveError::new(format!("solver.rk4_step: {e}")))?;
        self.rest();
        self.initialized = true;
        Ok(())
    }

    fn do_step(&mut self, target_time: f64, _log: &mut dyn Log) -> Result<(), StepFailure> {
        let dynamics = self.dynamics();
        let system = Driven {
            dynamics: &dynamics,
            force: self.force,
            slope: self.force_slope,
            input_time: self.input_time,
        };
        let mut rk = Rk4::new(self.rk4_step).map_err(|e| StepFailure::Error {
            message: e.to_string(),
        })?;
        let result = rk.advance(&system, &mut self.time, &mut self.state, target_time);
        // The inputs hold at the reached time with the values the step used; their
        // derivatives applied to this step only.
        self.force = self.forces_now();
        self.force_slope = [0.0; 2];
        self.input_time = self.time;
        result.map_err(|e| StepFailure::Discard {
            last_successful_time: self.time,
            message: format!("integration stopped at t = {} s: {e}", self.time),
        })
    }

    /// `J dv` for outputs, states and state derivatives (unknowns) on inputs and states
    /// (knowns; FMI 2.0 sections 2.1.9 and 3.2.2). Every Real row of the vehicle is an
    /// affine function `g = A (x, u) + c` of the state and the primary forces, so `J dv =
    /// g(dv) - g(0)` exactly (up to rounding): each unknown's getter on a copy of the
    /// instance with the state and the forces set to the seed, minus the same at zero (the
    /// term `c`, gravity and weight).
    fn directional_derivative(
        &mut self,
        unknowns: &[u32],
        knowns: &[u32],
        dv_known: &[f64],
        dv_unknown: &mut [f64],
    ) -> Result<(), SlaveError> {
        let row = |vr: u32| TABLE.row(vr).map_err(|e| SlaveError::new(e.to_string()));
        let mut origin = self.clone();
        origin.state = VehicleState::zeros();
        origin.force = [0.0; 2];
        origin.force_slope = [0.0; 2];
        origin.input_time = origin.time;
        let mut seed = origin.clone();
        for (&k, &dv) in knowns.iter().zip(dv_known) {
            let r = row(k)?;
            let is_state = continuous_states(model_info()).any(|cs| cs.state == k);
            let known = is_state || r.meta.causality == Causality::Input;
            let (Some(get), Some(set), true) = (r.real_getter(), r.real_setter(), known) else {
                return Err(SlaveError::new(format!(
                    "known {} (value reference {k}) is neither an input nor a continuous state",
                    r.meta.name
                )));
            };
            let value = get(&seed) + dv;
            set(&mut seed, value).map_err(SlaveError::new)?;
        }
        for (d, &u) in dv_unknown.iter_mut().zip(unknowns) {
            let r = row(u)?;
            let get = r
                .real_getter()
                .ok_or_else(|| SlaveError::new(format!("unknown {} is not a Real", r.meta.name)))?;
            *d = get(&seed) - get(&origin);
        }
        Ok(())
    }
}

/// The variable that sets vehicle parameter `id` (the row tagged with its key; the Rust
/// name should no row be, which the tests rule out).
fn variable_name(id: VehicleParamId) -> String {
    TABLE
        .by_tag(id.key())
        .map_or_else(|| id.to_string(), |row| row.meta.name.to_string())
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Every vehicle parameter the model can refuse is set by exactly one parameter row,
    /// and the refusal names that row's variable.
    #[test]
    fn every_vehicle_parameter_id_names_exactly_one_row() {
        for id in VehicleParamId::ALL {
            let rows: Vec<_> = TABLE
                .rows()
                .iter()
                .filter(|r| r.tag == Some(id.key()))
                .collect();
            assert_eq!(rows.len(), 1, "{id}");
            assert_eq!(rows[0].meta.causality, Causality::Parameter, "{id}");
            assert_ne!(rows[0].meta.name, id.to_string());
        }
        assert!(TABLE
            .rows()
            .iter()
            .filter_map(|r| r.tag)
            .all(|tag| VehicleParamId::from_key(tag).is_some()));
        let mut p = VehicleParameters::default();
        p.secondary_half_distance = 0.0;
        let e = p.validate().unwrap_err();
        assert!(
            e.describe(&variable_name)
                .starts_with("vehicle parameter secondary.d_2 = 0: "),
            "{}",
            e.describe(&variable_name)
        );
        assert!(e
            .to_string()
            .contains("VehicleParameters::secondary_half_distance"));
    }

    fn vr(name: &str) -> u32 {
        TABLE.by_name(name).expect(name).meta.value_reference
    }

    #[test]
    fn start_values_are_the_defaults() {
        let defaults = VehicleParameters::default();
        let expected = [
            ("coach.mass", defaults.coach_mass),
            ("bogie.mass", defaults.bogie_mass),
            ("secondary.stiffness", defaults.secondary_stiffness),
            ("gravity", defaults.gravity),
            ("solver.rk4_step", 1e-5),
            ("init.bogie.left.z", 0.0),
        ];
        for (name, x) in expected {
            let v = TABLE.by_name(name).unwrap();
            match v.meta.kind {
                VariableKind::Real { start, .. } => assert_eq!(start, Some(x), "{name}"),
                _ => panic!("{name} is not a Real"),
            }
        }
        let mut s = VehicleSlave::instantiate(None).unwrap();
        for v in model_info().variables {
            if let (Causality::Parameter, VariableKind::Real { start: Some(x), .. }) =
                (v.causality, v.kind)
            {
                assert_eq!(s.get_real(v.value_reference).unwrap(), x, "{}", v.name);
            }
        }
    }

    #[test]
    fn description_is_valid() {
        let me = &crate::MODEL_EXCHANGE;
        fmi2_export::description::try_model_description_xml_with(model_info(), Some(me))
            .expect("valid");
        assert_eq!(
            fmi2_export::description::model_exchange_problems(model_info(), me),
            Vec::<String>::new()
        );
        assert!(TABLE.is_inline());
    }

    #[test]
    fn free_fall_under_weight_forces_stays_at_rest_and_state_round_trips() {
        let mut s = VehicleSlave::instantiate(None).unwrap();
        s.set_real(vr("init.bogie.left.z"), -0.03).unwrap();
        s.set_real(vr("init.bogie.right.z"), -0.03).unwrap();
        s.exit_initialization_mode(&mut NoLog).unwrap();
        let f = [
            s.get_real(vr("static.left.F")).unwrap(),
            s.get_real(vr("static.right.F")).unwrap(),
        ];
        let w = s.parameters.weight();
        assert!((f[0] + f[1] - w).abs() < 1e-9 * w);
        s.set_real(vr("suspension.left.F"), f[0]).unwrap();
        s.set_real(vr("suspension.right.F"), f[1]).unwrap();
        let saved = s.save_state();
        s.do_step(0.01, &mut NoLog).unwrap();
        assert!((s.get_real(vr("bogie.left.z")).unwrap() + 0.03).abs() < 1e-12);
        // An extra 1 kN up for 1 ms on the whole vehicle: the bogie moves by ~(1/2) a t^2.
        s.restore_state(&saved).unwrap();
        s.set_real(vr("suspension.left.F"), f[0] + 500.0).unwrap();
        s.set_real(vr("suspension.right.F"), f[1] + 500.0).unwrap();
        s.do_step(1e-3, &mut NoLog).unwrap();
        let dz = s.get_real(vr("bogie.z")).unwrap() + 0.03;
        let expected = 0.5 * 1000.0 / s.parameters.bogie_mass * 1e-6;
        assert!(
            (dz - expected).abs() < 2e-2 * expected,
            "{dz:e} vs {expected:e}"
        );
    }

    /// The state derived from the table: parameters, the input slopes and the internal
    /// fields all come back, into an instance that was already initialized and stepped
    /// elsewhere; the restored instance steps on bit-identically; a non-finite or truncated
    /// payload is refused and changes nothing.
    #[test]
    fn table_state_round_trips_into_a_used_instance() {
        let mut a = VehicleSlave::instantiate(None).unwrap();
        a.set_real(vr("coach.mass"), 9000.0).unwrap();
        a.set_real(vr("init.bogie.left.z"), -0.01).unwrap();
        a.exit_initialization_mode(&mut NoLog).unwrap();
        a.set_real(vr("suspension.left.F"), 5e4).unwrap();
        a.set_input_derivative(vr("suspension.right.F"), 1, 1e3)
            .unwrap();
        a.do_step(1e-3, &mut NoLog).unwrap();
        a.set_input_derivative(vr("suspension.left.F"), 1, -2e3)
            .unwrap();
        let bytes = a.save_state();

        let mut b = VehicleSlave::instantiate(None).unwrap();
        b.exit_initialization_mode(&mut NoLog).unwrap();
        b.do_step(5e-4, &mut NoLog).unwrap();
        b.restore_state(&bytes).unwrap();
        assert_eq!(b.save_state(), bytes);
        assert_eq!(b.parameters, a.parameters);
        assert_eq!((b.time, b.initialized), (a.time, true));
        a.do_step(2e-3, &mut NoLog).unwrap();
        b.do_step(2e-3, &mut NoLog).unwrap();
        assert_eq!(a.state, b.state);

        let mut nan = bytes.clone();
        let at = nan.len() - 1 - 8; // input_time, before the initialization flag
        nan[at..at + 8].copy_from_slice(&f64::NAN.to_le_bytes());
        let before = b.save_state();
        let e = b.restore_state(&nan).unwrap_err();
        assert!(
            e.message.contains("input_time") && e.message.contains("non-finite"),
            "{e}"
        );
        let e = b.restore_state(&bytes[..bytes.len() - 3]).unwrap_err();
        assert!(e.message.contains("truncated"), "{e}");
        assert_eq!(b.save_state(), before);
    }
}
