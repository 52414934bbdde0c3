//! Integration tests of the wheel-centre trajectory (src/model/trajectory.rs) and the chord
//! flat (src/model/flat.rs), against closed forms derived independently here
//! (docs/wheel_trajectory.md) and a brute-force contact search.

use std::f64::consts::{PI, TAU};
use std::sync::Arc;

use proptest::prelude::*;
use wheelrail::model::flat::{ChordFlat, FlatShape};
use wheelrail::model::profile::{
    MeasuredProfile, Polygon, ProfileError, ProfileParam, WheelFlat, WheelProfile,
};
use wheelrail::model::trajectory::{
    contact_patch_filter, profile_envelope, rolling_envelope, rolling_envelope_unpruned,
    PeriodicCurve, Trajectory, TrajectoryOptions, DEFAULT_FILTER_POINTS,
};

/// Wheel radius of the metro wheel, m.
const R: f64 = 0.43;

fn options(nodes: usize) -> TrajectoryOptions {
    TrajectoryOptions {
        nodes,
        ..TrajectoryOptions::default()
    }
}

/// `count` probe distances spread over one revolution, off the nodes (an irrational step).
fn probes(count: usize) -> impl Iterator<Item = f64> {
    let c = TAU * R;
    (0..count).map(move |k| c * ((k as f64 * 0.618_033_988_749_895 + 0.123) % 1.0))
}

/// Largest `|trajectory - reference|` over the probes, m.
fn max_error(t: &Trajectory, reference: impl Fn(f64) -> f64, count: usize) -> f64 {
    probes(count)
        .map(|s| (t.value(s) - reference(s)).abs())
        .fold(0.0, f64::max)
}

/// The centre height above a flat rail at wheel angle `theta0`, by brute force: the largest
/// `(r - eps(theta)) cos(theta - theta0)` over `points` angles within `half_width` rad, then
/// over 2000 angles around every sample within reach of that best (a maximum at a kink of
/// the profile, e.g. the edge of a new flat, is then found to 1e-9 of the sample spacing).
fn brute_force_height(
    eps: &impl Fn(f64) -> f64,
    theta0: f64,
    half_width: f64,
    points: usize,
) -> f64 {
    let spacing = 2.0 * half_width / points as f64;
    let g = |phi: f64| (R - eps(theta0 + phi)) * phi.cos();
    let coarse: Vec<(f64, f64)> = (0..=points)
        .map(|k| {
            let phi = -half_width + k as f64 * spacing;
            (phi, g(phi))
        })
        .collect();
    let best = coarse.iter().map(|c| c.1).fold(f64::MIN, f64::max);
    let mut refined = best;
    // Around every local maximum of the samples that may hide a higher point nearby.
    let candidates = (1..points).filter(|&k| {
        coarse[k].1 >= best - 1e-6
            && coarse[k].1 >= coarse[k - 1].1
            && coarse[k].1 >= coarse[k + 1].1
    });
    for phi in candidates.map(|k| coarse[k].0) {
        for k in 0..=2000 {
            refined = refined.max(g(phi - spacing + spacing * k as f64 / 1000.0));
        }
    }
    refined
}

/// The closed-form trajectory over a new (chord) flat of half-angle `alpha` centred at `s_c`
/// (derived in docs/wheel_trajectory.md): the wheel pivots about the nearer edge, whose
/// height is `r cos(alpha - |u|/r)`, so `eps_t = r (1 - cos(alpha - |u|/r))` for
/// `|u| < r alpha`, 0 outside; slope `-sign(u) sin(alpha - |u|/r)`.
fn chord_closed_form(alpha: f64, s_c: f64, s: f64) -> (f64, f64) {
    let c = TAU * R;
    let u = (s - s_c + 0.5 * c).rem_euclid(c) - 0.5 * c;
    let x = alpha - u.abs() / R;
    if x <= 0.0 {
        return (0.0, 0.0);
    }
    (R * (1.0 - x.cos()), -u.signum() * x.sin())
}

/// Bessel J1 by its integral `J1(x) = (1/pi) int_0^pi cos(tau - x sin(tau)) dtau`, trapezoid
/// rule on a periodic integrand (spectrally accurate), independent of the filter's quadrature.
fn bessel_j1(x: f64) -> f64 {
    let n = 4000;
    let h = PI / n as f64;
    let mut sum = 0.5 * ((0.0f64).cos() + (PI - x * PI.sin()).cos());
    for k in 1..n {
        let tau = k as f64 * h;
        sum += (tau - x * tau.sin()).cos();
    }
    sum * h / PI
}

