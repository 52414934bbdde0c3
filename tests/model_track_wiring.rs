//! The wheelset model over either track (docs/track.md, section 8): the lumped track's path
//! unchanged, the discrete track's static start and fixed-step scheme.

use std::path::PathBuf;

use wheelrail::model::equilibrium::static_equilibrium;
use wheelrail::model::params::{Parameters, TrackModelKind};
use wheelrail::model::system::{WheelsetTrack, DOF, Z_RL, Z_W};
use wheelrail::model::track::TrackModel;
use wheelrail::simulation::{IntegratorKind, Simulation, SolverSettings};
use wheelrail::solver::Rk4;
use wheelrail_fmu::variables::Config;

fn resources() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("resources")
}

/// The default passage (the FMU's default configuration: 0.5 s at 50 km/h with the shipped
/// profiles) in communication steps of 1 ms: the normal loads after every step.
fn passage(sim: &mut Simulation, t_end: f64) -> Vec<[f64; 2]> {
    let mut loads = Vec::new();
    let steps = (t_end / 1e-3).round() as usize;
    for k in 1..=steps {
        sim.advance_to(k as f64 * 1e-3).unwrap();
        let o = sim.outputs();
        loads.push([o.wheels[0].normal_force, o.wheels[1].normal_force]);
    }
    loads
}

#[test]
fn lumped_track_is_the_previous_code_path_bit_for_bit() {
    let p = Config::default().effective_parameters();
    assert_eq!(p.track_model, TrackModelKind::Lumped, "the default track");
    // Equal steps (the located events and corners are the simulation layer's, held to the
    // convergence order by tests/simulation.rs).
    let settings = SolverSettings {
        locate_events: false,
        ..SolverSettings::default()
    };
    let mut sim = Simulation::new(p.clone(), &settings, Some(&resources()), 0.0).unwrap();
    assert!(sim.track.is_none());
    let new = passage(&mut sim, 0.5);
    // The path before the discrete track existed, written out: the model, its static
    // equilibrium and RK4 on the 12 states.
    let mut model = WheelsetTrack::new(p, Some(&resources())).unwrap();
    model.set_distance_rolled(0.0, 0.0);
    let mut x = static_equilibrium(&mut model, 0.0).unwrap().state;
    let mut rk4 = Rk4::new(settings.rk4_step).unwrap();
    let mut t = 0.0;
    let mut old = Vec::new();
    for k in 1..=500 {
        rk4.advance(&model, &mut t, &mut x, k as f64 * 1e-3)
            .unwrap();
        let o = model.outputs(t, &x);
        old.push([o.wheels[0].normal_force, o.wheels[1].normal_force]);
    }
    assert_eq!(new.len(), old.len());
    for (k, (a, b)) in new.iter().zip(&old).enumerate() {
        assert_eq!(a[0].to_bits(), b[0].to_bits(), "left N at step {k}");
        assert_eq!(a[1].to_bits(), b[1].to_bits(), "right N at step {k}");
    }
    let peak = old.iter().map(|n| n[0].max(n[1])).fold(0.0, f64::max);
    assert!(peak > 70e3, "the passage is excited (peak {peak} N)");
}

fn discrete(mut p: Parameters) -> Parameters {
    p.track_model = TrackModelKind::Discrete;
    p
}

