//! Every quantity of the model, in SI units, with its default and source.
//!
//! "Seed" is Table 1 of Otero Yugat, Martinez Miralles and De los Santos (2009), the paper
//! this model implements; `docs/model.md` lists every default with its source and explains
//! the few places where our formulation differs from the printed equations.

use std::path::PathBuf;

use super::creep::{KalkerSource, TangentialLaw};
use super::flat::{ChordFlat, FlatShape, CHORD_RELATION_TOLERANCE};
use super::hertz::HertzContact;
use super::track::DiscreteTrackParameters;
use super::trajectory::TrajectoryOptions;
use crate::names::{ParamId, ParamNames, RustNames, Setting, Side};

/// Standard gravity, m/s^2 (ISO 80000-3).
pub const STANDARD_GRAVITY: f64 = 9.80665;

/// Direction of the curve as seen in the direction of travel.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum CurveDirection {
    /// Centre of the curve on the left: the left wheel is the inner one (the seed's case).
    #[default]
    Left,
    /// Centre of the curve on the right: the right wheel is the inner one.
    Right,
    /// Straight track: `curve_radius` is not used and the cant must be zero.
    Straight,
}

impl CurveDirection {
    /// +1 for a left-hand curve, -1 for a right-hand curve, 0 for straight track.
    pub fn sign(self) -> f64 {
        match self {
            CurveDirection::Left => 1.0,
            CurveDirection::Right => -1.0,
            CurveDirection::Straight => 0.0,
        }
    }
}

/// How the static loads F_A (left) and F_B (right) that the coach puts on the wheelset
/// through the primary suspension are obtained.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub enum StaticLoads {
    /// From the coach share `coach_mass / 4` per wheelset with the quasi-static load
    /// transfer of the curve (cant, speed, centre-of-gravity height): see
    /// [`Parameters::static_suspension_loads`].
    #[default]
    FromCoach,
    /// Given directly, N (downward on the wheelset at the left and right suspension).
    Given { left: f64, right: f64 },
}

/// How the wheelset meets the vehicle above the primary suspension (`docs/coupling.md`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum CouplingMode {
    /// The seed's setting: the coach is fixed and the static loads F_A, F_B act through the
    /// suspension, whose springs are referenced so that they carry exactly those loads at
    /// the initial equilibrium. The bogie inputs are offsets from that rest position.
    #[default]
    Standalone,
    /// Co-simulation with a vehicle model: the suspension's upper ends follow the inputs
    /// `bogie.*.z`, `bogie.*.v` (measured from the unloaded reference, where the springs are
    /// at their free length); no internal static preload (F_A = F_B = 0); the loads arrive
    /// through the spring compression `k_cz (z_b - z_susp)` the partner imposes.
    Coupled,
}

/// What the Hertz spring of each wheel is fed with (docs/model.md, section 2.1;
/// docs/wheel_trajectory.md): `delta = z_r - z_wheel - input(s)`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum IrregularityInput {
    /// The raw radial deviation `eps(s)` of the tread under the wheel centre (the seed's
    /// input): the contact point is assumed to stay under the centre.
    RawDeviation,
    /// The wheel-centre trajectory of the rigid out-of-round wheel on a straight rail (the
    /// rolling envelope, `eps_t <= eps`): the wheel bridges hollows sharper than itself and
    /// pivots over a new flat's edges. Default: Pieringer, Kropp and Nielsen (Wear 314, 2014)
    /// found a Hertz spring fed with this trajectory close to a 3-D non-Hertzian contact
    /// model, and the raw deviation in large error (docs/model.md, section 2.1).
    #[default]
    Trajectory,
    /// The trajectory averaged over a circular contact patch of radius `a` at the nominal
    /// static wheel load (the contact filter `2 J1(k a)/(k a)`, docs/wheel_trajectory.md
    /// section 5): removes roughness shorter than the contact length.
    FilteredTrajectory,
}

impl IrregularityInput {
    /// The input for an integer code (0 raw, 1 trajectory, 2 filtered); `None` otherwise.
    pub fn from_code(code: i32) -> Option<Self> {
        match code {
            0 => Some(Self::RawDeviation),
            1 => Some(Self::Trajectory),
            2 => Some(Self::FilteredTrajectory),
            _ => None,
        }
    }

    /// The integer code (0 raw, 1 trajectory, 2 filtered).
    pub fn code(self) -> i32 {
        match self {
            Self::RawDeviation => 0,
            Self::Trajectory => 1,
            Self::FilteredTrajectory => 2,
        }
    }
}

