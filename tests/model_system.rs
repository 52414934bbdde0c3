//! The equations of motion against independent truths: exact static equilibrium, symmetry,
//! energy balance, convergence order, the two-mass limit of the linearisation, and the
//! quasi-static limit of a wheel-flat passage.

use wheelrail::model::linear::jacobian;
use wheelrail::model::params::{CurveDirection, Parameters, StaticLoads};
use wheelrail::model::static_equilibrium;
use wheelrail::model::system::{State, WheelsetTrack, DOF, PHI_S, PHI_W, Z_RL, Z_RR, Z_S, Z_W};
use wheelrail::names::{ParamId, Side};
use wheelrail::simulation::{IntegratorKind, Simulation, SolverSettings};

fn straight(mut p: Parameters) -> Parameters {
    p.curve_direction = CurveDirection::Straight;
    p.cant = 0.0;
    p
}

fn rel(a: f64, b: f64) -> f64 {
    (a - b).abs() / b.abs().max(1e-300)
}

/// Closed-form contact loads from the wheelset's vertical force balance and its roll-moment
/// balance about the centre: N_L + N_R = F_A + F_B + W - m a_c phi_w (the seed's curve
/// term), (d_c/2)(N_L - N_R) = d_s (F_A - F_B).
fn closed_form_contact_loads(model: &WheelsetTrack, phi_w: f64) -> (f64, f64) {
    let p = &model.parameters;
    let [fa, fb] = model.static_loads;
    let curve = p.wheelset_mass * p.signed_centripetal_acceleration() * phi_w;
    let total = fa + fb + model.wheelset_weight - curve;
    let difference = p.suspension_half_distance / (0.5 * p.contact_distance) * (fa - fb);
    (0.5 * (total + difference), 0.5 * (total - difference))
}

fn check_equilibrium(p: Parameters) {
    let mut model = WheelsetTrack::new(p, None).unwrap();
    let eq = static_equilibrium(&mut model, 0.0).unwrap();
    let x = eq.state;
    let force_scale = model.static_loads[0] + model.static_loads[1] + model.wheelset_weight;
    // Every derivative zero: velocities exactly, accelerations times mass to 1e-9 of the loads.
    let dx = model.derivative(0.0, &x);
    let p = &model.parameters;
    let masses = [
        p.wheelset_mass,
        p.wheelset_roll_inertia,
        p.rail_mass,
        p.rail_mass,
        p.sleeper_mass,
        p.sleeper_roll_inertia,
    ];
    for k in 0..DOF {
        assert_eq!(dx[k], 0.0);
        let residual = (dx[DOF + k] * masses[k]).abs();
        assert!(
            residual <= 1e-9 * force_scale,
            "state {k}: residual {residual:e} N vs scale {force_scale:e}"
        );
    }
    // Contact loads against the closed form.
    let o = model.outputs(0.0, &x);
    let (nl, nr) = closed_form_contact_loads(&model, x[PHI_W]);
    assert!(
        rel(o.wheels[0].normal_force, nl) < 1e-9,
        "{} vs {nl}",
        o.wheels[0].normal_force
    );
    assert!(
        rel(o.wheels[1].normal_force, nr) < 1e-9,
        "{} vs {nr}",
        o.wheels[1].normal_force
    );
    // Series springs: pad compression N / k_rz, ballast: the sleeper on two end springs.
    let n = [nl, nr];
    for i in 0..2 {
        let side = 1.0 - 2.0 * i as f64;
        let seat = x[Z_S] + side * p.rail_seat_half_distance * x[PHI_S];
        let pad_compression = seat - x[Z_RL + i];
        assert!(rel(pad_compression, n[i] / p.pad_stiffness) < 1e-9);
    }
    let k_b = p.ballast_stiffness;
    assert!(rel(x[Z_S], -(nl + nr) / (2.0 * k_b)) < 1e-9);
    let phi_s =
        p.rail_seat_half_distance * (nr - nl) / (2.0 * k_b * p.ballast_half_distance.powi(2));
    assert!((x[PHI_S] - phi_s).abs() <= 1e-9 * phi_s.abs().max(1e-12));
    // Hertz: the wheel is the approach below the rail at each contact.
    for i in 0..2 {
        let w = &model.wheels[i];
        let delta = w.hertz.penetration(n[i]);
        assert!(rel(o.wheels[i].penetration, delta) < 1e-8);
    }
    // Suspensions carry exactly their static loads.
    for i in 0..2 {
        assert!(rel(o.wheels[i].suspension_force_on_bogie, model.static_loads[i]) < 1e-12);
    }
}

