//! The simulation layer's stepping (src/simulation.rs): integrator steps end on the corners
//! of the wheel-centre trajectory (docs/performance.md, "Steps that end on the corners"),
//! checked against RK4's own convergence order, the step budget and a corner-free run.

use wheelrail::model::flat::FlatShape;
use wheelrail::model::{IrregularityInput, Parameters};
use wheelrail::simulation::{Integrator, IntegratorKind, Simulation, SolverSettings};
use wheelrail::solver::SolverError;

/// A new (chord) flat of 0.05 mm on the left wheel at 80 km/h, trajectory input: the
/// envelope pivots over the flat's centre, a corner once per revolution; shallow enough
/// that the wheel keeps contact (a contact loss and landing, `N ~ delta^1.5` switching on,
/// is a kink no step placement known in advance can meet).
fn new_flat() -> Parameters {
    let mut p = Parameters {
        speed: 80.0 / 3.6,
        irregularity_input: IrregularityInput::Trajectory,
        ..Parameters::default()
    };
    p.left.irregularity.flat_depth = 0.05e-3;
    p.left.irregularity.flat_shape = FlatShape::Chord;
    // A coarser trajectory grid keeps the debug-build test quick.
    p.trajectory.nodes = 1024;
    p
}

fn rk4(step: f64) -> SolverSettings {
    SolverSettings {
        kind: IntegratorKind::Rk4,
        rk4_step: step,
        ..SolverSettings::default()
    }
}

fn simulation(p: &Parameters, settings: &SolverSettings) -> Simulation {
    Simulation::new(p.clone(), settings, None, 0.0).expect("builds")
}

/// The corner times in `[0, t_end]` found by walking `next_input_corner`.
fn corner_times(sim: &Simulation, t_end: f64) -> Vec<f64> {
    let mut out = Vec::new();
    let mut t = 0.0;
    for _ in 0..1000 {
        let c = sim.model.next_input_corner(t);
        if c > t_end {
            break;
        }
        assert!(c > t, "the next corner after {t} s is {c} s");
        out.push(c);
        t = c;
    }
    out
}

/// Left normal force at each communication point of `dt` up to `t_end`.
fn normal_forces(sim: &mut Simulation, dt: f64, t_end: f64) -> Vec<f64> {
    let n = (t_end / dt).round() as usize;
    (1..=n)
        .map(|k| {
            sim.advance_to(k as f64 * dt).expect("advances");
            sim.outputs().wheels[0].normal_force
        })
        .collect()
}

fn max_difference(a: &[f64], b: &[f64]) -> f64 {
    a.iter()
        .zip(b)
        .map(|(x, y)| (x - y).abs())
        .fold(0.0, f64::max)
}

/// The corners the simulation stops at are the stored curve's, one per revolution of the
/// flat wheel, at `s = s_c + k 2 pi r`, and the round right wheel adds none.
#[test]
fn corners_are_the_trajectory_corners_once_per_revolution() {
    let p = new_flat();
    let sim = simulation(&p, &rk4(1e-5));
    let curve = sim.model.wheels[0]
        .contact_input
        .as_ref()
        .expect("a stored trajectory");
    assert!(sim.model.wheels[1].contact_input.is_none());
    let corners = curve.corners();
    assert!(!corners.is_empty());
    let t_end = 0.3;
    let times = corner_times(&sim, t_end);
    let period = curve.period();
    let v = p.speed;
    // Independently: every corner position plus whole periods, divided by the speed.
    let mut expected: Vec<f64> = (0..10)
        .flat_map(|k| corners.iter().map(move |c| (c + k as f64 * period) / v))
        .filter(|&t| t > 0.0 && t <= t_end)
        .collect();
    expected.sort_by(f64::total_cmp);
    assert_eq!(times.len(), expected.len());
    for (t, e) in times.iter().zip(&expected) {
        assert!((t - e).abs() <= 1e-12, "corner at {t} s, expected {e} s");
    }
}

