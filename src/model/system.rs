//! Equations of motion of the wheelset-track system (seed eq. 10-20 as corrected
//! and derived in `docs/model.md`).
//!
//! Coordinates (upward-positive displacements from the unloaded reference, docs/model.md section 1):
//! wheelset bounce `z_w` and roll `phi_w`, left and right rail `z_rL`, `z_rR`, sleeper
//! bounce `z_s` and roll `phi_s`. Roll is positive when the left side (+y, y pointing left
//! of the direction of travel) goes up: a point at lateral position y moves by
//! `z + y phi`. Twelve states: the six displacements, then their velocities.

use std::cell::Cell;
use std::sync::Arc;

use nalgebra::SVector;

use super::creep::{
    kalker_coefficients, saturation_scale, CreepForces, CreepLaw, Creepages, TangentialLaw,
};
use super::flat::{ChordFlat, FlatShape};
use super::hertz::{hertz_contact, ContactGeometry, HertzContact, HertzError};
use super::params::{
    IrregularityInput, ParameterError, Parameters, Requirement, TrackModelKind, WheelParameters,
};
use super::profile::{MeasuredProfile, Polygon, ProfileError, WheelFlat, WheelProfile};
use super::trajectory::{
    contact_patch_filter, profile_envelope, PeriodicCurve, DEFAULT_FILTER_POINTS,
};
use crate::coupled::VehicleParameterError;
use crate::names::{ParamId, ParamNames, RustNames, Setting, Side};
use crate::simulation::IntegratorKind;
use crate::solver::{OdeSystem, SolverError};

/// Number of mechanical degrees of freedom.
pub const DOF: usize = 6;
/// Number of states (displacements and velocities).
pub const STATES: usize = 2 * DOF;
/// The state vector: `[z_w, phi_w, z_rL, z_rR, z_s, phi_s, then the six velocities]`.
pub type State = SVector<f64, STATES>;

/// Index of the wheelset bounce `z_w`, m.
pub const Z_W: usize = 0;
/// Index of the wheelset roll `phi_w`, rad.
pub const PHI_W: usize = 1;
/// Index of the left rail displacement `z_rL`, m.
pub const Z_RL: usize = 2;
/// Index of the right rail displacement `z_rR`, m.
pub const Z_RR: usize = 3;
/// Index of the sleeper bounce `z_s`, m.
pub const Z_S: usize = 4;
/// Index of the sleeper roll `phi_s`, rad.
pub const PHI_S: usize = 5;

/// Could not build the model from its parameters. `Display` names parameters by their
/// Rust field paths; [`ModelError::describe`] with other names.
#[derive(Debug, Clone, PartialEq)]
#[non_exhaustive]
pub enum ModelError {
    Parameter(ParameterError),
    Hertz {
        side: Side,
        source: HertzError,
    },
    Profile {
        side: Side,
        source: ProfileError,
    },
    Equilibrium(String),
    /// The discretely supported track could not be built or stepped (its parameter errors
    /// name the field of [`super::track::DiscreteTrackParameters`]).
    Track(super::track::TrackError),
    /// The contact half-length of the filtered input is not below a quarter turn.
    ContactPatch {
        side: Side,
        half_length: f64,
        load: f64,
        limit: f64,
    },
    /// The integrator could not be made from valid settings (a saved integrator state).
    Integrator(SolverError),
    /// A vehicle parameter of the coupled reference ([`crate::coupled`]).
    Vehicle(VehicleParameterError),
    /// DOPRI5 was chosen over the discretely supported track, which is stepped with its own
    /// fixed-step scheme (docs/track.md section 8).
    Dopri5OverDiscreteTrack,
}

impl From<super::track::TrackError> for ModelError {
    fn from(e: super::track::TrackError) -> Self {
        ModelError::Track(e)
    }
}

impl From<ParameterError> for ModelError {
    fn from(e: ParameterError) -> Self {
        ModelError::Parameter(e)
    }
}

impl ModelError {
    /// The message with parameters and settings spelled by `names`.
    pub fn describe(&self, names: &dyn ParamNames) -> String {
        match self {
            ModelError::Parameter(e) => e.describe(names),
            ModelError::Hertz { side, source } => format!(
                "Hertz contact of the {side} wheel: {}",
                source.describe(*side, names)
            ),
            ModelError::Profile { side, source } => format!(
                "irregularity of the {side} wheel: {}",
                source.describe(*side, names)
            ),
            ModelError::Equilibrium(message) => {
                format!("static equilibrium not found: {message}")
            }
            ModelError::ContactPatch {
                side,
                half_length,
                load,
                limit,
            } => format!(
                "contact filter of the {side} wheel ({}): the contact half-length a = a1 \
                 N^(1/3) = {half_length} m at the nominal static load N = {load} N is not \
                 below a quarter of the circumference, {limit} m (cross-constraint contact \
                 patch); use {}, or a smaller {}",
                names.setting(Setting::IrregularityInput(
                    IrregularityInput::FilteredTrajectory
                )),
                names.setting(Setting::IrregularityInput(IrregularityInput::Trajectory)),
                names.name(ParamId::HertzA1(*side)),
            ),
            ModelError::Track(e) => format!("discrete track: {e}"),
            ModelError::Integrator(e) => format!("integrator: {e}"),
            ModelError::Vehicle(e) => e.to_string(),
            ModelError::Dopri5OverDiscreteTrack => format!(
                "{} is not available with {} (cross-constraint track solver): the discretely \
                 supported track is stepped with its own fixed-step scheme (docs/track.md \
                 section 8); use {} and set {}",
                names.setting(Setting::SolverMethod(IntegratorKind::Dopri5)),
                names.setting(Setting::TrackModel(TrackModelKind::Discrete)),
                names.setting(Setting::SolverMethod(IntegratorKind::Rk4)),
                names.name(ParamId::TrackStep),
            ),
        }
    }
}

impl std::fmt::Display for ModelError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.describe(&RustNames))
    }
}

impl std::error::Error for ModelError {
    fn source(&self) -> Option<&(dyn std::error::Error + 'static)> {
        match self {
            ModelError::Hertz { source, .. } => Some(source),
            ModelError::Profile { source, .. } => Some(source),
            ModelError::Integrator(e) => Some(e),
            ModelError::Vehicle(e) => Some(e),
            _ => None,
        }
    }
}

/// Everything about one wheel that stays constant during a run, precomputed.
#[derive(Debug, Clone, PartialEq)]
pub struct Wheel {
    pub hertz: HertzContact,
    pub creep: CreepLaw,
    /// The tread's radial deviation `eps(s)` (measured + flats + polygon): the raw
    /// irregularity (output `wheel.*.irregularity`).
    pub profile: WheelProfile,
    /// What the contact is fed with when that is not the raw deviation: the wheel-centre
    /// trajectory of `profile`, or its contact-patch-filtered form
    /// ([`IrregularityInput`]), computed once at construction (so a later change of
    /// `profile` does not reach it: build a new model). `None`: the raw deviation (the
    /// seed's input, and a round wheel's, whose trajectory is exactly 0 too).
    pub contact_input: Option<Arc<PeriodicCurve>>,
    /// Rolling radius r, m.
    pub radius: f64,
    /// Spin creepage from the contact angle, 1/m (signed per side).
    pub spin: f64,
    /// Lateral position of the contact point, m (+d_c/2 left, -d_c/2 right).
    pub arm: f64,
    /// Arm of the seed's roll-rate term `-arm phi_w' / v` in the longitudinal creepage: `arm`
    /// with [`Parameters::roll_rate_creepage`], else 0 (docs/model.md, section 2.2).
    pub roll_rate_arm: f64,
    /// The same constants folded for the right-hand side (see [`ContactConstants`]).
    pub folded: ContactConstants,
}