#[test]
fn static_equilibrium_default_curve_is_exact() {
    check_equilibrium(Parameters::default());
}

#[test]
fn static_equilibrium_unequal_given_loads_on_straight_track() {
    let mut p = straight(Parameters::default());
    p.static_loads = StaticLoads::Given {
        left: 70_000.0,
        right: 45_000.0,
    };
    check_equilibrium(p.clone());
    // The contact loads differ by (d_s / (d_c/2)) (F_A - F_B), not by F_A - F_B.
    let mut model = WheelsetTrack::new(p, None).unwrap();
    let x = static_equilibrium(&mut model, 0.0).unwrap().state;
    let o = model.outputs(0.0, &x);
    let dn = o.wheels[0].normal_force - o.wheels[1].normal_force;
    assert!(rel(dn, 1.21 / 0.755 * 25_000.0) < 1e-9, "dN = {dn}");
}

#[test]
fn curve_loads_the_inner_wheel_below_balance_speed() {
    let p = Parameters::default();
    let (fa, fb) = p.static_suspension_loads();
    let total = p.coach_mass / 4.0 * p.track_normal_specific_force();
    assert!(rel(fa + fb, total) < 1e-12);
    // 50 km/h is below the 55 km/h balance speed: excess cant loads the inner (left) side.
    assert!(fa > fb, "F_A = {fa}, F_B = {fb}");
    let expected = -p.coach_mass / 4.0 * p.uncompensated_lateral_acceleration() * p.coach_cg_height
        / p.suspension_half_distance;
    assert!(rel(fa - fb, expected) < 1e-12);
}

#[test]
fn identical_profiles_on_straight_track_stay_symmetric() {
    let mut p = straight(Parameters::default());
    for w in [&mut p.left, &mut p.right] {
        w.irregularity.polygon_order = 7;
        w.irregularity.polygon_amplitude = 50e-6;
        w.irregularity.polygon_phase = 0.3;
        w.irregularity.flat_depth = 0.2e-3;
        w.irregularity.flat_position = 1.0;
    }
    let mut sim = Simulation::new(p, &SolverSettings::default(), None, 0.0).unwrap();
    let mut max_difference: f64 = 0.0;
    let mut max_force: f64 = 0.0;
    for k in 1..=400 {
        sim.advance_to(k as f64 * 2.5e-4).unwrap();
        let x = sim.state();
        assert_eq!(x[PHI_W], 0.0, "wheelset roll at step {k}");
        assert_eq!(x[PHI_S], 0.0, "sleeper roll at step {k}");
        let o = sim.outputs();
        max_difference = max_difference
            .max((o.wheels[0].normal_force - o.wheels[1].normal_force).abs())
            .max((x[Z_RL] - x[Z_RR]).abs());
        max_force = max_force.max(o.wheels[0].normal_force);
    }
    assert_eq!(max_difference, 0.0);
    assert!(max_force > 60e3, "the irregularity excites the system");
}