/// Irregularity of one wheel's tread: the sum of the parts given (all optional).
#[derive(Debug, Clone, PartialEq, Default)]
pub struct IrregularitySpec {
    /// Measured (or synthetic) profile file, CSV (`angle_rad,deviation_m`,
    /// `angle_deg,deviation_m` or `arc_length_m,deviation_m`). A relative path is resolved
    /// against the FMU's `resources/` directory (or the crate's `resources/` in-process).
    /// `None`: no measured part. Default: none (the FMU's default scenario sets the
    /// shipped synthetic profiles).
    pub profile_file: Option<PathBuf>,
    /// Depth of the wheel flat, m. Rounded flat: 0 = no flat. Chord flat: 0 = derived
    /// from the length (both 0: no flat). Default 0.
    pub flat_depth: f64,
    /// Length of the flat along the tread, m. Rounded flat: 0 = `sqrt(16 r d)`, the length
    /// of a flat worn round after forming (docs/parameters.md). Chord flat: the chord's
    /// length, 0 = derived from the depth by `(l/2)^2 = 2 r d - d^2`. Default 0.
    pub flat_length: f64,
    /// Geometry of the flat: rounded (haversine, default) or new and sharp-edged (a chord of
    /// the wheel circle, [`super::flat::ChordFlat`]).
    pub flat_shape: FlatShape,
    /// Angle of the flat's centre on the wheel, rad, measured from the contact point at
    /// the start (s = 0). Default 0.
    pub flat_position: f64,
    /// Order (number of lobes) of a polygonal out-of-roundness. 0 = none. Default 0.
    pub polygon_order: u32,
    /// Radial amplitude of the polygon, m. Default 0.
    pub polygon_amplitude: f64,
    /// Phase of the polygon, rad: `eps = A cos(n theta - phase)`. Default 0.
    pub polygon_phase: f64,
}

/// Geometry and irregularity of one wheel and the rail under it.
#[derive(Debug, Clone, PartialEq)]
pub struct WheelParameters {
    /// Nominal rolling radius r, m. Default 0.43 m (840 mm metro wheel; Shock and Vibration
    /// 2019, article 2015465, Table 1). Sets the Hertz curvature along the rail, the
    /// circumference over which the irregularity repeats, and the creepages (seed eq. 15).
    pub rolling_radius: f64,
    /// Transverse radius of the wheel tread, m. Default `f64::INFINITY` (new conical tread).
    pub transverse_radius: f64,
    /// Transverse (crown) radius of the rail head, m. Default 0.30 m (UIC 54 / UIC 60 crown
    /// radius). Smaller: a narrower, stiffer contact.
    pub rail_crown_radius: f64,
    /// Contact angle, rad. Default 0 (contact on the tread). Gives the spin creepage
    /// `sin(angle)/r` (positive on the left wheel, negative on the right).
    pub contact_angle: f64,
    /// Override of the Hertz constants (K_H in N/m^1.5, a_1, b_1 in m/N^(1/3)). Default
    /// `None`: computed from the radii, E and nu by Hertz theory.
    pub hertz_override: Option<HertzContact>,
    /// The tread's irregularity (the excitation, seed fig. 4).
    pub irregularity: IrregularitySpec,
}

impl Default for WheelParameters {
    fn default() -> Self {
        Self {
            rolling_radius: 0.43,
            transverse_radius: f64::INFINITY,
            rail_crown_radius: 0.30,
            contact_angle: 0.0,
            hertz_override: None,
            irregularity: IrregularitySpec::default(),
        }
    }
}

/// Which track carries the wheelset (docs/model.md, section 1; docs/track.md).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum TrackModelKind {
    /// The seed's lumped track: one rail mass per side on one pad, one sleeper on the
    /// ballast (code 0).
    #[default]
    Lumped,
    /// Each rail a Timoshenko beam on discrete supports, a ring of sleepers (code 1,
    /// docs/track.md).
    Discrete,
}

impl TrackModelKind {
    /// The track for an integer code (0 lumped, 1 discrete); `None` otherwise.
    pub fn from_code(code: i32) -> Option<Self> {
        match code {
            0 => Some(Self::Lumped),
            1 => Some(Self::Discrete),
            _ => None,
        }
    }

    /// The integer code (0 lumped, 1 discrete).
    pub fn code(self) -> i32 {
        match self {
            Self::Lumped => 0,
            Self::Discrete => 1,
        }
    }
}