impl Wheel {
    /// What the contact sees after rolling `s` m, m: the raw deviation `eps(s)` or the
    /// stored trajectory (`delta = z_r - z_wheel - input`).
    #[inline(always)]
    pub fn input(&self, distance_rolled: f64) -> f64 {
        match &self.contact_input {
            None => self.profile.radial_deviation(distance_rolled),
            Some(curve) => curve.value(distance_rolled),
        }
    }

    /// [`Wheel::input`] and its slope `d input / ds` (m/m; at a kink, the side ahead).
    pub fn input_and_slope(&self, distance_rolled: f64) -> (f64, f64) {
        match &self.contact_input {
            None => (
                self.profile.radial_deviation(distance_rolled),
                self.profile.slope(distance_rolled),
            ),
            Some(curve) => curve.evaluate(distance_rolled),
        }
    }

    /// Creepages `(nu_x, nu_y)` (docs/model.md, section 2.2) with the contact input `input`
    /// (m), the wheelset's roll rate `omega` (rad/s) and `1/v` (s/m): `nu_x = input / r -
    /// roll_rate_arm omega / v` (the contact point a distance `r - input` below the axle
    /// turning at `v/r` slips forward at `v input / r`), `nu_y = r omega / v`.
    #[inline(always)]
    pub fn creepages(&self, input: f64, omega: f64, inverse_speed: f64) -> (f64, f64) {
        (
            input * self.folded.inverse_radius - self.roll_rate_arm * omega * inverse_speed,
            self.radius * omega * inverse_speed,
        )
    }
}

/// Per-wheel constants of the right-hand side, folded from [`HertzContact`] and
/// [`CreepLaw`] once at construction so that one contact costs one square root.
///
/// With `a = a1 N^(1/3)`, `b = b1 N^(1/3)` and `N = K_H delta^(3/2)` (seed eq. 1,
/// docs/model.md, section 7), `N^(1/3) = K_H^(1/3) sqrt(delta)`, hence `a b = a1 b1 K_H^(2/3)
/// delta`: the creep coefficients of seed eq. 4 are polynomials in `sqrt(delta)`,
/// `f11 = G C11 a b`, `f22 = G C22 a b`, `f23 = G C23 (a b)^(3/2)`. Kalker's simplified
/// theory (seed eq. 8-9) gives the same `f11`, `f22` (`8 a^2 b / (3 S1) = G C11 a b`) and
/// `3/4` of `f23` (`pi a^3 b / (4 S3) = (3/4) G C23 (a b)^(3/2)`), so both laws fold
/// into the same three numbers.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ContactConstants {
    /// Hertz constant K_H, N/m^1.5 (copied from [`HertzContact::k_h`]).
    pub k_h: f64,
    /// `f11 / delta = G C11 a1 b1 K_H^(2/3)`, N/m.
    pub longitudinal_per_penetration: f64,
    /// `f22 / delta = G C22 a1 b1 K_H^(2/3)`, N/m.
    pub lateral_per_penetration: f64,
    /// Spin force per `delta^(3/2)`: `f23 phi / delta^(3/2)` with the wheel's spin
    /// creepage `phi` (constant), N/m^1.5.
    pub spin_force_per_penetration: f64,
    /// Inverse rolling radius 1/r, 1/m.
    pub inverse_radius: f64,
    /// Friction coefficient when saturation is on.
    pub saturation: Option<f64>,
}

impl ContactConstants {
    fn new(hertz: &HertzContact, creep: &CreepLaw, spin: f64, radius: f64) -> Self {
        let g = creep.shear_modulus;
        let c = &creep.coefficients;
        let k_cbrt = hertz.k_h.cbrt();
        let ab_per_penetration = hertz.a1 * hertz.b1 * k_cbrt * k_cbrt;
        let spin_factor = match creep.law {
            TangentialLaw::KalkerLinear => 1.0,
            TangentialLaw::KalkerSimplified => 0.75,
        };
        Self {
            k_h: hertz.k_h,
            longitudinal_per_penetration: g * c.c11 * ab_per_penetration,
            lateral_per_penetration: g * c.c22 * ab_per_penetration,
            spin_force_per_penetration: spin_factor
                * g
                * c.c23
                * ab_per_penetration
                * ab_per_penetration.sqrt()
                * spin,
            inverse_radius: 1.0 / radius,
            saturation: creep.saturation,
        }
    }

    /// `(N, F_y)` at penetration `delta` with creepages `(nu_x, nu_y)`: seed eq. 1 and 3
    /// with the saturation of [`CreepLaw::forces`]; `(0, 0)` out of contact.
    #[inline(always)]
    fn normal_and_lateral(&self, delta: f64, nu_x: f64, nu_y: f64) -> (f64, f64) {
        if !(delta > 0.0) {
            return (0.0, 0.0);
        }
        let root = delta.sqrt();
        let normal = self.k_h * delta * root;
        let lateral =
            -(self.lateral_per_penetration * nu_y + self.spin_force_per_penetration * root) * delta;
        match self.saturation {
            None => (normal, lateral),
            Some(mu) => {
                let longitudinal = -self.longitudinal_per_penetration * nu_x * delta;
                let (scale, _) = saturation_scale(longitudinal, lateral, mu * normal);
                (normal, lateral * scale)
            }
        }
    }
}

/// Quantities at one contact, computed from a state.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct ContactState {
    /// Penetration delta = z_r - z_wheel - input, m (negative: the wheel has lifted).
    pub penetration: f64,
    /// Normal force N, N (>= 0).
    pub normal_force: f64,
    /// Semi-axes a (rolling direction) and b (lateral), m.
    pub semi_axis_a: f64,
    pub semi_axis_b: f64,
    pub creepages: Creepages,
    pub forces: CreepForces,
    /// What the contact sees, m: the raw deviation or the wheel-centre trajectory
    /// ([`Wheel::input`]).
    pub input: f64,
    /// Radial depth of the irregularity under the wheel centre, eps (the raw deviation), m.
    pub irregularity: f64,
    /// Vertical displacement of the wheel at the contact point, m.
    pub wheel_displacement: f64,
    /// Vertical velocity of the wheel at the contact point, m/s.
    pub wheel_velocity: f64,
}

impl ContactState {
    pub fn in_contact(&self) -> bool {
        self.normal_force > 0.0
    }
}

