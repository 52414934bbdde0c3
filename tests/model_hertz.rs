//! Hertz normal contact (src/model/hertz.rs): check values, the sphere limit, elliptic
//! integrals against published values, and Johnson's relations as invariants.

use proptest::prelude::*;
use std::f64::consts::{FRAC_PI_2, PI};
use wheelrail::model::hertz::{
    complete_elliptic_integrals, hertz_contact, ContactGeometry, ContactRadius, HertzContact,
    HertzError, HertzParam,
};

const E: f64 = 210e9;
const NU: f64 = 0.3;

fn e_star(e: f64, nu: f64) -> f64 {
    e / (2.0 * (1.0 - nu * nu))
}

fn rel(x: f64, y: f64) -> f64 {
    (x / y - 1.0).abs()
}

#[test]
fn default_geometry_matches_check_values() {
    // docs/parameters.md check case: r = 0.43, crown 0.30, E = 210 GPa, nu = 0.3, N = 60 kN:
    // K_H = 9.245e10 N/m^1.5, a = 5.845 mm, b = 4.598 mm.
    let h = hertz_contact(&ContactGeometry::default(), E, NU).unwrap();
    let (a, b) = h.semi_axes(60e3);
    println!(
        "K_H = {:.6e} N/m^1.5, a = {:.6} mm, b = {:.6} mm, delta = {:.6} mm",
        h.k_h,
        a * 1e3,
        b * 1e3,
        h.penetration(60e3) * 1e3
    );
    assert!(rel(h.k_h, 9.245e10) < 0.005, "K_H = {}", h.k_h);
    assert!(rel(a, 5.845e-3) < 0.005, "a = {a}");
    assert!(rel(b, 4.598e-3) < 0.005, "b = {b}");
    // a (rolling) is the major axis: A = 1/(2 r) < B = 1/(2 crown).
    assert!(h.aspect_ratio() > 1.0);
}

fn sphere_case(geom: &ContactGeometry, r_eq: f64) {
    let es = e_star(E, NU);
    let h = hertz_contact(geom, E, NU).unwrap();
    let n = 60e3;
    // Sphere (Johnson eq. 4.22-4.23): a = (3 N R / (4 E*))^(1/3), delta = a^2/R,
    // K_H = (4/3) E* sqrt(R).
    let a_ref = (3.0 * n * r_eq / (4.0 * es)).cbrt();
    let (a, b) = h.semi_axes(n);
    assert!(rel(a, a_ref) < 1e-9, "a = {a}, ref {a_ref}");
    assert!(rel(b, a_ref) < 1e-9, "b = {b}, ref {a_ref}");
    assert!(rel(h.penetration(n), a_ref * a_ref / r_eq) < 1e-9);
    assert!(rel(h.k_h, 4.0 / 3.0 * es * r_eq.sqrt()) < 1e-9);
    assert!(rel(h.aspect_ratio(), 1.0) < 1e-9);
}

#[test]
fn circle_matches_sphere_formula() {
    // Wheel with transverse radius = rolling radius on a flat rail: A = B = 1/(2 r), so
    // the equivalent sphere-on-plane radius is R = 1/(2 A) = r.
    let g = ContactGeometry {
        wheel_rolling_radius: 0.43,
        wheel_transverse_radius: 0.43,
        rail_rolling_radius: f64::INFINITY,
        rail_crown_radius: f64::INFINITY,
    };
    sphere_case(&g, 0.43);
    // Crossed cylinders of equal radii: A = B = 1/(2 R).
    let g = ContactGeometry {
        wheel_rolling_radius: 0.30,
        wheel_transverse_radius: f64::INFINITY,
        rail_rolling_radius: f64::INFINITY,
        rail_crown_radius: 0.30,
    };
    sphere_case(&g, 0.30);
}

