//! The contact input wired into the model (docs/model.md, sections 2.1-2.3): the wheel-centre
//! trajectory fed to the Hertz spring, the new (chord) flat, the longitudinal creepage with
//! and without the seed's roll-rate term, and the saturated creep law, each against an
//! independent truth (closed forms, the module functions called directly, the seed's own
//! formulation one switch away).

use std::f64::consts::TAU;
use std::sync::Arc;

use wheelrail::model::flat::{ChordFlat, FlatShape};
use wheelrail::model::params::{ParameterError, Requirement};
use wheelrail::model::profile::MeasuredProfile;
use wheelrail::model::trajectory::{
    contact_patch_filter, profile_envelope, rolling_envelope, TrajectoryOptions,
    DEFAULT_FILTER_POINTS,
};
use wheelrail::model::{IrregularityInput, ModelError, Parameters, WheelsetTrack};
use wheelrail::names::{ParamId, Side};
use wheelrail::simulation::{Simulation, SolverSettings};

const R: f64 = 0.43;

fn resources() -> std::path::PathBuf {
    std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("resources")
}

/// `count` distances over one revolution, off the nodes (an irrational step).
fn probes(count: usize) -> impl Iterator<Item = f64> {
    let c = TAU * R;
    (0..count).map(move |k| c * ((k as f64 * 0.618_033_988_749_895 + 0.123) % 1.0))
}

fn model(p: Parameters) -> WheelsetTrack {
    WheelsetTrack::new(p, Some(&resources())).expect("model builds")
}

/// The defaults are the physically consistent formulation; the seed's is one call away.
#[test]
fn defaults_and_the_seed_formulation() {
    let p = Parameters::default();
    assert_eq!(p.irregularity_input, IrregularityInput::Trajectory);
    assert!(p.saturation && !p.roll_rate_creepage);
    assert_eq!(p.friction_coefficient, 0.3);
    let seed = Parameters::seed();
    assert_eq!(seed.irregularity_input, IrregularityInput::RawDeviation);
    assert!(!seed.saturation && seed.roll_rate_creepage);
    // Nothing else differs.
    assert_eq!(
        Parameters {
            irregularity_input: p.irregularity_input,
            saturation: p.saturation,
            roll_rate_creepage: p.roll_rate_creepage,
            ..seed
        },
        p
    );
    for code in 0..3 {
        assert_eq!(IrregularityInput::from_code(code).unwrap().code(), code);
    }
    assert_eq!(IrregularityInput::from_code(3), None);
}

/// A round wheel: the trajectory input is exactly zero, as is the raw deviation, and no curve
/// is stored for it.
#[test]
fn round_wheel_gives_a_zero_trajectory() {
    let m = model(Parameters::default());
    for wheel in &m.wheels {
        assert!(wheel.contact_input.is_none());
        for s in probes(1000) {
            assert_eq!(wheel.input(s), 0.0);
            assert_eq!(wheel.input_and_slope(s), (0.0, 0.0));
        }
    }
    let x = wheelrail::model::static_equilibrium(&mut m.clone(), 0.0)
        .unwrap()
        .state;
    let o = m.outputs(0.3, &x);
    assert!(o
        .wheels
        .iter()
        .all(|w| w.trajectory == 0.0 && w.irregularity == 0.0));
}

