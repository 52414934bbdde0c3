//! Hertz normal contact (seed eq. 1) and the contact ellipse.
//!
//! The seed's eq. 1 gives the normal force as `N = K_H delta^(3/2)` for a positive
//! penetration `delta` (zero otherwise). The seed gives no value for `K_H`; here it is
//! computed from the principal radii of curvature of wheel and rail and the elastic
//! constants by Hertz theory (Johnson, *Contact Mechanics*, 1985, ch. 4.2), together with
//! the semi-axes of the contact ellipse at 1 N, `a_1` and `b_1`, which the creep law needs
//! (seed eq. 16-17, corrected per docs/model.md, section 7: `a = a_1 N^(1/3)`, `b = b_1 N^(1/3)`).
//!
//! Notation (Johnson ch. 4):
//! - gap between the undeformed surfaces `h = A x^2 + B y^2`, x rolling, y lateral,
//!   `A = (1/R'_wheel + 1/R'_rail) / 2` (rolling direction),
//!   `B = (1/R''_wheel + 1/R''_rail) / 2` (transverse direction);
//! - contact modulus for identical materials `E* = E / (2 (1 - nu^2))`;
//! - semi-major axis `a_maj` along the direction of the smaller of `A`, `B`, semi-minor
//!   `a_min = k a_maj`, `k = sqrt(1 - e^2)`, `e` the eccentricity.

use std::f64::consts::PI;

use crate::names::{ParamId, ParamNames, Side};

/// Principal radii of curvature at the contact point, m. `f64::INFINITY` means flat in
/// that direction (allowed, as long as the other body is curved in it).
///
/// Convex surfaces only (positive radii); a concave (conformal) wheel or rail radius is
/// not supported and is rejected.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ContactGeometry {
    /// Wheel rolling radius r (radius of the rolling circle, in the x-z plane), m.
    /// Default 0.43 m (metro wheel of 840 mm; docs/parameters.md; Shock and Vibration 2019,
    /// article 2015465, Table 1).
    pub wheel_rolling_radius: f64,
    /// Wheel transverse radius of the tread profile (y-z plane), m. Default
    /// `f64::INFINITY` (new conical tread; docs/parameters.md).
    pub wheel_transverse_radius: f64,
    /// Rail radius along the track (x-z plane), m. Default `f64::INFINITY` (the rail is
    /// straight on the scale of the contact; docs/parameters.md).
    pub rail_rolling_radius: f64,
    /// Rail head crown radius (y-z plane), m. Default 0.30 m (UIC 54 / UIC 60 crown
    /// radius; EN 13674-1 60E1/54E1 head profile; docs/parameters.md).
    pub rail_crown_radius: f64,
}

impl Default for ContactGeometry {
    fn default() -> Self {
        Self {
            wheel_rolling_radius: 0.43,
            wheel_transverse_radius: f64::INFINITY,
            rail_rolling_radius: f64::INFINITY,
            rail_crown_radius: 0.30,
        }
    }
}

/// Hertz constant and the semi-axes of the contact ellipse at 1 N.
///
/// `N = K_H delta^(3/2)` (seed eq. 1), `a = a1 N^(1/3)`, `b = b1 N^(1/3)` (docs/model.md,
/// section 7), with `a` the semi-axis in the rolling direction (x) and `b` the lateral one (y).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HertzContact {
    /// Hertz constant K_H, N/m^1.5 (seed eq. 1). No default: computed by
    /// [`hertz_contact`] (9.245e10 N/m^1.5 for the default geometry, E = 210 GPa,
    /// nu = 0.3) or given by the user through [`HertzContact::new`].
    pub k_h: f64,
    /// Semi-axis in the rolling direction (x) at N = 1 N, m/N^(1/3).
    pub a1: f64,
    /// Semi-axis in the lateral direction (y) at N = 1 N, m/N^(1/3).
    pub b1: f64,
}