#[test]
fn chord_flat_depth_and_length_from_either() {
    let d = 1e-3;
    let l = 2.0 * (2.0 * R * d - d * d).sqrt();
    let from_depth = ChordFlat::new(R, d, 0.0, 0.3).unwrap();
    assert!(
        (from_depth.length() - l).abs() <= 1e-15,
        "{}",
        from_depth.length()
    );
    let from_length = ChordFlat::new(R, 0.0, l, 0.3).unwrap();
    assert!(
        (from_length.depth() - d).abs() <= 1e-17,
        "{}",
        from_length.depth()
    );
    // The exact chord geometry: sin(alpha) = l / 2r, r cos(alpha) = r - d.
    let alpha = from_depth.half_angle();
    assert!((R * alpha.sin() - 0.5 * l).abs() <= 1e-16);
    assert!((R * alpha.cos() - (R - d)).abs() <= 1e-16);
    // Both given: consistent accepted, inconsistent refused naming the length.
    assert!(ChordFlat::new(R, d, l * (1.0 + 1e-9), 0.0).is_ok());
    match ChordFlat::new(R, d, 1.01 * l, 0.0) {
        Err(ProfileError::InvalidParameter { name, .. }) => {
            assert_eq!(name, ProfileParam::FlatLength)
        }
        other => panic!("{other:?}"),
    }
    // Both zero: no flat.
    let none = ChordFlat::new(R, 0.0, 0.0, 0.0).unwrap();
    assert_eq!(none.deviation_at_angle(0.0), 0.0);
    // Out of range.
    for (depth, length, position) in [
        (-1e-4, 0.0, 0.0),
        (f64::NAN, 0.0, 0.0),
        (0.05, 0.0, 0.0),
        (0.0, 2.0 * R, 0.0),
        (0.0, -0.1, 0.0),
        (0.0, 0.5, 0.0), // 0.5 m long: 0.08 m deep, beyond the deviation bound
        (1e-3, 0.0, f64::INFINITY),
    ] {
        assert!(
            ChordFlat::new(R, depth, length, position).is_err(),
            "{depth} {length} {position}"
        );
    }
    assert!(ChordFlat::new(0.0, 1e-3, 0.0, 0.0).is_err());
    assert_eq!(FlatShape::from_code(1), Some(FlatShape::Chord));
    assert_eq!(FlatShape::from_code(0), Some(FlatShape::Rounded));
    assert_eq!(FlatShape::from_code(2), None);
    assert_eq!(FlatShape::Chord.code(), 1);
}

#[test]
fn chord_flat_is_a_straight_cut() {
    let f = ChordFlat::new(R, 2e-3, 0.0, 1.0).unwrap();
    let alpha = f.half_angle();
    assert!((f.deviation_at_angle(1.0) - 2e-3).abs() <= 1e-16);
    for k in 0..=100 {
        let phi = alpha * (-0.999 + 1.998 * k as f64 / 100.0);
        let (eps, slope) = f.deviation_and_slope_at_angle(1.0 + phi);
        // Every point of the cut lies on the chord line at distance r - d from the centre.
        assert!(((R - eps) * phi.cos() - (R - 2e-3)).abs() <= 1e-15, "{phi}");
        // The slope is the derivative of the deviation.
        let dphi = 1e-7;
        let fd = (f.deviation_at_angle(1.0 + phi + dphi) - f.deviation_at_angle(1.0 + phi - dphi))
            / (2.0 * dphi);
        assert!((slope - fd).abs() <= 1e-8, "{phi}: {slope} vs {fd}");
    }
    // Continuous at the edges (zero just inside), zero outside, periodic.
    assert!(f.deviation_at_angle(1.0 + alpha * (1.0 - 1e-9)) <= 1e-11);
    assert_eq!(f.deviation_at_angle(1.0 + 1.001 * alpha), 0.0);
    assert_eq!(f.deviation_at_angle(1.0 - 1.001 * alpha), 0.0);
    assert!((f.deviation_at_angle(1.0 + 3.0 * TAU) - 2e-3).abs() <= 1e-15);
    assert!((f.radial_deviation(R * 1.0) - 2e-3).abs() <= 1e-15);
    assert!(f.deviation_at_angle(f64::NAN).is_nan());
}

#[test]
fn round_wheel_gives_exactly_zero() {
    let by_fn = rolling_envelope(R, options(1024), |_| 0.0).unwrap();
    let by_profile = profile_envelope(&WheelProfile::smooth(R), options(1024)).unwrap();
    for t in [&by_fn, &by_profile] {
        for (_, value, left, right) in t.curve().nodes() {
            assert_eq!((value, left, right), (0.0, 0.0, 0.0));
        }
        for s in probes(5000).chain([0.0, -3.0, 1e6]) {
            assert_eq!(t.evaluate(s), (0.0, 0.0), "{s}");
        }
        assert!(t.curve().corners().is_empty());
        assert_eq!(t.max_contact_offset(), 0.0);
    }
}

/// A new flat: the centre drops by the flat's full depth `r - sqrt(r^2 - (l/2)^2)` at the
/// flat's centre, pivoting about the edges, and the stored curve has its one corner there.
#[test]
fn chord_flat_trajectory_matches_the_closed_form() {
    let nodes = 4096;
    let h = TAU * R / nodes as f64;
    // One flat centred on a node (0) and one between nodes.
    for position in [0.0, 1.234_567] {
        let l = 0.05;
        let f = ChordFlat::new(R, 0.0, l, position).unwrap();
        let alpha = f.half_angle();
        let t = rolling_envelope(R, options(nodes), |theta| f.deviation_at_angle(theta)).unwrap();
        let s_c = R * position;
        let depth = R - (R * R - 0.25 * l * l).sqrt();
        let (centre, _) = t.evaluate(s_c);
        assert!((centre - depth).abs() <= 1e-12, "{centre} vs {depth}");
        // The pivot: slope +sin(alpha) before the centre, -sin(alpha) after.
        let corners = t.curve().corners();
        assert_eq!(corners.len(), 1, "{corners:?}");
        assert!((corners[0] - s_c).abs() <= 1e-9, "{corners:?} vs {s_c}");
        let before = t.evaluate(s_c - 1e-7).1;
        let after = t.evaluate(s_c + 1e-7).1;
        assert!((before - alpha.sin()).abs() <= 1e-6, "{before}");
        assert!((after + alpha.sin()).abs() <= 1e-6, "{after}");
        // Everywhere: the closed form, to the interpolation error at the edges, where only
        // the curvature jumps (by 1/r): a few hundredths of h^2 / r.
        let bound = 0.05 * h * h / R;
        let err = max_error(&t, |s| chord_closed_form(alpha, s_c, s).0, 20_000);
        assert!(err <= bound, "max error {err:e} > {bound:e}");
        // At the nodes the values and slopes are the envelope's own (no interpolation).
        for (s, value, left, right) in t.curve().nodes() {
            let (v, m) = chord_closed_form(alpha, s_c, s);
            assert!((value - v).abs() <= 1e-13, "{s}: {value} vs {v}");
            if (s - s_c).abs() > 1e-9 {
                assert!((left - m).abs() <= 1e-6 && (right - m).abs() <= 1e-6, "{s}");
            }
        }
        // Halfway from the centre to an edge the raw deviation (a parabola,
        // d (1 - xi^2), xi = 2|u|/l) is still 3/4 of the depth; the pivoting centre has risen
        // to d (1 - xi)^2 = d/4.
        let (raw, traj) = (f.radial_deviation(s_c + 0.25 * l), t.value(s_c + 0.25 * l));
        assert!((raw / depth - 0.75).abs() < 0.01, "{raw} vs {depth}");
        assert!((traj / depth - 0.25).abs() < 0.01, "{traj} vs {depth}");
    }
}