/// The model's input equals the module's rolling envelope (and, for input 2, its contact-patch
/// filter at the nominal static load) of the same full profile, computed here separately;
/// with input 0 it is the raw deviation, and the output `trajectory` equals `irregularity`.
#[test]
fn the_model_feeds_the_contact_with_the_selected_input() {
    let mut p = Parameters::default();
    p.left.irregularity.profile_file = Some("profiles/synthetic_left.csv".into());
    p.left.irregularity.polygon_order = 7;
    p.left.irregularity.polygon_amplitude = 2e-5;
    p.right.irregularity.flat_depth = 4e-4;
    p.right.irregularity.flat_shape = FlatShape::Chord;
    p.trajectory.nodes = 1024;
    let raw = model(Parameters {
        irregularity_input: IrregularityInput::RawDeviation,
        ..p.clone()
    });
    let trajectory = model(p.clone());
    let filtered = model(Parameters {
        irregularity_input: IrregularityInput::FilteredTrajectory,
        ..p.clone()
    });
    let loads = p.nominal_contact_loads();
    for (i, load) in loads.iter().enumerate() {
        let profile = &raw.wheels[i].profile;
        let envelope = profile_envelope(profile, p.trajectory).unwrap();
        let a = raw.wheels[i].hertz.a1 * load.cbrt();
        let patch = contact_patch_filter(envelope.curve(), a, DEFAULT_FILTER_POINTS).unwrap();
        assert!(raw.wheels[i].contact_input.is_none());
        for s in probes(2000).map(|s| s + 3.0 * TAU * R) {
            let eps = profile.radial_deviation(s);
            assert_eq!(raw.wheels[i].input(s), eps);
            assert_eq!(trajectory.wheels[i].input(s), envelope.value(s));
            assert_eq!(trajectory.wheels[i].profile.radial_deviation(s), eps);
            assert_eq!(filtered.wheels[i].input(s), patch.value(s));
        }
    }
    // The outputs: `irregularity` is the raw deviation in every case, `trajectory` the input.
    let t = 0.1234;
    let s = trajectory.distance_rolled(t);
    let x = wheelrail::model::static_equilibrium(&mut trajectory.clone(), 0.0)
        .unwrap()
        .state;
    for (m, expected) in [
        (&raw, raw.irregularities(s)),
        (&trajectory, [0, 1].map(|i| trajectory.wheels[i].input(s))),
    ] {
        let o = m.outputs(t, &x);
        for (i, (w, expected)) in o.wheels.iter().zip(expected).enumerate() {
            assert_eq!(w.irregularity, raw.irregularities(s)[i]);
            assert_eq!(w.trajectory, expected);
        }
    }
    // The chord flat's trajectory is not its deviation: the wheel pivots over its edges.
    let gap = probes(2000)
        .map(|s| (trajectory.wheels[1].input(s) - raw.wheels[1].input(s)).abs())
        .fold(0.0, f64::max);
    assert!(gap > 1e-4, "{gap:e}");
}

/// A new (chord) flat through the model: the input is the closed-form pivot about the nearer
/// edge, `eps_t = r (1 - cos(alpha - |u|/r))` (docs/wheel_trajectory.md, section 2.1), the
/// depth follows from the length by the chord relation, and the raw deviation is the chord.
#[test]
fn chord_flat_trajectory_through_the_model_matches_the_closed_form() {
    let length = 0.05;
    let position = 2.0;
    let mut p = Parameters::default();
    let irr = &mut p.left.irregularity;
    irr.flat_shape = FlatShape::Chord;
    irr.flat_length = length;
    irr.flat_position = position;
    let m = model(p);
    let alpha = (0.5 * length / R).asin();
    let depth = R - (R * R - 0.25 * length * length).sqrt();
    let wheel = &m.wheels[0];
    let chord = wheel.profile.chord_flat.expect("a chord flat");
    assert!((chord.depth() - depth).abs() < 1e-15, "{}", chord.depth());
    assert!(wheel.profile.flat.is_none());
    let c = TAU * R;
    let mut worst: f64 = 0.0;
    for s in probes(20_000) {
        let u = (s - position * R + 0.5 * c).rem_euclid(c) - 0.5 * c;
        let x = alpha - u.abs() / R;
        let closed = if x > 0.0 { R * (1.0 - x.cos()) } else { 0.0 };
        worst = worst.max((wheel.input(s) - closed).abs());
        // The raw deviation is the chord: r - (r - d) / cos(phi) inside the flat.
        let phi = u / R;
        let eps = if phi.abs() < alpha {
            R - (R - depth) / phi.cos()
        } else {
            0.0
        };
        assert!((wheel.profile.radial_deviation(s) - eps).abs() < 1e-15);
    }
    // The interpolation error at the default 4096 nodes (docs/wheel_trajectory.md, section 4).
    assert!(worst < 2e-8, "{worst:e}");
    // The centre: the full depth, a corner with slopes -+sin(alpha).
    let centre = position * R;
    assert!((wheel.input(centre) - depth).abs() < 1e-12);
    let curve = wheel.contact_input.as_ref().unwrap();
    let corners = curve.corners();
    assert_eq!(corners.len(), 1, "{corners:?}");
    assert!((corners[0] - centre).abs() < 1e-9);
    let (_, ahead) = wheel.input_and_slope(centre + 1e-9);
    let (_, behind) = wheel.input_and_slope(centre - 1e-9);
    assert!((ahead + alpha.sin()).abs() < 1e-6 && (behind - alpha.sin()).abs() < 1e-6);
}

