//! WheelRail's variable table: one declaration per variable (see
//! [`fmi2_export::table`]). Add a variable by adding one declaration below (any place:
//! rows are sorted by value reference); a per-wheel variable goes into `wheel_rows!` or
//! `wheel_outputs!`, with `$i` the wheel (0 left, 1 right) and `$side` its name.
//!
//! Accessor helpers: `config!(path)` is the getter and setter of a fixed parameter at
//! `config.<path>` (the setter invalidates what was built from the configuration);
//! `output!(path)` the getter and rate of an [`Outputs`] field;
//! `input!(value, slope)` the getter, setter and input-rate setter of an input.

use fmi2_export::slave::{DefaultExperiment, ModelInfo, Rows, Table};
use wheelrail::model::creep::{KalkerSource, TangentialLaw};
use wheelrail::model::flat::FlatShape;
use wheelrail::model::params::{CouplingMode, CurveDirection, IrregularityInput, StaticLoads};
use wheelrail::simulation::IntegratorKind;

use wheelrail::names::{ParamId, Side};

use super::errors::ModelParam;
use super::{vr, WheelRailSlave, DEFAULT_PROFILE_FILES};

/// WheelRail's table (rows in static storage: nothing stays behind when an importer
/// `dlclose`s the library, docs/reliability.md, memory row).
pub static TABLE: Table<WheelRailSlave> = Table::new(HEADER, declare);

const HEADER: ModelInfo = ModelInfo {
    model_name: "WheelRail",
    model_identifier: "WheelRail",
    description: "Vertical/roll dynamics of one wheelset on a curved ballasted track with Hertz normal contact and Kalker creep forces (Otero Yugat et al. 2009, corrected)",
    author: "WheelRail team",
    version: env!("CARGO_PKG_VERSION"),
    generation_tool: concat!("wheelrail ", env!("CARGO_PKG_VERSION"), " (Rust)"),
    variables: &[],
    units: crate::units::UNITS,
    log_categories: &[
        ("logContact", "Loss and recovery of wheel-rail contact"),
        ("logParameters", "Parameter validation and the derived quantities at initialization"),
        ("logSolver", "Integrator statistics per step"),
    ],
    default_experiment: DefaultExperiment {
        start_time: 0.0,
        // Two and a half wheel revolutions at 50 km/h (2 pi 0.43 m / 13.89 m/s = 0.195 s).
        stop_time: 0.5,
        tolerance: 1e-6,
        step_size: 1e-4,
    },
    max_output_derivative_order: 1,
    can_interpolate_inputs: true,
    provides_directional_derivative: true,
};

macro_rules! config {
    ($($path:tt)+) => {
        (
            |s: &WheelRailSlave| s.config.$($path)+,
            |s: &mut WheelRailSlave, v| s.set_fixed(|c| c.$($path)+ = v),
        )
    };
}

macro_rules! output {
    ($($path:tt)+) => {
        (
            |s: &WheelRailSlave| s.out().$($path)+,
            |s: &WheelRailSlave| s.rates().$($path)+,
        )
    };
}

macro_rules! input {
    ($($path:tt)+) => {
        (
            |s: &WheelRailSlave| s.inputs.$($path)+,
            |s: &mut WheelRailSlave, v| s.set_input(|i| i.$($path)+ = v),
        )
    };
}

/// The row of state `x[$k]` (`state.<name>`, a continuous local computed at initialization)
/// and of its derivative (`der(state.<name>)`).
macro_rules! state_rows {
    ($t:ident, $k:literal, $name:literal, $what:literal, $unit:literal, $rate_unit:literal) => {
        $t.real(
            super::FIRST_STATE + $k,
            concat!("state.", $name),
            concat!(
                $what,
                ": the continuous state x[",
                stringify!($k),
                "] (Model Exchange, docs/model_exchange.md)."
            ),
        )
        .unit($unit)
        .source("docs/model.md, section 1")
        .get(|s| s.state_value($k));
        $t.real(
            super::FIRST_DERIVATIVE + $k,
            concat!("der(state.", $name, ")"),
            concat!(
                "Time derivative of state.",
                $name,
                " (docs/model.md, section 3)."
            ),
        )
        .unit($rate_unit)
        .derivative_of(super::FIRST_STATE + $k)
        .source("docs/model.md, section 3")
        .get(|s| s.state_derivative($k));
    };
}