/// A wheel whose circle is offset by `e` from the axle: its radial deviation is
/// `eps = r - e cos(theta) - sqrt(r^2 - e^2 sin^2(theta))`, and the centre rises and falls
/// exactly by `e cos(theta0)` (a circle's support function), so `eps_t = -e cos(theta0)`.
fn eccentric_circle(e: f64) -> impl Fn(f64) -> f64 {
    move |theta: f64| {
        let x2 = (e * theta.sin()).powi(2);
        // r - sqrt(r^2 - x^2) without cancellation
        -e * theta.cos() + x2 / (R + (R * R - x2).sqrt())
    }
}

#[test]
fn eccentric_circle_is_exact() {
    let e = 2e-3;
    let t = rolling_envelope(R, options(1024), eccentric_circle(e)).unwrap();
    let err = max_error(&t, |s| -e * (s / R).cos(), 10_000);
    assert!(err <= 1e-11, "{err:e}");
    // Slopes: d/ds (-e cos(s/r)) = (e/r) sin(s/r).
    for (s, _, left, right) in t.curve().nodes() {
        let m = e / R * (s / R).sin();
        assert!(
            (left - m).abs() <= 1e-9 && left == right,
            "{s}: {left} vs {m}"
        );
    }
    assert!(t.curve().corners().is_empty());
    // The contact runs ahead of / behind the point under the centre by up to ~ e.
    assert!(
        (t.max_contact_offset() - e).abs() <= 0.05 * e,
        "{}",
        t.max_contact_offset()
    );
}

/// A measured profile (CSV-like samples, interpolated linearly) of the eccentric wheel gives
/// the same exact trajectory, to the samples' own interpolation error
/// (`e (2 pi / n)^2 / 8` = 5e-9 m for 1440 samples).
#[test]
fn measured_profile_of_an_eccentric_wheel() {
    let e = 2e-3;
    let n = 1440;
    let angles: Vec<f64> = (0..n).map(|i| TAU * i as f64 / n as f64).collect();
    let deviations: Vec<f64> = angles.iter().map(|&a| eccentric_circle(e)(a)).collect();
    let measured = MeasuredProfile::from_samples(angles, deviations).unwrap();
    let p = WheelProfile::new(R, Some(Arc::new(measured)), None, None).unwrap();
    let t = profile_envelope(&p, TrajectoryOptions::default()).unwrap();
    let err = max_error(&t, |s| -e * (s / R).cos(), 20_000);
    let bound = e * (TAU / n as f64).powi(2) / 8.0;
    assert!(err <= 2.0 * bound, "{err:e} vs {bound:e}");
}

/// A 1st-order out-of-roundness `eps = e cos(theta)`: the trajectory equals the deviation to
/// second order, `eps_t - eps = -(d eps/d theta)^2 / (2 r) + O(e^3/r^2)`; the largest gap is
/// `e^2 / (2 r)`, so it scales like `e^2 / r`.
#[test]
fn first_order_out_of_roundness_within_dev_squared_over_r() {
    for e in [2.5e-5, 1e-4, 4e-4, 1.6e-3] {
        let p = WheelProfile::new(
            R,
            None,
            None,
            Some(Polygon {
                order: 1,
                amplitude: e,
                phase: 0.0,
            }),
        )
        .unwrap();
        let t = profile_envelope(&p, options(2048)).unwrap();
        let gap = max_error(&t, |s| p.radial_deviation(s), 20_000);
        let ratio = gap / (e * e / R);
        assert!(
            (ratio - 0.5).abs() <= 0.02,
            "e = {e}: gap {gap:e}, ratio {ratio}"
        );
        // The second-order prediction pointwise.
        for s in probes(500) {
            let predicted = e * (s / R).cos() - (e * (s / R).sin()).powi(2) / (2.0 * R);
            assert!((t.value(s) - predicted).abs() <= 3.0 * e.powi(3) / (R * R) + 1e-13);
        }
    }
}

