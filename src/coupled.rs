//! Coupling with a vehicle model (`docs/coupling.md`): the partner's physics and
//! the monolithic reference.
//!
//! * [`VehicleParameters`] / [`VehicleDynamics`]: the share of a vehicle that one wheelset
//!   carries, above the primary suspension: half a bogie frame (bounce `z_b` and roll
//!   `phi_b`) and a quarter of the car body (bounce `z_c`) on the secondary suspension. Its
//!   inputs are the primary suspension forces on the bogie frame (WheelRail's
//!   `suspension.*.F`), its outputs the positions and velocities of the suspension's upper
//!   ends (WheelRail's `bogie.*.z`, `bogie.*.v`). `Vehicle.fmu` (`crates/vehicle-fmu/`)
//!   serves it.
//! * [`Monolithic`]: that vehicle and the wheelset-track model ([`CouplingMode::Coupled`])
//!   in one ODE of 18 states, integrated in-process: what a co-simulation converges to.
//!
//! Coordinates: upward-positive displacements from the unloaded reference (every spring at
//! its free length, no gravity), as in `docs/model.md`; roll positive when the left side
//! (+y) goes up, so a point at lateral position `y` moves by `z + y phi`.

use nalgebra::SVector;

use crate::model::equilibrium::static_equilibrium;
use crate::model::params::{
    CouplingMode, ParameterError, Parameters, Requirement, STANDARD_GRAVITY,
};
use crate::model::system::{ModelError, State, SuspensionInput, WheelsetTrack, PHI_W, STATES, Z_W};
use crate::names::ParamId;
use crate::solver::{OdeSystem, Rk4, SolverError};

/// Number of vehicle states: `[z_b, phi_b, z_c, v_b, omega_b, v_c]`.
pub const VEHICLE_STATES: usize = 6;
/// The vehicle's state vector.
pub type VehicleState = SVector<f64, VEHICLE_STATES>;
/// Number of states of the monolithic system (wheelset-track first, then the vehicle).
pub const MONOLITHIC_STATES: usize = STATES + VEHICLE_STATES;
/// The monolithic state vector.
pub type MonolithicState = SVector<f64, MONOLITHIC_STATES>;

/// Index of the bogie frame bounce `z_b`, m, in [`VehicleState`].
pub const Z_B: usize = 0;
/// Index of the bogie frame roll `phi_b`, rad.
pub const PHI_B: usize = 1;
/// Index of the car body bounce `z_c`, m.
pub const Z_C: usize = 2;

/// The share of the Manchester benchmark vehicle 1 (Iwnicki, *Manchester benchmarks for
/// rail vehicle simulation*, Vehicle System Dynamics 30 (1998) 295-313, DOI
/// 10.1080/00423119808969454; values as transcribed in the TTB-2D vehicle library,
/// `TrainProp_Manchester_BenchMark.m`) that one wheelset carries: a quarter of the car
/// body and half of a bogie frame, with half of a bogie's secondary springs per side.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct VehicleParameters {
    /// Car body share m_c, kg. Default 8000 kg = 32 000 kg / 4 (Iwnicki 1998).
    pub coach_mass: f64,
    /// Bogie frame share m_b, kg. Default 1307.5 kg = 2615 kg / 2 (Iwnicki 1998).
    pub bogie_mass: f64,
    /// Bogie frame share roll inertia I_b, kg m^2. Default 861 = 1722 / 2 (Iwnicki 1998,
    /// bogie frame roll inertia I_xx = 1722 kg m^2; its pitch inertia I_yy is 1476 kg m^2).
    pub bogie_roll_inertia: f64,
    /// Secondary vertical stiffness k_2 per side, N/m. Default 2.15e5 = 430 kN/m / 2
    /// (Iwnicki 1998: 430 kN/m per side of a bogie).
    pub secondary_stiffness: f64,
    /// Secondary vertical damping c_2 per side, N s/m. Default 1.0e4 = 20 kN s/m / 2
    /// (Iwnicki 1998).
    pub secondary_damping: f64,
    /// Half distance d_2 between the secondary springs, m. Default 1.0 m (typical
    /// passenger bogie, assumed: not among the vertical data of Iwnicki 1998 used here).
    pub secondary_half_distance: f64,
    /// Half distance d_s between the primary suspensions, m: where the bogie outputs are
    /// taken. Default 1.21 m, WheelRail's `geometry.d_s` (seed Table 1); must be equal.
    pub primary_half_distance: f64,
    /// Gravitational acceleration acting on the vehicle, m/s^2. Default 9.80665.
    pub gravity: f64,
}