/// With the steps ending on the corners RK4 keeps its fourth order across the flat:
/// halving the step divides the error by ~16 (observed order >= 3.3 between 4e-5 and
/// 2e-5 s and between 2e-5 and 1e-5 s; 3.9 and 3.6 measured), against a reference at
/// 1e-6 s. Stepping over the corner instead gave orders 5.8 and 1.1 and an error of 1.1e-5
/// at 1e-5 s, against 7.5e-8 here.
#[test]
fn rk4_keeps_fourth_order_across_a_new_flat() {
    let p = new_flat();
    let start = simulation(&p, &rk4(1e-5));
    // Up to 30 ms past the first corner: the pivot and the impact after it.
    let first = corner_times(&start, 1.0)[0];
    let dt = 1e-3;
    let t_end = ((first + 0.03) / dt).ceil() * dt;
    let run = |h: f64| {
        let mut sim = start.clone();
        sim.integrator = Integrator::new(&rk4(h)).unwrap();
        normal_forces(&mut sim, dt, t_end)
    };
    let reference = run(1e-6);
    let peak = reference.iter().cloned().fold(0.0, f64::max);
    let errors: Vec<f64> = [4e-5, 2e-5, 1e-5]
        .iter()
        .map(|&h| max_difference(&run(h), &reference) / peak)
        .collect();
    for w in errors.windows(2) {
        let order = (w[0] / w[1]).log2();
        assert!(order >= 3.3, "observed order {order} (errors {errors:?})");
    }
    assert!(errors[2] < 1e-6, "errors {errors:?}");
}

/// A run without corners (round wheels) is the plain fixed-step RK4, bit for bit: the
/// integrator's own `advance` on the same model.
#[test]
fn without_corners_the_steps_are_the_plain_rk4() {
    let mut p = new_flat();
    p.left.irregularity.flat_depth = 0.0;
    let mut sim = simulation(&p, &rk4(3e-5));
    assert_eq!(sim.model.next_input_corner(0.0), f64::INFINITY);
    let mut t = sim.time();
    let mut x = *sim.state();
    let mut plain = wheelrail::solver::Rk4::new(3e-5).unwrap();
    for k in 1..=20 {
        let target = k as f64 * 1e-3;
        sim.advance_to(target).unwrap();
        plain.advance(&sim.model, &mut t, &mut x, target).unwrap();
        assert_eq!(sim.time(), t);
        assert_eq!(sim.state(), &x);
    }
    assert_eq!(sim.rhs_evaluations(), plain.rhs_evaluations());
}

/// The budget of a call is the plain step count `ceil(span / h)` (as documented for the
/// FMU's `solver.max_steps`); each corner inside adds one step, and more corners than
/// `max_steps` in one call are refused before any work.
#[test]
fn corner_steps_and_the_budget() {
    let p = new_flat();
    let h = 1e-4;
    let probe = simulation(&p, &rk4(h));
    let corner = probe.model.next_input_corner(0.0);
    assert!(corner.is_finite());
    let mut fresh = simulation(&p, &rk4(h));
    // An interval of 10 whole steps with the corner in its middle.
    let t0 = corner - 5.5 * h;
    let t1 = t0 + 10.0 * h;
    fresh.advance_to(t0).unwrap();
    let (t, x) = (fresh.time(), *fresh.state());
    for (max_steps, accepted) in [(9, false), (10, true)] {
        let mut sim = simulation(
            &p,
            &SolverSettings {
                max_steps,
                ..rk4(h)
            },
        );
        sim.set_time_and_state(t, x);
        let before = sim.rhs_evaluations();
        let result = sim.advance_to(t1);
        if accepted {
            result.unwrap();
            assert_eq!(sim.time(), t1);
            assert_eq!(
                sim.rhs_evaluations() - before,
                4 * 11,
                "10 steps and the corner's"
            );
        } else {
            assert!(matches!(result, Err(SolverError::TooManySteps { .. })));
            assert_eq!((sim.time(), sim.state()), (t, &x));
            assert_eq!(sim.rhs_evaluations(), before);
        }
    }
    // Two plain steps over 3.4 revolutions (three corners), with a budget of two: refused.
    let rev = 2.0 * std::f64::consts::PI * p.left.rolling_radius / p.speed;
    let big = 1.7 * rev;
    let mut sim = simulation(
        &p,
        &SolverSettings {
            max_steps: 2,
            ..rk4(big)
        },
    );
    assert!(corner_times(&sim, 3.4 * rev).len() >= 3);
    let (t, x) = (sim.time(), *sim.state());
    let result = sim.advance_to(t + 3.4 * rev);
    assert!(
        matches!(result, Err(SolverError::TooManySteps { .. })),
        "{result:?}"
    );
    assert_eq!((sim.time(), sim.state()), (t, &x));
}