/// What was wrong with the input of [`hertz_contact`] or [`HertzContact::new`].
#[derive(Debug, Clone, Copy, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum HertzError {
    /// Young's modulus not finite or not positive.
    #[error("Young's modulus must be finite and > 0 Pa, got {0}")]
    YoungModulus(f64),
    /// Poisson's ratio outside the open interval (-1, 0.5).
    #[error("Poisson's ratio must lie in (-1, 0.5), got {0}")]
    PoissonRatio(f64),
    /// A radius of curvature is NaN, zero or negative.
    #[error("{name} must be > 0 m (f64::INFINITY = flat), got {value}")]
    Radius {
        /// The field of [`ContactGeometry`].
        name: ContactRadius,
        /// The rejected value, m.
        value: f64,
    },
    /// Both bodies are flat in one direction: line contact, no ellipse.
    #[error(
        "both wheel and rail are flat in the {direction} direction (line contact): \
         at least one of the two radii must be finite"
    )]
    FlatInDirection {
        /// "rolling (x)" or "transverse (y)".
        direction: &'static str,
    },
    /// A curvature sum overflowed (radius so small that 1/R is not finite).
    #[error("curvature sum in the {direction} direction is not finite ({value} 1/m)")]
    Curvature {
        /// "rolling (x)" or "transverse (y)".
        direction: &'static str,
        /// The curvature sum, 1/m.
        value: f64,
    },
    /// The ratio of the curvature sums is so extreme that the ellipse degenerates
    /// (semi-axis ratio below about 1e-12).
    #[error("curvature ratio {0} is too extreme for an elliptic contact")]
    CurvatureRatio(f64),
    /// A directly given Hertz parameter is not finite or not positive.
    #[error("{name} must be finite and > 0, got {value}")]
    Parameter {
        /// The field of [`HertzContact`].
        name: HertzParam,
        /// The rejected value.
        value: f64,
    },
}

impl HertzError {
    /// The message with the parameters of the wheel on `side` spelled by `names` where the
    /// refused value is one of them.
    pub fn describe(&self, side: Side, names: &dyn ParamNames) -> String {
        let id = match *self {
            HertzError::Radius { name, .. } => name.wheel_param(side),
            HertzError::Parameter { name, .. } => Some(name.wheel_param(side)),
            _ => None,
        };
        match (id, self) {
            (Some(id), HertzError::Radius { value, .. }) => format!(
                "{} must be > 0 m (infinite = flat), got {value}",
                names.name(id)
            ),
            (Some(id), HertzError::Parameter { value, .. }) => {
                format!("{} must be finite and > 0, got {value}", names.name(id))
            }
            _ => self.to_string(),
        }
    }
}

/// A radius of curvature of [`ContactGeometry`]; `Display`: its field name.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum ContactRadius {
    WheelRolling,
    WheelTransverse,
    RailRolling,
    RailCrown,
}

impl ContactRadius {
    /// The wheel parameter (of the wheel on `side`) the radius comes from; the rail's
    /// rolling radius is no parameter (a straight rail).
    pub fn wheel_param(self, side: Side) -> Option<ParamId> {
        match self {
            ContactRadius::WheelRolling => Some(ParamId::WheelRadius(side)),
            ContactRadius::WheelTransverse => Some(ParamId::TransverseRadius(side)),
            ContactRadius::RailRolling => None,
            ContactRadius::RailCrown => Some(ParamId::RailCrownRadius(side)),
        }
    }
}

impl std::fmt::Display for ContactRadius {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            ContactRadius::WheelRolling => "wheel_rolling_radius",
            ContactRadius::WheelTransverse => "wheel_transverse_radius",
            ContactRadius::RailRolling => "rail_rolling_radius",
            ContactRadius::RailCrown => "rail_crown_radius",
        })
    }
}

/// A field of [`HertzContact`]; `Display`: its name.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum HertzParam {
    KH,
    A1,
    B1,
}

impl HertzParam {
    /// The override parameter of the wheel on `side`.
    pub fn wheel_param(self, side: Side) -> ParamId {
        match self {
            HertzParam::KH => ParamId::HertzKH(side),
            HertzParam::A1 => ParamId::HertzA1(side),
            HertzParam::B1 => ParamId::HertzB1(side),
        }
    }
}

impl std::fmt::Display for HertzParam {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            HertzParam::KH => "k_h",
            HertzParam::A1 => "a1",
            HertzParam::B1 => "b1",
        })
    }
}

/// Complete elliptic integrals of the first and second kind, `K(m)` and `E(m)`, of
/// parameter `m = e^2` (`0 <= m < 1`), by the arithmetic-geometric mean (Abramowitz &
/// Stegun 17.6), to about 1e-15 relative.
///
/// `K = pi / (2 a_N)`, `E = K (1 - sum_n 2^(n-1) c_n^2)` with `a_0 = 1`,
/// `b_0 = sqrt(1 - m)`, `c_0 = sqrt(m)`. Returns `(inf, 1)` for `m == 1` and `(NaN, NaN)`
/// for `m` outside `[0, 1]` or NaN.
pub fn complete_elliptic_integrals(m: f64) -> (f64, f64) {
    if !(0.0..=1.0).contains(&m) {
        return (f64::NAN, f64::NAN);
    }
    if m == 1.0 {
        return (f64::INFINITY, 1.0);
    }
    let s = agm(m, (1.0 - m).sqrt());
    // E = K - (K - E) = K - m D
    (s.k, s.k - m * s.d)
}