/// Where the upper ends of the primary suspension are and what extra forces act, as
/// functions of time (first-order extrapolation from the last set point, which is what
/// `fmi2SetRealInputDerivatives` of order 1 asks for).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Inputs {
    /// Time at which the values below were set, s.
    pub reference_time: f64,
    /// Bogie (upper suspension end) displacement left/right, m.
    pub bogie_z: [f64; 2],
    /// Their time derivatives given with the input, m/s (used for extrapolation only).
    pub bogie_z_slope: [f64; 2],
    /// Bogie velocity left/right, m/s.
    pub bogie_v: [f64; 2],
    pub bogie_v_slope: [f64; 2],
    /// Extra vertical force on the wheelset at the left/right suspension, N.
    pub force_ext: [f64; 2],
    pub force_ext_slope: [f64; 2],
}

impl Inputs {
    /// (z, v, F_ext) of side `i` at time `t`.
    #[inline]
    pub fn at(&self, i: usize, t: f64) -> (f64, f64, f64) {
        let dt = t - self.reference_time;
        (
            self.bogie_z[i] + self.bogie_z_slope[i] * dt,
            self.bogie_v[i] + self.bogie_v_slope[i] * dt,
            self.force_ext[i] + self.force_ext_slope[i] * dt,
        )
    }
}

impl Inputs {
    /// The suspension input of side `i` at time `t` ([`Inputs::at`]).
    #[inline(always)]
    pub fn suspension(&self, i: usize, t: f64) -> SuspensionInput {
        let dt = t - self.reference_time;
        SuspensionInput {
            z: self.bogie_z[i] + self.bogie_z_slope[i] * dt,
            v: self.bogie_v[i] + self.bogie_v_slope[i] * dt,
            force: self.force_ext[i] + self.force_ext_slope[i] * dt,
        }
    }
}

/// The upper end of one primary suspension and the extra force there, at one instant.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct SuspensionInput {
    /// Displacement of the upper end (bogie), m.
    pub z: f64,
    /// Its velocity, m/s.
    pub v: f64,
    /// Extra vertical force on the wheelset, N (upward).
    pub force: f64,
}

/// The wheelset as a rigid body: bounce and roll with their rates.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct WheelsetMotion {
    /// Bounce z_w, m.
    pub z: f64,
    /// Roll phi_w, rad.
    pub phi: f64,
    /// Bounce velocity, m/s.
    pub v: f64,
    /// Roll rate, rad/s.
    pub omega: f64,
}

impl WheelsetMotion {
    /// The wheelset's part of a state of this model.
    #[inline(always)]
    pub fn of(x: &State) -> Self {
        Self {
            z: x[Z_W],
            phi: x[PHI_W],
            v: x[DOF + Z_W],
            omega: x[DOF + PHI_W],
        }
    }
}

/// The rail head under one wheel: displacement (m) and velocity (m/s), upward. From any
/// track model: the lumped rail of [`WheelsetTrack`], or a rail on discrete supports.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct RailMotion {
    pub z: f64,
    pub v: f64,
}

/// What the contact law is given at one wheel.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct ContactKinematics {
    /// Penetration delta = z_r - z_wheel - input, m.
    pub penetration: f64,
    /// The contact input ([`Wheel::input`]), m.
    pub input: f64,
    /// Creepages nu_x, nu_y ([`Wheel::creepages`]).
    pub creepage_longitudinal: f64,
    pub creepage_lateral: f64,
    /// Displacement and velocity of the wheel at the contact point, m and m/s.
    pub wheel_z: f64,
    pub wheel_v: f64,
}

/// The contact law in one of its two forms: `(N, F_y, detail)` at one wheel. Everything else
/// of the equations of motion (kinematics, springs, Newton-Euler) is written once, in
/// [`WheelsetTrack::wheel_side`] and the acceleration functions, for both.
pub trait ContactLaw {
    /// What the law reports beyond N and F_y.
    type Detail: Copy;
    /// Normal force N (>= 0), lateral creep force on the wheel F_y (N) and the detail.
    fn contact(wheel: &Wheel, kinematics: &ContactKinematics) -> (f64, f64, Self::Detail);
}

/// The full contact law: Hertz with the semi-axes ([`HertzContact::contact_at`]), every
/// creep force ([`CreepLaw::forces`]); the outputs' and the equilibrium's form.
#[derive(Debug, Clone, Copy)]
pub struct FullContact;

impl ContactLaw for FullContact {
    type Detail = ContactState;

    #[inline]
    fn contact(wheel: &Wheel, k: &ContactKinematics) -> (f64, f64, ContactState) {
        // N = K_H delta^(3/2) (seed eq. 1) with the semi-axes a, b = (a1, b1) N^(1/3)
        // (docs/model.md, section 7) from the same square root.
        let (normal, semi_a, semi_b) = wheel.hertz.contact_at(k.penetration);
        let mut contact = ContactState {
            penetration: k.penetration,
            normal_force: normal,
            input: k.input,
            irregularity: k.input,
            wheel_displacement: k.wheel_z,
            wheel_velocity: k.wheel_v,
            creepages: Creepages {
                longitudinal: k.creepage_longitudinal,
                lateral: k.creepage_lateral,
                spin: wheel.spin,
            },
            ..ContactState::default()
        };
        if normal > 0.0 {
            contact.semi_axis_a = semi_a;
            contact.semi_axis_b = semi_b;
            contact.forces = wheel
                .creep
                .forces(semi_a, semi_b, normal, &contact.creepages);
        }
        (normal, contact.forces.lateral, contact)
    }
}

/// The folded contact law of the right-hand side ([`ContactConstants::normal_and_lateral`]):
/// N and F_y only, one square root.
#[derive(Debug, Clone, Copy)]
pub struct FoldedContact;

impl ContactLaw for FoldedContact {
    type Detail = ();

    #[inline(always)]
    fn contact(wheel: &Wheel, k: &ContactKinematics) -> (f64, f64, ()) {
        let (normal, lateral) = wheel.folded.normal_and_lateral(
            k.penetration,
            k.creepage_longitudinal,
            k.creepage_lateral,
        );
        (normal, lateral, ())
    }
}

/// The wheel's side of one contact: the forces on the wheelset (and, opposite, the normal
/// force on the rail).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WheelSide<D> {
    /// Normal contact force N, N: upward on the wheel, downward on the rail.
    pub normal: f64,
    /// Lateral creep force on the wheel F_y, N (moment `r F_y` about the axle).
    pub lateral: f64,
    /// Force of the primary suspension on the wheelset, N (upward), with the static load and
    /// the extra force.
    pub suspension: f64,
    /// The contact law's detail.
    pub detail: D,
}

/// [`WheelsetTrack::rhs_context`]: the time-varying context of the right-hand side, bit
/// for bit.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct RhsContext([u64; 15]);