#[test]
fn rk4_is_fourth_order_on_the_full_nonlinear_model() {
    let mut p = Parameters::default();
    p.left.irregularity.polygon_order = 7;
    p.left.irregularity.polygon_amplitude = 40e-6;
    p.right.irregularity.polygon_order = 8;
    p.right.irregularity.polygon_amplitude = 30e-6;
    p.right.irregularity.polygon_phase = 1.0;
    let t_end = 0.02;
    let at = |h: f64| {
        let settings = SolverSettings {
            rk4_step: h,
            ..SolverSettings::default()
        };
        let mut sim = Simulation::new(p.clone(), &settings, None, 0.0).unwrap();
        sim.advance_to(t_end).unwrap();
        *sim.state()
    };
    // Scaled error norm: each state relative to its own magnitude over the run.
    let x1 = at(1e-4);
    let x2 = at(5e-5);
    let x3 = at(2.5e-5);
    let x4 = at(1.25e-5);
    let norm = |a: &State, b: &State| {
        (0..12)
            .map(|k| ((a[k] - b[k]) / x4[k].abs().max(1e-9)).powi(2))
            .sum::<f64>()
            .sqrt()
    };
    let e1 = norm(&x1, &x2);
    let e2 = norm(&x2, &x3);
    let e3 = norm(&x3, &x4);
    let r1 = e1 / e2;
    let r2 = e2 / e3;
    eprintln!(
        "RK4 error ratios on halving: {r1:.2}, {r2:.2} (errors {e1:.3e}, {e2:.3e}, {e3:.3e})"
    );
    assert!((14.0..=18.0).contains(&r1), "ratio {r1}");
    assert!((14.0..=18.0).contains(&r2), "ratio {r2}");
}

fn disturbed_undamped(mut p: Parameters, roll: bool) -> (WheelsetTrack, State) {
    p = straight(p);
    p.primary_damping = 0.0;
    p.pad_damping = 0.0;
    p.ballast_damping = 0.0;
    let mut model = WheelsetTrack::new(p, None).unwrap();
    let mut x = static_equilibrium(&mut model, 0.0).unwrap().state;
    x[DOF + Z_W] = 0.01;
    x[DOF + Z_RL] = -0.02;
    x[DOF + Z_RR] = -0.02;
    if roll {
        x[DOF + PHI_W] = 0.01;
        x[DOF + PHI_S] = -0.003;
    }
    (model, x)
}

/// Largest energy drift over 0.1 s of free vibration without damping, J.
fn energy_drift(rk4_step: f64) -> (f64, f64) {
    let (model, x0) = disturbed_undamped(Parameters::default(), false);
    let settings = SolverSettings {
        rk4_step,
        ..SolverSettings::default()
    };
    let mut sim = Simulation::new(model.parameters.clone(), &settings, None, 0.0).unwrap();
    sim.set_time_and_state(0.0, x0);
    let e0 = sim.model.mechanical_energy(&x0);
    let kinetic0 = 0.5 * 1200.0 * 0.01f64.powi(2) + 70.0 * 0.02f64.powi(2);
    let mut max_drift: f64 = 0.0;
    for k in 1..=200 {
        sim.advance_to(k as f64 * 5e-4).unwrap();
        let e = sim.model.mechanical_energy(sim.state());
        max_drift = max_drift.max((e - e0).abs());
    }
    (max_drift, kinetic0)
}

#[test]
fn energy_is_conserved_without_damping_to_integrator_accuracy() {
    // Symmetric bounce on straight track: no roll, hence no creep force doing work.
    let (drift, kinetic) = energy_drift(1e-5);
    let (drift_half, _) = energy_drift(5e-6);
    eprintln!(
        "energy drift {drift:.3e} J (h = 1e-5 s), {drift_half:.3e} J (h = 5e-6 s), of kinetic {kinetic:.3e} J"
    );
    assert!(drift < 1e-5 * kinetic, "drift {drift:e} J");
    // The drift is the integrator's: it falls at least as h^4 when the step is halved.
    assert!(drift / drift_half > 12.0, "ratio {}", drift / drift_half);
}