/// A rounded flat long enough to be followed (its hollow curves less than the wheel:
/// `L^2 > 2 pi^2 r d`) gives a trajectory equal to the deviation but for the second-order
/// term; a short one is bridged, and the centre drops much less than the depth.
#[test]
fn rounded_flat_followed_when_long_bridged_when_short() {
    let d = 3e-4;
    let long = (100.0 * R * d).sqrt();
    let p = WheelProfile::new(
        R,
        None,
        Some(WheelFlat {
            depth: d,
            length: long,
            position: 2.0,
        }),
        None,
    )
    .unwrap();
    let t = profile_envelope(&p, options(4096)).unwrap();
    // Followed: the centre drops the full depth at the flat's centre, no corner, and the gap
    // is within the second-order bound r (max d eps/ds)^2 / 2 = r (pi d / L)^2 / 2.
    assert!(
        (t.value(2.0 * R) - d).abs() <= 1e-12,
        "{}",
        t.value(2.0 * R)
    );
    assert!(t.curve().corners().is_empty());
    let bound = R * (PI * d / long).powi(2) / 2.0;
    let gap = max_error(&t, |s| p.radial_deviation(s), 20_000);
    assert!(
        gap <= 1.05 * bound && gap <= 0.06 * d,
        "{gap:e} vs {bound:e}"
    );

    let short = (4.0 * R * d).sqrt();
    let mut p_short = p.clone();
    p_short.flat = Some(WheelFlat {
        depth: d,
        length: short,
        position: 2.0,
    });
    let t_short = profile_envelope(&p_short, options(4096)).unwrap();
    let drop = t_short.value(2.0 * R);
    assert!(drop < 0.75 * d && drop > 0.1 * d, "{drop:e} vs {d:e}");
    // The wheel bridges the hollow: the contact jumps across it, one corner.
    assert_eq!(t_short.curve().corners().len(), 1);
}

/// The envelope never lies above the profile (`eps_t <= eps`: the centre is never lower than
/// the raw deviation puts it), never lets the rail into the wheel and touches it, for sums
/// of polygons, rounded and new flats.
fn check_envelope(eps: impl Fn(f64) -> f64, nodes: usize) {
    let t = rolling_envelope(R, options(nodes), &eps).unwrap();
    for (i, (s, value, _, _)) in t.curve().nodes().enumerate() {
        let theta0 = s / R;
        assert!(
            value <= eps(theta0) + 1e-16,
            "{s}: {value} > {}",
            eps(theta0)
        );
        if i % 16 == 0 {
            let brute = brute_force_height(&eps, theta0, 0.12, 24_000);
            let height = R - value;
            // No penetration: no point of the wheel lies below the rail.
            assert!(brute <= height + 1e-14, "{s}: brute {brute} > {height}");
            // Contact: some point touches (to the brute-force search's resolution).
            assert!(height - brute <= 1e-10, "{s}: {height} vs brute {brute}");
        }
    }
    // Between nodes, to the interpolation error: the cubic through a cell's end values and
    // slopes stays within h |slope change| / 4 of any envelope with the same end data (the
    // envelope's curvature can be large where the contact runs over a nearly straight part of
    // the outline, e.g. a polygon crest on a new flat).
    let h = t.curve().spacing();
    let nodes: Vec<(f64, f64, f64, f64)> = t.curve().nodes().collect();
    for s in probes(4000) {
        let i = ((s / h) as usize).min(nodes.len() - 1);
        let change = (nodes[(i + 1) % nodes.len()].2 - nodes[i].3).abs();
        let tolerance = 0.25 * h * change + 1e-12;
        assert!(
            t.value(s) <= eps(s / R) + tolerance,
            "{s}: {} > {} + {tolerance:e}",
            t.value(s),
            eps(s / R)
        );
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(12))]
    #[test]
    fn envelope_bounds_the_profile(
        order in 1u32..24,
        amplitude in -2e-4f64..2e-4,
        phase in 0.0f64..TAU,
        depth in 1e-5f64..2e-3,
        length in 0.02f64..0.15,
        flat_position in 0.0f64..TAU,
        chord_depth in 5e-5f64..1e-3,
        chord_position in 0.0f64..TAU,
    ) {
        // Features at least ~8 nodes long (a node every 1.3 mm): resolved by the grid.
        let p = WheelProfile::new(
            R,
            None,
            Some(WheelFlat { depth, length, position: flat_position }),
            Some(Polygon { order, amplitude, phase }),
        ).unwrap();
        let chord = ChordFlat::new(R, chord_depth, 0.0, chord_position).unwrap();
        check_envelope(
            |theta| p.radial_deviation(R * theta) + chord.deviation_at_angle(theta),
            2048,
        );
    }
}

/// Grid convergence: the largest error vs the number of nodes, and its order, for a smooth
/// trajectory (the eccentric wheel, order 4 expected from Hermite interpolation with exact
/// slopes) and for the new flat (order 2: its curvature jumps at the edges).
#[test]
fn grid_convergence_order() {
    let order_of = |errors: &[(usize, f64)]| -> Vec<f64> {
        errors
            .windows(2)
            .map(|w| (w[0].1 / w[1].1).log2() / (w[1].0 as f64 / w[0].0 as f64).log2())
            .collect()
    };
    let e = 2e-3;
    let smooth: Vec<(usize, f64)> = [16, 32, 64, 128]
        .iter()
        .map(|&n| {
            let t = rolling_envelope(R, options(n), eccentric_circle(e)).unwrap();
            (n, max_error(&t, |s| -e * (s / R).cos(), 20_000))
        })
        .collect();
    let f = ChordFlat::new(R, 0.0, 0.05, 1.0).unwrap();
    let flat: Vec<(usize, f64)> = [512, 1024, 2048, 4096, 8192]
        .iter()
        .map(|&n| {
            let t = rolling_envelope(R, options(n), |theta| f.deviation_at_angle(theta)).unwrap();
            let err = max_error(&t, |s| chord_closed_form(f.half_angle(), R, s).0, 40_000);
            (n, err)
        })
        .collect();
    let (o_smooth, o_flat) = (order_of(&smooth), order_of(&flat));
    // Where the edges fall within a cell changes with n, so the flat's pairwise orders
    // scatter; the least-squares slope of log(error) vs log(n) is the order.
    let (xs, ys): (Vec<f64>, Vec<f64>) =
        flat.iter().map(|&(n, e)| ((n as f64).ln(), e.ln())).unzip();
    let (mx, my) = (
        xs.iter().sum::<f64>() / xs.len() as f64,
        ys.iter().sum::<f64>() / ys.len() as f64,
    );
    let fitted = -xs
        .iter()
        .zip(&ys)
        .map(|(x, y)| (x - mx) * (y - my))
        .sum::<f64>()
        / xs.iter().map(|x| (x - mx).powi(2)).sum::<f64>();
    eprintln!("eccentric wheel e = 2 mm: {smooth:?}, orders {o_smooth:?}");
    eprintln!("new flat l = 50 mm: {flat:?}, orders {o_flat:?}, fitted {fitted}");
    for o in &o_smooth {
        assert!(*o >= 3.5, "{o_smooth:?}");
    }
    // O(h^2): bounded by 0.05 h^2 / r on every grid; the fitted order is near 2 but scatters
    // with where the edges fall (knots inserted at the edges on some grids, not others).
    assert!(fitted >= 1.6, "{fitted}");
    for &(n, e) in &flat {
        let h = TAU * R / n as f64;
        assert!(e <= 0.05 * h * h / R, "{n}: {e:e}");
    }
}