/// Every parameter of the wheelset-track model. `Default` is the seed's Table 1 completed
/// with the values of docs/parameters.md.
#[derive(Debug, Clone, PartialEq)]
pub struct Parameters {
    /// Young's modulus E of wheel and rail steel, Pa. Default 210 GPa (seed Table 1).
    pub young_modulus: f64,
    /// Shear modulus G of wheel and rail steel, Pa. Default 79.3 GPa (seed Table 1). With E
    /// it fixes Poisson's ratio nu = E/(2G) - 1 = 0.324; G scales all creep forces.
    pub shear_modulus: f64,
    /// Coach mass M_c, kg. Default 48 000 kg (seed Table 1). One wheelset carries a quarter.
    pub coach_mass: f64,
    /// Height of the coach's centre of gravity above the rail, m. Default 1.5 m (typical;
    /// docs/parameters.md). Sets the quasi-static load transfer in a curve.
    pub coach_cg_height: f64,
    /// How F_A and F_B are obtained. Default: from the coach.
    pub static_loads: StaticLoads,
    /// Wheelset mass, kg. Default 1200 kg: the seed's M_w = 600 kg is carried by each wheel
    /// equation (eq. 10, 11), i.e. it is the mass per wheel (docs/model.md, section 7).
    pub wheelset_mass: f64,
    /// Wheelset roll inertia I_wx about the longitudinal axis, kg m^2. Default 915 (seed).
    pub wheelset_roll_inertia: f64,
    /// Forward speed v, m/s. Default 50 km/h = 13.89 m/s (docs/parameters.md). Tunable.
    pub speed: f64,
    /// Half distance a_0 between the nominal rolling circles, m. Default 0.75 m (seed). Used
    /// for the cant angle: sin(theta) = cant / (2 a_0).
    pub rolling_circle_half_distance: f64,
    /// Half distance d_s between the primary suspensions, m. Default 1.21 m (seed).
    pub suspension_half_distance: f64,
    /// Distance d_c between the two contact points, m. Default 1.51 m (seed). The contacts
    /// act at +-d_c/2 from the wheelset centre.
    pub contact_distance: f64,
    /// Half distance d_b between the ballast supports of the sleeper, m. Default 0.50 m (seed).
    pub ballast_half_distance: f64,
    /// Half distance d_r between the rail seats on the sleeper, m. Default 0.76 m (seed).
    pub rail_seat_half_distance: f64,
    /// Sleeper height b_s, m. Default 0.14 m (seed Table 1, fig. 3). Documented only: no
    /// equation of the seed uses it (the sleeper's roll is about its own centre).
    pub sleeper_height: f64,
    /// Primary suspension stiffness k_cz per wheel, N/m. Default 1.173e6 (Shock and
    /// Vibration 2019, article 2015465, Table 1).
    pub primary_stiffness: f64,
    /// Primary suspension damping c_cz per wheel, N s/m. Default 1.96e4 (same source).
    pub primary_damping: f64,
    /// Effective mass M_r of each rail, kg. Default 70 kg (beam on elastic foundation,
    /// m_eff = 3 m / (2 beta) for UIC 60 on the pads and ballast below; docs/parameters.md).
    pub rail_mass: f64,
    /// Rail pad stiffness k_rz, N/m. Default 6.5e7 (Zhai, Wang, Lin, JSV 270 (2004)).
    pub pad_stiffness: f64,
    /// Rail pad damping c_rz, N s/m. Default 7.5e4 (same source).
    pub pad_damping: f64,
    /// Sleeper mass (whole sleeper), kg. Default 251 kg (Zhai et al. 2004: 125.5 kg per half).
    pub sleeper_mass: f64,
    /// Sleeper roll inertia I_sx, kg m^2. Default 141 (rigid bar of 2.6 m and 251 kg).
    pub sleeper_roll_inertia: f64,
    /// Ballast stiffness k_sz under each sleeper end, N/m. Default 1.3775e8 (Zhai et al. 2004).
    pub ballast_stiffness: f64,
    /// Ballast damping c_sz under each sleeper end, N s/m. Default 5.88e4 (Zhai et al. 2004).
    pub ballast_damping: f64,
    /// Curve radius R_0, m. Default 300 m (seed Table 1). Not used on straight track.
    pub curve_radius: f64,
    /// Direction of the curve. Default left-hand (seed: "a curved track oriented to the left").
    pub curve_direction: CurveDirection,
    /// Cant (superelevation of the outer rail), m. Default 0.12 m (docs/parameters.md; balance
    /// speed 55 km/h at R_0 = 300 m).
    pub cant: f64,
    /// Gravitational acceleration g, m/s^2. Default 9.80665.
    pub gravity: f64,
    /// Left wheel (inner in the default left-hand curve).
    pub left: WheelParameters,
    /// Right wheel.
    pub right: WheelParameters,
    /// Tangential contact law. Default Kalker's linear theory (seed eq. 3-4, 16-17).
    pub tangential_law: TangentialLaw,
    /// Source of Kalker's coefficients C11, C22, C23. Default the seed's fits (eq. 5-7).
    pub kalker_source: KalkerSource,
    /// Whether creep forces saturate at mu N (Shen-Hedrick-Elkins). Default true: the
    /// tangential force cannot exceed the friction limit (the seed's unsaturated linear
    /// theory, `false`, lets it reach 0.68 N over a 0.3 mm flat at 80 km/h; docs/model.md,
    /// section 2.3).
    pub saturation: bool,
    /// Friction coefficient mu for the saturation, dimensionless. Default 0.3: dry rail
    /// (docs/parameters.md, section 1).
    pub friction_coefficient: f64,
    /// Whether the longitudinal creepage carries the seed's roll-rate term
    /// `-+ (d_c/2) phi_w' / v` (seed eq. 15). Default false: rolling about the track axis
    /// moves the contact point laterally and vertically, not forward (docs/model.md,
    /// section 2.2).
    pub roll_rate_creepage: bool,
    /// What the contact is fed with: raw deviation, wheel-centre trajectory (default) or
    /// filtered trajectory.
    pub irregularity_input: IrregularityInput,
    /// Grid of the stored trajectory (nodes per revolution, search oversampling). Default
    /// 4096 x 4 (docs/wheel_trajectory.md, section 4).
    pub trajectory: TrajectoryOptions,
    /// Standalone (the seed's fixed coach, default) or coupled to a vehicle model through
    /// the primary suspension (`docs/coupling.md`).
    pub coupling_mode: CouplingMode,
    /// The track under the wheelset. Default the lumped track (the seed's).
    pub track_model: TrackModelKind,
    /// The discretely supported track's own data (rail, ring, observation point,
    /// discretisation), used with [`TrackModelKind::Discrete`]. Its per-support values
    /// (pads, sleepers, ballast, d_r, d_b) are replaced by this struct's lumped ones in
    /// [`Parameters::discrete_track_parameters`], so that both tracks share them.
    pub discrete_track: DiscreteTrackParameters,
}