/// A long smooth deviation, the eccentric (1st-order) out-of-roundness `e cos(theta)`: the
/// trajectory equals the deviation within `e^2 / (2 r)` (docs/wheel_trajectory.md, section 2),
/// and its rate output is the slope times the speed.
#[test]
fn first_order_out_of_roundness_gives_the_deviation_within_dev_squared_over_r() {
    let e = 5e-4;
    let mut p = Parameters::default();
    p.left.irregularity.polygon_order = 1;
    p.left.irregularity.polygon_amplitude = e;
    let m = model(p);
    let wheel = &m.wheels[0];
    let bound = e * e / (2.0 * R);
    let mut largest: f64 = 0.0;
    for s in probes(20_000) {
        let gap = wheel.profile.radial_deviation(s) - wheel.input(s);
        // Never above the profile, and no further below than the second-order term.
        // (The third-order term is ~e/r of the second.)
        assert!(
            gap >= -1e-12 && gap <= bound * (1.0 + 4.0 * e / R) + 1e-12,
            "s {s}: {gap:e}"
        );
        largest = largest.max(gap);
    }
    assert!(largest > 0.9 * bound, "{largest:e} vs {bound:e}");
    // wheel.left.trajectory's derivative output: v d eps_t / ds.
    let x = wheelrail::model::static_equilibrium(&mut m.clone(), 0.0)
        .unwrap()
        .state;
    for t in [0.01, 0.05, 0.2] {
        let s = m.distance_rolled(t);
        let rate = m.output_rates(t, &x).wheels[0].trajectory;
        let h = 1e-6;
        let fd = (wheel.input(s + h) - wheel.input(s - h)) / (2.0 * h) * m.speed();
        assert!(
            (rate - fd).abs() < 1e-6 * m.speed() * e / R,
            "{rate} vs {fd}"
        );
    }
}

/// The envelope never lies above the profile, for the shipped synthetic profiles with a flat
/// and a polygon on top (to the interpolation error between the nodes, which reaches 4e-9 m
/// next to the kinks of the piecewise-linear measured profile), and
/// stays within a few micrometres of it on average (the wheel follows the long waves).
#[test]
fn envelope_never_above_the_profile_of_the_default_scenario() {
    let mut p = Parameters::default();
    for (i, side) in ["left", "right"].iter().enumerate() {
        let irr = &mut p.wheel_mut(i).irregularity;
        irr.profile_file = Some(format!("profiles/synthetic_{side}.csv").into());
        irr.flat_depth = 5e-4;
        irr.flat_position = 4.0;
        irr.polygon_order = 9;
        irr.polygon_amplitude = 3e-5;
    }
    let m = model(p);
    for wheel in &m.wheels {
        let mut total = 0.0;
        for s in probes(50_000) {
            let gap = wheel.profile.radial_deviation(s) - wheel.input(s);
            assert!(
                gap >= -1e-8,
                "s = {s}: trajectory above the profile by {:e}",
                -gap
            );
            total += gap;
        }
        let mean = total / 50_000.0;
        assert!(mean > 0.0 && mean < 5e-6, "mean gap {mean:e} m");
    }
}

/// A restored model (measured profiles given, no file read) rebuilds the same contact input
/// as the one that read the files.
#[test]
fn restored_models_rebuild_the_same_trajectory() {
    let mut p = Parameters::default();
    p.left.irregularity.profile_file = Some("profiles/synthetic_left.csv".into());
    p.right.irregularity.flat_depth = 3e-4;
    p.right.irregularity.flat_shape = FlatShape::Chord;
    p.trajectory.nodes = 1024;
    let read = model(p.clone());
    let measured = MeasuredProfile::from_file(
        &resources().join("profiles/synthetic_left.csv"),
        p.left.rolling_radius,
    )
    .unwrap();
    let restored =
        WheelsetTrack::with_measured_profiles(p, [Some(Arc::new(measured)), None]).unwrap();
    assert_eq!(read.wheels, restored.wheels);
    assert!(restored.wheels.iter().all(|w| w.contact_input.is_some()));
}

/// Chord flats refused by name: depth and length both given but not a chord of this wheel,
/// longer than the diameter.
#[test]
fn inconsistent_chord_flats_are_refused_naming_the_parameter() {
    let mut p = Parameters::default();
    p.right.irregularity.flat_shape = FlatShape::Chord;
    p.right.irregularity.flat_depth = 3e-4;
    p.right.irregularity.flat_length = 0.03;
    let e = WheelsetTrack::new(p.clone(), None).unwrap_err();
    assert!(
        matches!(
            e,
            ModelError::Parameter(ParameterError {
                param: ParamId::FlatLength(Side::Right),
                requirement: Requirement::ChordRelation(Side::Right),
                ..
            })
        ),
        "{e:?}"
    );
    assert!(e.to_string().contains("chord flat"), "{e}");
    // The consistent length passes.
    p.right.irregularity.flat_length = ChordFlat::length_for_depth(R, 3e-4);
    assert!(WheelsetTrack::new(p.clone(), None).is_ok());
    p.right.irregularity.flat_depth = 0.0;
    p.right.irregularity.flat_length = 0.9;
    let e = WheelsetTrack::new(p, None).unwrap_err();
    assert!(
        matches!(
            e,
            ModelError::Parameter(ParameterError {
                param: ParamId::FlatLength(Side::Right),
                requirement: Requirement::ChordShorterThanDiameter,
                ..
            })
        ),
        "{e:?}"
    );
    assert!(e.to_string().contains("diameter"), "{e}");
}