macro_rules! wheel_rows {
    ($t:ident, $i:literal, $w:ident, $side:literal, $base:literal) => {
        $t.real($base, concat!("wheel.", $side, ".radius"),
            "Nominal rolling radius r of the wheel (seed: r). Sets Hertz curvature, circumference and creepages.")
            .parameter().model_param(ParamId::WheelRadius(Side::BOTH[$i])).unit("m").range(0.1, 2.0)
            .source("Shock and Vibration 2019, art. 2015465, Table 1 (840 mm metro wheel)")
            .access(config!(parameters.$w.rolling_radius));
        $t.real($base + 1, concat!("wheel.", $side, ".transverse_radius"),
            "Transverse radius of the wheel tread; 0 = infinite (conical tread).")
            .parameter().model_param(ParamId::TransverseRadius(Side::BOTH[$i])).unit("m").range(0.0, 1e6)
            .source("new conical tread (docs/parameters.md, section 1)")
            .get(|s| { let r = s.config.parameters.$w.transverse_radius; if r.is_finite() { r } else { 0.0 } })
            .set(|s, v| s.set_fixed(|c| c.parameters.$w.transverse_radius = if v == 0.0 { f64::INFINITY } else { v }));
        $t.real($base + 2, concat!("wheel.", $side, ".rail_crown_radius"),
            "Transverse (crown) radius of the rail head under this wheel.")
            .parameter().model_param(ParamId::RailCrownRadius(Side::BOTH[$i])).unit("m").range(0.01, 1e6)
            .source("EN 13674-1, 60E1 (UIC 60) and 54E1 rail heads: crown radius R300")
            .access(config!(parameters.$w.rail_crown_radius));
        $t.real($base + 3, concat!("wheel.", $side, ".contact_angle"),
            "Contact angle; gives the spin creepage sin(angle)/r. A large angle's spin creep moment can lift a wheel off (lift-off constraint, docs/parameters.md section 4).")
            .parameter().model_param(ParamId::ContactAngle(Side::BOTH[$i])).unit("rad").range(-1.2, 1.2).source("default 0 (tread contact)")
            .access(config!(parameters.$w.contact_angle));
        $t.real($base + 4, concat!("wheel.", $side, ".hertz.K_H"),
            "Override of the Hertz constant K_H (seed eq. 1); 0 = computed from the radii, E and nu. Used only when hertz.a1 and hertz.b1 are set too (all three > 0).")
            .parameter().model_param(ParamId::HertzKH(Side::BOTH[$i])).unit("N/m1.5").range(0.0, 1e13).source("default 0 (computed)")
            .access(config!(hertz_override[$i][0]));
        $t.real($base + 5, concat!("wheel.", $side, ".hertz.a1"),
            "Override of the longitudinal semi-axis at 1 N (seed: a_L/a_R), a = a1 N^(1/3); 0 = computed. Used only with hertz.K_H and hertz.b1.")
            .parameter().model_param(ParamId::HertzA1(Side::BOTH[$i])).unit("m/N(1/3)").range(0.0, 1e-2).source("default 0 (computed)")
            .access(config!(hertz_override[$i][1]));
        $t.real($base + 6, concat!("wheel.", $side, ".hertz.b1"),
            "Override of the lateral semi-axis at 1 N (seed: b_L/b_R), b = b1 N^(1/3); 0 = computed. Used only with hertz.K_H and hertz.a1.")
            .parameter().model_param(ParamId::HertzB1(Side::BOTH[$i])).unit("m/N(1/3)").range(0.0, 1e-2).source("default 0 (computed)")
            .access(config!(hertz_override[$i][2]));
        $t.real($base + 10, concat!("wheel.", $side, ".flat.depth"),
            "Depth of the wheel flat (shape: flat.shape). Rounded: 0 = none. Chord: 0 = from flat.length by (l/2)^2 = 2 r d - d^2 (both 0: none).")
            .parameter().model_param(ParamId::FlatDepth(Side::BOTH[$i])).unit("m").range(0.0, 0.01).source("default 0")
            .access(config!(parameters.$w.irregularity.flat_depth));
        $t.real($base + 11, concat!("wheel.", $side, ".flat.length"),
            "Length of the flat. Rounded: 0 = sqrt(16 r d) (flat worn round). Chord: the chord, 0 = from flat.depth; with both given they must satisfy (l/2)^2 = 2 r d - d^2 to 1e-6. Flat length constraint: shorter than half the circumference, pi x wheel radius. Chord flat constraint: a chord is shorter than the diameter, 2 x wheel radius, at most 0.01 m deep, and with flat.depth given too must satisfy the chord relation.")
            .parameter().model_param(ParamId::FlatLength(Side::BOTH[$i])).unit("m").range(0.0, 1.0)
            .source("docs/parameters.md, section 3 (flat worn round after forming); chord of the wheel circle (docs/wheel_trajectory.md, section 2.1)")
            .access(config!(parameters.$w.irregularity.flat_length));
        $t.integer($base + 17, concat!("wheel.", $side, ".flat.shape"),
            "0: rounded (haversine) flat, eps = (d/2)(1 - cos(2 pi x / L)); 1: new, sharp-edged flat, a chord of the wheel circle.")
            .parameter().range(0, 1).source("docs/wheel_trajectory.md, section 2.1")
            .get(|s| s.config.parameters.$w.irregularity.flat_shape.code())
            .set(|s, v| s.set_fixed(|c| c.parameters.$w.irregularity.flat_shape = FlatShape::from_code(v).unwrap_or_default()));
        $t.real($base + 12, concat!("wheel.", $side, ".flat.position"),
            "Angle of the flat's centre from the contact point at the start.")
            .parameter().model_param(ParamId::FlatPosition(Side::BOTH[$i])).unit("rad").range(-100.0, 100.0).source("default 0")
            .access(config!(parameters.$w.irregularity.flat_position));
        $t.integer($base + 13, concat!("wheel.", $side, ".polygon.order"),
            "Order (lobes) of a polygonal out-of-roundness; 0 = none.")
            .parameter().model_param(ParamId::PolygonOrder(Side::BOTH[$i])).range(0, 100).source("default 0")
            .get(|s| s.config.parameters.$w.irregularity.polygon_order as i32)
            .set(|s, v| s.set_fixed(|c| c.parameters.$w.irregularity.polygon_order = v as u32));
        $t.real($base + 14, concat!("wheel.", $side, ".polygon.amplitude"),
            "Radial amplitude of the polygon: eps = A cos(n theta - phase).")
            .parameter().model_param(ParamId::PolygonAmplitude(Side::BOTH[$i])).unit("m").range(-0.01, 0.01).source("default 0")
            .access(config!(parameters.$w.irregularity.polygon_amplitude));
        $t.real($base + 15, concat!("wheel.", $side, ".polygon.phase"), "Phase of the polygon.")
            .parameter().model_param(ParamId::PolygonPhase(Side::BOTH[$i])).unit("rad").range(-100.0, 100.0).source("default 0")
            .access(config!(parameters.$w.irregularity.polygon_phase));
        $t.string($base + 16, concat!("wheel.", $side, ".profile_file"),
            "Measured/synthetic profile CSV (angle_rad|angle_deg|arc_length_m, deviation_m), relative to the FMU's resources/ or absolute; \"\" = none.")
            .parameter().start(DEFAULT_PROFILE_FILES[$i])
            .source("synthetic profile of our own making (docs/parameters.md, wheel profiles)")
            .get(|s| s.config.profile_files[$i].clone())
            .set(|s, v| s.set_fixed(|c| c.profile_files[$i] = v.to_string()));
    };
}

