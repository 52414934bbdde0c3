//! WheelRail's table: storage, the public value references, the serialized state.

use super::*;

/// Rows, variables and fields fit their static storage (else they would spill to a
/// leaked heap block), sorted by value reference.
#[test]
fn table_fits_its_static_storage() {
    let rows = TABLE.rows();
    assert!(
        rows.len() <= fmi2_export::table::CAPACITY,
        "{} rows",
        rows.len()
    );
    assert!(TABLE.is_inline());
    assert_eq!(model_info().variables.len(), rows.len());
    assert!(rows
        .windows(2)
        .all(|w| w[0].meta.value_reference < w[1].meta.value_reference));
}

/// The value reference of every row is found by `by_vr`, nothing else is.
#[test]
fn by_vr_finds_exactly_the_rows() {
    let rows = TABLE.rows();
    let max = rows.last().unwrap().meta.value_reference;
    for vr in (0..max + 10).chain([u32::MAX]) {
        let expected = rows.iter().find(|r| r.meta.value_reference == vr);
        let found = TABLE.by_vr(vr);
        assert_eq!(
            found.map(|r| r.meta.name),
            expected.map(|r| r.meta.name),
            "vr {vr}"
        );
    }
}

/// The public coupling value references name the variables they are documented for.
#[test]
fn public_value_references_match_the_table() {
    for (value_reference, name) in [
        (vr::BOGIE_LEFT_Z, "bogie.left.z"),
        (vr::BOGIE_RIGHT_Z, "bogie.right.z"),
        (vr::BOGIE_LEFT_V, "bogie.left.v"),
        (vr::BOGIE_RIGHT_V, "bogie.right.v"),
        (vr::SUSPENSION_LEFT_F_EXT, "suspension.left.F_ext"),
        (vr::SUSPENSION_RIGHT_F_EXT, "suspension.right.F_ext"),
        (vr::CONTACT_LEFT_N, "contact.left.N"),
        (vr::CONTACT_RIGHT_N, "contact.right.N"),
        (vr::SUSPENSION_LEFT_F, "suspension.left.F"),
        (vr::SUSPENSION_RIGHT_F, "suspension.right.F"),
    ] {
        let row = TABLE.by_name(name).expect(name);
        assert_eq!(row.meta.value_reference, value_reference, "{name}");
    }
}

fn resources() -> PathBuf {
    // The repository's resources/ (two levels above this crate).
    std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../resources")
}

fn named(name: &str) -> u32 {
    TABLE.by_name(name).expect(name).meta.value_reference
}

/// The state derived from the table comes back whole: every settable row (parameters,
/// inputs), the internal fields and the simulation, so that the restored slave steps on
/// bit-identically; and the same bytes again when saved once more.
#[test]
fn serialized_state_round_trips_and_continues_bit_identically() {
    let mut a = WheelRailSlave::instantiate(Some(resources())).unwrap();
    a.set_real(named("wheel.left.flat.depth"), 0.2e-3).unwrap();
    a.set_integer(named("solver.method"), 2).unwrap();
    a.set_boolean(named("contact.saturation"), true).unwrap();
    a.set_string(named("wheel.right.profile_file"), "").unwrap();
    a.set_real(named("bogie.left.z"), 1e-4).unwrap();
    a.setup_experiment(None, 0.25, None).unwrap();
    a.exit_initialization_mode(&mut NoLog).unwrap();
    a.do_step(0.251, &mut NoLog).unwrap();
    a.set_input_derivative(named("bogie.left.z"), 1, 1e-3)
        .unwrap();
    let bytes = a.save_state();

    let mut b = WheelRailSlave::instantiate(None).unwrap();
    b.restore_state(&bytes).unwrap();
    assert_eq!(b.config(), a.config());
    assert_eq!(b.save_state(), bytes);
    a.do_step(0.252, &mut NoLog).unwrap();
    b.do_step(0.252, &mut NoLog).unwrap();
    for name in [
        "contact.left.N",
        "wheel.left.z",
        "track.distance",
        "bogie.left.z",
    ] {
        let (x, y) = (
            a.get_real(named(name)).unwrap(),
            b.get_real(named(name)).unwrap(),
        );
        assert_eq!(x.to_bits(), y.to_bits(), "{name}: {x} vs {y}");
    }
}