impl Default for Parameters {
    fn default() -> Self {
        Self {
            young_modulus: 210e9,
            shear_modulus: 79.3e9,
            coach_mass: 48_000.0,
            coach_cg_height: 1.5,
            static_loads: StaticLoads::FromCoach,
            wheelset_mass: 1200.0,
            wheelset_roll_inertia: 915.0,
            speed: 50.0 / 3.6,
            rolling_circle_half_distance: 0.75,
            suspension_half_distance: 1.21,
            contact_distance: 1.51,
            ballast_half_distance: 0.50,
            rail_seat_half_distance: 0.76,
            sleeper_height: 0.14,
            primary_stiffness: 1.173e6,
            primary_damping: 1.96e4,
            rail_mass: 70.0,
            pad_stiffness: 6.5e7,
            pad_damping: 7.5e4,
            sleeper_mass: 251.0,
            sleeper_roll_inertia: 141.0,
            ballast_stiffness: 1.3775e8,
            ballast_damping: 5.88e4,
            curve_radius: 300.0,
            curve_direction: CurveDirection::Left,
            cant: 0.12,
            gravity: STANDARD_GRAVITY,
            left: WheelParameters::default(),
            right: WheelParameters::default(),
            tangential_law: TangentialLaw::KalkerLinear,
            kalker_source: KalkerSource::SeedFit,
            saturation: true,
            friction_coefficient: 0.3,
            roll_rate_creepage: false,
            irregularity_input: IrregularityInput::Trajectory,
            trajectory: TrajectoryOptions::default(),
            coupling_mode: CouplingMode::Standalone,
            track_model: TrackModelKind::Lumped,
            discrete_track: DiscreteTrackParameters::default(),
        }
    }
}

impl Parameters {
    /// The defaults with the seed's contact formulation: the raw radial deviation into the
    /// Hertz spring, the roll-rate term in the longitudinal creepage and unsaturated creep
    /// forces (seed eq. 1, 15-17). Every other value as in [`Parameters::default`].
    pub fn seed() -> Self {
        Self::default().with_seed_contact()
    }