/// The wheelset-track system: parameters turned into the constants the right-hand side
/// needs, plus the time-varying context (speed, distance rolled, inputs).
#[derive(Debug, Clone, PartialEq)]
pub struct WheelsetTrack {
    /// The parameters the model was built from. Read-only after construction except
    /// through [`WheelsetTrack::set_speed`]: the derived constants (Hertz, creep, inverse
    /// masses, the contact inputs) are not recomputed; build a new model to change the
    /// others.
    pub parameters: Parameters,
    pub wheels: [Wheel; 2],
    /// Static loads F_A, F_B through the suspension, N (downward on the wheelset).
    pub static_loads: [f64; 2],
    /// Suspension spring reference: the displacement of each suspension point at which
    /// the spring force (beyond the static load) is zero, m. Set by the equilibrium solve.
    pub suspension_reference: [f64; 2],
    /// Wheelset's own load normal to the track, N.
    pub wheelset_weight: f64,
    /// Signed centripetal acceleration for the seed's curve coupling term, m/s^2.
    curve_acceleration: f64,
    /// Forward speed v, m/s (tunable: see [`WheelsetTrack::set_speed`]).
    speed: f64,
    /// 1/v, s/m, kept with `speed` (the creepages divide by v on the hot path).
    inverse_speed: f64,
    /// Inverse masses and inertias in the order of the degrees of freedom (1/kg,
    /// 1/(kg m^2)), from `parameters` at construction.
    inverse_inertias: [f64; DOF],
    /// Distance rolled at `distance_reference_time`, m.
    distance_at_reference: f64,
    distance_reference_time: f64,
    pub inputs: Inputs,
    /// The contact inputs `[input_L, input_R]` at the distance of the last right-hand side:
    /// RK4's second and third stages share a time, as do its last stage and the next
    /// step's first (and DOPRI5's FSAL stage), so every other lookup is saved.
    /// Interior mutability keeps `derivative(&self)`; it makes the type `!Sync`, which
    /// no caller needs (each thread owns its model).
    input_memo: Cell<(f64, [f64; 2])>,
}

/// Where the measured part of a wheel profile comes from.
#[derive(Debug, Clone, Copy)]
enum MeasuredSource<'a> {
    /// Read the profile file of the parameters, a relative name against the directory.
    Files(Option<&'a std::path::Path>),
    /// Already loaded (a restored state): no file is read.
    Given(&'a [Option<Arc<MeasuredProfile>>; 2]),
}

/// The tread's irregularity of wheel `i` (measured part, rounded or chord flat, polygon).
fn load_profile(
    wheel: &WheelParameters,
    i: usize,
    side: Side,
    source: MeasuredSource,
) -> Result<WheelProfile, ModelError> {
    let irr = &wheel.irregularity;
    let err = |source| ModelError::Profile { side, source };
    let measured = match source {
        MeasuredSource::Given(profiles) => profiles[i].clone(),
        MeasuredSource::Files(resource_dir) => match &irr.profile_file {
            None => None,
            Some(name) => {
                let path = if name.is_absolute() {
                    name.clone()
                } else {
                    match resource_dir {
                        Some(dir) => dir.join(name),
                        None => name.clone(),
                    }
                };
                Some(Arc::new(
                    MeasuredProfile::from_file(&path, wheel.rolling_radius).map_err(err)?,
                ))
            }
        },
    };
    let rounded = irr.flat_shape == FlatShape::Rounded && irr.flat_depth > 0.0;
    let flat = rounded.then_some(WheelFlat {
        depth: irr.flat_depth,
        length: irr.flat_length,
        position: irr.flat_position,
    });
    let polygon = (irr.polygon_order > 0 && irr.polygon_amplitude != 0.0).then_some(Polygon {
        order: irr.polygon_order,
        amplitude: irr.polygon_amplitude,
        phase: irr.polygon_phase,
    });
    let profile = WheelProfile::new(wheel.rolling_radius, measured, flat, polygon).map_err(err)?;
    let chord =
        irr.flat_shape == FlatShape::Chord && (irr.flat_depth > 0.0 || irr.flat_length > 0.0);
    if !chord {
        return Ok(profile);
    }
    let flat = ChordFlat::new(
        wheel.rolling_radius,
        irr.flat_depth,
        irr.flat_length,
        irr.flat_position,
    )
    .map_err(err)?;
    profile.with_chord_flat(flat).map_err(err)
}

/// The curve the contact is fed with for `profile` (`None`: the raw deviation), computed
/// once: the rolling envelope of the whole profile, filtered over the contact patch at the
/// nominal static load `nominal_load` (N) for [`IrregularityInput::FilteredTrajectory`].
fn contact_input_curve(
    p: &Parameters,
    profile: &WheelProfile,
    hertz: &HertzContact,
    nominal_load: f64,
    side: Side,
) -> Result<Option<Arc<PeriodicCurve>>, ModelError> {
    let err = |source| ModelError::Profile { side, source };
    if p.irregularity_input == IrregularityInput::RawDeviation || profile.is_round() {
        return Ok(None);
    }
    let trajectory = profile_envelope(profile, p.trajectory).map_err(err)?;
    let curve = match p.irregularity_input {
        IrregularityInput::FilteredTrajectory => {
            // Semi-axis along the rolling direction at the nominal load, a = a1 N^(1/3).
            let half_length = hertz.a1 * nominal_load.cbrt();
            let limit = 0.25 * profile.circumference();
            if !(half_length.is_finite() && half_length < limit) {
                return Err(ModelError::ContactPatch {
                    side,
                    half_length,
                    load: nominal_load,
                    limit,
                });
            }
            contact_patch_filter(trajectory.curve(), half_length, DEFAULT_FILTER_POINTS)
                .map_err(err)?
        }
        _ => trajectory.into_curve(),
    };
    Ok(Some(Arc::new(curve)))
}

impl Wheel {
    fn new(p: &Parameters, i: usize, source: MeasuredSource) -> Result<Self, ModelError> {
        let (side, sign) = [(Side::Left, 1.0), (Side::Right, -1.0)][i];
        let wheel = p.wheel(i);
        let hertz = match wheel.hertz_override {
            Some(h) => h,
            None => hertz_contact(
                &ContactGeometry {
                    wheel_rolling_radius: wheel.rolling_radius,
                    wheel_transverse_radius: wheel.transverse_radius,
                    rail_rolling_radius: f64::INFINITY,
                    rail_crown_radius: wheel.rail_crown_radius,
                },
                p.young_modulus,
                p.poisson_ratio(),
            )
            .map_err(|source| ModelError::Hertz { side, source })?,
        };
        let coefficients =
            kalker_coefficients(p.kalker_source, hertz.a1 / hertz.b1, p.poisson_ratio());
        let creep = CreepLaw {
            law: p.tangential_law,
            coefficients,
            shear_modulus: p.shear_modulus,
            saturation: p.saturation.then_some(p.friction_coefficient),
        };
        let spin = sign * wheel.contact_angle.sin() / wheel.rolling_radius;
        let arm = sign * 0.5 * p.contact_distance;
        let profile = load_profile(wheel, i, side, source)?;
        let contact_input =
            contact_input_curve(p, &profile, &hertz, p.nominal_contact_loads()[i], side)?;
        Ok(Self {
            folded: ContactConstants::new(&hertz, &creep, spin, wheel.rolling_radius),
            hertz,
            creep,
            profile,
            contact_input,
            radius: wheel.rolling_radius,
            spin,
            arm,
            roll_rate_arm: if p.roll_rate_creepage { arm } else { 0.0 },
        })
    }
}

/// Forces on the wheelset and the track at one state, the building block of the outputs
/// and of the equilibrium.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Forces {
    pub contact: [ContactState; 2],
    /// Force of each primary suspension on the wheelset, N (upward positive), including
    /// the static load and any external force.
    pub suspension_on_wheelset: [f64; 2],
    /// Force of each rail pad on the sleeper, N (upward positive on the sleeper).
    pub pad_on_sleeper: [f64; 2],
    /// Force of the ballast under each sleeper end on the sleeper, N (upward positive).
    pub ballast_on_sleeper: [f64; 2],
}