/// A forged state whose parameter lies outside its declared range, or whose layout is
/// another table's, is refused and leaves the slave unchanged.
#[test]
fn forged_states_are_refused_whole() {
    let mut a = WheelRailSlave::instantiate(Some(resources())).unwrap();
    // A value found once in the state (the default 0, automatic, is not).
    a.set_real(named("solver.rk4_step"), 1.234_567e-5).unwrap();
    let bytes = a.save_state();
    let step = a.config().solver.rk4_step.to_le_bytes();
    let at = bytes.windows(8).position(|w| w == step).unwrap();
    let mut forged = bytes.clone();
    forged[at..at + 8].copy_from_slice(&1.0f64.to_le_bytes());
    let e = a.restore_state(&forged).unwrap_err();
    assert!(
        e.message.contains("solver.rk4_step") && e.message.contains("outside"),
        "{e}"
    );
    let mut other_layout = bytes.clone();
    other_layout[4] ^= 1;
    let e = a.restore_state(&other_layout).unwrap_err();
    assert!(e.message.contains("layout"), "{e}");
    assert_eq!(a.save_state(), bytes);
}

/// Every parameter the model can name in an error is set by exactly one parameter row (the
/// row tagged with its key), every tag is such an id, and no Rust name is a variable name.
#[test]
fn every_param_id_names_exactly_one_parameter_row() {
    use wheelrail::names::ParamId;
    let rows = TABLE.rows();
    for id in ParamId::ALL {
        let tagged: Vec<_> = rows.iter().filter(|r| r.tag == Some(id.key())).collect();
        assert_eq!(tagged.len(), 1, "{id:?}");
        let row = tagged[0];
        assert_eq!(row.meta.causality, Causality::Parameter, "{id:?}");
        assert_eq!(errors::variable_name(id), Some(row.meta.name));
        assert!(TABLE.by_name(&id.rust_name()).is_none(), "{id}");
        if let Some(side) = id.side() {
            assert!(
                row.meta.name.contains(side.name()),
                "{id:?}: {}",
                row.meta.name
            );
        }
    }
    assert!(rows
        .iter()
        .filter_map(|r| r.tag)
        .all(|tag| ParamId::from_key(tag).is_some()));
}

/// A setting is spelled `variable = code` with the code the row's setter takes back to
/// the same setting.
#[test]
fn settings_are_spelled_with_the_codes_their_rows_take() {
    use wheelrail::model::params::{CurveDirection, IrregularityInput, TrackModelKind};
    use wheelrail::names::{ParamNames, Setting};
    use wheelrail::simulation::IntegratorKind;
    let settings = [
        Setting::TrackModel(TrackModelKind::Lumped),
        Setting::TrackModel(TrackModelKind::Discrete),
        Setting::SolverMethod(IntegratorKind::Rk4),
        Setting::SolverMethod(IntegratorKind::Dopri5),
        Setting::CurveDirection(CurveDirection::Left),
        Setting::CurveDirection(CurveDirection::Right),
        Setting::CurveDirection(CurveDirection::Straight),
        Setting::IrregularityInput(IrregularityInput::RawDeviation),
        Setting::IrregularityInput(IrregularityInput::Trajectory),
        Setting::IrregularityInput(IrregularityInput::FilteredTrajectory),
    ];
    for setting in settings {
        let text = errors::FmiNames.setting(setting);
        let (name, code) = text.split_once(" = ").expect(&text);
        assert_eq!(Some(name), errors::variable_name(setting.param()), "{text}");
        let mut s = WheelRailSlave::instantiate(None).unwrap();
        s.set_integer(named(name), code.parse().expect(&text))
            .unwrap();
        let p = &s.config().parameters;
        let now = match setting {
            Setting::SolverMethod(_) => Setting::SolverMethod(s.config().solver.kind),
            Setting::CurveDirection(_) => Setting::CurveDirection(p.curve_direction),
            Setting::IrregularityInput(_) => Setting::IrregularityInput(p.irregularity_input),
            Setting::TrackModel(_) => Setting::TrackModel(p.track_model),
        };
        assert_eq!(now, setting, "{text}");
    }
}