macro_rules! wheel_outputs {
    ($t:ident, $i:literal, $side:literal, $bogie_z:expr, $bogie_v:expr) => {
        $t.real(1000 + $i, concat!("contact.", $side, ".N"), "Normal contact force (seed eq. 1, fig. 8).")
            .output().unit("N").get_rate(output!(wheels[$i].normal_force));
        $t.real(1002 + $i, concat!("contact.", $side, ".Fx"), "Longitudinal creep force on the wheel (seed eq. 16-17, fig. 10).")
            .output().unit("N").get_rate(output!(wheels[$i].longitudinal_force));
        $t.real(1004 + $i, concat!("contact.", $side, ".Fy"), "Lateral creep force on the wheel (seed eq. 16-17, fig. 9).")
            .output().unit("N").get_rate(output!(wheels[$i].lateral_force));
        $t.real(1010 + $i, concat!("wheel.", $side, ".z"), "Vertical displacement of the wheel at the contact point (seed: z_wL/z_wR, fig. 5).")
            .output().unit("m").get_rate(output!(wheels[$i].wheel_z));
        $t.real(1012 + $i, concat!("wheel.", $side, ".v"), "Vertical velocity of the wheel at the contact point.")
            .output().unit("m/s").get_rate(output!(wheels[$i].wheel_v));
        $t.real(1030 + $i, concat!("rail.", $side, ".z"), "Rail vertical displacement (seed: z_rL/z_rR, fig. 6); with track.model = 1 the rail under the wheel.")
            .output().unit("m").get_rate(output!(wheels[$i].rail_z));
        $t.real(1032 + $i, concat!("rail.", $side, ".v"), "Rail vertical velocity.")
            .output().unit("m/s").get_rate(output!(wheels[$i].rail_v));
        $t.real(1040 + $i, concat!("sleeper.", $side, ".z"), "Sleeper displacement under the rail seat (seed: z_sL/z_sR, fig. 7); with track.model = 1 of the sleeper nearest the wheels.")
            .output().unit("m").get_rate(output!(wheels[$i].sleeper_z));
        $t.real(1050 + $i, concat!("suspension.", $side, ".F"), "Force the primary suspension exerts on the bogie frame, upward positive (static load + spring + damper).")
            .output().unit("N").depends_on(&[$bogie_z, $bogie_v])
            .get_rate(output!(wheels[$i].suspension_force_on_bogie));
        $t.real(1060 + $i, concat!("contact.", $side, ".penetration"), "Penetration delta = z_r - z_wheel - eps (negative: wheel lifted).")
            .output().unit("m").get_rate(output!(wheels[$i].penetration));
        $t.real(1062 + $i, concat!("contact.", $side, ".a"), "Contact ellipse semi-axis in the rolling direction, a = a1 N^(1/3).")
            .output().unit("m").get_rate(output!(wheels[$i].semi_axis_a));
        $t.real(1064 + $i, concat!("contact.", $side, ".b"), "Contact ellipse lateral semi-axis, b = b1 N^(1/3).")
            .output().unit("m").get_rate(output!(wheels[$i].semi_axis_b));
        $t.real(1070 + $i, concat!("contact.", $side, ".creepage.longitudinal"), "Longitudinal creepage (seed eq. 15, corrected).")
            .output().get_rate(output!(wheels[$i].creepage_longitudinal));
        $t.real(1072 + $i, concat!("contact.", $side, ".creepage.lateral"), "Lateral creepage r dphi_w/dt / v (seed eq. 15, corrected).")
            .output().get_rate(output!(wheels[$i].creepage_lateral));
        $t.real(1074 + $i, concat!("contact.", $side, ".creepage.spin"), "Spin creepage sin(contact angle)/r.")
            .output().unit("1/m").get_rate(output!(wheels[$i].creepage_spin));
        $t.boolean(1080 + $i, concat!("contact.", $side, ".in_contact"), "Whether the wheel touches the rail (N > 0).")
            .output().get(|s| s.out().wheels[$i].in_contact);
        $t.boolean(1082 + $i, concat!("contact.", $side, ".saturated"), "Whether the creep force is limited by friction.")
            .output().get(|s| s.out().wheels[$i].saturated);
        $t.real(1090 + $i, concat!("wheel.", $side, ".irregularity"), "Radial depth of the tread irregularity under the wheel centre, eps (the raw deviation; positive: material missing).")
            .output().unit("m").get_rate(output!(wheels[$i].irregularity));
        $t.real(1092 + $i, concat!("wheel.", $side, ".trajectory"), "Vertical input the contact sees, delta = z_r - z_wheel - input (contact.irregularity_input): the wheel-centre trajectory (its drop below the round wheel's path), filtered or not; equal to wheel.*.irregularity with the raw input.")
            .output().unit("m").get_rate(output!(wheels[$i].trajectory));
    };
}