/// DOPRI5 stops at the corners too, and its segments share one budget of attempted steps:
/// with `max_steps` attempts a call never makes more, corners or not.
#[test]
fn dopri5_segments_share_the_attempt_budget() {
    let p = new_flat();
    let settings = SolverSettings {
        kind: IntegratorKind::Dopri5,
        relative_tolerance: 1e-6,
        max_steps: 40,
        ..SolverSettings::default()
    };
    let mut sim = simulation(&p, &settings);
    let first = corner_times(&sim, 1.0)[0];
    let t_end = ((first + 0.03) / 1e-3).ceil() * 1e-3;
    let attempts = |sim: &Simulation| match &sim.integrator {
        Integrator::Dopri5(d) => d.accepted_steps() + d.rejected_steps(),
        Integrator::Rk4(_) => unreachable!(),
    };
    let result = sim.advance_to(t_end);
    assert!(matches!(result, Err(SolverError::TooManySteps { .. })));
    assert!(attempts(&sim) <= 40, "{} attempts", attempts(&sim));
    // With room enough it lands, and agrees with RK4 at 1e-6 s.
    let mut sim = simulation(
        &p,
        &SolverSettings {
            max_steps: 1_000_000,
            ..settings
        },
    );
    let mut reference = simulation(&p, &rk4(1e-6));
    let a = normal_forces(&mut sim, 1e-3, t_end);
    let b = normal_forces(&mut reference, 1e-3, t_end);
    let peak = b.iter().cloned().fold(0.0, f64::max);
    assert!(max_difference(&a, &b) / peak < 1e-4);
}

fn automatic() -> SolverSettings {
    SolverSettings {
        rk4_step: 0.0,
        ..SolverSettings::default()
    }
}

fn rk4_step_of(sim: &Simulation) -> f64 {
    match &sim.integrator {
        Integrator::Rk4(r) => r.step_size(),
        Integrator::Dopri5(_) => unreachable!(),
    }
}

