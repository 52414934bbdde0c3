//! The new, sharp-edged wheel flat: a chord of the wheel circle.
//!
//! A flat worn by a sliding (locked) wheel is, when new, a plane cut through the tread: in the
//! wheel's plane a chord of the circle of radius `r`. With `l` the chord's length and `d` its
//! depth (the sagitta, the largest radial deviation, at the flat's centre),
//!
//! ```text
//!     (l/2)^2 = r^2 - (r - d)^2 = 2 r d - d^2      (exact)
//!     d = r - sqrt(r^2 - (l/2)^2)                   (r (1 - cos alpha), sin alpha = l / (2 r))
//! ```
//!
//! `alpha` is the half-angle the chord subtends at the wheel centre. At a wheel angle `phi`
//! from the flat's centre, `|phi| < alpha`, the chord lies at distance `r cos(alpha)` from the
//! centre, so the radius is `r cos(alpha) / cos(phi)` and the radial deviation (positive =
//! material missing, the convention of [`super::profile`] and docs/model.md section 2.1) is
//!
//! ```text
//!     eps(phi) = r - r cos(alpha) / cos(phi),        zero for |phi| >= alpha.
//! ```
//!
//! It is continuous (zero at the edges) with a slope that jumps at the edges. The rounded
//! (haversine) flat a flat becomes after some running is [`super::profile::WheelFlat`]; which
//! one a wheel carries is a [`FlatShape`]. The wheel-centre trajectory over this flat has a
//! closed form (docs/wheel_trajectory.md).

use std::f64::consts::{PI, TAU};

use super::profile::{ProfileError, ProfileParam, MAX_DEVIATION};
use super::trajectory::wrap_periodic;

/// Which geometry a wheel flat has.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum FlatShape {
    /// The rounded flat `eps = (d/2)(1 - cos(2 pi x / L))` ([`super::profile::WheelFlat`]),
    /// `L = sqrt(16 r d)` when only the depth is given.
    #[default]
    Rounded,
    /// A new, sharp-edged flat: a chord of the wheel circle ([`ChordFlat`]).
    Chord,
}

impl FlatShape {
    /// The shape for an integer code: 0 = rounded, 1 = chord; `None` for any other code.
    pub fn from_code(code: i32) -> Option<Self> {
        match code {
            0 => Some(Self::Rounded),
            1 => Some(Self::Chord),
            _ => None,
        }
    }

    /// The integer code of the shape (0 = rounded, 1 = chord).
    pub fn code(self) -> i32 {
        match self {
            Self::Rounded => 0,
            Self::Chord => 1,
        }
    }
}

/// Relative tolerance within which a given depth and a given length must satisfy the chord
/// relation `(l/2)^2 = 2 r d - d^2` when both are given (a length to 1 part in 10^6).
pub const CHORD_RELATION_TOLERANCE: f64 = 1e-6;

/// A sharp-edged flat: the chord of the wheel circle (see the module documentation).
///
/// Built and validated by [`ChordFlat::new`]; the derived half-angle is cached, so the fields
/// are read through accessors.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ChordFlat {
    /// Wheel radius r, m.
    radius: f64,
    /// Depth d (sagitta), m.
    depth: f64,
    /// Chord length l, m.
    length: f64,
    /// Wheel angle of the flat's centre, rad, wrapped into `[0, 2 pi)`.
    position: f64,
    /// Half-angle alpha = asin(l / (2 r)), rad.
    half_angle: f64,
    /// r cos(alpha) = r - d: the chord's distance from the wheel centre, m.
    chord_distance: f64,
}