impl WheelsetTrack {
    /// Builds the system (validating the parameters, computing Hertz constants, loading
    /// profile files relative to `resource_dir`, computing the contact inputs). The
    /// suspension reference is zero: call
    /// [`crate::model::equilibrium::static_equilibrium`] for the initial state.
    pub fn new(
        parameters: Parameters,
        resource_dir: Option<&std::path::Path>,
    ) -> Result<Self, ModelError> {
        Self::build(parameters, MeasuredSource::Files(resource_dir))
    }

    /// As [`WheelsetTrack::new`] with the measured profiles already loaded (left, right;
    /// `None`: no measured part): no file is read, the profile file names of the
    /// parameters are kept for the record only.
    pub fn with_measured_profiles(
        parameters: Parameters,
        measured: [Option<Arc<MeasuredProfile>>; 2],
    ) -> Result<Self, ModelError> {
        Self::build(parameters, MeasuredSource::Given(&measured))
    }

    fn build(parameters: Parameters, source: MeasuredSource) -> Result<Self, ModelError> {
        parameters.validate()?;
        let left = Wheel::new(&parameters, 0, source)?;
        let right = Wheel::new(&parameters, 1, source)?;
        let (fa, fb) = parameters.static_suspension_loads();
        Ok(Self {
            wheels: [left, right],
            static_loads: [fa, fb],
            suspension_reference: [0.0, 0.0],
            wheelset_weight: parameters.wheelset_weight(),
            curve_acceleration: parameters.signed_centripetal_acceleration(),
            speed: parameters.speed,
            inverse_speed: 1.0 / parameters.speed,
            inverse_inertias: [
                1.0 / parameters.wheelset_mass,
                1.0 / parameters.wheelset_roll_inertia,
                1.0 / parameters.rail_mass,
                1.0 / parameters.rail_mass,
                1.0 / parameters.sleeper_mass,
                1.0 / parameters.sleeper_roll_inertia,
            ],
            distance_at_reference: 0.0,
            distance_reference_time: 0.0,
            inputs: Inputs::default(),
            input_memo: Cell::new((f64::NAN, [0.0; 2])),
            parameters,
        })
    }

    /// Forward speed v, m/s.
    pub fn speed(&self) -> f64 {
        self.speed
    }

    /// Changes the speed from time `t` on: the distance rolled stays continuous (it is the
    /// integral of the speed); the curve terms and the quasi-static loads follow the new
    /// speed.
    pub fn set_speed(&mut self, t: f64, speed: f64) -> Result<(), ParameterError> {
        if !(speed.is_finite() && speed > 0.0) {
            return Err(ParameterError {
                param: ParamId::Speed,
                value: speed,
                requirement: Requirement::Positive,
            });
        }
        self.distance_at_reference = self.distance_rolled(t);
        self.distance_reference_time = t;
        self.speed = speed;
        self.inverse_speed = 1.0 / speed;
        self.parameters.speed = speed;
        // Everything that depends on the speed follows it: the curve coupling term and the
        // quasi-static loads (load transfer, track-normal component of the centripetal
        // acceleration). The suspension springs keep their reference, so the system moves
        // dynamically towards the new balance.
        self.curve_acceleration = self.parameters.signed_centripetal_acceleration();
        let (fa, fb) = self.parameters.static_suspension_loads();
        self.static_loads = [fa, fb];
        self.wheelset_weight = self.parameters.wheelset_weight();
        Ok(())
    }

    /// Sets the distance rolled at time `t` (used at initialisation and state restore).
    pub fn set_distance_rolled(&mut self, t: f64, distance: f64) {
        self.distance_at_reference = distance;
        self.distance_reference_time = t;
    }

    /// (distance at reference, reference time): what a state snapshot must carry.
    pub fn distance_reference(&self) -> (f64, f64) {
        (self.distance_at_reference, self.distance_reference_time)
    }

    /// Distance rolled s(t), m: s = s_ref + v (t - t_ref), exact for piecewise-constant v.
    #[inline]
    pub fn distance_rolled(&self, t: f64) -> f64 {
        self.distance_at_reference + self.speed * (t - self.distance_reference_time)
    }

    /// The penetrations `[delta_L, delta_R]` (m) at time `t` and state `x` on the lumped
    /// track: `delta = z_r - (z_w + arm phi_w) - input` as in [`WheelsetTrack::wheel_side`]
    /// (positive in contact), without the forces. Their sign changes are the contact losses
    /// and recoveries, where the normal force `~ delta^1.5` switches on or off.
    #[inline]
    pub fn penetrations(&self, t: f64, x: &State) -> [f64; 2] {
        let inputs = self.contact_inputs(self.distance_rolled(t));
        [0, 1].map(|i| x[Z_RL + i] - (x[Z_W] + self.wheels[i].arm * x[PHI_W]) - inputs[i])
    }

    /// The first time after `t` (s) at which a wheel's contact input has a corner (a slope
    /// jump of the stored trajectory: the pivot over a bridged hollow or a new flat's
    /// centre), from `s(t) = s_ref + v (t - t_ref)`; `f64::INFINITY` when neither input has
    /// corners (the raw deviation, a round wheel, the filtered trajectory), at `v <= 0`, or
    /// for a non-finite `t`. The right-hand side is continuous there but its time
    /// derivative jumps, so an integrator that ends a step on it keeps its order.
    pub fn next_input_corner(&self, t: f64) -> f64 {
        if !(self.speed > 0.0 && self.speed.is_finite()) {
            return f64::INFINITY;
        }
        let s = self.distance_rolled(t);
        let mut next = f64::INFINITY;
        for wheel in &self.wheels {
            if let Some(curve) = &wheel.contact_input {
                let corner = curve.next_corner_after(s);
                if corner.is_finite() {
                    let at = self.distance_reference_time
                        + (corner - self.distance_at_reference) / self.speed;
                    next = next.min(at);
                }
            }
        }
        next
    }

    /// What the right-hand side at time `t` reads besides `t`, the state and the constants
    /// fixed at construction, as bits: the suspension inputs at `t` (extrapolated), the
    /// distance rolled at `t`, the speed and what follows it, the static loads, the
    /// suspension reference and the weight. Equal contexts (with equal `t` and state) give
    /// bit-identical derivatives, so a derivative may be reused (DOPRI5's first stage across
    /// communication steps, [`crate::simulation::Simulation::advance_to`]).
    pub fn rhs_context(&self, t: f64) -> RhsContext {
        let [l, r] = [0, 1].map(|i| self.inputs.suspension(i, t));
        RhsContext(
            [
                l.z,
                l.v,
                l.force,
                r.z,
                r.v,
                r.force,
                self.distance_rolled(t),
                self.speed,
                self.inverse_speed,
                self.curve_acceleration,
                self.static_loads[0],
                self.static_loads[1],
                self.suspension_reference[0],
                self.suspension_reference[1],
                self.wheelset_weight,
            ]
            .map(f64::to_bits),
        )
    }