    /// These parameters with the seed's contact formulation (see [`Parameters::seed`]).
    pub fn with_seed_contact(mut self) -> Self {
        self.irregularity_input = IrregularityInput::RawDeviation;
        self.roll_rate_creepage = true;
        self.saturation = false;
        self
    }
}

/// What a parameter's value must satisfy: the requirement a [`ParameterError`] states.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Requirement {
    /// Finite and > 0.
    Positive,
    /// Finite and >= 0.
    NonNegative,
    /// Finite.
    Finite,
    /// At least 1 (a count).
    AtLeastOne,
    /// > 0, infinite meaning flat (a radius of curvature).
    PositiveOrFlat,
    /// Finite, within +-1.2 rad (a contact angle).
    ContactAngle,
    /// Finite, in [0, 0.01] m (a flat's depth).
    FlatDepth,
    /// Finite, >= 0 and shorter than half the circumference (a flat's length).
    FlatLength,
    /// A chord flat's length below the wheel's diameter.
    ChordShorterThanDiameter,
    /// A chord flat's depth and length, both given, satisfy the chord relation; the
    /// depth is that of this wheel.
    ChordRelation(Side),
    /// The chord of the given length is at most 0.01 m deep.
    ChordDepthLimit,
    /// Finite with |A| <= 0.01 m (a polygon's amplitude).
    PolygonAmplitude,
    /// Finite and >= 10 m (a curve radius).
    CurveRadius,
    /// Poisson's ratio E/(2G) - 1 in [0, 0.5).
    PoissonRatio,
    /// |cant| below the rolling circles' half distance a0.
    CantVsGauge,
    /// 0 on straight track.
    ZeroOnStraightTrack,
    /// Finite and > 0 for the rest state of a coupled run (the primary stiffness).
    PositiveWhenCoupled,
    /// Not 0 together with the other DOPRI5 tolerance.
    NotBothTolerancesZero,
}

impl Requirement {
    /// The requirement in words, other parameters named by `names`.
    pub fn describe(self, names: &dyn ParamNames) -> String {
        use Requirement::*;
        match self {
            Positive => "must be finite and > 0".into(),
            NonNegative => "must be finite and >= 0".into(),
            Finite => "must be finite".into(),
            AtLeastOne => "must be >= 1".into(),
            PositiveOrFlat => "must be > 0 (infinite = flat)".into(),
            ContactAngle => "must be finite and within +-1.2 rad".into(),
            FlatDepth => "must be finite, >= 0 and <= 0.01 m".into(),
            FlatLength => "must be finite, >= 0 and (cross-constraint flat length) shorter \
                           than half the circumference, pi x wheel radius"
                .into(),
            ChordShorterThanDiameter => "(cross-constraint chord flat) a chord must be \
                                         shorter than the wheel's diameter, 2 x wheel radius"
                .into(),
            ChordRelation(side) => format!(
                "(cross-constraint chord flat) with {} given too, depth and length must \
                 satisfy the chord relation (l/2)^2 = 2 r d - d^2 to 1e-6; give one of them \
                 and 0 for the other",
                names.name(ParamId::FlatDepth(side))
            ),
            ChordDepthLimit => "(cross-constraint chord flat) the chord of this length is \
                                deeper than 0.01 m, the largest flat depth"
                .into(),
            PolygonAmplitude => "must be finite and |A| <= 0.01 m".into(),
            CurveRadius => "must be finite and >= 10 m".into(),
            PoissonRatio => format!(
                "cross-constraint Poisson's ratio: E/(2G) - 1 with {} must lie in [0, 0.5), \
                 i.e. E/3 < G <= E/2",
                names.name(ParamId::YoungModulus)
            ),
            CantVsGauge => format!(
                "cross-constraint cant vs gauge: must be finite and |{}| < {} (cant angle \
                 asin(cant / 2 a0) below 30 degrees)",
                names.name(ParamId::Cant),
                names.name(ParamId::RollingCircleHalfDistance)
            ),
            ZeroOnStraightTrack => format!(
                "must be 0 on straight track ({})",
                names.setting(Setting::CurveDirection(CurveDirection::Straight))
            ),
            PositiveWhenCoupled => {
                "must be finite and > 0 for the rest state of a coupled run".into()
            }
            NotBothTolerancesZero => format!(
                "must not be 0 together with {}",
                names.name(ParamId::AbsoluteTolerance)
            ),
        }
    }
}