/// `K`, and `D = (K - E) / m`, from the AGM.
struct Agm {
    k: f64,
    d: f64,
}

/// AGM for parameter `m` with complementary modulus `kc = sqrt(1 - m)` passed separately
/// (so that callers working with `kc` near 0 or 1 lose no digits forming `1 - m`).
///
/// `D = (K - E)/m = K sum_n 2^(n-1) (c_n^2 / m)` is formed without the cancellation of
/// `K - E` near `m = 0`: `c_(n+1) = c_n^2 / (4 a_(n+1))` (A&S 17.6.2 rearranged), scaled by
/// `1/sqrt(m)`: `g_0 = 1`, `g_(n+1) = g_n^2 sqrt(m) / (4 a_(n+1))`. At `m = 0`, `D = pi/4`.
fn agm(m: f64, kc: f64) -> Agm {
    let sqrt_m = m.sqrt();
    let (mut a, mut b) = (1.0_f64, kc);
    let mut g = 1.0_f64; // c_n / sqrt(m)
    let mut pow = 0.5_f64; // 2^(n-1)
    let mut sum = pow * g * g; // sum_n 2^(n-1) c_n^2 / m
    for _ in 0..64 {
        let a_next = 0.5 * (a + b);
        let b_next = (a * b).sqrt();
        g = g * g * sqrt_m / (4.0 * a_next);
        pow *= 2.0;
        let term = pow * g * g;
        sum += term;
        a = a_next;
        b = b_next;
        if term <= f64::EPSILON * 1e-3 * sum && (a - b).abs() <= f64::EPSILON * a {
            break;
        }
    }
    let k = PI / (2.0 * a);
    Agm { k, d: k * sum }
}

/// Shape of the contact ellipse for a curvature ratio (larger / smaller sum) `>= 1`.
struct EllipseShape {
    /// `k = a_min / a_maj`, in (0, 1].
    k: f64,
    /// `K(e)`.
    k_int: f64,
    /// `(K(e) - E(e)) / e^2`.
    d_int: f64,
}

/// `g(k) = ((a/b)^2 E - K) / (K - E)` written without cancellation near `k = 1`:
/// with `m = e^2 = 1 - k^2`, `E/k^2 - K = m (K - D) / k^2` and `K - E = m D`, so
/// `g = (K - D) / (k^2 D)` (Johnson eq. 4.39 for `B/A`). `g(1) = 1`, `g` increases
/// without bound as `k -> 0`.
fn shape_ratio(k: f64) -> (f64, Agm) {
    let m = (1.0 - k) * (1.0 + k);
    let s = agm(m, k);
    ((s.k - s.d) / (k * k * s.d), s)
}