impl Default for VehicleParameters {
    fn default() -> Self {
        Self {
            coach_mass: 8000.0,
            bogie_mass: 1307.5,
            bogie_roll_inertia: 861.0,
            secondary_stiffness: 2.15e5,
            secondary_damping: 1.0e4,
            secondary_half_distance: 1.0,
            primary_half_distance: 1.21,
            gravity: STANDARD_GRAVITY,
        }
    }
}

/// A parameter of [`VehicleParameters`]; `Display`: its field path
/// (`VehicleParameters::coach_mass`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum VehicleParamId {
    CoachMass,
    BogieMass,
    BogieRollInertia,
    SecondaryStiffness,
    SecondaryDamping,
    SecondaryHalfDistance,
    PrimaryHalfDistance,
    Gravity,
}

impl VehicleParamId {
    /// Every id, each once.
    pub const ALL: [VehicleParamId; 8] = [
        VehicleParamId::CoachMass,
        VehicleParamId::BogieMass,
        VehicleParamId::BogieRollInertia,
        VehicleParamId::SecondaryStiffness,
        VehicleParamId::SecondaryDamping,
        VehicleParamId::SecondaryHalfDistance,
        VehicleParamId::PrimaryHalfDistance,
        VehicleParamId::Gravity,
    ];

    /// Its position in [`VehicleParamId::ALL`] (an opaque key for a wrapper's table);
    /// [`VehicleParamId::from_key`] inverts it.
    pub fn key(self) -> u32 {
        Self::ALL
            .iter()
            .position(|&id| id == self)
            .unwrap_or_default() as u32
    }

    /// The id of [`VehicleParamId::key`] `key`; `None` for any other number.
    pub fn from_key(key: u32) -> Option<Self> {
        Self::ALL.get(key as usize).copied()
    }

    /// The field name in [`VehicleParameters`].
    pub fn field(self) -> &'static str {
        match self {
            VehicleParamId::CoachMass => "coach_mass",
            VehicleParamId::BogieMass => "bogie_mass",
            VehicleParamId::BogieRollInertia => "bogie_roll_inertia",
            VehicleParamId::SecondaryStiffness => "secondary_stiffness",
            VehicleParamId::SecondaryDamping => "secondary_damping",
            VehicleParamId::SecondaryHalfDistance => "secondary_half_distance",
            VehicleParamId::PrimaryHalfDistance => "primary_half_distance",
            VehicleParamId::Gravity => "gravity",
        }
    }
}

impl std::fmt::Display for VehicleParamId {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "VehicleParameters::{}", self.field())
    }
}

/// A vehicle parameter out of range. `Display` names it by its field path;
/// [`VehicleParameterError::describe`] with other names.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct VehicleParameterError {
    pub param: VehicleParamId,
    pub value: f64,
}

impl VehicleParameterError {
    /// The message with the parameter spelled by `name`.
    pub fn describe(&self, name: &dyn Fn(VehicleParamId) -> String) -> String {
        let requirement = if self.param == VehicleParamId::SecondaryDamping {
            "must be finite and >= 0"
        } else {
            "must be finite and > 0"
        };
        format!(
            "vehicle parameter {} = {}: {requirement}",
            name(self.param),
            self.value
        )
    }
}

impl std::fmt::Display for VehicleParameterError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.describe(&|id| id.to_string()))
    }
}

impl std::error::Error for VehicleParameterError {}