impl ChordFlat {
    /// A chord flat on a wheel of radius `radius` (m, finite, > 0), centred at wheel angle
    /// `position` (rad, finite, any value). Give the depth `depth` (m) or the chord length
    /// `length` (m), or both; a value of 0 means "derive it from the other one" by the chord
    /// relation `(l/2)^2 = 2 r d - d^2`. When both are non-zero they must satisfy the relation
    /// to [`CHORD_RELATION_TOLERANCE`] (relative, on the length). Both 0: no flat (zero
    /// deviation everywhere). Limits: `0 <= d <` [`MAX_DEVIATION`] and `d < r`,
    /// `0 <= l < 2 r`.
    pub fn new(radius: f64, depth: f64, length: f64, position: f64) -> Result<Self, ProfileError> {
        let invalid = |name, value, message: String| ProfileError::InvalidParameter {
            name,
            value,
            message,
        };
        if !(radius.is_finite() && radius > 0.0) {
            return Err(invalid(
                ProfileParam::Radius,
                radius,
                "must be finite and > 0 m".to_string(),
            ));
        }
        if !(depth.is_finite() && depth >= 0.0 && depth < MAX_DEVIATION.min(radius)) {
            return Err(invalid(
                ProfileParam::FlatDepth,
                depth,
                format!(
                    "a chord flat's depth must be in [0, {}) m (below {MAX_DEVIATION} m and \
                     the wheel radius)",
                    MAX_DEVIATION.min(radius)
                ),
            ));
        }
        if !(length.is_finite() && length >= 0.0 && length < 2.0 * radius) {
            return Err(invalid(
                ProfileParam::FlatLength,
                length,
                format!(
                    "a chord flat's length must be in [0, 2 r) = [0, {}) m",
                    2.0 * radius
                ),
            ));
        }
        if !position.is_finite() {
            return Err(invalid(
                ProfileParam::FlatPosition,
                position,
                "must be finite (rad)".to_string(),
            ));
        }
        let (depth, length) = match (depth > 0.0, length > 0.0) {
            (false, false) => (0.0, 0.0),
            (true, false) => (depth, Self::length_for_depth(radius, depth)),
            (false, true) => {
                let d = Self::depth_for_length(radius, length);
                if d >= MAX_DEVIATION {
                    return Err(invalid(
                        ProfileParam::FlatLength,
                        length,
                        format!(
                            "the chord of this length is {d} m deep, beyond the {MAX_DEVIATION} \
                             m bound on a deviation"
                        ),
                    ));
                }
                (d, length)
            }
            (true, true) => {
                let expected = Self::length_for_depth(radius, depth);
                if (length - expected).abs() > CHORD_RELATION_TOLERANCE * expected {
                    return Err(invalid(
                        ProfileParam::FlatLength,
                        length,
                        format!(
                            "with depth {depth} m a chord of a wheel of radius {radius} m is \
                             {expected} m long ((l/2)^2 = 2 r d - d^2); give one of the two or \
                             consistent values"
                        ),
                    ));
                }
                (depth, length)
            }
        };
        // alpha from both relations: sin(alpha) = l / (2 r), cos(alpha) = (r - d) / r.
        let half_angle = (0.5 * length).atan2(radius - depth);
        Ok(Self {
            radius,
            depth,
            length,
            position: wrap_periodic(position, TAU),
            half_angle,
            chord_distance: radius - depth,
        })
    }

    /// The chord length for a depth: `l = 2 sqrt(2 r d - d^2)`, m.
    pub fn length_for_depth(radius: f64, depth: f64) -> f64 {
        2.0 * (depth * (2.0 * radius - depth)).max(0.0).sqrt()
    }

    /// The depth for a chord length: `d = r - sqrt(r^2 - (l/2)^2)`, written
    /// `(l/2)^2 / (r + sqrt(r^2 - (l/2)^2))` to avoid the cancellation for short flats, m.
    pub fn depth_for_length(radius: f64, length: f64) -> f64 {
        let half_sq = 0.25 * length * length;
        half_sq / (radius + (radius * radius - half_sq).max(0.0).sqrt())
    }

    /// Wheel radius r, m.
    pub fn radius(&self) -> f64 {
        self.radius
    }

    /// Depth d at the centre, m.
    pub fn depth(&self) -> f64 {
        self.depth
    }

    /// Chord length l, m (the straight length; the arc it cuts off is `2 r alpha`).
    pub fn length(&self) -> f64 {
        self.length
    }

    /// Wheel angle of the flat's centre, rad, in `[0, 2 pi)`.
    pub fn position(&self) -> f64 {
        self.position
    }

    /// Half-angle `alpha = asin(l / (2 r))` subtended at the wheel centre, rad.
    pub fn half_angle(&self) -> f64 {
        self.half_angle
    }

    /// Signed angle from the flat's centre, wrapped into `[-pi, pi)`; NaN stays NaN.
    #[inline]
    fn offset(&self, theta: f64) -> f64 {
        let phi = theta - self.position;
        if (-PI..PI).contains(&phi) {
            phi
        } else {
            wrap_periodic(phi + PI, TAU) - PI
        }
    }

    /// `(eps, d eps / d theta)` at wheel angle `theta` (rad, any finite value): m and m/rad.
    /// `eps = r - (r - d) / cos(phi)` and `d eps/d phi = -(r - d) sin(phi) / cos^2(phi)` for
    /// `|phi| < alpha`, zero outside; NaN for a non-finite angle.
    #[inline]
    pub fn deviation_and_slope_at_angle(&self, theta: f64) -> (f64, f64) {
        if !theta.is_finite() {
            return (f64::NAN, f64::NAN);
        }
        let phi = self.offset(theta);
        if phi.abs() >= self.half_angle {
            return (0.0, 0.0);
        }
        let (sin, cos) = phi.sin_cos();
        let radius_here = self.chord_distance / cos;
        // Clamped at 0: rounding must not make the deviation negative right at an edge.
        (
            (self.radius - radius_here).max(0.0),
            -radius_here * sin / cos,
        )
    }

    /// The radial deviation `eps` at wheel angle `theta` (rad), m.
    #[inline]
    pub fn deviation_at_angle(&self, theta: f64) -> f64 {
        self.deviation_and_slope_at_angle(theta).0
    }

    /// The radial deviation after rolling `distance_rolled` m (`theta = s / r`), m: the
    /// counterpart of [`super::profile::WheelProfile::radial_deviation`].
    #[inline]
    pub fn radial_deviation(&self, distance_rolled: f64) -> f64 {
        self.deviation_at_angle(distance_rolled / self.radius)
    }

    /// `d eps / d s` after rolling `distance_rolled` m, m/m.
    #[inline]
    pub fn slope(&self, distance_rolled: f64) -> f64 {
        self.deviation_and_slope_at_angle(distance_rolled / self.radius)
            .1
            / self.radius
    }
}