/// The contact-patch filter's wavenumber response `2 J1(k a)/(k a)`, at `k a` near 2 and at
/// the first zero of J1, measured on a pure cosine of that wavelength.
#[test]
fn contact_patch_filter_transfer_function() {
    let c = TAU * R;
    let gain = |k: f64, a: f64| -> f64 {
        let nodes = 16_384;
        let curve = PeriodicCurve::from_fn(c, nodes, |s| {
            (1e-5 * (k * s).cos(), -1e-5 * k * (k * s).sin())
        })
        .unwrap();
        let filtered = contact_patch_filter(&curve, a, DEFAULT_FILTER_POINTS).unwrap();
        // Projection on the cosine (exact for a trigonometric polynomial on uniform nodes).
        let sum: f64 = filtered.nodes().map(|(s, y, _, _)| y * (k * s).cos()).sum();
        2.0 * sum / nodes as f64 / 1e-5
    };
    let a = 6e-3;
    // An integer number of wavelengths per revolution, k a close to 2.
    let waves = (2.0 / a * c / TAU).round();
    let k = TAU * waves / c;
    let expected = 2.0 * bessel_j1(k * a) / (k * a);
    let measured = gain(k, a);
    assert!((k * a - 2.0).abs() < 0.02);
    assert!(
        (measured - expected).abs() <= 1e-6,
        "{measured} vs {expected}"
    );
    assert!((expected - 0.5767).abs() < 0.01, "J1 sanity: {expected}");
    // The first zero of J1 (3.831 705 970 2): that wavelength is filtered out.
    let a0 = 3.831_705_970_2 / k;
    assert!(gain(k, a0).abs() <= 1e-6, "{}", gain(k, a0));
    // Long wavelengths pass: 2 J1(x)/x = 1 - x^2/8 + ...
    let k_long = TAU * 3.0 / c;
    let x = k_long * a;
    assert!((gain(k_long, a) - 2.0 * bessel_j1(x) / x).abs() <= 1e-9);
    assert!((gain(k_long, a) - (1.0 - x * x / 8.0)).abs() <= x.powi(4) / 100.0);
    // A constant passes unchanged.
    let constant = PeriodicCurve::from_fn(c, 64, |_| (2.5e-4, 0.0)).unwrap();
    let filtered = contact_patch_filter(&constant, a, 16).unwrap();
    for (_, y, m, _) in filtered.nodes() {
        assert!((y - 2.5e-4).abs() <= 1e-19 && m == 0.0);
    }
}

/// Filtering the trajectory of a new flat rounds the pivot: no corner is left, and the peak is
/// the patch average of `eps_t = d - sin(alpha) |u| + cos(alpha) u^2 / (2 r) + ...` around the
/// centre, `d - sin(alpha) 4 a / (3 pi) + cos(alpha) a^2 / (8 r)` (the weight's moments
/// `E|u| = 4 a / (3 pi)`, `E u^2 = a^2 / 4`).
#[test]
fn contact_patch_filter_smooths_the_pivot() {
    let f = ChordFlat::new(R, 0.0, 0.04, 0.5).unwrap();
    let t = rolling_envelope(R, options(4096), |theta| f.deviation_at_angle(theta)).unwrap();
    let a = 6e-3;
    let filtered = contact_patch_filter(t.curve(), a, DEFAULT_FILTER_POINTS).unwrap();
    assert!(filtered.corners().is_empty());
    let s_c = 0.5 * R;
    let alpha = f.half_angle();
    let expected = f.depth() - alpha.sin() * 4.0 * a / (3.0 * PI) + alpha.cos() * a * a / (8.0 * R);
    let peak = filtered.value(s_c);
    assert!(
        (peak - expected).abs() <= 1e-3 * f.depth(),
        "{peak} vs {expected} (depth {})",
        f.depth()
    );
    // The slope is continuous across the former corner (it was +-sin(alpha)).
    let (left, right) = (
        filtered.evaluate(s_c - 1e-9).1,
        filtered.evaluate(s_c + 1e-9).1,
    );
    assert!((left - right).abs() <= 1e-3 * alpha.sin(), "{left} {right}");
    assert!(left.abs() <= 0.1 * alpha.sin(), "{left}");
}