impl VehicleParameters {
    /// Every value must be finite and positive (damping may be zero).
    pub fn validate(&self) -> Result<(), VehicleParameterError> {
        use VehicleParamId::*;
        let checks = [
            (CoachMass, self.coach_mass, false),
            (BogieMass, self.bogie_mass, false),
            (BogieRollInertia, self.bogie_roll_inertia, false),
            (SecondaryStiffness, self.secondary_stiffness, false),
            (SecondaryDamping, self.secondary_damping, true),
            (SecondaryHalfDistance, self.secondary_half_distance, false),
            (PrimaryHalfDistance, self.primary_half_distance, false),
            (Gravity, self.gravity, false),
        ];
        for (param, value, zero_ok) in checks {
            let ok = value.is_finite() && (value > 0.0 || (zero_ok && value == 0.0));
            if !ok {
                return Err(VehicleParameterError { param, value });
            }
        }
        Ok(())
    }

    /// Weight the primary suspension carries at rest, N: (m_b + m_c) g.
    pub fn weight(&self) -> f64 {
        (self.bogie_mass + self.coach_mass) * self.gravity
    }
}

/// The vehicle's equations of motion with the primary forces as inputs.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct VehicleDynamics {
    pub parameters: VehicleParameters,
}

impl VehicleDynamics {
    /// Secondary spring-damper forces on the car body, N (upward), left and right:
    /// `Q_i = -k_2 (z_c - z_b -+ d_2 phi_b) - c_2 (v_c - v_b -+ d_2 omega_b)`.
    pub fn secondary_forces(&self, y: &VehicleState) -> [f64; 2] {
        let p = &self.parameters;
        let d2 = p.secondary_half_distance;
        [1.0, -1.0].map(|side| {
            let stretch = y[Z_C] - y[Z_B] - side * d2 * y[PHI_B];
            let rate = y[3 + Z_C] - y[3 + Z_B] - side * d2 * y[3 + PHI_B];
            -p.secondary_stiffness * stretch - p.secondary_damping * rate
        })
    }

    /// Accelerations `[z_b'', phi_b'', z_c'']` under the primary forces `primary` (on the
    /// bogie frame at +-d_s, upward positive, N):
    ///
    /// ```text
    /// m_c z_c''   = Q_L + Q_R - m_c g
    /// m_b z_b''   = F_L + F_R - Q_L - Q_R - m_b g
    /// I_b phi_b'' = d_s (F_L - F_R) - d_2 (Q_L - Q_R)
    /// ```
    pub fn accelerations(&self, y: &VehicleState, primary: [f64; 2]) -> [f64; 3] {
        let p = &self.parameters;
        let [ql, qr] = self.secondary_forces(y);
        let [fl, fr] = primary;
        let zb = (fl + fr - ql - qr) / p.bogie_mass - p.gravity;
        let phib = (p.primary_half_distance * (fl - fr) - p.secondary_half_distance * (ql - qr))
            / p.bogie_roll_inertia;
        let zc = (ql + qr) / p.coach_mass - p.gravity;
        [zb, phib, zc]
    }

    /// dy/dt under the primary forces.
    pub fn derivative(&self, y: &VehicleState, primary: [f64; 2]) -> VehicleState {
        let a = self.accelerations(y, primary);
        VehicleState::from_column_slice(&[y[3], y[4], y[5], a[0], a[1], a[2]])
    }

    /// Positions of the primary suspension's upper ends, m: `z_b +- d_s phi_b`.
    pub fn upper_ends(&self, y: &VehicleState) -> [f64; 2] {
        let d = self.parameters.primary_half_distance;
        [y[Z_B] + d * y[PHI_B], y[Z_B] - d * y[PHI_B]]
    }

    /// Velocities of the upper ends, m/s.
    pub fn upper_end_velocities(&self, y: &VehicleState) -> [f64; 2] {
        let d = self.parameters.primary_half_distance;
        [y[3 + Z_B] + d * y[3 + PHI_B], y[3 + Z_B] - d * y[3 + PHI_B]]
    }

    /// The vehicle at rest with the upper ends at `upper` (left, right), m: the bogie
    /// from them, the car body where the secondary springs carry its weight,
    /// `z_c = z_b - m_c g / (2 k_2)`.
    pub fn rest_state(&self, upper: [f64; 2]) -> VehicleState {
        let p = &self.parameters;
        let mut y = VehicleState::zeros();
        y[Z_B] = 0.5 * (upper[0] + upper[1]);
        y[PHI_B] = (upper[0] - upper[1]) / (2.0 * p.primary_half_distance);
        y[Z_C] = y[Z_B] - p.coach_mass * p.gravity / (2.0 * p.secondary_stiffness);
        y
    }