/// One error of each family the model reports, as the importer reads it: named by the FMU
/// variables (the same text as when the model spelled FMI names itself), while the model's
/// own `Display` names the Rust fields.
#[test]
fn model_errors_of_each_family_name_the_fmu_variables() {
    use wheelrail::model::hertz::{hertz_contact, ContactGeometry};
    use wheelrail::model::params::{CurveDirection, IrregularityInput, Parameters};
    use wheelrail::model::profile::{Polygon, WheelProfile};
    use wheelrail::model::system::{ModelError, WheelsetTrack};
    use wheelrail::names::Side;
    let message = |e: &ModelError| {
        let m = errors::model_error_message(e);
        assert!(
            !m.contains("Parameters::") && !m.contains("SolverSettings::"),
            "{m}"
        );
        m
    };
    // Parameters.
    let mut p = Parameters::default();
    p.curve_direction = CurveDirection::Straight;
    let e = WheelsetTrack::new(p, None).unwrap_err();
    assert_eq!(
        message(&e),
        "parameter track.cant = 0.12: must be 0 on straight track (track.curve_direction = 0)"
    );
    assert!(!e.to_string().contains("track."), "{e}");
    assert!(e.to_string().contains("Parameters::cant"), "{e}");
    let mut p = Parameters::default();
    p.shear_modulus = 0.6 * p.young_modulus; // nu < 0
    let m = message(&WheelsetTrack::new(p, None).unwrap_err());
    assert!(
        m.starts_with("parameter material.shear_modulus = ")
            && m.contains("with material.young_modulus must lie in [0, 0.5)"),
        "{m}"
    );
    // Hertz contact.
    let geometry = ContactGeometry {
        wheel_rolling_radius: 0.43,
        wheel_transverse_radius: f64::INFINITY,
        rail_rolling_radius: f64::INFINITY,
        rail_crown_radius: -0.3,
    };
    let source = hertz_contact(&geometry, 210e9, 0.3).unwrap_err();
    let e = ModelError::Hertz {
        side: Side::Right,
        source,
    };
    let m = message(&e);
    assert!(
        m.starts_with("Hertz contact of the right wheel: wheel.right.rail_crown_radius must"),
        "{m}"
    );
    // Wheel profile.
    let polygon = Polygon {
        order: 0,
        amplitude: 1e-4,
        phase: 0.0,
    };
    let source = WheelProfile::new(0.43, None, None, Some(polygon)).unwrap_err();
    let e = ModelError::Profile {
        side: Side::Left,
        source,
    };
    let m = message(&e);
    assert!(
        m.contains("parameter wheel.left.polygon.order = 0: must be >= 1"),
        "{m}"
    );
    assert!(!e.to_string().contains("wheel.left"), "{e}");
    // Contact patch: a 10 cm wheel whose contact is longer than a quarter turn.
    let mut p = Parameters::default();
    p.irregularity_input = IrregularityInput::FilteredTrajectory;
    p.left.rolling_radius = 0.1;
    p.left.irregularity.flat_depth = 2e-4;
    p.left.hertz_override = Some(HertzContact {
        k_h: 9e10,
        a1: 1e-2,
        b1: 1e-2,
    });
    let e = WheelsetTrack::new(p, None).unwrap_err();
    let m = message(&e);
    assert!(
        m.starts_with("contact filter of the left wheel (contact.irregularity_input = 2)")
            && m.contains("use contact.irregularity_input = 1, or a smaller wheel.left.hertz.a1"),
        "{m}"
    );
    assert!(
        e.to_string()
            .contains("Parameters::irregularity_input = IrregularityInput::Trajectory"),
        "{e}"
    );
    // Two settings that do not combine: DOPRI5 over the discrete track, built for real.
    let mut p = Parameters::default();
    p.track_model = wheelrail::model::params::TrackModelKind::Discrete;
    let settings = wheelrail::simulation::SolverSettings {
        kind: wheelrail::simulation::IntegratorKind::Dopri5,
        ..Default::default()
    };
    let e = match wheelrail::simulation::Simulation::new(p, &settings, None, 0.0) {
        Err(e) => e,
        Ok(_) => panic!("DOPRI5 over the discrete track must be refused"),
    };
    assert!(matches!(e, ModelError::Dopri5OverDiscreteTrack), "{e:?}");
    assert_eq!(
        message(&e),
        "solver.method = 2 is not available with track.model = 1 (cross-constraint track \
         solver): the discretely supported track is stepped with its own fixed-step scheme \
         (docs/track.md section 8); use solver.method = 1 and set solver.track_step"
    );
    assert!(
        e.to_string()
            .contains("SolverSettings::kind = IntegratorKind::Dopri5 is not available with"),
        "{e}"
    );
}