#[test]
fn evaluation_is_periodic_and_rejects_non_finite_distances() {
    let p = WheelProfile::new(
        R,
        None,
        None,
        Some(Polygon {
            order: 7,
            amplitude: 5e-5,
            phase: 0.3,
        }),
    )
    .unwrap();
    let t = profile_envelope(&p, TrajectoryOptions::default()).unwrap();
    let c = TAU * R;
    for s in probes(200) {
        let (v, m) = t.evaluate(s);
        for shifted in [s + c, s - 7.0 * c, s + 1000.0 * c] {
            let (v2, m2) = t.evaluate(shifted);
            assert!((v - v2).abs() <= 1e-12 && (m - m2).abs() <= 1e-8, "{s}");
        }
    }
    for s in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
        let (v, m) = t.evaluate(s);
        assert!(v.is_nan() && m.is_nan());
    }
    assert!(t.evaluate(1e300).0.is_finite());
}

#[test]
fn invalid_inputs_are_refused_with_the_name() {
    let name_of = |r: Result<Trajectory, ProfileError>| match r {
        Err(ProfileError::InvalidParameter { name, .. }) => name.name(),
        other => panic!("{other:?}"),
    };
    let zero = |_: f64| 0.0;
    assert_eq!(name_of(rolling_envelope(0.0, options(64), zero)), "radius");
    assert_eq!(
        name_of(rolling_envelope(f64::NAN, options(64), zero)),
        "radius"
    );
    assert_eq!(
        name_of(rolling_envelope(R, options(4), zero)),
        "trajectory.nodes"
    );
    assert_eq!(
        name_of(rolling_envelope(R, options(usize::MAX), zero)),
        "trajectory.nodes"
    );
    let bad_oversampling = TrajectoryOptions {
        nodes: 64,
        oversampling: 0,
    };
    assert_eq!(
        name_of(rolling_envelope(R, bad_oversampling, zero)),
        "trajectory.oversampling"
    );
    let too_many = TrajectoryOptions {
        nodes: 1 << 20,
        oversampling: 16,
    };
    assert_eq!(
        name_of(rolling_envelope(R, too_many, zero)),
        "trajectory.oversampling"
    );
    assert_eq!(
        name_of(rolling_envelope(R, options(64), |_| f64::NAN)),
        "deviation"
    );
    assert_eq!(
        name_of(rolling_envelope(R, options(64), |_| 0.06)),
        "deviation"
    );
    // A deviation beyond half the radius (a 2 cm wheel with 1.5 cm out-of-roundness).
    assert_eq!(
        name_of(rolling_envelope(0.02, options(64), |t: f64| 0.015 * t.cos())),
        "deviation"
    );
    // Filter arguments.
    let curve = PeriodicCurve::from_fn(1.0, 64, |_| (0.0, 0.0)).unwrap();
    for (a, points) in [
        (0.0, 16),
        (f64::NAN, 16),
        (0.3, 16),
        (1e-3, 1),
        (1e-3, 1 << 20),
    ] {
        assert!(
            contact_patch_filter(&curve, a, points).is_err(),
            "{a} {points}"
        );
    }
    assert!(PeriodicCurve::from_fn(0.0, 64, |_| (0.0, 0.0)).is_err());
    assert!(PeriodicCurve::from_fn(1.0, 64, |_| (f64::NAN, 0.0)).is_err());
}

/// The curves the stored cubics are checked on: a new flat centred between nodes (one
/// corner inside a cell) on a power-of-two grid (the cell index by a mask) and on a grid of
/// 3000 nodes (by a remainder), a short flat whose hollow the wheel bridges (a corner where
/// the contact jumps), and a smooth curve sampled by `from_fn`.
fn cubic_test_curves() -> &'static [PeriodicCurve] {
    static CURVES: std::sync::OnceLock<Vec<PeriodicCurve>> = std::sync::OnceLock::new();
    CURVES.get_or_init(|| {
        let f = ChordFlat::new(R, 0.0, 0.05, 1.234_567).unwrap();
        let chord = |nodes| {
            rolling_envelope(R, options(nodes), |theta| f.deviation_at_angle(theta))
                .unwrap()
                .into_curve()
        };
        let d = 0.5e-3;
        let bridged = WheelProfile::new(
            R,
            None,
            Some(WheelFlat {
                depth: d,
                length: (4.0 * R * d).sqrt(),
                position: 2.0,
            }),
            None,
        )
        .unwrap();
        let smooth = PeriodicCurve::from_fn(TAU * R, 1000, |s| {
            let k = TAU / (TAU * R);
            (1e-4 * (3.0 * k * s).sin(), 3e-4 * k * (3.0 * k * s).cos())
        })
        .unwrap();
        vec![
            chord(4096),
            chord(3000),
            profile_envelope(&bridged, options(4096))
                .unwrap()
                .into_curve(),
            smooth,
        ]
    })
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(4000))]
    /// `PeriodicCurve::evaluate` and `value` (the cells' stored cubics, located by one
    /// multiplication) equal the Hermite interpolant of the nodes formed at each call
    /// (`evaluate_hermite`, the curve's definition) to rounding, at any distance: within a
    /// period, around the wrap (0 and P from either side) and thousands of periods on or
    /// back. Rounding: the cell coordinate carries |s|/h ulps, so the value may differ by
    /// that times the slope times h; a wrong cell or coefficient differs by ~h |slope|.
    #[test]
    fn stored_cubics_equal_the_hermite_interpolant(
        which in 0usize..4,
        revolutions in -3000i64..3000,
        fraction in 0.0f64..1.0,
        near_wrap in prop::sample::select(vec![None, Some(0.0), Some(1.0)]),
        offset in -1e-9f64..1e-9,
    ) {
        let curve = &cubic_test_curves()[which];
        let period = curve.period();
        let h = curve.spacing();
        let within = match near_wrap {
            None => fraction * period,
            Some(end) => end * period + offset,
        };
        let s = revolutions as f64 * period + within;
        let (y, dy) = curve.evaluate(s);
        let (y_ref, dy_ref) = curve.evaluate_hermite(s);
        let (y_max, slope_max) = curve.nodes().fold((0.0f64, 0.0f64), |m, n| {
            (m.0.max(n.1.abs()), m.1.max(n.2.abs()).max(n.3.abs()))
        });
        let ulps = 16.0 * f64::EPSILON * (s.abs() / h + 2.0);
        let tolerance = ulps * h * slope_max + 16.0 * f64::EPSILON * y_max;
        prop_assert!((y - y_ref).abs() <= tolerance, "s = {s}: {y:e} vs {y_ref:e}");
        prop_assert_eq!(curve.value(s).to_bits(), y.to_bits());
        // The slope, away from a corner (where the two forms may pick different sides
        // within rounding of it).
        let near_corner = curve.corners().iter().any(|c| {
            let d = (s - c).rem_euclid(period);
            d.min(period - d) <= 1e-9 * period
        });
        if !near_corner {
            prop_assert!(
                (dy - dy_ref).abs() <= 1e3 * ulps * slope_max + 1e-12 * slope_max,
                "s = {s}: slope {dy:e} vs {dy_ref:e}"
            );
        }
    }
}