#[test]
fn energy_decreases_monotonically_with_damping() {
    let (mut model, x0) = disturbed_undamped(Parameters::default(), true);
    let mut p = model.parameters.clone();
    p.primary_damping = 1.96e4;
    p.pad_damping = 7.5e4;
    p.ballast_damping = 5.88e4;
    model = WheelsetTrack::new(p.clone(), None).unwrap();
    let _ = static_equilibrium(&mut model, 0.0).unwrap();
    let mut sim = Simulation::new(p, &SolverSettings::default(), None, 0.0).unwrap();
    sim.set_time_and_state(0.0, x0);
    let mut previous = sim.model.mechanical_energy(&x0);
    let first = previous;
    for k in 1..=400 {
        sim.advance_to(k as f64 * 1e-4).unwrap();
        let e = sim.model.mechanical_energy(sim.state());
        assert!(
            e <= previous + 1e-12 * first.abs(),
            "energy rose at step {k}: {previous} -> {e}"
        );
        previous = e;
    }
    assert!(previous < first);
}

/// With the ballast made rigid the sleeper is clamped, and the symmetric (bounce) motion is
/// two masses: the wheelset m_w on the suspension 2 k_cz and the contacts 2 k_H to the
/// rails 2 m_r, which sit on the pads 2 k_rz. The antisymmetric (roll) motion is the same
/// with inertias and arms. Both 2x2 problems are solved by hand.
#[test]
fn linearised_frequencies_match_the_two_mass_limit() {
    let mut p = straight(Parameters::default());
    p.ballast_stiffness = 1e16;
    let mut model = WheelsetTrack::new(p.clone(), None).unwrap();
    let x = static_equilibrium(&mut model, 0.0).unwrap().state;
    let n = model.outputs(0.0, &x).wheels[0].normal_force;
    let k_h = model.wheels[0].hertz.k_h;
    // Linearised Hertz stiffness dN/d(delta) = (3/2) K_H^(2/3) N^(1/3).
    let k_contact = 1.5 * k_h.powf(2.0 / 3.0) * n.cbrt();
    let two_mass = |m1: f64, m2: f64, k1: f64, k12: f64, k2: f64| {
        // det([k1 + k12 - w2 m1, -k12; -k12, k12 + k2 - w2 m2]) = 0
        let a = m1 * m2;
        let b = -(m1 * (k12 + k2) + m2 * (k1 + k12));
        let c = (k1 + k12) * (k12 + k2) - k12 * k12;
        let disc = (b * b - 4.0 * a * c).sqrt();
        [(-b - disc) / (2.0 * a), (-b + disc) / (2.0 * a)]
    };
    let bounce = two_mass(
        p.wheelset_mass,
        2.0 * p.rail_mass,
        2.0 * p.primary_stiffness,
        2.0 * k_contact,
        2.0 * p.pad_stiffness,
    );
    // Roll: wheelset inertia I_w; rail "inertia" 2 m_r h^2 with h = d_c/2 taken as the
    // antisymmetric rail coordinate z_r = h theta; pads at the rails.
    let h = 0.5 * p.contact_distance;
    let roll = two_mass(
        p.wheelset_roll_inertia,
        2.0 * p.rail_mass * h * h,
        2.0 * p.primary_stiffness * p.suspension_half_distance.powi(2),
        2.0 * k_contact * h * h,
        2.0 * p.pad_stiffness * h * h,
    );
    // Eigenvalues of the stiffness block of the Jacobian: d(acc)/d(q) = -M^-1 K.
    let j = jacobian(&model, 0.0, &x);
    let stiffness = j.fixed_view::<DOF, DOF>(DOF, 0).into_owned();
    let mut omega2: Vec<f64> = stiffness
        .complex_eigenvalues()
        .iter()
        .map(|l| -l.re)
        .collect();
    omega2.sort_by(f64::total_cmp);
    let mut expected = vec![bounce[0], bounce[1], roll[0], roll[1]];
    expected.sort_by(f64::total_cmp);
    // The two largest belong to the (rigid) ballast.
    for (k, e) in expected.iter().enumerate() {
        let f = omega2[k].sqrt() / (2.0 * std::f64::consts::PI);
        let fe = e.sqrt() / (2.0 * std::f64::consts::PI);
        eprintln!("mode {k}: {f:.4} Hz (hand: {fe:.4} Hz)");
        assert!(
            rel(omega2[k], *e) < 1e-5,
            "mode {k}: {} vs {}",
            omega2[k],
            e
        );
    }
}