    /// `[input_L, input_R]`, what the two contacts see after rolling `s` m
    /// ([`Wheel::input`]), reusing the last result when `s` is the same (see `input_memo`).
    #[inline(always)]
    pub fn contact_inputs(&self, s: f64) -> [f64; 2] {
        let (s_memo, memo) = self.input_memo.get();
        // A NaN key (the initial one, or a NaN distance) never matches; -0 matches +0,
        // where the inputs agree.
        if s == s_memo {
            return memo;
        }
        let inputs = [self.wheels[0].input(s), self.wheels[1].input(s)];
        self.input_memo.set((s, inputs));
        inputs
    }

    /// `[eps_L, eps_R]`, the raw radial deviations after rolling `s` m
    /// ([`WheelProfile::radial_deviation`]).
    pub fn irregularities(&self, s: f64) -> [f64; 2] {
        [
            self.wheels[0].profile.radial_deviation(s),
            self.wheels[1].profile.radial_deviation(s),
        ]
    }

    /// The wheel's side of contact `i` (0 left, 1 right), written once for both forms of
    /// the contact law `L`: the wheel's kinematics from the wheelset's motion, the
    /// penetration against the rail under it, the creepages, the contact law, and the
    /// primary suspension (docs/model.md, sections 2-3). Needs of the track only the rail's
    /// motion under the wheel, so that any track model can be put under the wheelset; the
    /// rail receives `-normal`.
    #[inline(always)]
    pub fn wheel_side<L: ContactLaw>(
        &self,
        i: usize,
        wheelset: &WheelsetMotion,
        rail: RailMotion,
        input: f64,
        suspension: SuspensionInput,
    ) -> WheelSide<L::Detail> {
        let p = &self.parameters;
        let wheel = &self.wheels[i];
        // Contact (seed eq. 1 in displacements, docs/model.md section 2.1):
        // delta = z_r - z_wheel - input, z_wheel = z_w +- (d_c/2) phi_w.
        let wheel_z = wheelset.z + wheel.arm * wheelset.phi;
        let wheel_v = wheelset.v + wheel.arm * wheelset.omega;
        let (nu_x, nu_y) = wheel.creepages(input, wheelset.omega, self.inverse_speed);
        let kinematics = ContactKinematics {
            penetration: rail.z - wheel_z - input,
            input,
            creepage_longitudinal: nu_x,
            creepage_lateral: nu_y,
            wheel_z,
            wheel_v,
        };
        let (normal, lateral, detail) = L::contact(wheel, &kinematics);
        // Primary suspension on the wheelset at +-d_s: the static load, the spring and
        // damper relative to the bogie (upper end), and any external force.
        let arm = (1.0 - 2.0 * i as f64) * p.suspension_half_distance;
        let susp_z = wheelset.z + arm * wheelset.phi;
        let susp_v = wheelset.v + arm * wheelset.omega;
        WheelSide {
            normal,
            lateral,
            suspension: -self.static_loads[i]
                - p.primary_stiffness * (susp_z - suspension.z - self.suspension_reference[i])
                - p.primary_damping * (susp_v - suspension.v)
                + suspension.force,
            detail,
        }
    }

    /// The wheelset's accelerations `[z_w'', phi_w'']` from its two sides (Newton-Euler,
    /// docs/model.md section 3): suspensions at +-d_s, normal forces at +-d_c/2, lateral
    /// creep forces at the contact points a radius r below the axle, own weight, and the
    /// seed's curve coupling `(v^2/R_0) phi_w` (eq. 10-11, kept per docs/model.md).
    #[inline(always)]
    pub fn wheelset_accelerations<D>(&self, phi_w: f64, sides: &[WheelSide<D>; 2]) -> [f64; 2] {
        let [l, r] = sides;
        let [wl, wr] = &self.wheels;
        let inv = &self.inverse_inertias;
        let zw_dd = (l.suspension + r.suspension + l.normal + r.normal - self.wheelset_weight)
            * inv[Z_W]
            + self.curve_acceleration * phi_w;
        let phiw_dd = (self.parameters.suspension_half_distance * (l.suspension - r.suspension)
            + wl.arm * l.normal
            + wr.arm * r.normal
            + wl.radius * l.lateral
            + wr.radius * r.lateral)
            * inv[PHI_W];
        [zw_dd, phiw_dd]
    }

    /// The wheelset's acceleration `[z_w'', phi_w'']` per unit normal load on each wheel
    /// (column `j` for wheel `j`, 1/kg and 1/(kg m)): the linear part of
    /// [`WheelsetTrack::wheelset_accelerations`] in the normal loads.
    pub fn contact_influence(&self) -> [[f64; 2]; 2] {
        let inv = &self.inverse_inertias;
        [0, 1].map(|j| [inv[Z_W], self.wheels[j].arm * inv[PHI_W]])
    }

    /// Force of the rail pad of side `i` on the sleeper and of the ballast under that
    /// sleeper end, N (upward on the sleeper): `k_rz (z_r - z_seat) + c_rz (v_r - v_seat)`
    /// with the seat at +-d_r, `-k_sz z_end - c_sz v_end` with the end at +-d_b.
    #[inline(always)]
    fn pad_and_ballast(&self, i: usize, x: &State) -> (f64, f64) {
        let p = &self.parameters;
        let side = 1.0 - 2.0 * i as f64;
        let (z_s, phi_s, vz_s, vphi_s) = (x[Z_S], x[PHI_S], x[DOF + Z_S], x[DOF + PHI_S]);
        let seat_z = z_s + side * p.rail_seat_half_distance * phi_s;
        let seat_v = vz_s + side * p.rail_seat_half_distance * vphi_s;
        let end_z = z_s + side * p.ballast_half_distance * phi_s;
        let end_v = vz_s + side * p.ballast_half_distance * vphi_s;
        (
            p.pad_stiffness * (x[Z_RL + i] - seat_z) + p.pad_damping * (x[DOF + Z_RL + i] - seat_v),
            -p.ballast_stiffness * end_z - p.ballast_damping * end_v,
        )
    }

    /// Force of the rail pad of side `i` on the sleeper at state `x`, N (upward on the
    /// sleeper): the first part of [`Self::forces`]' `pad_on_sleeper`, without the rest
    /// of the force assembly.
    pub fn pad_on_sleeper(&self, i: usize, x: &State) -> f64 {
        self.pad_and_ballast(i, x).0
    }

    /// The track's accelerations `[z_rL'', z_rR'', z_s'', phi_s'']` under the normal
    /// contact forces (down on the rails), from the pad and ballast forces (rails: seed eq.
    /// 13-14; sleeper: eq. 18-20 as one rigid body).
    #[inline(always)]
    fn track_accelerations(&self, normal: [f64; 2], pad: [f64; 2], ballast: [f64; 2]) -> [f64; 4] {
        let p = &self.parameters;
        let inv = &self.inverse_inertias;
        [
            (-normal[0] - pad[0]) * inv[Z_RL],
            (-normal[1] - pad[1]) * inv[Z_RR],
            (pad[0] + pad[1] + ballast[0] + ballast[1]) * inv[Z_S],
            (p.rail_seat_half_distance * (pad[0] - pad[1])
                + p.ballast_half_distance * (ballast[0] - ballast[1]))
                * inv[PHI_S],
        ]
    }