/// The stored cubics at the corners themselves and a NaN or infinite distance.
#[test]
fn stored_cubics_at_corners_and_non_finite_distances() {
    for curve in cubic_test_curves() {
        for c in curve.corners() {
            for s in [c - 1e-7, c + 1e-7, c + 3.0 * curve.period() + 1e-7] {
                let (y, dy) = curve.evaluate(s);
                let (y_ref, dy_ref) = curve.evaluate_hermite(s);
                assert!((y - y_ref).abs() <= 1e-15, "{s}: {y:e} vs {y_ref:e}");
                assert!((dy - dy_ref).abs() <= 1e-9, "{s}: {dy:e} vs {dy_ref:e}");
            }
        }
        for s in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
            assert!(curve.value(s).is_nan());
            assert!(curve.evaluate(s).0.is_nan() && curve.evaluate(s).1.is_nan());
        }
        // Beyond 2^52 cells (no fraction left): the period-wrapped path, finite.
        let far = 1e17;
        let (y, y_ref) = (curve.value(far), curve.evaluate_hermite(far).0);
        assert!(y.is_finite() && (y - y_ref).abs() <= 1e-9, "{y} vs {y_ref}");
    }
    // The flat and the bridged hollow have their corners.
    assert!(cubic_test_curves()[..3]
        .iter()
        .all(|c| !c.corners().is_empty()));
}

/// Largest differences between two trajectories of the same wheel at their nodes and
/// corners: `(value m, slope m/m)`, or `None` if their corners differ in number.
fn envelope_difference(a: &Trajectory, b: &Trajectory) -> Option<(f64, f64)> {
    let (ca, cb) = (a.curve().corners(), b.curve().corners());
    if ca.len() != cb.len() {
        return None;
    }
    let mut value = 0.0f64;
    let mut slope = 0.0f64;
    for (x, y) in a.curve().nodes().zip(b.curve().nodes()) {
        value = value.max((x.1 - y.1).abs());
        slope = slope.max((x.2 - y.2).abs()).max((x.3 - y.3).abs());
    }
    for (&s, &t) in ca.iter().zip(cb) {
        let (x, y) = (a.evaluate(s), b.evaluate(t));
        value = value.max((x.0 - y.0).abs()).max((s - t).abs() * y.1.abs());
    }
    Some((value, slope))
}

/// The pruned contact search (`rolling_envelope`: a second candidate only where it may
/// touch, the golden section stopped early where the parabola's vertex fits) against the
/// unpruned reference (every candidate, the section to the full tolerance): equal to
/// `VALUE_TOLERANCE` in the value and `SLOPE_TOLERANCE` in the slope, with the same
/// corners, for a wheel of `deviation`.
fn assert_pruned_equals_reference(deviation: impl Fn(f64) -> f64 + Copy, nodes: usize) {
    /// m: 1e-4 of a nanometre.
    const VALUE_TOLERANCE: f64 = 1e-13;
    /// m/m: the slope `-z_c tan(phi) / r` is about the contact angle, which the vertex of
    /// either search places to ~1e-10 rad only (the heights are flat to rounding there):
    /// measured 2e-10 to 9e-10 at the nodes; at a node snapped to a contact jump the slopes
    /// are taken either side of the bisected jump, which moves with that rounding (2.2e-8
    /// measured). Between the nodes 1e-7 moves the value by at most ~0.15 x spacing x 1e-7,
    /// 1e-11 m at 4096 nodes.
    const SLOPE_TOLERANCE: f64 = 1e-7;
    /// m, between the nodes (or 4 midpoint thresholds, see below).
    const PROBE_TOLERANCE: f64 = 1e-11;
    let fast = rolling_envelope(R, options(nodes), deviation).unwrap();
    let reference = rolling_envelope_unpruned(R, options(nodes), deviation).unwrap();
    let (value, slope) = envelope_difference(&fast, &reference).unwrap_or_else(|| {
        panic!(
            "corners {:?} vs {:?}",
            fast.curve().corners(),
            reference.curve().corners()
        )
    });
    // Between the nodes a cell's midpoint test (a knot there or not) may come out either way
    // where the miss is at its threshold (1e-10 m, or 1 % of the cell's slope change times
    // its length), the slopes differing by the above: the curves then differ by about that
    // threshold, far inside the interpolation error the envelope is allowed
    // (`check_envelope`: a quarter of the cell's slope change times its length). Measured
    // up to 1.8e-9 m.
    let h = reference.curve().spacing();
    let nodes: Vec<(f64, f64, f64, f64)> = reference.curve().nodes().collect();
    let mut probe = 0.0f64;
    for s in probes(2000) {
        let i = ((s / h) as usize).min(nodes.len() - 1);
        let change = (nodes[(i + 1) % nodes.len()].2 - nodes[i].3).abs() * h;
        let threshold = 1e-10f64.max(0.01 * change);
        let difference = (fast.value(s) - reference.value(s)).abs();
        probe = probe.max(difference);
        assert!(
            difference <= PROBE_TOLERANCE.max(4.0 * threshold),
            "at {s} m: differs by {difference:e} m (threshold {threshold:e} m)"
        );
    }
    println!("pruned vs reference: value {value:e} m, slope {slope:e}, probes {probe:e} m");
    assert!(value <= VALUE_TOLERANCE, "value differs by {value:e} m");
    assert!(slope <= SLOPE_TOLERANCE, "slope differs by {slope:e}");
}