/// Solves `g(k) = ratio` (ratio = larger / smaller curvature sum, >= 1) for `k` by
/// bisection on `ln k` (robust: `g` is monotone in `k`).
fn solve_shape(ratio: f64) -> Option<EllipseShape> {
    if ratio == 1.0 {
        let s = agm(0.0, 1.0);
        return Some(EllipseShape {
            k: 1.0,
            k_int: s.k,
            d_int: s.d,
        });
    }
    // Bracket: g(1) = 1 < ratio; halve k until g(k) >= ratio.
    let mut hi = 1.0_f64;
    let mut lo = 0.5_f64;
    let mut found = false;
    for _ in 0..40 {
        if shape_ratio(lo).0 >= ratio {
            found = true;
            break;
        }
        hi = lo;
        lo *= 0.5;
    }
    if !found {
        return None;
    }
    // Bisection in ln k to full precision (~60 steps for a factor-2 bracket).
    for _ in 0..200 {
        let mid = (lo * hi).sqrt();
        if mid <= lo || mid >= hi {
            break;
        }
        if shape_ratio(mid).0 >= ratio {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    let k = 0.5 * (lo + hi);
    let (_, s) = shape_ratio(k);
    Some(EllipseShape {
        k,
        k_int: s.k,
        d_int: s.d,
    })
}

fn check_radius(name: ContactRadius, value: f64) -> Result<f64, HertzError> {
    // NaN fails `value > 0`.
    if value > 0.0 {
        Ok(1.0 / value) // curvature, 1/m; 0 for f64::INFINITY
    } else {
        Err(HertzError::Radius { name, value })
    }
}

/// Hertz constant `K_H` and semi-axes at 1 N for two bodies of the same material
/// (wheel and rail steel), from the principal radii of curvature.
///
/// Method (Johnson, *Contact Mechanics*, §4.2; docs/parameters.md):
/// `A = (1/R_wheel,rolling + 1/R_rail,rolling)/2`, `B = (1/R_wheel,transverse +
/// 1/R_rail,transverse)/2`, `E* = E / (2 (1 - nu^2))`. With the semi-major axis along the
/// smaller curvature sum (`A < B`: `a` major), the eccentricity solves
/// `B/A = ((a/b)^2 E(e) - K(e)) / (K(e) - E(e))` (Johnson eq. 4.39), then
/// `a^3 = 3 N (K - E) / (2 pi E* A e^2)`, `b = a sqrt(1 - e^2)`,
/// `delta = 3 N K / (2 pi a E*)` (Johnson eq. 4.40), and `K_H = N / delta^(3/2)`.
/// `A > B` is the same with the axes exchanged; `A == B` (circle) comes out of the same
/// formulas continuously, since `(K - E)/e^2` is computed without cancellation:
/// `a = (3 N R / (4 E*))^(1/3)`, `delta = a^2 / R`, `R = 1/(2A)`.
///
/// # Errors
/// [`HertzError`] naming the bad input: non-finite or non-positive `young_modulus`,
/// `poisson_ratio` outside (-1, 0.5), a radius NaN or `<= 0`, both bodies flat in one
/// direction, or a curvature ratio beyond about 1e18.
pub fn hertz_contact(
    geom: &ContactGeometry,
    young_modulus: f64,
    poisson_ratio: f64,
) -> Result<HertzContact, HertzError> {
    if !(young_modulus.is_finite() && young_modulus > 0.0) {
        return Err(HertzError::YoungModulus(young_modulus));
    }
    if !(poisson_ratio > -1.0 && poisson_ratio < 0.5) {
        return Err(HertzError::PoissonRatio(poisson_ratio));
    }
    let kw_x = check_radius(ContactRadius::WheelRolling, geom.wheel_rolling_radius)?;
    let kw_y = check_radius(ContactRadius::WheelTransverse, geom.wheel_transverse_radius)?;
    let kr_x = check_radius(ContactRadius::RailRolling, geom.rail_rolling_radius)?;
    let kr_y = check_radius(ContactRadius::RailCrown, geom.rail_crown_radius)?;

    // Gap h = A x^2 + B y^2 (Johnson eq. 4.9 with both bodies convex, axes aligned).
    let a_curv = 0.5 * (kw_x + kr_x);
    let b_curv = 0.5 * (kw_y + kr_y);
    for (direction, value) in [("rolling (x)", a_curv), ("transverse (y)", b_curv)] {
        if value == 0.0 {
            return Err(HertzError::FlatInDirection { direction });
        }
        if !value.is_finite() {
            return Err(HertzError::Curvature { direction, value });
        }
    }

    // Contact modulus, identical materials: 1/E* = 2 (1 - nu^2) / E (Johnson eq. 4.22).
    let e_star = young_modulus / (2.0 * (1.0 - poisson_ratio * poisson_ratio));

    // Major axis along the smaller curvature sum.
    let (small, large) = if a_curv <= b_curv {
        (a_curv, b_curv)
    } else {
        (b_curv, a_curv)
    };
    let ratio = large / small;
    if !(ratio.is_finite() && ratio <= 1e18) {
        return Err(HertzError::CurvatureRatio(ratio));
    }
    let shape = solve_shape(ratio).ok_or(HertzError::CurvatureRatio(ratio))?;

    // At N = 1 N: a_maj^3 = 3 (K - E) / (2 pi E* A_small e^2) (Johnson eq. 4.40 rearranged).
    let major1 = (3.0 * shape.d_int / (2.0 * PI * e_star * small)).cbrt();
    let minor1 = shape.k * major1;
    // delta = 3 N K(e) / (2 pi a_maj E*) (Johnson eq. 4.40), at N = 1 N.
    let delta1 = 3.0 * shape.k_int / (2.0 * PI * major1 * e_star);
    // K_H = N / delta^(3/2) at N = 1 N (seed eq. 1).
    let k_h = 1.0 / (delta1 * delta1.sqrt());

    let (a1, b1) = if a_curv <= b_curv {
        (major1, minor1)
    } else {
        (minor1, major1)
    };
    Ok(HertzContact { k_h, a1, b1 })
}

/// Cube root for the hot path, relative error below 4.5e-16 (two ulp; the unit test
/// measures it against `f64::cbrt`) for `x` in `[1e-200, 1e200]`, `f64::cbrt` outside
/// (zero, negative, non-finite, extreme values). The library `cbrt` reached here is the
/// correctly rounded software one, ~30 ns; this is a few multiplications and three divisions.
///
/// Method: an initial guess from the exponent bits (`bits/3 + 0x2A9F7893782DA1CE`, within
/// ~3 %), two Halley steps `y <- y (y^3 + 2x) / (2 y^3 + x)` (cubic convergence: 3e-2 ->
/// 3e-5 -> 6e-15) and one Newton step `y <- y - (y - x / y^2) / 3` (-> rounding level).
#[inline]
pub fn fast_cbrt(x: f64) -> f64 {
    if !(1e-200..=1e200).contains(&x) {
        return x.cbrt();
    }
    let mut y = f64::from_bits(x.to_bits() / 3 + 0x2A9F_7893_782D_A1CE);
    for _ in 0..2 {
        let y3 = y * y * y;
        y *= (y3 + 2.0 * x) / (2.0 * y3 + x);
    }
    y - (y - x / (y * y)) / 3.0
}

impl HertzContact {
    /// Hertz parameters given directly by a user (override of [`hertz_contact`]):
    /// `k_h` in N/m^1.5, `a1`, `b1` in m/N^(1/3). All must be finite and > 0.
    ///
    /// # Errors
    /// [`HertzError::Parameter`] naming the first bad value.
    pub fn new(k_h: f64, a1: f64, b1: f64) -> Result<Self, HertzError> {
        for (name, value) in [
            (HertzParam::KH, k_h),
            (HertzParam::A1, a1),
            (HertzParam::B1, b1),
        ] {
            if !(value.is_finite() && value > 0.0) {
                return Err(HertzError::Parameter { name, value });
            }
        }
        Ok(Self { k_h, a1, b1 })
    }

    /// Normal force N, N, for the penetration `penetration` (delta, m): seed eq. 1,
    /// `N = K_H delta^(3/2)` for `delta > 0`, else 0 (the wheel lifts, no tension).
    #[inline]
    pub fn normal_force(&self, penetration: f64) -> f64 {
        if penetration > 0.0 {
            self.k_h * penetration * penetration.sqrt()
        } else {
            0.0
        }
    }

    /// Normal force and semi-axes `(N, a, b)` (N, m, m) at the penetration `penetration`
    /// (delta, m) in one go, for the right-hand side: `N = K_H delta^(3/2)` (seed eq. 1) and
    /// `a = a1 N^(1/3)`, `b = b1 N^(1/3)` (docs/model.md, section 7) with `N^(1/3)` computed as
    /// `K_H^(1/3) delta^(1/2)`: the square root is the one of `N` and `K_H^(1/3)` does not
    /// depend on the state, so no cube root sits on the dependency chain. Equal to
    /// [`HertzContact::normal_force`] and [`HertzContact::semi_axes`] to a few ulp;
    /// `(0, 0, 0)` for `delta <= 0`.
    #[inline]
    pub fn contact_at(&self, penetration: f64) -> (f64, f64, f64) {
        if penetration > 0.0 {
            let root = penetration.sqrt();
            let c = fast_cbrt(self.k_h) * root;
            (self.k_h * penetration * root, self.a1 * c, self.b1 * c)
        } else {
            (0.0, 0.0, 0.0)
        }
    }

    /// Penetration delta, m, that carries `normal_force` (N): inverse of seed eq. 1,
    /// `delta = (N / K_H)^(2/3)`; 0 for `N <= 0`.
    #[inline]
    pub fn penetration(&self, normal_force: f64) -> f64 {
        if normal_force > 0.0 {
            let c = fast_cbrt(normal_force / self.k_h);
            c * c
        } else {
            0.0
        }
    }

    /// Semi-axes `(a, b)`, m, at the normal force `normal_force` (N):
    /// `a = a1 N^(1/3)`, `b = b1 N^(1/3)` (docs/model.md, section 7); `(0, 0)` for `N <= 0`.
    #[inline]
    pub fn semi_axes(&self, normal_force: f64) -> (f64, f64) {
        if normal_force > 0.0 {
            let c = fast_cbrt(normal_force);
            (self.a1 * c, self.b1 * c)
        } else {
            (0.0, 0.0)
        }
    }

    /// Aspect ratio `a/b` of the contact ellipse (rolling over lateral), dimensionless;
    /// independent of N.
    #[inline]
    pub fn aspect_ratio(&self) -> f64 {
        self.a1 / self.b1
    }

    /// Maximum contact pressure `p0 = 3 N / (2 pi a b)`, Pa (Johnson eq. 4.41); 0 for
    /// `N <= 0`.
    #[inline]
    pub fn max_pressure(&self, normal_force: f64) -> f64 {
        if normal_force > 0.0 {
            3.0 * fast_cbrt(normal_force) / (2.0 * PI * self.a1 * self.b1)
        } else {
            0.0
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn contact_at_matches_the_separate_formulas() {
        let h = HertzContact::new(8.5e10, 2.1e-4, 1.6e-4).unwrap();
        for delta in [1e-9, 3e-7, 8.1e-5, 2e-4, 1e-3] {
            let (n, a, b) = h.contact_at(delta);
            let (a_ref, b_ref) = h.semi_axes(h.normal_force(delta));
            assert!((n / h.normal_force(delta) - 1.0).abs() < 1e-15);
            assert!((a / a_ref - 1.0).abs() < 1e-15, "a at {delta}");
            assert!((b / b_ref - 1.0).abs() < 1e-15, "b at {delta}");
            // Against the textbook power directly: N^(1/3) = (K delta^1.5)^(1/3).
            let c = (8.5e10 * delta.powf(1.5)).powf(1.0 / 3.0);
            assert!((a / (2.1e-4 * c) - 1.0).abs() < 1e-14);
        }
        assert_eq!(h.contact_at(0.0), (0.0, 0.0, 0.0));
        assert_eq!(h.contact_at(-1e-5), (0.0, 0.0, 0.0));
    }

    #[test]
    fn fast_cbrt_matches_std_to_an_ulp() {
        // Log-uniform sweep over the fast range (deterministic LCG), plus exact cubes.
        let mut state: u64 = 0x9E37_79B9_7F4A_7C15;
        let mut worst = 0.0f64;
        for _ in 0..200_000 {
            state = state
                .wrapping_mul(6_364_136_223_846_793_005)
                .wrapping_add(1);
            let u = (state >> 11) as f64 / (1u64 << 53) as f64;
            let x = 10f64.powf(-199.0 + 398.0 * u);
            let r = x.cbrt();
            worst = worst.max(((fast_cbrt(x) - r) / r).abs());
        }
        assert!(worst < 4.5e-16, "worst relative error {worst:e}");
        for k in [1.0, 2.0, 3.0, 10.0, 1e3, 1e5] {
            assert!((fast_cbrt(k * k * k) - k).abs() <= 2.0 * f64::EPSILON * k);
        }
        assert_eq!(fast_cbrt(0.0), 0.0);
        assert_eq!(fast_cbrt(-8.0), -2.0);
        assert!(fast_cbrt(f64::NAN).is_nan());
        assert_eq!(fast_cbrt(f64::INFINITY), f64::INFINITY);
    }

    #[test]
    fn shape_ratio_is_one_at_circle_and_grows() {
        let (g1, _) = shape_ratio(1.0);
        assert!((g1 - 1.0).abs() < 1e-15, "g(1) = {g1}");
        let mut prev = g1;
        for i in 1..100 {
            let k = 1.0 - i as f64 * 0.0099;
            let (g, _) = shape_ratio(k);
            assert!(g > prev, "g not increasing at k = {k}");
            prev = g;
        }
    }

    #[test]
    fn d_matches_k_minus_e_over_m_away_from_zero() {
        let m = 0.3;
        let (k, e) = complete_elliptic_integrals(m);
        let s = agm(m, (1.0 - m).sqrt());
        assert!(((k - e) / m - s.d).abs() < 1e-14 * s.d);
    }

    #[test]
    fn solve_shape_inverts_ratio() {
        for &r in &[1.0 + 1e-12, 1.001, 1.5, 3.0, 10.0, 100.0, 1e4] {
            let s = solve_shape(r).unwrap();
            let (g, _) = shape_ratio(s.k);
            assert!((g / r - 1.0).abs() < 1e-12, "r = {r}: g = {g}");
        }
    }
}