    /// The primary forces (left, right), N, that hold the vehicle at rest in state `y`
    /// (from [`VehicleDynamics::rest_state`]): `F_L + F_R = (m_b + m_c) g` and
    /// `d_s (F_L - F_R) = d_2 (Q_L - Q_R)`.
    pub fn static_primary_forces(&self, y: &VehicleState) -> [f64; 2] {
        let p = &self.parameters;
        let [ql, qr] = self.secondary_forces(y);
        let sum = p.weight() + (ql + qr - p.coach_mass * p.gravity);
        let difference = p.secondary_half_distance * (ql - qr) / p.primary_half_distance;
        [0.5 * (sum + difference), 0.5 * (sum - difference)]
    }
}

/// The vehicle and the wheelset-track model in one ODE (the monolithic reference).
#[derive(Debug, Clone, PartialEq)]
pub struct Monolithic {
    /// The wheelset-track model in [`CouplingMode::Coupled`], its inputs held at zero: the
    /// suspension's upper ends come from the vehicle's state at every evaluation.
    pub track: WheelsetTrack,
    pub vehicle: VehicleDynamics,
}

/// How the initial bogie positions were found.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CoupledRest {
    /// Positions of the primary suspension's upper ends, m.
    pub bogie_z: [f64; 2],
    /// Fixed-point iterations used.
    pub iterations: usize,
    /// Largest force imbalance left at the upper ends, N.
    pub residual: f64,
}

/// Largest number of fixed-point iterations of [`coupled_rest`].
pub const REST_ITERATIONS: usize = 50;

/// Finds the coupled system's rest position by the fixed point every master can also
/// run through the FMI interface (`docs/coupling.md`, "Initialization"):
/// with the bogie's upper ends at `z_i`, the wheelset-track equilibrium gives the
/// suspension forces `F_i` on the bogie; the vehicle at rest there needs `F*_i`; move
/// `z_i += (F_i - F*_i) / k_cz` (a stiffer spring force means the bogie sits too low)
/// until `|F_i - F*_i| < tolerance`. Converges linearly at the ratio of the primary to the
/// contact-track stiffness (about 1 %).
pub fn coupled_rest(
    track: &mut WheelsetTrack,
    vehicle: &VehicleDynamics,
    tolerance: f64,
) -> Result<CoupledRest, ModelError> {
    let k = track.parameters.primary_stiffness;
    if !(k.is_finite() && k > 0.0) {
        return Err(ModelError::Parameter(ParameterError {
            param: ParamId::PrimaryStiffness,
            value: k,
            requirement: Requirement::PositiveWhenCoupled,
        }));
    }
    let w = vehicle.parameters.weight();
    let mut z = [-w / (2.0 * k); 2];
    for iteration in 0..REST_ITERATIONS {
        track.inputs.bogie_z = z;
        track.inputs.bogie_v = [0.0; 2];
        let eq = static_equilibrium(track, 0.0)?;
        let f = track.forces(0.0, &eq.state);
        let y = vehicle.rest_state(z);
        let target = vehicle.static_primary_forces(&y);
        let mut residual = 0.0f64;
        for i in 0..2 {
            let on_bogie = -f.suspension_on_wheelset[i];
            let r = on_bogie - target[i];
            residual = residual.max(r.abs());
            z[i] += r / k;
        }
        if residual < tolerance {
            return Ok(CoupledRest {
                bogie_z: track.inputs.bogie_z,
                iterations: iteration,
                residual,
            });
        }
    }
    Err(ModelError::Equilibrium(format!(
        "coupled rest not found in {REST_ITERATIONS} iterations"
    )))
}