/// A parameter with a non-physical value: which one, its value and what is required.
/// `Display` names the parameter by its Rust field path; [`ParameterError::describe`]
/// with other names.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ParameterError {
    pub param: ParamId,
    pub value: f64,
    pub requirement: Requirement,
}

impl ParameterError {
    /// The message with parameters spelled by `names`.
    pub fn describe(&self, names: &dyn ParamNames) -> String {
        format!(
            "parameter {} = {}: {}",
            names.name(self.param),
            self.value,
            self.requirement.describe(names)
        )
    }
}

impl std::fmt::Display for ParameterError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.describe(&RustNames))
    }
}

impl std::error::Error for ParameterError {}

pub(crate) fn require(
    param: ParamId,
    value: f64,
    ok: bool,
    requirement: Requirement,
) -> Result<(), ParameterError> {
    if value.is_nan() || !ok {
        Err(ParameterError {
            param,
            value,
            requirement,
        })
    } else {
        Ok(())
    }
}

pub(crate) fn positive(param: ParamId, value: f64) -> Result<(), ParameterError> {
    require(
        param,
        value,
        value.is_finite() && value > 0.0,
        Requirement::Positive,
    )
}

pub(crate) fn non_negative(param: ParamId, value: f64) -> Result<(), ParameterError> {
    require(
        param,
        value,
        value.is_finite() && value >= 0.0,
        Requirement::NonNegative,
    )
}

impl WheelParameters {
    fn validate(&self, side: Side) -> Result<(), ParameterError> {
        use ParamId::*;
        positive(WheelRadius(side), self.rolling_radius)?;
        require(
            TransverseRadius(side),
            self.transverse_radius,
            self.transverse_radius > 0.0,
            Requirement::PositiveOrFlat,
        )?;
        require(
            RailCrownRadius(side),
            self.rail_crown_radius,
            self.rail_crown_radius > 0.0,
            Requirement::PositiveOrFlat,
        )?;
        require(
            ContactAngle(side),
            self.contact_angle,
            self.contact_angle.abs() <= 1.2,
            Requirement::ContactAngle,
        )?;
        if let Some(h) = self.hertz_override {
            positive(HertzKH(side), h.k_h)?;
            positive(HertzA1(side), h.a1)?;
            positive(HertzB1(side), h.b1)?;
        }
        let irr = &self.irregularity;
        require(
            FlatDepth(side),
            irr.flat_depth,
            irr.flat_depth.is_finite() && (0.0..=0.01).contains(&irr.flat_depth),
            Requirement::FlatDepth,
        )?;
        require(
            FlatLength(side),
            irr.flat_length,
            irr.flat_length.is_finite()
                && irr.flat_length >= 0.0
                && irr.flat_length < std::f64::consts::PI * self.rolling_radius,
            Requirement::FlatLength,
        )?;
        if irr.flat_shape == FlatShape::Chord {
            let (r, d, l) = (self.rolling_radius, irr.flat_depth, irr.flat_length);
            require(
                FlatLength(side),
                l,
                l < 2.0 * r,
                Requirement::ChordShorterThanDiameter,
            )?;
            if d > 0.0 && l > 0.0 {
                let expected = ChordFlat::length_for_depth(r, d);
                require(
                    FlatLength(side),
                    l,
                    (l - expected).abs() <= CHORD_RELATION_TOLERANCE * expected,
                    Requirement::ChordRelation(side),
                )?;
            }
            if d == 0.0 && l > 0.0 {
                require(
                    FlatLength(side),
                    l,
                    ChordFlat::depth_for_length(r, l) <= 0.01,
                    Requirement::ChordDepthLimit,
                )?;
            }
        }
        require(
            FlatPosition(side),
            irr.flat_position,
            irr.flat_position.is_finite(),
            Requirement::Finite,
        )?;
        require(
            PolygonAmplitude(side),
            irr.polygon_amplitude,
            irr.polygon_amplitude.is_finite() && irr.polygon_amplitude.abs() <= 0.01,
            Requirement::PolygonAmplitude,
        )?;
        require(
            PolygonPhase(side),
            irr.polygon_phase,
            irr.polygon_phase.is_finite(),
            Requirement::Finite,
        )?;
        Ok(())
    }
}