#[test]
fn every_discrete_track_field_names_a_parameter_row() {
    use wheelrail::model::track::DiscreteTrackParameters;
    type Spoil = fn(&mut DiscreteTrackParameters);
    // Each field made invalid alone: validate() must name it, and the adapter's name for
    // it must be a parameter row of the table.
    let cases: [(&str, Spoil); 20] = [
        ("rail_young_modulus", |p| p.rail_young_modulus = f64::NAN),
        ("rail_shear_modulus", |p| p.rail_shear_modulus = f64::NAN),
        ("rail_density", |p| p.rail_density = f64::NAN),
        ("rail_area", |p| p.rail_area = f64::NAN),
        ("rail_second_moment", |p| p.rail_second_moment = f64::NAN),
        ("rail_shear_coefficient", |p| {
            p.rail_shear_coefficient = f64::NAN
        }),
        ("sleeper_spacing", |p| p.sleeper_spacing = f64::NAN),
        ("sleepers", |p| p.sleepers = 0),
        ("pad_stiffness", |p| p.pad_stiffness = f64::NAN),
        ("pad_damping", |p| p.pad_damping = f64::NAN),
        ("sleeper_mass", |p| p.sleeper_mass = f64::NAN),
        ("sleeper_roll_inertia", |p| {
            p.sleeper_roll_inertia = f64::NAN
        }),
        ("rail_seat_half_distance", |p| {
            p.rail_seat_half_distance = f64::NAN
        }),
        ("ballast_half_distance", |p| {
            p.ballast_half_distance = f64::NAN
        }),
        ("ballast_stiffness", |p| p.ballast_stiffness = f64::NAN),
        ("ballast_damping", |p| p.ballast_damping = f64::NAN),
        ("wheel_start", |p| p.wheel_start = f64::NAN),
        ("observation_position", |p| {
            p.observation_position = f64::NAN
        }),
        ("elements_per_span", |p| p.elements_per_span = 0),
        ("mode_cutoff_frequency", |p| {
            p.mode_cutoff_frequency = f64::NAN
        }),
    ];
    assert_eq!(cases.len(), errors::TRACK_FIELD_NAMES.len());
    for (field, spoil) in cases {
        let mut p = DiscreteTrackParameters::default();
        spoil(&mut p);
        let e = p.validate().expect_err(field);
        assert_eq!(e.field, field);
        let (_, name) = errors::TRACK_FIELD_NAMES
            .iter()
            .find(|(f, _)| *f == field)
            .unwrap_or_else(|| panic!("{field} has no FMI name"));
        let row = TABLE
            .by_name(name)
            .unwrap_or_else(|| panic!("{name} is no row"));
        assert_eq!(row.meta.causality, Causality::Parameter, "{name}");
    }
}