#[test]
fn discrete_track_starts_at_rest_on_its_static_flexibility() {
    // Slow (5 mm rolled in the 50 ms below): the static flexibility hardly changes.
    let slow = Parameters {
        speed: 0.1,
        ..Parameters::default()
    };
    let p = discrete(slow.clone());
    let lumped = Simulation::new(slow, &SolverSettings::default(), None, 0.0).unwrap();
    let mut sim = Simulation::new(p, &SolverSettings::default(), None, 0.0).unwrap();
    let coupling = sim.track.as_ref().expect("the discrete track");
    let loads = coupling.loads();
    let o = sim.outputs();
    let lo = lumped.outputs();
    for ((w, l), load) in o.wheels.iter().zip(&lo.wheels).zip(loads) {
        // The loads are the wheelset's balance, nearly independent of the track.
        let n = w.normal_force;
        assert!(
            (n - l.normal_force).abs() < 1e-6 * n,
            "{n} vs {}",
            l.normal_force
        );
        assert!((n - load).abs() < 1e-6 * n, "{n} vs {load}");
    }
    // The rail under the wheels is the static deflection -F N.
    let f = coupling.track.static_flexibility(0.0);
    let x = *sim.state();
    for i in 0..2 {
        let w = -(f[i][0] * loads[0] + f[i][1] * loads[1]);
        assert!(
            (x[Z_RL + i] - w).abs() < 1e-9 * w.abs(),
            "{} vs {w}",
            x[Z_RL + i]
        );
    }
    // At rest it stays at rest (round wheels, no input, nearly no motion along the track).
    let z0 = x[Z_W];
    sim.advance_to(0.05).unwrap();
    let x = *sim.state();
    // (the flexibility rises away from the sleeper, 3 % over the 0.3 m to mid-span, with
    // a kink over the sleeper: 5 mm change it by ~5e-4)
    assert!((x[Z_W] - z0).abs() < 2e-3 * z0.abs(), "{} vs {z0}", x[Z_W]);
    assert!(x[DOF + Z_W].abs() < 1e-4, "{}", x[DOF + Z_W]);
    let o = sim.outputs();
    for (w, load) in o.wheels.iter().zip(loads) {
        let n = w.normal_force;
        assert!((n - load).abs() < 0.02 * load, "{n} vs {load}");
    }
}

#[test]
fn discrete_track_refuses_dopri5() {
    let settings = SolverSettings {
        kind: IntegratorKind::Dopri5,
        ..SolverSettings::default()
    };
    let err = Simulation::new(discrete(Parameters::default()), &settings, None, 0.0).unwrap_err();
    assert!(
        matches!(
            err,
            wheelrail::model::system::ModelError::Dopri5OverDiscreteTrack
        ),
        "{err:?}"
    );
    assert!(
        err.to_string()
            .contains("SolverSettings::kind = IntegratorKind::Dopri5 is not available with"),
        "{err}"
    );
}

#[test]
fn discrete_scheme_is_second_order() {
    // A 0.3 mm flat at 80 km/h: the load history at three steps, errors at a common time.
    let mut p = discrete(Parameters::default());
    p.speed = 80.0 / 3.6;
    for w in [&mut p.left, &mut p.right] {
        w.irregularity.flat_depth = 0.3e-3;
        w.irregularity.flat_length = (16.0 * w.rolling_radius * 0.3e-3).sqrt();
        w.irregularity.flat_position = 0.1;
    }
    let run = |h: f64| {
        let settings = SolverSettings {
            track_step: h,
            ..SolverSettings::default()
        };
        let mut sim = Simulation::new(p.clone(), &settings, None, 0.0).unwrap();
        let mut out = Vec::new();
        for k in 1..=40 {
            sim.advance_to(k as f64 * 1e-3).unwrap();
            out.push(sim.state()[Z_W]);
        }
        out
    };
    let a = run(1e-4);
    let b = run(5e-5);
    let c = run(2.5e-5);
    let err = |u: &[f64], v: &[f64]| {
        u.iter()
            .zip(v)
            .map(|(x, y)| (x - y).abs())
            .fold(0.0, f64::max)
    };
    let (e1, e2) = (err(&a, &b), err(&b, &c));
    eprintln!(
        "wheelset bounce errors on halving: {e1:.3e}, {e2:.3e}, ratio {}",
        e1 / e2
    );
    assert!(e1 / e2 > 3.0 && e1 / e2 < 5.5, "ratio {}", e1 / e2);
}