#[test]
fn continuous_near_circle() {
    let es = e_star(E, NU);
    let r = 0.43;
    let n = 60e3;
    let a_ref = (3.0 * n * r / (4.0 * es)).cbrt();
    let delta_ref = a_ref * a_ref / r;
    for ratio in [1.0 + 1e-9, 1.0 - 1e-9, 1.0 + 1e-6, 1.0 - 1e-6] {
        // A = 1/(2 r) fixed, B = ratio A: crown radius r / ratio on a flat-tread wheel.
        let g = ContactGeometry {
            wheel_rolling_radius: r,
            wheel_transverse_radius: f64::INFINITY,
            rail_rolling_radius: f64::INFINITY,
            rail_crown_radius: r / ratio,
        };
        let h = hertz_contact(&g, E, NU).unwrap();
        let (a, b) = h.semi_axes(n);
        let tol = if (ratio - 1.0).abs() < 1e-8 {
            1e-6
        } else {
            1e-3
        };
        assert!(rel(a, a_ref) < tol, "ratio {ratio}: a = {a}");
        assert!(rel(b, a_ref) < tol, "ratio {ratio}: b = {b}");
        assert!(rel(h.penetration(n), delta_ref) < tol);
        // a is major iff A < B iff ratio > 1.
        assert_eq!(a >= b, ratio > 1.0, "ratio {ratio}: a = {a}, b = {b}");
    }
}

#[test]
fn elliptic_integrals_published_values() {
    let (k0, e0) = complete_elliptic_integrals(0.0);
    assert!((k0 - FRAC_PI_2).abs() < 1e-15);
    assert!((e0 - FRAC_PI_2).abs() < 1e-15);
    // A&S Table 17.1 / DLMF 19.2: K(m = 0.5), E(m = 0.5).
    let (k, e) = complete_elliptic_integrals(0.5);
    assert!(rel(k, 1.854_074_677_301_372) < 1e-13, "K(0.5) = {k}");
    assert!(rel(e, 1.350_643_881_047_675) < 1e-13, "E(0.5) = {e}");
    // Legendre's relation with m' = 1 - m: E K' + E' K - K K' = pi/2.
    for m in [1e-6, 0.1, 0.3, 0.7, 0.99, 0.999_999] {
        let (k, e) = complete_elliptic_integrals(m);
        let (kp, ep) = complete_elliptic_integrals(1.0 - m);
        let l = e * kp + ep * k - k * kp;
        assert!(rel(l, FRAC_PI_2) < 1e-12, "Legendre at m = {m}: {l}");
    }
    let (kn, en) = complete_elliptic_integrals(-0.1);
    assert!(kn.is_nan() && en.is_nan());
}

#[test]
fn round_trip_and_k_h_independent_of_load() {
    let h = hertz_contact(&ContactGeometry::default(), E, NU).unwrap();
    for n in [1.0, 1e3, 58.9e3, 138e3, 1e6] {
        let d = h.penetration(n);
        assert!(rel(h.normal_force(d), n) < 1e-13, "N = {n}");
    }
    // Same K_H from two loads: a, b, delta from Johnson's formulas at N1 and N2 and
    // K_H = N / delta^(3/2) at each.
    let (n1, n2) = (20e3, 120e3);
    let k1 = n1 / h.penetration(n1).powf(1.5);
    let k2 = n2 / h.penetration(n2).powf(1.5);
    assert!(rel(k1, k2) < 1e-13 && rel(k1, h.k_h) < 1e-13);
    let (a1, b1) = h.semi_axes(n1);
    let (a2, b2) = h.semi_axes(n2);
    assert!(rel(a2 / a1, (n2 / n1).cbrt()) < 1e-14);
    assert!(rel(a1 / b1, a2 / b2) < 1e-14);
    assert_eq!(h.normal_force(0.0), 0.0);
    assert_eq!(h.normal_force(-1e-5), 0.0);
    assert_eq!(h.penetration(-1.0), 0.0);
    assert_eq!(h.semi_axes(0.0), (0.0, 0.0));
}

#[test]
fn a_greater_b_is_symmetric() {
    // Exchanging the curvatures of x and y exchanges a and b and keeps K_H.
    let g1 = ContactGeometry::default();
    let g2 = ContactGeometry {
        wheel_rolling_radius: g1.rail_crown_radius,
        wheel_transverse_radius: f64::INFINITY,
        rail_rolling_radius: f64::INFINITY,
        rail_crown_radius: g1.wheel_rolling_radius,
    };
    let h1 = hertz_contact(&g1, E, NU).unwrap();
    let h2 = hertz_contact(&g2, E, NU).unwrap();
    assert!(rel(h1.k_h, h2.k_h) < 1e-14);
    assert!(rel(h1.a1, h2.b1) < 1e-14 && rel(h1.b1, h2.a1) < 1e-14);
}