    /// Forces at time `t` and state `x`, with the suspension inputs of [`WheelsetTrack::inputs`].
    #[inline]
    pub fn forces(&self, t: f64, x: &State) -> Forces {
        let suspension = [self.inputs.suspension(0, t), self.inputs.suspension(1, t)];
        self.forces_with(t, x, suspension)
    }

    /// Forces at time `t` and state `x` with the suspension inputs given: the full contact
    /// law ([`FullContact`]) in [`WheelsetTrack::wheel_side`], the raw irregularity beside
    /// the contact input.
    pub fn forces_with(&self, t: f64, x: &State, suspension: [SuspensionInput; 2]) -> Forces {
        let s = self.distance_rolled(t);
        // Shares the memo with the right-hand side: outputs at the time of its last stage.
        let inputs = self.contact_inputs(s);
        let wheelset = WheelsetMotion::of(x);
        let mut forces = Forces::default();
        for i in 0..2 {
            let rail = RailMotion {
                z: x[Z_RL + i],
                v: x[DOF + Z_RL + i],
            };
            let side = self.wheel_side::<FullContact>(i, &wheelset, rail, inputs[i], suspension[i]);
            let mut contact = side.detail;
            if self.wheels[i].contact_input.is_some() {
                contact.irregularity = self.wheels[i].profile.radial_deviation(s);
            }
            forces.contact[i] = contact;
            forces.suspension_on_wheelset[i] = side.suspension;
            (forces.pad_on_sleeper[i], forces.ballast_on_sleeper[i]) = self.pad_and_ballast(i, x);
        }
        forces
    }

    /// Accelerations from forces (Newton-Euler, `docs/model.md` section 3): the functions
    /// of the right-hand side applied to the forces.
    #[inline]
    pub fn accelerations(&self, x: &State, f: &Forces) -> [f64; DOF] {
        let sides = [0, 1].map(|i| WheelSide {
            normal: f.contact[i].normal_force,
            lateral: f.contact[i].forces.lateral,
            suspension: f.suspension_on_wheelset[i],
            detail: (),
        });
        let [zw_dd, phiw_dd] = self.wheelset_accelerations(x[PHI_W], &sides);
        let [zrl_dd, zrr_dd, zs_dd, phis_dd] = self.track_accelerations(
            [sides[0].normal, sides[1].normal],
            f.pad_on_sleeper,
            f.ballast_on_sleeper,
        );
        [zw_dd, phiw_dd, zrl_dd, zrr_dd, zs_dd, phis_dd]
    }

    /// The right-hand side dx/dt = f(t, x) with the suspension inputs of
    /// [`WheelsetTrack::inputs`] ([`WheelsetTrack::derivative_with`]). Inlined into the
    /// integrators' stages (a call costs ~30 instructions of ~350 per evaluation).
    #[inline(always)]
    pub fn derivative(&self, t: f64, x: &State) -> State {
        let suspension = [self.inputs.suspension(0, t), self.inputs.suspension(1, t)];
        self.derivative_with(t, x, suspension).0
    }

    /// The right-hand side with the suspension inputs given, and the suspension forces on
    /// the wheelset (N, upward) on the way: [`WheelsetTrack::wheel_side`] with the folded
    /// contact law ([`FoldedContact`]: N and F_y only, one square root), then the same
    /// acceleration functions as [`WheelsetTrack::accelerations`] of
    /// [`WheelsetTrack::forces`]; `tests/model_system.rs` and the unit tests check that both
    /// paths agree to rounding.
    #[inline(always)]
    pub fn derivative_with(
        &self,
        t: f64,
        x: &State,
        suspension: [SuspensionInput; 2],
    ) -> (State, [f64; 2]) {
        let s = self.distance_rolled(t);
        let inputs = self.contact_inputs(s);
        let wheelset = WheelsetMotion::of(x);
        // Both sides written out (constant indices: no bounds checks, no loop).
        let rail = |i: usize| RailMotion {
            z: x[Z_RL + i],
            v: x[DOF + Z_RL + i],
        };
        let sides = [
            self.wheel_side::<FoldedContact>(0, &wheelset, rail(0), inputs[0], suspension[0]),
            self.wheel_side::<FoldedContact>(1, &wheelset, rail(1), inputs[1], suspension[1]),
        ];
        let (pad_l, ballast_l) = self.pad_and_ballast(0, x);
        let (pad_r, ballast_r) = self.pad_and_ballast(1, x);
        let [zw_dd, phiw_dd] = self.wheelset_accelerations(wheelset.phi, &sides);
        let [zrl_dd, zrr_dd, zs_dd, phis_dd] = self.track_accelerations(
            [sides[0].normal, sides[1].normal],
            [pad_l, pad_r],
            [ballast_l, ballast_r],
        );
        let dx = State::from([
            x[DOF + Z_W],
            x[DOF + PHI_W],
            x[DOF + Z_RL],
            x[DOF + Z_RR],
            x[DOF + Z_S],
            x[DOF + PHI_S],
            zw_dd,
            phiw_dd,
            zrl_dd,
            zrr_dd,
            zs_dd,
            phis_dd,
        ]);
        (dx, [sides[0].suspension, sides[1].suspension])
    }

    /// Total mechanical energy, J: kinetic energy of all bodies plus the potential energy
    /// of every spring (Hertz: (2/5) K_H delta^(5/2)), the suspension's static preload and
    /// the wheelset's weight. Conserved when all damping is zero, there is no irregularity,
    /// no creep force and no curve term (the curve term is not conservative).
    pub fn mechanical_energy(&self, x: &State) -> f64 {
        let p = &self.parameters;
        let v = |k: usize| x[DOF + k];
        let kinetic = 0.5 * p.wheelset_mass * v(Z_W).powi(2)
            + 0.5 * p.wheelset_roll_inertia * v(PHI_W).powi(2)
            + 0.5 * p.rail_mass * (v(Z_RL).powi(2) + v(Z_RR).powi(2))
            + 0.5 * p.sleeper_mass * v(Z_S).powi(2)
            + 0.5 * p.sleeper_roll_inertia * v(PHI_S).powi(2);
        let mut potential = self.wheelset_weight * x[Z_W];
        for (i, wheel) in self.wheels.iter().enumerate() {
            let side = 1.0 - 2.0 * i as f64;
            let wheel_z = x[Z_W] + wheel.arm * x[PHI_W];
            let delta = x[Z_RL + i] - wheel_z;
            if delta > 0.0 {
                potential += 0.4 * wheel.hertz.k_h * delta * delta * delta.sqrt();
            }
            let susp_z = x[Z_W] + side * p.suspension_half_distance * x[PHI_W];
            let stretch = susp_z - self.inputs.bogie_z[i] - self.suspension_reference[i];
            potential +=
                self.static_loads[i] * susp_z + 0.5 * p.primary_stiffness * stretch * stretch;
            let seat_z = x[Z_S] + side * p.rail_seat_half_distance * x[PHI_S];
            potential += 0.5 * p.pad_stiffness * (x[Z_RL + i] - seat_z).powi(2);
            let end_z = x[Z_S] + side * p.ballast_half_distance * x[PHI_S];
            potential += 0.5 * p.ballast_stiffness * end_z * end_z;
        }
        kinetic + potential
    }
}