impl Monolithic {
    /// Builds the reference from WheelRail's parameters (the coupling mode is forced to
    /// coupled) and the vehicle's, and returns it with its rest state at t = 0.
    pub fn new(
        mut parameters: Parameters,
        vehicle: VehicleParameters,
        resource_dir: Option<&std::path::Path>,
    ) -> Result<(Self, MonolithicState), ModelError> {
        vehicle.validate().map_err(ModelError::Vehicle)?;
        parameters.coupling_mode = CouplingMode::Coupled;
        let mut track = WheelsetTrack::new(parameters, resource_dir)?;
        track.set_distance_rolled(0.0, 0.0);
        let vehicle = VehicleDynamics {
            parameters: vehicle,
        };
        let rest = coupled_rest(&mut track, &vehicle, 1e-9 * vehicle.parameters.weight())?;
        track.inputs.bogie_z = rest.bogie_z;
        let eq = static_equilibrium(&mut track, 0.0)?;
        let y = vehicle.rest_state(rest.bogie_z);
        track.inputs = Default::default();
        let mut x = MonolithicState::zeros();
        x.fixed_rows_mut::<STATES>(0).copy_from(&eq.state);
        x.fixed_rows_mut::<VEHICLE_STATES>(STATES).copy_from(&y);
        Ok((Self { track, vehicle }, x))
    }

    fn split(x: &MonolithicState) -> (State, VehicleState) {
        (
            x.fixed_rows::<STATES>(0).into_owned(),
            x.fixed_rows::<VEHICLE_STATES>(STATES).into_owned(),
        )
    }

    /// The suspension inputs of the wheelset-track model at state `x`: the upper ends'
    /// positions and velocities from the vehicle, no extra force.
    fn suspension_inputs(&self, x: &MonolithicState) -> [SuspensionInput; 2] {
        let y = Self::split(x).1;
        let up = self.vehicle.upper_ends(&y);
        let up_v = self.vehicle.upper_end_velocities(&y);
        [0, 1].map(|i| SuspensionInput {
            z: up[i],
            v: up_v[i],
            force: 0.0,
        })
    }

    /// Primary suspension forces on the wheelset, N (upward), at `(t, x)`, and the track's
    /// forces, with the suspension's upper ends where the vehicle puts them.
    pub fn primary_forces(
        &self,
        t: f64,
        x: &MonolithicState,
    ) -> (crate::model::system::Forces, [f64; 2]) {
        let (xt, _) = Self::split(x);
        let f = self.track.forces_with(t, &xt, self.suspension_inputs(x));
        let s = f.suspension_on_wheelset;
        (f, s)
    }

    /// Normal contact forces (left, right), N.
    pub fn normal_forces(&self, t: f64, x: &MonolithicState) -> [f64; 2] {
        let (f, _) = self.primary_forces(t, x);
        [f.contact[0].normal_force, f.contact[1].normal_force]
    }

    /// Positions of the primary suspension's upper ends, m (what `Vehicle.fmu` outputs).
    pub fn bogie_z(&self, x: &MonolithicState) -> [f64; 2] {
        self.vehicle.upper_ends(&Self::split(x).1)
    }

    /// Wheelset bounce z_w, m.
    pub fn wheelset_z(x: &MonolithicState) -> f64 {
        x[Z_W]
    }

    /// Wheelset roll phi_w, rad.
    pub fn wheelset_phi(x: &MonolithicState) -> f64 {
        x[PHI_W]
    }

    /// Integrates with fixed-step RK4 (`step`, s) from `(t0, x)` and records
    /// `(t, x)` at every multiple of `sample` up to `t_end`.
    pub fn run(
        &self,
        x0: MonolithicState,
        step: f64,
        sample: f64,
        t_end: f64,
    ) -> Result<Vec<(f64, MonolithicState)>, SolverError> {
        let mut rk = Rk4::new(step)?;
        let mut t = 0.0;
        let mut x = x0;
        let n = (t_end / sample).round() as usize;
        let mut out = Vec::with_capacity(n + 1);
        out.push((t, x));
        for k in 1..=n {
            rk.advance(self, &mut t, &mut x, k as f64 * sample)?;
            out.push((t, x));
        }
        Ok(out)
    }
}