/// An output outside the fast check's `Outputs` (the sleeper's support force, computed from
/// the pad) that is not finite while every state variable and every `Outputs` field is
/// finite is still caught after a step, and named.
#[test]
fn a_non_finite_support_force_is_caught_and_named() {
    use wheelrail::model::system::Z_S;
    let mut a = WheelRailSlave::instantiate(Some(resources())).unwrap();
    for side in ["left", "right"] {
        a.set_string(named(&format!("wheel.{side}.profile_file")), "")
            .unwrap();
    }
    a.setup_experiment(None, 0.0, None).unwrap();
    a.exit_initialization_mode(&mut NoLog).unwrap();
    assert_eq!(a.first_non_finite(), None);
    let sim = a.simulation.as_ref().unwrap();
    let mut x = *sim.state();
    // Finite, but the pad force k_rz (z_r - z_seat) overflows to infinity.
    x[Z_S] = 1e305;
    let forged = Simulation::restored(
        sim.model.parameters.clone(),
        &a.config.solver,
        [None, None],
        sim.time(),
        x,
    )
    .unwrap();
    assert!(forged.state().iter().all(|v| v.is_finite()));
    assert!(outputs_finite(&forged.outputs()));
    a.simulation = Some(forged);
    a.cached = None;
    let what = a
        .first_non_finite()
        .expect("the support force is not finite");
    assert!(what.contains("sleeper.left.support_force"), "{what}");
}

/// With the automatic RK4 step (the default) and a speed change during the run (to 0.2
/// m/s, where the step shrinks below 1.25e-4 s), a saved state restored into a new
/// instance steps on bit-identically: the step is a function of the parameters alone.
#[test]
fn automatic_step_after_a_speed_change_restores_bit_identically() {
    let mut a = WheelRailSlave::instantiate(Some(resources())).unwrap();
    assert_eq!(a.config().solver.rk4_step, 0.0, "the default is automatic");
    a.setup_experiment(None, 0.0, None).unwrap();
    a.exit_initialization_mode(&mut NoLog).unwrap();
    a.do_step(0.01, &mut NoLog).unwrap();
    let step_of = |s: &WheelRailSlave| match &s.simulation.as_ref().unwrap().integrator {
        wheelrail::simulation::Integrator::Rk4(r) => r.step_size(),
        wheelrail::simulation::Integrator::Dopri5(_) => unreachable!(),
    };
    assert_eq!(step_of(&a), wheelrail::simulation::FAST_RK4_STEP);
    a.set_real(named("vehicle.speed"), 0.2).unwrap();
    a.do_step(0.02, &mut NoLog).unwrap();
    let slow = step_of(&a);
    assert!(slow < wheelrail::simulation::FAST_RK4_STEP, "{slow}");
    let bytes = a.save_state();
    let mut b = WheelRailSlave::instantiate(None).unwrap();
    b.restore_state(&bytes).unwrap();
    assert_eq!(step_of(&b).to_bits(), slow.to_bits());
    for t in [0.03, 0.04] {
        a.do_step(t, &mut NoLog).unwrap();
        b.do_step(t, &mut NoLog).unwrap();
    }
    for name in ["contact.left.N", "wheel.left.z", "track.distance"] {
        let (x, y) = (
            a.get_real(named(name)).unwrap(),
            b.get_real(named(name)).unwrap(),
        );
        assert_eq!(x.to_bits(), y.to_bits(), "{name}: {x} vs {y}");
    }
}