impl OdeSystem<STATES> for WheelsetTrack {
    #[inline(always)]
    fn rhs(&self, t: f64, x: &State) -> State {
        self.derivative(t, x)
    }
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;
    use crate::model::creep::TangentialLaw;
    use crate::model::equilibrium::static_equilibrium;

    /// A xorshift generator of uniform numbers in [-1, 1) from `seed` (reproducible draws).
    pub(crate) fn uniform(mut seed: u64) -> impl FnMut() -> f64 {
        move || {
            seed ^= seed << 13;
            seed ^= seed >> 7;
            seed ^= seed << 17;
            (seed >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0
        }
    }

    /// `fast` equals `reference` to rounding: within 1e-12 of each entry (at least 1e-3).
    pub(crate) fn assert_equal_to_rounding(fast: &[f64], reference: &[f64], context: &str) {
        for (k, (f, r)) in fast.iter().zip(reference).enumerate() {
            let scale = r.abs().max(1e-3);
            assert!(
                (f - r).abs() <= 1e-12 * scale,
                "{context}, state {k}: {f} vs {r}"
            );
        }
    }

    /// The reference path: the full force assembly, then the accelerations.
    fn reference_derivative(model: &WheelsetTrack, t: f64, x: &State) -> State {
        let f = model.forces(t, x);
        let acc = model.accelerations(x, &f);
        let mut dx = State::zeros();
        for k in 0..DOF {
            dx[k] = x[DOF + k];
            dx[DOF + k] = acc[k];
        }
        dx
    }

    /// A model with every irregularity kind (measured file, flat, polygon) on the left,
    /// a flat on the right (rounded, or new with the trajectory inputs), optional
    /// saturation, the simplified law, the contact input and the seed's roll-rate term.
    fn model(
        saturation: bool,
        law: TangentialLaw,
        input: IrregularityInput,
        roll_rate: bool,
    ) -> WheelsetTrack {
        let resources = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("resources");
        let mut p = Parameters {
            saturation,
            friction_coefficient: 0.05, // small, so that saturation is reached
            tangential_law: law,
            irregularity_input: input,
            roll_rate_creepage: roll_rate,
            ..Parameters::default()
        };
        // A coarser trajectory grid keeps the test quick; the paths share it.
        p.trajectory.nodes = 1024;
        let left = &mut p.left.irregularity;
        left.profile_file = Some("profiles/synthetic_left.csv".into());
        left.flat_depth = 3e-4;
        left.polygon_order = 7;
        left.polygon_amplitude = 2e-5;
        p.right.irregularity.flat_depth = 5e-4;
        p.right.irregularity.flat_position = 1.0;
        if input != IrregularityInput::RawDeviation {
            p.right.irregularity.flat_shape = FlatShape::Chord;
        }
        p.right.contact_angle = 0.05;
        let mut m = WheelsetTrack::new(p, Some(&resources)).expect("model builds");
        // Sets the suspension reference, as a run does.
        static_equilibrium(&mut m, 0.0).expect("equilibrium");
        m.inputs = Inputs {
            reference_time: 0.01,
            bogie_z: [1e-4, -2e-4],
            bogie_z_slope: [3e-3, 1e-3],
            bogie_v: [0.01, -0.02],
            bogie_v_slope: [0.5, -0.1],
            force_ext: [150.0, -80.0],
            force_ext_slope: [1e3, 2e3],
        };
        m
    }

    /// The fast right-hand side equals the reference assembly to rounding, for states
    /// around equilibrium with random perturbations (contact loss on some draws), at many
    /// times (so the profile, flat and polygon are all visited), with the memo both hit
    /// and missed.
    #[test]
    fn derivative_equals_forces_then_accelerations() {
        let mut uniform = uniform(0x2545_F491_4F6C_DD1D);
        let mut lost_contact = 0;
        let mut saturated = 0;
        use IrregularityInput::*;
        let (linear, simplified) = (TangentialLaw::KalkerLinear, TangentialLaw::KalkerSimplified);
        for (saturation, law, input, roll_rate) in [
            (false, linear, RawDeviation, true),
            (true, linear, RawDeviation, true),
            (false, simplified, RawDeviation, false),
            (true, simplified, Trajectory, false),
            (true, linear, Trajectory, true),
            (false, linear, FilteredTrajectory, false),
        ] {
            let m = model(saturation, law, input, roll_rate);
            let x0 = static_equilibrium(&mut m.clone(), 0.0).unwrap().state;
            for draw in 0..4000 {
                let t = 0.2 * (uniform() + 1.0);
                let mut x = x0;
                for k in 0..DOF {
                    // ~0.1 mm and ~0.05 m/s perturbations: contact loss on some draws.
                    x[k] += 1e-4 * uniform() * if k == PHI_W || k == PHI_S { 0.1 } else { 1.0 };
                    x[DOF + k] += 0.05 * uniform();
                }
                let reference = reference_derivative(&m, t, &x);
                let f = m.forces(t, &x);
                lost_contact += f.contact.iter().filter(|c| !c.in_contact()).count();
                saturated += f.contact.iter().filter(|c| c.forces.saturated).count();
                // Twice: the second call is served by the input memo.
                for _ in 0..2 {
                    let fast = m.derivative(t, &x);
                    assert_equal_to_rounding(
                        fast.as_slice(),
                        reference.as_slice(),
                        &format!("draw {draw}"),
                    );
                }
            }
        }
        assert!(lost_contact > 100, "contact loss visited: {lost_contact}");
        assert!(saturated > 100, "saturation visited: {saturated}");
    }

    /// The memo never hides a changed distance or a NaN, for either kind of input.
    #[test]
    fn input_memo_follows_the_distance() {
        for input in [
            IrregularityInput::RawDeviation,
            IrregularityInput::Trajectory,
        ] {
            let m = model(false, TangentialLaw::KalkerLinear, input, false);
            for s in [0.0, 0.013, 0.013, 1.7, 0.013, -0.0] {
                let inputs = m.contact_inputs(s);
                assert_eq!(inputs[0], m.wheels[0].input(s));
                assert_eq!(inputs[1], m.wheels[1].input(s));
                let eps = m.irregularities(s);
                assert_eq!(eps[0], m.wheels[0].profile.radial_deviation(s));
                assert_eq!(eps[1], m.wheels[1].profile.radial_deviation(s));
            }
            assert!(m.contact_inputs(f64::NAN).iter().all(|e| e.is_nan()));
            assert!(m.contact_inputs(f64::NAN).iter().all(|e| e.is_nan()));
            let x = State::zeros();
            assert!(m.derivative(f64::NAN, &x).iter().any(|v| v.is_nan()));
        }
    }
}