/// The shipped profiles (measured-style, 720 samples, the left with a 0.3 mm flat) at the
/// default nodes, and a new flat and a polygon.
#[test]
fn pruned_search_equals_the_reference_on_the_shipped_profiles() {
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("resources/profiles");
    for side in ["left", "right"] {
        let m = MeasuredProfile::from_file(&dir.join(format!("synthetic_{side}.csv")), R).unwrap();
        let p = WheelProfile::new(R, Some(Arc::new(m)), None, None).unwrap();
        assert_pruned_equals_reference(|theta| p.radial_deviation(R * theta), 4096);
    }
    let chord = ChordFlat::new(R, 3e-4, 0.0, 1.0).unwrap();
    assert_pruned_equals_reference(|theta| chord.deviation_at_angle(theta), 4096);
    let flat = WheelProfile::new(
        R,
        None,
        Some(WheelFlat {
            depth: 3e-4,
            length: 0.0,
            position: 1.0,
        }),
        None,
    )
    .unwrap();
    assert_pruned_equals_reference(|theta| flat.radial_deviation(R * theta), 4096);
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(16))]
    /// Random measured (piecewise linear) profiles with a rounded flat and a chord flat.
    #[test]
    fn pruned_search_equals_the_reference(
        samples in prop::collection::vec(-3e-4f64..3e-4, 8..400),
        depth in 0.0f64..2e-3,
        flat_position in 0.0f64..TAU,
        chord_depth in 0.0f64..1e-3,
        chord_position in 0.0f64..TAU,
        nodes in prop::sample::select(vec![1024usize, 4096]),
    ) {
        let n = samples.len();
        let angles = (0..n).map(|i| TAU * i as f64 / n as f64).collect();
        let measured = MeasuredProfile::from_samples(angles, samples).unwrap();
        let flat = (depth > 1e-5).then_some(WheelFlat { depth, length: 0.0, position: flat_position });
        let p = WheelProfile::new(R, Some(Arc::new(measured)), flat, None).unwrap();
        let chord = ChordFlat::new(R, chord_depth.max(1e-6), 0.0, chord_position).unwrap();
        assert_pruned_equals_reference(
            |theta| p.radial_deviation(R * theta) + chord.deviation_at_angle(theta),
            nodes,
        );
    }
}

/// `next_corner_after` against a scan of every corner over neighbouring periods: strictly
/// after `s`, within one period, and no corner in between; on a corner it gives the next
/// one; without corners (a round wheel's smooth curve) it is infinite.
#[test]
fn next_corner_after_is_the_first_corner_ahead() {
    let period = TAU * R;
    // Two flats: two corners per revolution, one on a node, one between nodes.
    let a = ChordFlat::new(R, 0.0, 0.05, 0.0).unwrap();
    let b = ChordFlat::new(R, 0.0, 0.03, 2.0).unwrap();
    let t = rolling_envelope(R, options(1024), |theta| {
        a.deviation_at_angle(theta) + b.deviation_at_angle(theta)
    })
    .unwrap();
    let curve = t.curve();
    let corners = curve.corners().to_vec();
    assert_eq!(corners.len(), 2, "{corners:?}");
    let brute = |s: f64| {
        let k0 = (s / period).floor() as i64;
        (k0 - 1..=k0 + 1)
            .flat_map(|k| corners.iter().map(move |c| c + k as f64 * period))
            .filter(|&c| c > s)
            .fold(f64::INFINITY, f64::min)
    };
    let mut probes: Vec<f64> = (0..2000)
        .map(|k| (k as f64 * 0.618_033_988_749_895 % 1.0 - 0.3) * 7.0 * period)
        .collect();
    for k in -3..4 {
        for c in &corners {
            probes.push(c + k as f64 * period);
        }
    }
    for s in probes {
        let next = curve.next_corner_after(s);
        assert!(
            next > s && next - s <= period * (1.0 + 1e-12),
            "{s} -> {next}"
        );
        let expected = brute(s);
        assert!(
            (next - expected).abs() <= 1e-12 * period.max(s.abs()),
            "{s}: {next} vs {expected}"
        );
    }
    assert_eq!(curve.next_corner_after(f64::NAN), f64::INFINITY);
    let smooth = PeriodicCurve::from_fn(period, 64, |s| (1e-6 * s.sin(), 1e-6 * s.cos())).unwrap();
    assert_eq!(smooth.next_corner_after(0.3), f64::INFINITY);
}