fn flat_parameters(speed: f64, depth: f64) -> Parameters {
    let mut p = Parameters::default();
    p.speed = speed;
    p.left.irregularity.flat_depth = depth;
    // Flat centre reached after 0.05 m of rolling.
    p.left.irregularity.flat_position = 0.05 / p.left.rolling_radius;
    p
}

fn flat_peak_for(p: Parameters, settings: SolverSettings, dt_out: f64) -> (f64, f64) {
    let speed = p.speed;
    let length = (16.0 * p.left.rolling_radius * p.left.irregularity.flat_depth).sqrt();
    let t_end = (0.05 + length) / speed + 0.01;
    let mut sim = Simulation::new(p, &settings, None, 0.0).unwrap();
    let static_n = sim.outputs().wheels[0].normal_force;
    let mut peak: f64 = 0.0;
    let n = (t_end / dt_out).ceil() as usize;
    for k in 1..=n {
        sim.advance_to(k as f64 * dt_out).unwrap();
        peak = peak.max(sim.outputs().wheels[0].normal_force);
    }
    (peak, static_n)
}

fn flat_peak(speed: f64, depth: f64, settings: SolverSettings, dt_out: f64) -> (f64, f64) {
    flat_peak_for(flat_parameters(speed, depth), settings, dt_out)
}

/// The peak of the quasi-static solution (static balance at each position of the flat with
/// the coach fixed), found independently of any time integration.
fn quasi_static_peak(p: Parameters) -> f64 {
    let mut model = WheelsetTrack::new(p, None).unwrap();
    let mut x = static_equilibrium(&mut model, 0.0).unwrap().state;
    let mut peak: f64 = 0.0;
    let length = (16.0 * 0.43 * model.parameters.left.irregularity.flat_depth).sqrt();
    let t_end = (0.05 + length) / model.speed();
    for k in 0..=2000 {
        let t = k as f64 / 2000.0 * t_end;
        x = wheelrail::model::quasi_static_state(&mut model, t, &x)
            .unwrap()
            .state;
        peak = peak.max(model.outputs(t, &x).wheels[0].normal_force);
    }
    peak
}

/// The same flat on both wheels at the same place: the wheelset does not roll, so no
/// creep force acts (with roll, the lateral creep moment `f22 r^2 dphi/ds` does not vanish
/// as v -> 0: the creepage r dphi/dt / v is rate-independent, like friction).
fn twin_flats(speed: f64, depth: f64) -> Parameters {
    let mut p = flat_parameters(speed, depth);
    p.right.irregularity = p.left.irregularity.clone();
    p
}

/// The quasi-static limit of a passage over twin flats, with the seed's contact (the raw
/// deviation, exactly 0 outside the flat, so the quasi-static peak is the static load to
/// rounding) or with the trajectory (whose cubic interpolant dips below 0 by at most
/// ~1e-9 m next to the flat's edges: docs/wheel_trajectory.md, section 4).
fn check_flat_peak_tends_to_the_static_load(seed: bool, quasi_tolerance: f64) {
    let settings = SolverSettings::default();
    let depth = 0.3e-3;
    let contact = |p: Parameters| if seed { p.with_seed_contact() } else { p };
    let mut peaks = Vec::new();
    for speed in [2.0, 0.5, 0.05] {
        let (peak, static_n) = flat_peak_for(contact(twin_flats(speed, depth)), settings, 1e-3);
        peaks.push((speed, peak, static_n));
    }
    let quasi = quasi_static_peak(contact(twin_flats(0.05, depth)));
    let (fast_peak, fast_static) = flat_peak_for(contact(twin_flats(15.0, depth)), settings, 1e-5);
    let slow_static = peaks[2].2;
    eprintln!("seed contact {seed}: quasi-static peak {quasi:.6} N (static {slow_static:.6} N), peaks (speed, peak, static): {peaks:?}, at 15 m/s {fast_peak:.1} N");
    // The quasi-static solution never exceeds the static load: dropping into the flat
    // unloads the suspension.
    assert!(
        rel(quasi, slow_static) < quasi_tolerance,
        "{quasi} vs {slow_static}"
    );
    let excess: Vec<f64> = peaks.iter().map(|(_, p, s)| p / s - 1.0).collect();
    assert!(
        excess[2] < 1e-3,
        "peak at 0.05 m/s exceeds static by {}",
        excess[2]
    );
    assert!(
        excess[0] > excess[1] && excess[1] > excess[2],
        "excess falls with speed: {excess:?}"
    );
    assert!(
        fast_peak > 1.3 * fast_static,
        "a flat at speed is an impact"
    );
}