/// The stored trajectory of the default rounded flat converges with the grid: the peak normal
/// force of a 0.3 mm flat at 80 km/h, and the trajectory itself against 16384 nodes.
#[test]
fn trajectory_grid_converges() {
    let run = |nodes: usize| {
        let mut p = Parameters {
            speed: 80.0 / 3.6,
            ..Parameters::default()
        };
        p.left.irregularity.flat_depth = 3e-4;
        p.left.irregularity.flat_position = 0.05 / R;
        p.trajectory.nodes = nodes;
        let mut sim = Simulation::new(p, &SolverSettings::default(), None, 0.0).unwrap();
        let mut peak: f64 = 0.0;
        for k in 1..=800 {
            sim.advance_to(k as f64 * 1e-5).unwrap();
            peak = peak.max(sim.outputs().wheels[0].normal_force);
        }
        (peak, sim.model.wheels[0].contact_input.clone().unwrap())
    };
    let (reference_peak, reference) = run(16384);
    let mut previous = f64::INFINITY;
    for nodes in [1024, 2048, 4096] {
        let (peak, curve) = run(nodes);
        let gap = probes(20_000)
            .map(|s| (curve.value(s) - reference.value(s)).abs())
            .fold(0.0, f64::max);
        let peak_error = (peak / reference_peak - 1.0).abs();
        eprintln!("{nodes} nodes: trajectory within {gap:.3e} m of 16384 nodes, peak N {peak:.1} N ({peak_error:.2e})");
        assert!(gap < previous, "{nodes}: {gap:e} after {previous:e}");
        previous = gap;
        if nodes == 4096 {
            assert!(gap < 2e-8, "{gap:e}");
            assert!(peak_error < 1e-3, "{peak_error:e}");
        }
    }
}

/// The rounded flat of the default length `L = sqrt(16 r d)` curves more than the wheel at
/// its centre (`2 pi^2 d / L^2 = 1.23 / r`): the wheel bridges its middle, the trajectory has
/// one corner there and drops less than the depth; a flat with `L^2 > 2 pi^2 r d` is
/// followed to the full depth. Checked against a brute-force envelope.
#[test]
fn default_rounded_flat_is_bridged_at_its_centre() {
    let d = 3e-4;
    let length = (16.0 * R * d).sqrt();
    let mut p = Parameters::default();
    p.left.irregularity.flat_depth = d;
    p.left.irregularity.flat_position = 1.0;
    let m = model(p);
    let wheel = &m.wheels[0];
    let centre = 1.0 * R;
    let drop = wheel.input(centre);
    // Brute force: the highest point of the outline under the centre.
    let eps = |theta: f64| wheel.profile.radial_deviation(R * theta);
    let theta0 = 1.0;
    let brute = (0..=200_000)
        .map(|k| {
            let phi = -0.1 + 0.2 * k as f64 / 200_000.0;
            (R - eps(theta0 + phi)) * phi.cos()
        })
        .fold(f64::MIN, f64::max);
    assert!(
        (R - brute - drop).abs() < 1e-10,
        "{drop:e} vs {:e}",
        R - brute
    );
    assert!(drop < 0.99 * d && drop > 0.9 * d, "{drop:e} of {d:e}");
    let corners = wheel.contact_input.as_ref().unwrap().corners();
    assert_eq!(corners.len(), 1);
    assert!((corners[0] - centre).abs() < 1e-6 * length);
    eprintln!(
        "rounded flat d = {d:e} m, L = {length:.4} m: trajectory depth {drop:.6e} m ({:.4} d)",
        drop / d
    );
    // Long enough to be followed (here L^2 = 1.44 x 2 pi^2 r d): the full depth, no corner.
    let followed = rolling_envelope(R, TrajectoryOptions::default(), |theta| {
        let u = (R * (theta - 1.0) + 0.5 * TAU * R).rem_euclid(TAU * R) - 0.5 * TAU * R;
        let l = (2.0 * std::f64::consts::PI.powi(2) * R * d).sqrt() * 1.2;
        if u.abs() < 0.5 * l {
            0.5 * d * (1.0 + (TAU * u / l).cos())
        } else {
            0.0
        }
    })
    .unwrap();
    assert!(
        (followed.value(centre) - d).abs() < 1e-10,
        "{:e} vs {d:e}, corners {:?}",
        followed.value(centre),
        followed.curve().corners()
    );
    assert!(followed.curve().corners().is_empty());
}