#[rustfmt::skip]
fn declare(t: &mut Rows<WheelRailSlave>) {
    // Version 4: the state is the table's (rows, internal fields) plus the simulation
    // block of `super::state`, with the measured profiles' samples and the discrete
    // track's state embedded.
    t.state_version(4);

    // ---------------------------------------------------------------- parameters
    t.real(1, "vehicle.speed", "Forward speed v (seed: v). Tunable: may change between steps; the distance rolled stays continuous. The creep damping of the roll grows as 1/v: the RK4 stability constraint (see solver.rk4_step) bounds the speed from below for a fixed step (0.013 m/s at 1e-5 s, 0.16 m/s at 1.25e-4 s); the automatic step (the default) is chosen again for the new speed before the next step.")
        .tunable().model_param(ParamId::Speed).unit("m/s").range(0.1, 40.0)
        .source("Barcelona metro service speed, 50 km/h (docs/parameters.md, section 1)")
        .get(|s| s.config.parameters.speed)
        .set(|s, v| s.set_speed(v));
    t.real(2, "vehicle.coach_mass", "Coach mass M_c (seed Table 1); a wheelset carries M_c/4.")
        .parameter().model_param(ParamId::CoachMass).unit("kg").range(0.0, 1e6).source("seed Table 1")
        .access(config!(parameters.coach_mass));
    t.real(3, "vehicle.cg_height", "Height of the coach's centre of gravity above the rail (quasi-static load transfer in the curve).")
        .parameter().model_param(ParamId::CoachCgHeight).unit("m").range(0.0, 5.0)
        .source("assumed typical coach value; the seed gives none (docs/parameters.md, section 1)")
        .access(config!(parameters.coach_cg_height));
    t.integer(4, "vehicle.static_load_mode", "0: static loads F_A, F_B from the coach with the curve's load transfer; 1: given by vehicle.static_load.left/right.")
        .parameter().range(0, 1).source("default 0")
        .get(|s| matches!(s.config.parameters.static_loads, StaticLoads::Given { .. }) as i32)
        .set(|s, v| s.set_fixed(|c| c.parameters.static_loads = if v == 1 {
            StaticLoads::Given { left: 0.0, right: 0.0 } } else { StaticLoads::FromCoach }));
    t.real(5, "vehicle.static_load.left", "Static load F_A on the left suspension when static_load_mode = 1 (seed: F_A), downward positive. Lift-off constraint: the static equilibrium must keep both wheels on the rails; loads that lift a wheel off are refused at initialization.")
        .parameter().model_param(ParamId::StaticLoad(Side::Left)).unit("N").range(-1e7, 1e7).source("user")
        .access(config!(given_static_loads[0]));
    t.real(6, "vehicle.static_load.right", "Static load F_B on the right suspension when static_load_mode = 1 (seed: F_B), downward positive. Lift-off constraint as for vehicle.static_load.left.")
        .parameter().model_param(ParamId::StaticLoad(Side::Right)).unit("N").range(-1e7, 1e7).source("user")
        .access(config!(given_static_loads[1]));
    t.real(10, "wheelset.mass", "Wheelset mass: 2 x the seed's M_w = 600 kg, which each per-wheel equation carries (docs/model.md, section 7).")
        .parameter().model_param(ParamId::WheelsetMass).unit("kg").range(1.0, 1e5).source("seed Table 1 (x2)")
        .access(config!(parameters.wheelset_mass));
    t.real(11, "wheelset.roll_inertia", "Wheelset roll inertia I_wx (seed Table 1).")
        .parameter().model_param(ParamId::WheelsetRollInertia).unit("kg.m2").range(100.0, 1e5).source("seed Table 1")
        .access(config!(parameters.wheelset_roll_inertia));
    t.real(20, "geometry.a0", "Half distance a_0 between the rolling circles (seed Table 1); sets the cant angle asin(cant/2a0).")
        .parameter().model_param(ParamId::RollingCircleHalfDistance).unit("m").range(0.5, 2.0).source("seed Table 1")
        .access(config!(parameters.rolling_circle_half_distance));
    t.real(21, "geometry.d_s", "Half distance d_s between the primary suspensions (seed Table 1).")
        .parameter().model_param(ParamId::SuspensionHalfDistance).unit("m").range(0.1, 3.0).source("seed Table 1")
        .access(config!(parameters.suspension_half_distance));
    t.real(22, "geometry.d_c", "Distance d_c between the contact points (seed Table 1); contacts at +-d_c/2.")
        .parameter().model_param(ParamId::ContactDistance).unit("m").range(0.1, 3.0).source("seed Table 1")
        .access(config!(parameters.contact_distance));
    t.real(23, "geometry.d_b", "Half distance d_b between the ballast supports (seed Table 1).")
        .parameter().model_param(ParamId::BallastHalfDistance).unit("m").range(0.05, 3.0).source("seed Table 1")
        .access(config!(parameters.ballast_half_distance));
    t.real(24, "geometry.d_r", "Half distance d_r between the rail seats (seed Table 1).")
        .parameter().model_param(ParamId::RailSeatHalfDistance).unit("m").range(0.05, 3.0).source("seed Table 1")
        .access(config!(parameters.rail_seat_half_distance));
    t.real(25, "geometry.b_s", "Sleeper height b_s (seed Table 1, fig. 3). Documented only: no equation uses it.")
        .parameter().model_param(ParamId::SleeperHeight).unit("m").range(0.01, 1.0).source("seed Table 1")
        .access(config!(parameters.sleeper_height));
    t.real(30, "material.young_modulus", "Young's modulus E of wheel and rail (seed Table 1). With G it must give Poisson's ratio E/(2G) - 1 in [0, 0.5).")
        .parameter().model_param(ParamId::YoungModulus).unit("Pa").range(1.6e11, 2.35e11).source("seed Table 1")
        .access(config!(parameters.young_modulus));
    t.real(31, "material.shear_modulus", "Shear modulus G (seed Table 1); scales the creep forces. Cross-constraint Poisson's ratio: nu = E/(2G) - 1 must lie in [0, 0.5), i.e. E/3 < G <= E/2.")
        .parameter().model_param(ParamId::ShearModulus).unit("Pa").range(7.1e10, 1.05e11).source("seed Table 1")
        .access(config!(parameters.shear_modulus));
    t.real(32, "gravity", "Gravitational acceleration g.")
        .parameter().model_param(ParamId::Gravity).unit("m/s2").range(5.0, 20.0).source("ISO 80000-3 standard gravity")
        .access(config!(parameters.gravity));
    t.real(40, "suspension.stiffness", "Primary suspension stiffness k_cz per wheel (seed: k_cz).")
        .parameter().model_param(ParamId::PrimaryStiffness).unit("N/m").range(0.0, 1e10).source("Shock and Vibration 2019, art. 2015465, Table 1")
        .access(config!(parameters.primary_stiffness));
    t.real(41, "suspension.damping", "Primary suspension damping c_cz per wheel (seed: c_cz).")
        .parameter().model_param(ParamId::PrimaryDamping).unit("N.s/m").range(0.0, 1e6).source("Shock and Vibration 2019, art. 2015465, Table 1")
        .access(config!(parameters.primary_damping));
    t.real(50, "rail.mass", "Effective mass of each rail M_r (seed: M_rL, M_rR).")
        .parameter().model_param(ParamId::RailMass).unit("kg").range(1.0, 1e4)
        .source("beam on elastic foundation, UIC 60 rail (docs/parameters.md, section 1)")
        .access(config!(parameters.rail_mass));
    t.real(51, "pad.stiffness", "Rail pad stiffness k_rz (seed: k_rz).")
        .parameter().model_param(ParamId::PadStiffness).unit("N/m").range(1e5, 1e11).source("Zhai, Wang, Lin, JSV 270 (2004)")
        .access(config!(parameters.pad_stiffness));
    t.real(52, "pad.damping", "Rail pad damping c_rz (seed: c_rz).")
        .parameter().model_param(ParamId::PadDamping).unit("N.s/m").range(0.0, 1e6).source("Zhai, Wang, Lin, JSV 270 (2004)")
        .access(config!(parameters.pad_damping));
    t.real(53, "sleeper.mass", "Mass of the whole sleeper (seed: M_s in each per-end equation; docs/model.md, section 7).")
        .parameter().model_param(ParamId::SleeperMass).unit("kg").range(1.0, 1e4).source("Zhai, Wang, Lin, JSV 270 (2004)")
        .access(config!(parameters.sleeper_mass));
    t.real(54, "sleeper.roll_inertia", "Sleeper roll inertia I_sx (seed: I_sx); m L^2/12 for 2.6 m.")
        .parameter().model_param(ParamId::SleeperRollInertia).unit("kg.m2").range(10.0, 1e4).source("rigid bar of 2.6 m and 251 kg, m L^2/12")
        .access(config!(parameters.sleeper_roll_inertia));
    t.real(55, "ballast.stiffness", "Ballast stiffness k_sz under each sleeper end (seed: k_sz).")
        .parameter().model_param(ParamId::BallastStiffness).unit("N/m").range(1e5, 1e11).source("Zhai, Wang, Lin, JSV 270 (2004)")
        .access(config!(parameters.ballast_stiffness));
    t.real(56, "ballast.damping", "Ballast damping c_sz under each sleeper end (seed: c_sz).")
        .parameter().model_param(ParamId::BallastDamping).unit("N.s/m").range(0.0, 1e6).source("Zhai, Wang, Lin, JSV 270 (2004)")
        .access(config!(parameters.ballast_damping));
    t.real(60, "track.curve_radius", "Curve radius R_0 (seed Table 1).")
        .parameter().model_param(ParamId::CurveRadius).unit("m").range(50.0, 1e7).source("seed Table 1")
        .access(config!(parameters.curve_radius));
    t.integer(61, "track.curve_direction", "1: left-hand curve (left wheel inner, the seed's case); -1: right-hand; 0: straight track (cant must be 0).")
        .parameter().model_param(ParamId::CurveDirection).range(-1, 1).source("seed: curve oriented to the left")
        .get(|s| s.config.parameters.curve_direction.sign() as i32)
        .set(|s, v| s.set_fixed(|c| c.parameters.curve_direction = match v {
            1 => CurveDirection::Left, -1 => CurveDirection::Right, _ => CurveDirection::Straight }));
    t.real(62, "track.cant", "Cant (superelevation of the outer rail). Cant vs gauge constraint: |cant| < geometry.a0 (cant angle below 30 degrees); 0 on straight track (track.curve_direction = 0).")
        .parameter().model_param(ParamId::Cant).unit("m").range(-0.3, 0.3)
        .source("chosen with the default speed: balance speed 55 km/h (docs/parameters.md, section 1)")
        .access(config!(parameters.cant));
    t.integer(70, "contact.tangential_law", "1: Kalker's linear theory (seed eq. 3-4, 16-17); 2: Kalker's simplified theory (seed eq. 8-9).")
        .parameter().range(1, 2).source("seed")
        .get(|s| match s.config.parameters.tangential_law { TangentialLaw::KalkerLinear => 1, TangentialLaw::KalkerSimplified => 2 })
        .set(|s, v| s.set_fixed(|c| c.parameters.tangential_law = if v == 2 { TangentialLaw::KalkerSimplified } else { TangentialLaw::KalkerLinear }));
    t.integer(71, "contact.kalker_source", "1: Kalker coefficients from the seed's fits (eq. 5-7); 2: from Kalker's table (1990, E.3) interpolated in a/b and nu.")
        .parameter().range(1, 2)
        .source("seed eq. 5-7; Kalker, Three-dimensional elastic bodies in rolling contact, 1990, Table E.3 (docs/parameters.md, section 2)")
        .get(|s| match s.config.parameters.kalker_source { KalkerSource::SeedFit => 1, KalkerSource::Table => 2 })
        .set(|s, v| s.set_fixed(|c| c.parameters.kalker_source = if v == 2 { KalkerSource::Table } else { KalkerSource::SeedFit }));
    t.boolean(72, "contact.saturation", "Saturate creep forces at mu N (Shen-Hedrick-Elkins), so that the tangential force never exceeds the friction limit; false = the seed's unsaturated linear theory.")
        .parameter()
        .source("Shen, Hedrick, Elkins, 8th IAVSD Symposium 1983 (docs/parameters.md, section 2); default saturated (docs/model.md, section 2.3)")
        .access(config!(parameters.saturation));
    t.real(73, "contact.friction_coefficient", "Friction coefficient mu for the saturation.")
        .parameter().model_param(ParamId::FrictionCoefficient).range(0.01, 2.0).source("dry rail: 0.23-0.35 measured in curves, Chollet, DynoTRAIN, IAVSD 2015 (docs/parameters.md, section 1)")
        .access(config!(parameters.friction_coefficient));
    t.integer(74, "contact.irregularity_input", "What the Hertz spring is fed with, delta = z_r - z_wheel - input: 0 = the raw radial deviation (the seed); 1 = the wheel-centre trajectory of the rigid wheel (rolling envelope); 2 = that trajectory averaged over the contact patch at the nominal static load (contact filter 2 J1(ka)/(ka)). Contact patch constraint: with 2, the contact half-length a = a1 N^(1/3) at the nominal load must stay below a quarter of the circumference.")
        .parameter().model_param(ParamId::IrregularityInput).range(0, 2)
        .source("Pieringer, Kropp, Nielsen, Wear 314 (2014); contact filter: Remington, JASA 81 (1987), Thompson, Railway Noise and Vibration (2009) (docs/model.md, section 2.1; docs/wheel_trajectory.md)")
        .get(|s| s.config.parameters.irregularity_input.code())
        .set(|s, v| s.set_fixed(|c| c.parameters.irregularity_input = IrregularityInput::from_code(v).unwrap_or_default()));
    t.boolean(75, "contact.roll_rate_creepage", "Keep the seed's roll-rate term -+(d_c/2) dphi_w/dt / v in the longitudinal creepage (seed eq. 15); false = without it: rolling about the track axis moves the contact point sideways and vertically, not forward.")
        .parameter()
        .source("seed eq. 15; default without it (docs/model.md, section 2.2)")
        .access(config!(parameters.roll_rate_creepage));
    t.integer(80, "solver.method", "1: fixed-step RK4 (the seed's method); 2: adaptive Dormand-Prince 5(4).")
        .parameter().model_param(ParamId::SolverMethod).range(1, 2).source("seed: RK4")
        .get(|s| match s.config.solver.kind { IntegratorKind::Rk4 => 1, IntegratorKind::Dopri5 => 2 })
        .set(|s, v| s.set_fixed(|c| c.solver.kind = if v == 2 { IntegratorKind::Dopri5 } else { IntegratorKind::Rk4 }));
    t.real(81, "solver.rk4_step", "RK4 internal step: each communication step is split into equal steps of at most this. 0 (the default) = automatic: 1.25e-4 s, or less where the model linearised at the static equilibrium of the parameters needs it (the step times the Jacobian's spectral radius at most 0.6, as at the default parameters; at most half the RK4 stability limit); chosen at initialization and again after a change of vehicle.speed, logged under logSolver. With solver.locate_events, 1.25e-4 s keeps the peak normal force of the default passage and of a 0.3 mm flat at 80 km/h within 0.1 % of a converged reference at ~600x real time (docs/performance.md, section \"Steps that end on the kinks\"); the seed's parameter set uses 1e-5 s. RK4 stability constraint: the step must satisfy RK4's stability limit for the model linearised at the initial state (it shrinks at low speed, with a stiff track or light masses); a step beyond it is refused at initialization with the largest stable step in the message.")
        .parameter().model_param(ParamId::Rk4Step).unit("s").range(0.0, 5e-4)
        .source("seed: RK4; step our choice (docs/model.md, section 6; docs/performance.md)")
        .access(config!(solver.rk4_step));
    t.real(82, "solver.relative_tolerance", "DOPRI5 relative tolerance.")
        .parameter().model_param(ParamId::RelativeTolerance).range(1e-13, 1e-1).source("default 1e-6")
        .access(config!(solver.relative_tolerance));
    t.real(83, "solver.absolute_tolerance", "DOPRI5 absolute tolerance (m, rad, m/s, rad/s).")
        .parameter().model_param(ParamId::AbsoluteTolerance).range(1e-16, 1e-2).source("default 1e-10")
        .access(config!(solver.absolute_tolerance));
    t.real(84, "solver.max_step", "DOPRI5 largest internal step.")
        .parameter().model_param(ParamId::MaxStep).unit("s").range(1e-8, 1.0).source("default 1e-3 s")
        .access(config!(solver.max_step));
    t.integer(85, "solver.max_steps", "Cap on internal integrator steps per fmi2DoStep (RK4: refused before any work if more equal steps are needed, or more trajectory corners lie inside; each corner adds one step, each located contact change at most nine, at most 64 changes per step; DOPRI5: attempts, the step stops at the last accepted point). Beyond it fmi2DoStep returns fmi2Discard, so that a tiny adaptive step or a huge communication step cannot hang the host. Default 10^6: a 10 s step at RK4 steps of 1e-5 s (125 s at the automatic step's 1.25e-4 s), ~1 s of CPU.")
        .parameter().model_param(ParamId::MaxSteps).range(1, i32::MAX).source("our choice (docs/parameters.md, section 1)")
        .get(|s| s.config.solver.max_steps.min(i32::MAX as u64) as i32)
        .set(|s, v| s.set_fixed(|c| c.solver.max_steps = v.max(1) as u64));
    t.boolean(87, "solver.locate_events", "End the integrator's internal steps where the right-hand side has a kink (track.model = 0): RK4 at each contact loss and recovery (the penetration's sign change, located within the step by regula falsi, at most 64 per communication step) and, with DOPRI5 too, at each corner of the wheel-centre trajectory (contact.irregularity_input = 1; known in advance, and announced as time events in Model Exchange). Keeps RK4's fourth order through impacts with contact loss (docs/performance.md, section \"Steps that end on the kinks\"); false = equal steps straight through them (the seed's).")
        .parameter()
        .source("our choice (docs/performance.md, \"Steps that end on the kinks\"); the seed parameter set: false")
        .access(config!(solver.locate_events));
    t.integer(90, "coupling.mode", "0: standalone (the seed's fixed coach; static loads F_A, F_B act through the suspension); 1: coupled to a vehicle model: the suspension's upper ends follow bogie.*.z/v from the unloaded reference, no internal static preload, suspension.*.F is what the partner applies to its bogie frame (docs/coupling.md).")
        .parameter().range(0, 1).source("docs/coupling.md")
        .get(|s| match s.config.parameters.coupling_mode { CouplingMode::Standalone => 0, CouplingMode::Coupled => 1 })
        .set(|s, v| s.set_fixed(|c| c.parameters.coupling_mode = if v == 1 { CouplingMode::Coupled } else { CouplingMode::Standalone }));

    t.real(86, "solver.track_step", "Fixed internal step over the discretely supported track (track.model = 1): the track is stepped exactly, the wheelset by the trapezoidal rule with the contact solved implicitly at the step's end (docs/track.md, section 8); each communication step is split into equal steps of at most this length. Not used with track.model = 0.")
        .parameter().model_param(ParamId::TrackStep).unit("s").range(1e-7, 1e-3)
        .source("docs/track.md, section 3.2: the 0.3 mm flat's peak at 80 km/h within 0.1 % at 5e-5 s")
        .access(config!(solver.track_step));

    // ---------------------------------------------------------------- the discrete track
    const RAIL: &str = "UIC 60 / 60E1 rail: UIC leaflet 861-3, EN 13674-1 (docs/track.md, section 1.2)";
    t.integer(300, "track.model", "0: the lumped track (one rail mass per side on one pad, one sleeper on the ballast; the seed's); 1: each rail a Timoshenko beam on discrete supports (pad, sleeper, ballast per sleeper), a ring of track.sleepers spans (docs/track.md). With 1, rail.*.z/v are the rail under each wheel, sleeper.* the sleeper nearest the wheels; the pads, sleepers and ballast per support are pad.*, sleeper.*, ballast.*, geometry.d_r, geometry.d_b. Model Exchange constraint: 1 is refused in Model Exchange (FMI 2.0 fixes the number of states: Model Exchange keeps the lumped track's 12). Track solver constraint: 1 needs solver.method = 1 (the track is stepped with solver.track_step, not by DOPRI5).")
        .parameter().model_param(ParamId::TrackModel).range(0, 1).source("docs/model.md, section 1; docs/track.md")
        .get(|s| s.config.parameters.track_model.code())
        .set(|s, v| s.set_track_model(v));
    t.integer(301, "track.sleepers", "Number of sleepers of the modelled ring track (track.model = 1): periodic, so the wheels never reach an end; 32 make transients and receptances independent of the length. Bounds the set-up's work and memory (each sleeper adds a wave's eigenproblem and its modes). Track size constraint: with track.elements_per_span and track.mode_cutoff_frequency it must keep each mode shape table within 2^21 entries (refused at initialization, not allocated).")
        .parameter().range(4, 256).source("docs/track.md, section 3")
        .get(|s| s.config.parameters.discrete_track.sleepers as i32)
        .set(|s, v| s.set_fixed(|c| c.parameters.discrete_track.sleepers = v.max(0) as usize));
    t.real(302, "track.sleeper_spacing", "Distance between sleepers (track.model = 1).")
        .parameter().unit("m").range(0.05, 5.0).source("Zhai, Wang, Lin, JSV 270 (2004), the source of the support values")
        .access(config!(parameters.discrete_track.sleeper_spacing));
    t.real(303, "track.rail.young_modulus", "Young's modulus E of the rail steel (track.model = 1).")
        .parameter().unit("Pa").range(1e9, 1e12).source("seed Table 1; EN 13674-1 rail steel")
        .access(config!(parameters.discrete_track.rail_young_modulus));
    t.real(304, "track.rail.shear_modulus", "Shear modulus G of the rail steel (track.model = 1).")
        .parameter().unit("Pa").range(1e9, 1e12).source("seed Table 1")
        .access(config!(parameters.discrete_track.rail_shear_modulus));
    t.real(305, "track.rail.density", "Density of the rail steel (track.model = 1); with track.rail.area the rail weighs 60.37 kg/m.")
        .parameter().unit("kg/m3").range(1e3, 2e4).source("structural steel, 7850 kg/m3 (UIC 60: 60.34 kg/m)")
        .access(config!(parameters.discrete_track.rail_density));
    t.real(306, "track.rail.area", "Cross-section area A of the rail (track.model = 1).")
        .parameter().unit("m2").range(1e-4, 0.1).source(RAIL)
        .access(config!(parameters.discrete_track.rail_area));
    t.real(307, "track.rail.second_moment", "Second moment of area I of the rail about its horizontal axis (track.model = 1).")
        .parameter().unit("m4").range(1e-7, 1e-3).source(RAIL)
        .access(config!(parameters.discrete_track.rail_second_moment));
    t.real(308, "track.rail.shear_coefficient", "Timoshenko shear coefficient kappa of the rail section (track.model = 1).")
        .parameter().range(0.01, 1.0).source("D. Thompson, Railway Noise and Vibration, Elsevier 2009, ch. 3 (UIC 60); Knothe and Grassie, VSD 22 (1993): 0.34-0.4")
        .access(config!(parameters.discrete_track.rail_shear_coefficient));
    t.real(309, "track.wheel_start", "Position of the wheels at the start relative to the sleepers, from sleeper 0 in the direction of travel (track.model = 1): 0 = over a sleeper, half the spacing = mid-span. Wheel start constraint: must lie in [0, track.sleeper_spacing).")
        .parameter().unit("m").range(0.0, 5.0).source("default over a sleeper (docs/track.md, section 1.2)")
        .access(config!(parameters.discrete_track.wheel_start));
    t.real(310, "track.observation_position", "Fixed point of the track where rail.*.z_observation is taken, from sleeper 0 (track.model = 1). Observation position constraint: must lie on the ring, in [0, track.sleepers x track.sleeper_spacing).")
        .parameter().unit("m").range(0.0, 1280.0).source("default mid-span half way round the default ring (docs/track.md, section 1.2)")
        .access(config!(parameters.discrete_track.observation_position));
    t.integer(311, "track.elements_per_span", "Timoshenko finite elements per span of each rail (track.model = 1).")
        .parameter().range(1, 32).source("docs/track.md, section 3: the impact peak within 0.04 % from 4 to 24")
        .get(|s| s.config.parameters.discrete_track.elements_per_span as i32)
        .set(|s, v| s.set_fixed(|c| c.parameters.discrete_track.elements_per_span = v.max(0) as usize));
    t.real(312, "track.mode_cutoff_frequency", "Highest natural frequency of the track modes kept (track.model = 1); the modes above keep their static flexibility (track.static_correction).")
        .parameter().unit("Hz").range(1.0, 50000.0).source("docs/track.md, section 3.2")
        .access(config!(parameters.discrete_track.mode_cutoff_frequency));
    t.boolean(313, "track.static_correction", "Add the static flexibility of the modes above the cutoff (the mode-acceleration method), so that static deflections are exact whatever the cutoff (track.model = 1).")
        .parameter().source("docs/track.md, section 2.3")
        .access(config!(parameters.discrete_track.static_correction));

    wheel_rows!(t, 0, left, "left", 100);
    wheel_rows!(t, 1, right, "right", 200);

    // ---------------------------------------------------------------- inputs
    const COUPLING: &str = "coupling interface (docs/coupling.md)";
    t.real(vr::BOGIE_LEFT_Z, "bogie.left.z", "Vertical displacement of the upper end of the left primary suspension (bogie frame), from the reference; 0 = the seed's fixed coach. Bounded to +-1 m, 20 x the suspension's static deflection: the linear spring has no travel limit and its force beyond that is more than the wheelset model can carry (docs/parameters.md, section 5).")
        .input().unit("m").range(-1.0, 1.0).source(COUPLING)
        .access(input!(bogie_z[0])).input_rate(|s, d| s.set_input_rate(|i| i.bogie_z_slope[0] = d));
    t.real(vr::BOGIE_RIGHT_Z, "bogie.right.z", "Vertical displacement of the upper end of the right primary suspension. Bounded to +-1 m (see bogie.left.z).")
        .input().unit("m").range(-1.0, 1.0).source(COUPLING)
        .access(input!(bogie_z[1])).input_rate(|s, d| s.set_input_rate(|i| i.bogie_z_slope[1] = d));
    t.real(vr::BOGIE_LEFT_V, "bogie.left.v", "Vertical velocity of the upper end of the left primary suspension. Bounded to +-10 m/s, 100 x the velocities of running on irregular track (docs/parameters.md, section 5).")
        .input().unit("m/s").range(-10.0, 10.0).source(COUPLING)
        .access(input!(bogie_v[0])).input_rate(|s, d| s.set_input_rate(|i| i.bogie_v_slope[0] = d));
    t.real(vr::BOGIE_RIGHT_V, "bogie.right.v", "Vertical velocity of the upper end of the right primary suspension. Bounded to +-10 m/s (see bogie.left.v).")
        .input().unit("m/s").range(-10.0, 10.0).source(COUPLING)
        .access(input!(bogie_v[1])).input_rate(|s, d| s.set_input_rate(|i| i.bogie_v_slope[1] = d));
    t.real(vr::SUSPENSION_LEFT_F_EXT, "suspension.left.F_ext", "Extra vertical force on the wheelset at the left suspension, upward positive. Bounded to +-1 MN, ~17 x the static wheel load, beyond the linear track and Hertz models' range (docs/parameters.md, section 5).")
        .input().unit("N").range(-1e6, 1e6).source(COUPLING)
        .access(input!(force_ext[0])).input_rate(|s, d| s.set_input_rate(|i| i.force_ext_slope[0] = d));
    t.real(vr::SUSPENSION_RIGHT_F_EXT, "suspension.right.F_ext", "Extra vertical force on the wheelset at the right suspension, upward positive. Bounded to +-1 MN (see suspension.left.F_ext).")
        .input().unit("N").range(-1e6, 1e6).source(COUPLING)
        .access(input!(force_ext[1])).input_rate(|s, d| s.set_input_rate(|i| i.force_ext_slope[1] = d));

    // ---------------------------------------------------------------- calculated parameters
    t.real(900, "vehicle.static_load_applied.left", "Static load F_A on the left suspension in use (computed from the coach or given).")
        .calculated().unit("N").source("computed")
        .get(|s| s.sim_value(|sim| sim.model.static_loads[0]));
    t.real(901, "vehicle.static_load_applied.right", "Static load F_B on the right suspension in use.")
        .calculated().unit("N").source("computed")
        .get(|s| s.sim_value(|sim| sim.model.static_loads[1]));
    t.real(902, "track.cant_angle", "Cant angle asin(cant / 2 a0).")
        .calculated().unit("rad").source("computed")
        .get(|s| s.config.parameters.cant_angle());
    t.real(903, "material.poisson_ratio", "Poisson's ratio E/2G - 1.")
        .calculated().source("computed")
        .get(|s| s.config.parameters.poisson_ratio());
    t.real(904, "contact.left.K_H", "Hertz constant K_H in use, left (seed eq. 1).")
        .calculated().unit("N/m1.5").source("computed")
        .get(|s| s.sim_value(|sim| sim.model.wheels[0].hertz.k_h));
    t.real(905, "contact.right.K_H", "Hertz constant K_H in use, right.")
        .calculated().unit("N/m1.5").source("computed")
        .get(|s| s.sim_value(|sim| sim.model.wheels[1].hertz.k_h));
    t.real(906, "contact.left.a1", "Longitudinal semi-axis at 1 N in use, left.")
        .calculated().unit("m/N(1/3)").source("computed")
        .get(|s| s.sim_value(|sim| sim.model.wheels[0].hertz.a1));
    t.real(907, "contact.right.a1", "Longitudinal semi-axis at 1 N in use, right.")
        .calculated().unit("m/N(1/3)").source("computed")
        .get(|s| s.sim_value(|sim| sim.model.wheels[1].hertz.a1));
    t.real(908, "contact.left.b1", "Lateral semi-axis at 1 N in use, left.")
        .calculated().unit("m/N(1/3)").source("computed")
        .get(|s| s.sim_value(|sim| sim.model.wheels[0].hertz.b1));
    t.real(909, "contact.right.b1", "Lateral semi-axis at 1 N in use, right.")
        .calculated().unit("m/N(1/3)").source("computed")
        .get(|s| s.sim_value(|sim| sim.model.wheels[1].hertz.b1));
    t.real(910, "track.balance_speed", "Speed at which the cant balances the curve: sqrt(g R0 tan(theta)).")
        .calculated().unit("m/s").source("computed")
        .get(|s| {
            let p = &s.config.parameters;
            (p.gravity * p.curve_radius * p.cant_angle().tan()).abs().sqrt()
        });

    // ---------------------------------------------------------------- outputs
    wheel_outputs!(t, 0, "left", vr::BOGIE_LEFT_Z, vr::BOGIE_LEFT_V);
    wheel_outputs!(t, 1, "right", vr::BOGIE_RIGHT_Z, vr::BOGIE_RIGHT_V);
    t.real(1020, "wheelset.z", "Wheelset bounce z_w (centre).")
        .output().unit("m").get_rate(output!(wheelset_z));
    t.real(1021, "wheelset.phi", "Wheelset roll phi_w, left side up positive (seed: phi_w, fig. 5c).")
        .output().unit("rad").get_rate(output!(wheelset_phi));
    t.real(1022, "wheelset.v", "Wheelset bounce velocity.")
        .output().unit("m/s").get_rate(output!(wheelset_v));
    t.real(1023, "wheelset.omega", "Wheelset roll rate.")
        .output().unit("rad/s").get_rate(output!(wheelset_omega));
    t.real(1042, "sleeper.z", "Sleeper bounce z_s (centre); with track.model = 1 of the sleeper nearest the wheels.")
        .output().unit("m").get_rate(output!(sleeper_z));
    t.real(1043, "sleeper.phi", "Sleeper roll phi_s (seed: phi_s, fig. 7c); with track.model = 1 of the sleeper nearest the wheels.")
        .output().unit("rad").get_rate(output!(sleeper_phi));
    t.real(1046, "sleeper.left.support_force", "Force of the left rail on the sleeper through its pad, positive in compression (downward on the sleeper): with track.model = 1 that of the sleeper nearest the wheels (docs/track.md, section 6), with 0 of the one sleeper.")
        .output().unit("N").get_rate((|s| s.support_force(0), |s| s.support_force_rate(0)));
    t.real(1047, "sleeper.right.support_force", "Force of the right rail on the sleeper through its pad, positive in compression (see sleeper.left.support_force).")
        .output().unit("N").get_rate((|s| s.support_force(1), |s| s.support_force_rate(1)));
    t.real(1098, "rail.left.z_observation", "Left rail displacement at the fixed point track.observation_position (track.model = 1); with track.model = 0 the rail mass's, rail.left.z (the lumped rail has no extent along the track).")
        .output().unit("m").get_rate((|s| s.rail_observation(0), |s| s.rail_observation_rate(0)));
    t.real(1099, "rail.right.z_observation", "Right rail displacement at the fixed point track.observation_position (see rail.left.z_observation).")
        .output().unit("m").get_rate((|s| s.rail_observation(1), |s| s.rail_observation_rate(1)));
    t.real(1095, "track.distance", "Distance rolled s (integral of the speed).")
        .output().unit("m").get_rate(output!(distance));

    // ---------------------------------------------------------------- Model Exchange
    // The continuous state vector x of src/model/system.rs in its order, and der(x): what
    // Model Exchange's fmi2GetContinuousStates / fmi2GetDerivatives exchange
    // (docs/model_exchange.md; variables/model_exchange.rs has the rest).
    state_rows!(t, 0, "wheelset.z", "Wheelset bounce z_w", "m", "m/s");
    state_rows!(t, 1, "wheelset.phi", "Wheelset roll phi_w", "rad", "rad/s");
    state_rows!(t, 2, "rail.left.z", "Left rail displacement z_rL", "m", "m/s");
    state_rows!(t, 3, "rail.right.z", "Right rail displacement z_rR", "m", "m/s");
    state_rows!(t, 4, "sleeper.z", "Sleeper bounce z_s", "m", "m/s");
    state_rows!(t, 5, "sleeper.phi", "Sleeper roll phi_s", "rad", "rad/s");
    state_rows!(t, 6, "wheelset.v", "Wheelset bounce velocity", "m/s", "m/s2");
    state_rows!(t, 7, "wheelset.omega", "Wheelset roll rate", "rad/s", "rad/s2");
    state_rows!(t, 8, "rail.left.v", "Left rail velocity", "m/s", "m/s2");
    state_rows!(t, 9, "rail.right.v", "Right rail velocity", "m/s", "m/s2");
    state_rows!(t, 10, "sleeper.v", "Sleeper bounce velocity", "m/s", "m/s2");
    state_rows!(t, 11, "sleeper.omega", "Sleeper roll rate", "rad/s", "rad/s2");

    // ---------------------------------------------------------------- internal state
    // Restored after the rows (whose setters may reset them), before the simulation block.
    t.internal_real("start_time", |s| s.start_time, |s, v| s.start_time = v);
    t.internal_real("bogie.left.z.slope", |s| s.inputs.bogie_z_slope[0], |s, v| s.inputs.bogie_z_slope[0] = v);
    t.internal_real("bogie.right.z.slope", |s| s.inputs.bogie_z_slope[1], |s, v| s.inputs.bogie_z_slope[1] = v);
    t.internal_real("bogie.left.v.slope", |s| s.inputs.bogie_v_slope[0], |s, v| s.inputs.bogie_v_slope[0] = v);
    t.internal_real("bogie.right.v.slope", |s| s.inputs.bogie_v_slope[1], |s, v| s.inputs.bogie_v_slope[1] = v);
    t.internal_real("suspension.left.F_ext.slope", |s| s.inputs.force_ext_slope[0], |s, v| s.inputs.force_ext_slope[0] = v);
    t.internal_real("suspension.right.F_ext.slope", |s| s.inputs.force_ext_slope[1], |s, v| s.inputs.force_ext_slope[1] = v);
    t.internal_boolean("initialized", |s| s.initialized, |s, v| s.initialized = v);
    t.internal_boolean("contact.left.last", |s| s.last_contact[0], |s, v| s.last_contact[0] = v);
    t.internal_boolean("contact.right.last", |s| s.last_contact[1], |s, v| s.last_contact[1] = v);
}