/// The automatic step (`rk4_step = 0`, `wheelrail::simulation::automatic_step`): at the
/// default parameters (50 and 80 km/h) 1.25e-4 s, the setting whose peak normal forces
/// `accuracy_cost` measures within 0.1 %; finer where the fastest mode of the linearised
/// model is faster (a light wheelset) or its stability limit is shorter (low speed, where a
/// fixed 1.25e-4 s would diverge). Either way a run stays finite, and the step is a function
/// of the parameters alone (a restored simulation gets the same step).
#[test]
fn the_automatic_step_is_fast_where_stable_and_stable_everywhere() {
    use wheelrail::simulation::{automatic_step, AUTO_STEP_RESOLUTION, FAST_RK4_STEP};
    for speed in [50.0 / 3.6, 80.0 / 3.6] {
        let p = Parameters {
            speed,
            ..new_flat()
        };
        let fast = simulation(&p, &automatic());
        assert_eq!(rk4_step_of(&fast), FAST_RK4_STEP);
        let s = fast.rk4_stability().unwrap();
        assert!(FAST_RK4_STEP <= 0.5 * s.max_stable_step, "{s:?}");
        assert!(
            FAST_RK4_STEP * s.spectral_radius <= AUTO_STEP_RESOLUTION,
            "{s:?}"
        );
    }
    for speed in [0.1, 0.3] {
        let slow = Parameters {
            speed,
            ..new_flat()
        };
        let mut sim = simulation(&slow, &automatic());
        let h = rk4_step_of(&sim);
        let stability = sim.rk4_stability().unwrap();
        assert_eq!(h.to_bits(), automatic_step(&stability).to_bits());
        assert!(h < FAST_RK4_STEP && h <= 0.5 * stability.max_stable_step * (1.0 + 1e-12));
        assert!(h * stability.spectral_radius <= AUTO_STEP_RESOLUTION * (1.0 + 1e-12));
        // A fixed 1.25e-4 s is unstable at 0.1 m/s (and refused); the automatic step runs.
        if speed == 0.1 {
            assert!(FAST_RK4_STEP > stability.max_stable_step);
        }
        sim.advance_to(0.05).unwrap();
        assert!(sim.state().iter().all(|v| v.is_finite()));
        // Choosing again (as after a speed change) solves the equilibrium on the model in
        // place and puts back what it changes: the same step, distance and reference.
        let before = (
            sim.model.distance_reference(),
            sim.model.suspension_reference,
        );
        assert_eq!(sim.retune_automatic_step().unwrap(), Some(h));
        assert_eq!(
            (
                sim.model.distance_reference(),
                sim.model.suspension_reference
            ),
            before
        );
        // Restored from its parts, the simulation chooses the same step.
        let restored = Simulation::restored(
            sim.model.parameters.clone(),
            &automatic(),
            [None, None],
            sim.time(),
            *sim.state(),
        )
        .unwrap();
        assert_eq!(rk4_step_of(&restored).to_bits(), h.to_bits());
    }
}

/// The larger of the two wheels' peak normal force over the communication points, N.
fn peak_normal_force(sim: &mut Simulation, dt: f64, t_end: f64) -> f64 {
    let n = (t_end / dt).round() as usize;
    (1..=n).fold(0.0, |peak: f64, k| {
        sim.advance_to(k as f64 * dt).expect("advances");
        let w = &sim.outputs().wheels;
        peak.max(w[0].normal_force).max(w[1].normal_force)
    })
}

/// Where the fastest mode is faster than the default's (a wheelset of a tenth of the
/// default mass: contact resonance at 6.1e3 rad/s instead of 4.5e3), the automatic step is
/// finer than 1.25e-4 s and the peak normal force over a 0.3 mm flat at 80 km/h is closer to
/// the converged reference (RK4 at 1e-6 s): measured 1.4e-3 against 2.9e-3 with a fixed
/// 1.25e-4 s; at the default masses both are 1.4e-4.
#[test]
fn the_automatic_step_follows_a_faster_contact_resonance() {
    let mut p = Parameters {
        speed: 80.0 / 3.6,
        irregularity_input: IrregularityInput::Trajectory,
        ..Parameters::default()
    };
    p.left.irregularity.flat_depth = 0.3e-3;
    let mut light = p.clone();
    light.wheelset_mass *= 0.1;
    let t_end = 0.3;
    let mut errors = Vec::new();
    for params in [p, light] {
        let base = simulation(&params, &automatic());
        let h = rk4_step_of(&base);
        let run = |step: f64| {
            let mut sim = base.clone();
            sim.integrator = Integrator::new(&rk4(step)).unwrap();
            peak_normal_force(&mut sim, 1e-3, t_end)
        };
        let reference = run(1e-6);
        let automatic = peak_normal_force(&mut base.clone(), 1e-3, t_end);
        let fixed = run(1.25e-4);
        errors.push((
            h,
            (automatic - reference).abs() / reference,
            (fixed - reference).abs() / reference,
        ));
    }
    let [(h0, auto0, fixed0), (h1, auto1, fixed1)] = errors[..] else {
        unreachable!()
    };
    assert_eq!(h0, 1.25e-4);
    assert_eq!(auto0, fixed0);
    assert!(auto0 < 1e-3, "{errors:?}");
    assert!(h1 < 0.85 * 1.25e-4, "{errors:?}");
    assert!(auto1 < 0.6 * fixed1 && auto1 < 2e-3, "{errors:?}");
}