#[test]
fn bad_inputs_are_named() {
    let g = ContactGeometry::default();
    assert_eq!(
        hertz_contact(&g, 0.0, NU),
        Err(HertzError::YoungModulus(0.0))
    );
    assert!(matches!(
        hertz_contact(&g, f64::INFINITY, NU),
        Err(HertzError::YoungModulus(_))
    ));
    assert_eq!(
        hertz_contact(&g, E, 0.5),
        Err(HertzError::PoissonRatio(0.5))
    );
    assert_eq!(
        hertz_contact(&g, E, -1.0),
        Err(HertzError::PoissonRatio(-1.0))
    );
    assert!(matches!(
        hertz_contact(&g, E, f64::NAN),
        Err(HertzError::PoissonRatio(_))
    ));
    let bad = ContactGeometry {
        rail_crown_radius: -0.3,
        ..g
    };
    assert_eq!(
        hertz_contact(&bad, E, NU),
        Err(HertzError::Radius {
            name: ContactRadius::RailCrown,
            value: -0.3
        })
    );
    let bad = ContactGeometry {
        wheel_rolling_radius: f64::NAN,
        ..g
    };
    assert!(matches!(
        hertz_contact(&bad, E, NU),
        Err(HertzError::Radius {
            name: ContactRadius::WheelRolling,
            ..
        })
    ));
    let flat = ContactGeometry {
        rail_crown_radius: f64::INFINITY,
        ..g
    };
    assert!(matches!(
        hertz_contact(&flat, E, NU),
        Err(HertzError::FlatInDirection { .. })
    ));
    assert!(HertzContact::new(9e10, 1e-4, 1e-4).is_ok());
    assert_eq!(
        HertzContact::new(9e10, 0.0, 1e-4),
        Err(HertzError::Parameter {
            name: HertzParam::A1,
            value: 0.0
        })
    );
    assert!(matches!(
        HertzContact::new(f64::NAN, 1e-4, 1e-4),
        Err(HertzError::Parameter {
            name: HertzParam::KH,
            ..
        })
    ));
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(256))]
    /// For random radii with A/B in [0.01, 100]: delta > 0, N = (2/3) pi a b p0 with p0
    /// taken from delta (Johnson eq. 4.40: delta = p0 a_min K(e) / E*), and the
    /// curvature sums A, B recovered from a, b, p0 (Johnson eq. 4.39).
    #[test]
    fn johnson_relations_hold(
        ln_r_wheel in (0.1f64).ln()..(2.0f64).ln(),
        ln_ratio in (0.01f64).ln()..(100.0f64).ln(),
        ln_n in (1.0f64).ln()..(1e6f64).ln(),
        nu in -0.5f64..0.49,
    ) {
        let r = ln_r_wheel.exp();
        let a_curv = 1.0 / (2.0 * r);
        let b_curv = a_curv / ln_ratio.exp();
        let g = ContactGeometry {
            wheel_rolling_radius: r,
            wheel_transverse_radius: f64::INFINITY,
            rail_rolling_radius: f64::INFINITY,
            rail_crown_radius: 1.0 / (2.0 * b_curv),
        };
        let n = ln_n.exp();
        let es = e_star(E, nu);
        let h = hertz_contact(&g, E, nu).unwrap();
        let (a, b) = h.semi_axes(n);
        let delta = h.penetration(n);
        prop_assert!(delta > 0.0 && a > 0.0 && b > 0.0);
        let (maj, min) = if a >= b { (a, b) } else { (b, a) };
        let k = min / maj;
        let m = (1.0 - k) * (1.0 + k);
        let (ki, ei) = complete_elliptic_integrals(m);
        let p0 = delta * es / (min * ki);
        prop_assert!(rel(2.0 / 3.0 * PI * a * b * p0, n) < 1e-9,
            "N = {}, from p0 {}", n, 2.0 / 3.0 * PI * a * b * p0);
        // Johnson eq. 4.39: curvature along the major axis
        // = p0 min (K - E) / (E* e^2 maj^2), along the minor axis
        // = p0 min ((maj/min)^2 E - K) / (E* e^2 maj^2).
        let c = p0 * min / (es * m * maj * maj);
        let (small, large) = if a_curv <= b_curv { (a_curv, b_curv) } else { (b_curv, a_curv) };
        if m > 1e-6 {
            prop_assert!(rel(c * (ki - ei), small) < 1e-8);
            prop_assert!(rel(c * (ei / (k * k) - ki), large) < 1e-8);
        }
        // The major axis is along the smaller curvature sum.
        prop_assert_eq!(a >= b, a_curv <= b_curv);
    }
}