impl OdeSystem<MONOLITHIC_STATES> for Monolithic {
    /// The wheelset-track model's own right-hand side (the FMU's fast path,
    /// [`WheelsetTrack::derivative_with`]) with the upper ends from the vehicle, and the
    /// vehicle under the suspension forces it returns.
    fn rhs(&self, t: f64, x: &MonolithicState) -> MonolithicState {
        let (xt, y) = Self::split(x);
        let (dxt, s) = self
            .track
            .derivative_with(t, &xt, self.suspension_inputs(x));
        // The suspension pushes the bogie frame with the opposite force.
        let va = self.vehicle.accelerations(&y, [-s[0], -s[1]]);
        let mut dx = MonolithicState::zeros();
        dx.fixed_rows_mut::<STATES>(0).copy_from(&dxt);
        for k in 0..3 {
            dx[STATES + k] = y[3 + k];
            dx[STATES + 3 + k] = va[k];
        }
        dx
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn monolithic_rest_is_at_rest() {
        let (m, x0) = Monolithic::new(Parameters::default(), VehicleParameters::default(), None)
            .expect("builds");
        // At rest every acceleration is ~0: the largest force imbalance / mass.
        let dx = m.rhs(0.0, &x0);
        let worst = dx.iter().fold(0.0f64, |a, v| a.max(v.abs()));
        assert!(worst < 1e-4, "largest acceleration at rest {worst:e}");
        // The suspension carries the vehicle's weight: F_L + F_R = (m_b + m_c) g.
        let (_, s) = m.primary_forces(0.0, &x0);
        let w = m.vehicle.parameters.weight();
        assert!(((-s[0] - s[1]) - w).abs() < 1e-6 * w, "{s:?} vs {w}");
    }

    /// The monolithic reference runs the wheelset-track model's own fast right-hand side:
    /// equal, to rounding, to the full force assembly (full contact law, the accelerations of
    /// `WheelsetTrack::accelerations`) with the vehicle under the same suspension forces, for
    /// states around the rest with random perturbations, on the default scenario's profiles.
    #[test]
    fn rhs_is_the_fast_path_equal_to_the_reference_assembly() {
        let resources = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("resources");
        let mut p = Parameters::default();
        p.left.irregularity.profile_file = Some("profiles/synthetic_left.csv".into());
        p.right.irregularity.flat_depth = 3e-4;
        p.trajectory.nodes = 1024;
        let (m, x0) = Monolithic::new(p, VehicleParameters::default(), Some(&resources)).unwrap();
        let mut uniform = crate::model::system::tests::uniform(0x9E37_79B9_7F4A_7C15);
        for draw in 0..2000 {
            let t = 0.2 * (uniform() + 1.0);
            let mut x = x0;
            for k in 0..MONOLITHIC_STATES {
                x[k] += if k % 12 < 6 { 5e-5 } else { 0.05 } * uniform();
            }
            let fast = m.rhs(t, &x);
            let (xt, y) = Monolithic::split(&x);
            let (f, s) = m.primary_forces(t, &x);
            let acc = m.track.accelerations(&xt, &f);
            let va = m.vehicle.accelerations(&y, [-s[0], -s[1]]);
            let mut reference = MonolithicState::zeros();
            for k in 0..crate::model::system::DOF {
                reference[k] = xt[crate::model::system::DOF + k];
                reference[crate::model::system::DOF + k] = acc[k];
            }
            for k in 0..3 {
                reference[STATES + k] = y[3 + k];
                reference[STATES + 3 + k] = va[k];
            }
            crate::model::system::tests::assert_equal_to_rounding(
                fast.as_slice(),
                reference.as_slice(),
                &format!("draw {draw}"),
            );
        }
    }

    #[test]
    fn secondary_statics() {
        let v = VehicleDynamics::default();
        let y = v.rest_state([-0.02, -0.02]);
        let [ql, qr] = v.secondary_forces(&y);
        let w = v.parameters.coach_mass * v.parameters.gravity;
        assert!((ql + qr - w).abs() < 1e-9 * w);
        let a = v.accelerations(&y, v.static_primary_forces(&y));
        assert!(a.iter().all(|x| x.abs() < 1e-12), "{a:?}");
    }
}