#[test]
fn flat_peak_tends_to_the_static_load_as_speed_tends_to_zero() {
    check_flat_peak_tends_to_the_static_load(true, 1e-12);
}

#[test]
fn flat_peak_tends_to_the_static_load_with_the_trajectory_input() {
    check_flat_peak_tends_to_the_static_load(false, 1e-6);
}

#[test]
fn rk4_and_dopri5_agree_with_a_fine_reference_on_a_flat() {
    let dt_out = 1e-5;
    let reference = SolverSettings {
        rk4_step: 1e-6,
        ..SolverSettings::default()
    };
    let (peak_ref, _) = flat_peak(13.89, 0.3e-3, reference, dt_out);
    let (peak_rk4, _) = flat_peak(13.89, 0.3e-3, SolverSettings::default(), dt_out);
    let dopri = SolverSettings {
        kind: IntegratorKind::Dopri5,
        relative_tolerance: 1e-8,
        absolute_tolerance: 1e-12,
        ..SolverSettings::default()
    };
    let (peak_dp, _) = flat_peak(13.89, 0.3e-3, dopri, dt_out);
    eprintln!("peak N: reference {peak_ref:.3}, RK4 {peak_rk4:.3}, DOPRI5 {peak_dp:.3}");
    assert!(rel(peak_rk4, peak_ref) < 1e-4);
    assert!(rel(peak_dp, peak_ref) < 1e-4);
}

#[test]
fn speed_change_keeps_the_distance_continuous() {
    let mut sim =
        Simulation::new(Parameters::default(), &SolverSettings::default(), None, 0.0).unwrap();
    sim.advance_to(0.01).unwrap();
    let s1 = sim.outputs().distance;
    sim.set_speed(20.0).unwrap();
    assert_eq!(sim.outputs().distance, s1);
    sim.advance_to(0.02).unwrap();
    let s2 = sim.outputs().distance;
    assert!(rel(s2, s1 + 20.0 * 0.01) < 1e-12);
}

#[test]
fn invalid_parameters_are_refused_by_name() {
    let cases: Vec<(Box<dyn Fn(&mut Parameters)>, ParamId)> = vec![
        (Box::new(|p| p.wheelset_mass = 0.0), ParamId::WheelsetMass),
        (Box::new(|p| p.pad_stiffness = -1.0), ParamId::PadStiffness),
        (Box::new(|p| p.speed = f64::NAN), ParamId::Speed),
        (
            Box::new(|p| p.left.rolling_radius = 0.0),
            ParamId::WheelRadius(Side::Left),
        ),
        (
            Box::new(|p| p.right.irregularity.flat_depth = -1e-3),
            ParamId::FlatDepth(Side::Right),
        ),
        (
            Box::new(|p| p.curve_radius = f64::INFINITY),
            ParamId::CurveRadius,
        ),
        (
            Box::new(|p| {
                p.curve_direction = CurveDirection::Straight;
                p.cant = 0.1
            }),
            ParamId::Cant,
        ),
    ];
    for (mutate, id) in cases {
        let mut p = Parameters::default();
        mutate(&mut p);
        let e = p.validate().unwrap_err();
        assert_eq!(e.param, id, "{e}");
        // Display names the Rust field, and the typed id says which one.
        assert!(e.to_string().contains(&id.rust_name()), "{e}");
        assert!(WheelsetTrack::new(p, None).is_err());
    }
}