impl Parameters {
    /// Checks every value for physical sense; the error names the first offending
    /// parameter.
    pub fn validate(&self) -> Result<(), ParameterError> {
        use ParamId::*;
        positive(YoungModulus, self.young_modulus)?;
        positive(ShearModulus, self.shear_modulus)?;
        let nu = self.poisson_ratio();
        require(
            ShearModulus,
            self.shear_modulus,
            (0.0..0.5).contains(&nu),
            Requirement::PoissonRatio,
        )?;
        non_negative(CoachMass, self.coach_mass)?;
        non_negative(CoachCgHeight, self.coach_cg_height)?;
        if let StaticLoads::Given { left, right } = self.static_loads {
            for (side, load) in [(Side::Left, left), (Side::Right, right)] {
                require(
                    StaticLoad(side),
                    load,
                    load.is_finite(),
                    Requirement::Finite,
                )?;
            }
        }
        positive(WheelsetMass, self.wheelset_mass)?;
        positive(WheelsetRollInertia, self.wheelset_roll_inertia)?;
        positive(Speed, self.speed)?;
        positive(RollingCircleHalfDistance, self.rolling_circle_half_distance)?;
        positive(SuspensionHalfDistance, self.suspension_half_distance)?;
        positive(ContactDistance, self.contact_distance)?;
        positive(BallastHalfDistance, self.ballast_half_distance)?;
        positive(RailSeatHalfDistance, self.rail_seat_half_distance)?;
        positive(SleeperHeight, self.sleeper_height)?;
        non_negative(PrimaryStiffness, self.primary_stiffness)?;
        non_negative(PrimaryDamping, self.primary_damping)?;
        positive(RailMass, self.rail_mass)?;
        positive(PadStiffness, self.pad_stiffness)?;
        non_negative(PadDamping, self.pad_damping)?;
        positive(SleeperMass, self.sleeper_mass)?;
        positive(SleeperRollInertia, self.sleeper_roll_inertia)?;
        positive(BallastStiffness, self.ballast_stiffness)?;
        non_negative(BallastDamping, self.ballast_damping)?;
        require(
            CurveRadius,
            self.curve_radius,
            self.curve_radius.is_finite() && self.curve_radius >= 10.0,
            Requirement::CurveRadius,
        )?;
        require(
            Cant,
            self.cant,
            self.cant.is_finite() && self.cant.abs() < self.rolling_circle_half_distance,
            Requirement::CantVsGauge,
        )?;
        if self.curve_direction == self::CurveDirection::Straight && self.cant != 0.0 {
            return Err(ParameterError {
                param: Cant,
                value: self.cant,
                requirement: Requirement::ZeroOnStraightTrack,
            });
        }
        positive(Gravity, self.gravity)?;
        positive(FrictionCoefficient, self.friction_coefficient)?;
        self.left.validate(Side::Left)?;
        self.right.validate(Side::Right)?;
        Ok(())
    }

    /// Poisson's ratio nu = E/(2G) - 1 (isotropic steel), dimensionless.
    pub fn poisson_ratio(&self) -> f64 {
        self.young_modulus / (2.0 * self.shear_modulus) - 1.0
    }

    /// Cant angle theta of the track plane, rad: sin(theta) = cant / (2 a_0).
    pub fn cant_angle(&self) -> f64 {
        (self.cant / (2.0 * self.rolling_circle_half_distance)).asin()
    }

    /// Centripetal acceleration v^2 / R_0 in the horizontal plane, m/s^2, signed by the
    /// curve direction (positive towards the left, i.e. for a left-hand curve). 0 on
    /// straight track.
    pub fn signed_centripetal_acceleration(&self) -> f64 {
        self.curve_direction.sign() * self.speed * self.speed / self.curve_radius
    }

    /// Specific force normal to the (canted) track plane, m/s^2:
    /// g cos(theta) + (v^2/R_0) sin(theta). Multiplies every mass's quasi-static load.
    pub fn track_normal_specific_force(&self) -> f64 {
        let theta = self.cant_angle();
        let a_c = self.signed_centripetal_acceleration().abs();
        self.gravity * theta.cos() + a_c * theta.sin()
    }

    /// Uncompensated lateral specific force in the track plane, m/s^2, towards the outer
    /// rail: (v^2/R_0) cos(theta) - g sin(theta). Negative below the balance speed.
    pub fn uncompensated_lateral_acceleration(&self) -> f64 {
        let theta = self.cant_angle();
        let a_c = self.signed_centripetal_acceleration().abs();
        a_c * theta.cos() - self.gravity * theta.sin()
    }

    /// The static loads (F_A left, F_B right), N, that the coach puts on the wheelset through
    /// the primary suspension (downward, positive).
    ///
    /// From the coach: a wheelset carries m = M_c / 4. Normal to the track plane the share is
    /// m (g cos(theta) + a_c sin(theta)); the uncompensated lateral force m a_lat at the
    /// centre-of-gravity height h_cg tilts it about the rail plane. Taken by the suspension
    /// at +-d_s, the moment balance gives F_outer - F_inner = m a_lat h_cg / d_s, so that the
    /// contact loads (arm d_c/2) differ by m a_lat h_cg / (d_c/2): the quasi-static
    /// overturning balance at rail level.
    ///
    /// In [`CouplingMode::Coupled`] there is no internal preload: (0, 0). The equivalent of
    /// F_A, F_B is then the partner's static suspension force, `k_cz (z_b - z_susp)` at the
    /// coupled equilibrium.
    pub fn static_suspension_loads(&self) -> (f64, f64) {
        if self.coupling_mode == CouplingMode::Coupled {
            return (0.0, 0.0);
        }
        self.standalone_suspension_loads()
    }

    /// The nominal static contact loads `[N_L, N_R]`, N, from the standalone static loads
    /// (also in [`CouplingMode::Coupled`], where the partner's load is not known before the
    /// run) by the wheelset's force and moment balance without the curve and creep terms
    /// (docs/model.md, section 4): `N_L + N_R = F_A + F_B + W`,
    /// `(d_c/2)(N_L - N_R) = d_s (F_A - F_B)`. A wheel the balance would unload gets half
    /// the total. Sets the contact-patch filter's radius ([`IrregularityInput`]).
    pub fn nominal_contact_loads(&self) -> [f64; 2] {
        let (fa, fb) = self.standalone_suspension_loads();
        let total = fa + fb + self.wheelset_weight();
        let difference = self.suspension_half_distance / (0.5 * self.contact_distance) * (fa - fb);
        [0.5 * (total + difference), 0.5 * (total - difference)].map(|n| {
            if n > 0.0 {
                n
            } else {
                (0.5 * total.abs()).max(1.0)
            }
        })
    }

    /// [`Parameters::static_suspension_loads`] as in [`CouplingMode::Standalone`].
    fn standalone_suspension_loads(&self) -> (f64, f64) {
        match self.static_loads {
            StaticLoads::Given { left, right } => (left, right),
            StaticLoads::FromCoach => {
                let m = self.coach_mass / 4.0;
                let total = m * self.track_normal_specific_force();
                let outer_minus_inner =
                    m * self.uncompensated_lateral_acceleration() * self.coach_cg_height
                        / self.suspension_half_distance;
                // Left-hand curve: the left wheel is inner.
                let left_minus_right = match self.curve_direction {
                    CurveDirection::Left => -outer_minus_inner,
                    CurveDirection::Right => outer_minus_inner,
                    CurveDirection::Straight => 0.0,
                };
                (
                    0.5 * (total + left_minus_right),
                    0.5 * (total - left_minus_right),
                )
            }
        }
    }

    /// Wheelset's own load normal to the track, N.
    pub fn wheelset_weight(&self) -> f64 {
        self.wheelset_mass * self.track_normal_specific_force()
    }
}

impl Parameters {
    /// Wheel `i` (0 left, 1 right).
    pub fn wheel(&self, i: usize) -> &WheelParameters {
        if i == 0 {
            &self.left
        } else {
            &self.right
        }
    }

    /// Wheel `i` (0 left, 1 right), mutable.
    pub fn wheel_mut(&mut self, i: usize) -> &mut WheelParameters {
        if i == 0 {
            &mut self.left
        } else {
            &mut self.right
        }
    }
}

impl Parameters {
    /// The discrete track's parameters with the per-support values (pads, sleepers,
    /// ballast, rail seat and ballast half distances) of these parameters: the two tracks
    /// differ only in how the rail is modelled.
    pub fn discrete_track_parameters(&self) -> DiscreteTrackParameters {
        DiscreteTrackParameters {
            pad_stiffness: self.pad_stiffness,
            pad_damping: self.pad_damping,
            sleeper_mass: self.sleeper_mass,
            sleeper_roll_inertia: self.sleeper_roll_inertia,
            rail_seat_half_distance: self.rail_seat_half_distance,
            ballast_half_distance: self.ballast_half_distance,
            ballast_stiffness: self.ballast_stiffness,
            ballast_damping: self.ballast_damping,
            ..self.discrete_track.clone()
        }
    }
}
