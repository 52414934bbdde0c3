//! The wheel-centre trajectory (rolling envelope) of a rigid out-of-round wheel on a flat,
//! rigid rail, and the contact-patch filter applied to it (docs/wheel_trajectory.md).
//!
//! The irregularity `eps(theta)` of [`super::profile`] is the radial deviation of the wheel
//! from its nominal circle (positive = material missing): the wheel's running surface is the
//! closed curve of radius `R(theta) = r - eps(theta)` at material angle `theta`. When the
//! material angle `theta0` is at the bottom, the material point at `theta` lies
//! `R(theta) cos(theta - theta0)` below the wheel centre, so a rigid wheel resting on a
//! straight rail has its centre at the height
//!
//! ```text
//!     z_c(theta0) = max_theta R(theta) cos(theta - theta0)        (above the rail)
//! ```
//!
//! The contact sees this instead of the raw deviation as the *equivalent irregularity*
//!
//! ```text
//!     eps_t(theta0) = r - z_c(theta0)   with   eps_t <= eps(theta0)   (take theta = theta0),
//! ```
//!
//! so that `delta = z_r - z_wheel - eps_t` (docs/model.md section 2.1) holds with the same
//! sign convention; a rigid round wheel gives `eps_t = 0`. By the envelope theorem the slope is
//! `d eps_t / d theta0 = -R(theta*) sin(theta* - theta0) = -z_c tan(theta* - theta0)` at the
//! maximiser `theta*` (the contact point): no differencing needed.
//!
//! [`rolling_envelope`] computes `eps_t` once (at initialization) on a uniform grid of
//! nodes, stores it as a [`PeriodicCurve`] (piecewise cubic Hermite with the exact slopes,
//! C1), and inserts a corner only where the contact point jumps (the pivot over the centre of
//! a new flat, or a bridged hollow). [`contact_patch_filter`] averages a curve over a
//! circular contact patch of radius `a` (transfer function `2 J1(k a) / (k a)`). Evaluation
//! ([`PeriodicCurve::evaluate`]) is O(1) and does not allocate.

use std::f64::consts::{PI, TAU};

use super::profile::{ProfileError, ProfileParam, WheelProfile, MAX_DEVIATION};

/// Default number of trajectory nodes per wheel revolution: 4096, a node every 0.66 mm along
/// the tread of a 0.43 m wheel, a tenth of a typical contact length (docs/wheel_trajectory.md
/// shows the convergence).
pub const DEFAULT_NODES: usize = 4096;
/// Default number of search points per node for the contact search.
pub const DEFAULT_OVERSAMPLING: usize = 4;
/// Fewest nodes accepted.
pub const MIN_NODES: usize = 8;
/// Most nodes accepted (2^20, 24 MB of nodes).
pub const MAX_NODES: usize = 1 << 20;
/// Most search points (nodes x oversampling) accepted (2^22, 32 MB of samples).
pub const MAX_SEARCH_POINTS: usize = 1 << 22;
/// Most oversampling accepted.
pub const MAX_OVERSAMPLING: usize = 16;
/// Default number of quadrature points of [`contact_patch_filter`].
pub const DEFAULT_FILTER_POINTS: usize = 128;
/// Most quadrature points of [`contact_patch_filter`] accepted.
pub const MAX_FILTER_POINTS: usize = 4096;

/// Golden-section iterations at most: the bracket of two search cells shrinks by 0.618 per
/// iteration, so 80 reach far below the angle resolution.
const MAX_GOLDEN_ITERATIONS: usize = 80;
/// Bisection steps locating a contact jump inside a cell (2^-60 of the cell).
const BISECTION_STEPS: usize = 60;
/// Where a corner lies within this fraction of a cell from a node, it is put on the node.
const SNAP_FRACTION: f64 = 1e-6;
/// The one-sided contacts at a corner are taken this fraction of a cell either side of it:
/// far enough for the two sides to differ beyond rounding, near enough for the slopes.
const SIDE_OFFSET: f64 = 1e-5;
/// A cell whose interpolant misses the envelope at its middle by more than this (m), and by
/// more than `MIDPOINT_FRACTION` of its slope change times its length, is searched for a
/// contact jump.
const MIDPOINT_TOLERANCE: f64 = 1e-10;
/// See `MIDPOINT_TOLERANCE`.
const MIDPOINT_FRACTION: f64 = 0.01;
/// Spacing of the three points whose parabola sharpens a smooth maximum's location, rad.
const PARABOLA_SPACING: f64 = 1e-6;
/// How closely (relative to the height) the vertex's height must match the parabola's for
/// the pruned search's early vertex ([`Search::refine`]): 16 roundings.
const EARLY_FIT: f64 = 16.0 * f64::EPSILON;

/// How densely [`rolling_envelope`] samples.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct TrajectoryOptions {
    /// Nodes of the stored curve per revolution, `MIN_NODES..=MAX_NODES`. The interpolation
    /// error falls like `nodes^-4` where the trajectory is smooth and like `nodes^-2` where
    /// only its curvature jumps (the edges of a new flat).
    pub nodes: usize,
    /// Search points per node, `1..=MAX_OVERSAMPLING`, with `nodes * oversampling <=
    /// MAX_SEARCH_POINTS`: the contact point is located on this finer grid, then refined on the
    /// deviation function itself.
    pub oversampling: usize,
}

impl Default for TrajectoryOptions {
    fn default() -> Self {
        Self {
            nodes: DEFAULT_NODES,
            oversampling: DEFAULT_OVERSAMPLING,
        }
    }
}

impl TrajectoryOptions {
    fn validate(&self) -> Result<(), ProfileError> {
        let invalid = |name, value: usize, message: String| ProfileError::InvalidParameter {
            name,
            value: value as f64,
            message,
        };
        if !(MIN_NODES..=MAX_NODES).contains(&self.nodes) {
            return Err(invalid(
                ProfileParam::TrajectoryNodes,
                self.nodes,
                format!("must be in [{MIN_NODES}, {MAX_NODES}]"),
            ));
        }
        if !(1..=MAX_OVERSAMPLING).contains(&self.oversampling) {
            return Err(invalid(
                ProfileParam::TrajectoryOversampling,
                self.oversampling,
                format!("must be in [1, {MAX_OVERSAMPLING}]"),
            ));
        }
        if self.nodes * self.oversampling > MAX_SEARCH_POINTS {
            return Err(invalid(
                ProfileParam::TrajectoryOversampling,
                self.oversampling,
                format!("nodes x oversampling must not exceed {MAX_SEARCH_POINTS}"),
            ));
        }
        Ok(())
    }
}

/// One node of a [`PeriodicCurve`]: value, slopes on either side (equal except at a corner),
/// and the corner inside the cell to its right (1-based index into the corners, 0 = none).
#[derive(Debug, Clone, Copy, PartialEq)]
struct Node {
    value: f64,
    slope_left: f64,
    slope_right: f64,
    corner: u32,
}

/// A knot strictly inside a cell: position (m), value, slopes either side (a corner where they
/// differ, else a smooth knot where the contact runs fast).
#[derive(Debug, Clone, Copy, PartialEq)]
struct Corner {
    position: f64,
    value: f64,
    slope_left: f64,
    slope_right: f64,
}

/// A periodic curve `y(s)` of period `P` stored on `n` uniform nodes as a piecewise cubic
/// Hermite interpolant of values and slopes: C1 everywhere except at explicit corners, where
/// the value is continuous and the slope jumps. Evaluation is O(1), allocation-free.
#[derive(Debug, Clone, PartialEq)]
pub struct PeriodicCurve {
    period: f64,
    inverse_period: f64,
    spacing: f64,
    inverse_spacing: f64,
    /// `n + 1` nodes; node `n` repeats node 0 one period on, so a cell reads two entries.
    nodes: Vec<Node>,
    corners: Vec<Corner>,
    /// The same interpolant as `n` cubics in powers of the cell coordinate, for the hot
    /// path ([`PeriodicCurve::value`], [`PeriodicCurve::evaluate`]); built from `nodes` and
    /// `corners` once.
    cells: Vec<CellCubic>,
    /// The cubics either side of each corner, in `cells`' order of corners.
    split_cells: Vec<SplitCell>,
    /// `n - 1` when `n` is a power of two (the cell index is then a mask), else 0.
    index_mask: u64,
    /// Positions of the corners in `[0, P)`, increasing ([`PeriodicCurve::corners`]), for
    /// [`PeriodicCurve::next_corner_after`].
    corner_positions: Vec<f64>,
}

/// The cubic of one cell in powers of `t = u - floor(u)`, `u = s / h`: `y = c[0] + t (c[1] +
/// t (c[2] + t c[3]))` with the coefficients of [`hermite_coefficients`]; `split`: 0, or the
/// 1-based index of the cell's [`SplitCell`] (a knot inside the cell).
#[derive(Debug, Clone, Copy, PartialEq)]
struct CellCubic {
    c: [f64; 4],
    split: u32,
}

/// A cell with a knot at `t = at` (0 < at < 1): the cubic left of it in `tau = t /
/// at`, the one right of it in `tau = (t - at) / (1 - at)`, each `[y, c1, c2, c3]` in its
/// own `tau` as [`hermite_coefficients`] gives it.
#[derive(Debug, Clone, Copy, PartialEq)]
struct SplitCell {
    at: f64,
    left: [f64; 4],
    left_scale: f64,
    right: [f64; 4],
    right_scale: f64,
}

/// `[y0, c1, c2, c3]` of the Hermite cubic of a piece of length `h` (see [`hermite`]).
#[inline]
fn cubic(h: f64, y0: f64, m0: f64, y1: f64, m1: f64) -> [f64; 4] {
    let (c1, c2, c3) = hermite_coefficients(h, y0, m0, y1, m1);
    [y0, c1, c2, c3]
}

/// `c[0] + t (c[1] + t (c[2] + t c[3]))` and its derivative in `t` (Horner).
#[inline(always)]
fn horner(c: &[f64; 4], t: f64) -> (f64, f64) {
    (
        c[0] + t * (c[1] + t * (c[2] + t * c[3])),
        c[1] + t * (2.0 * c[2] + 3.0 * t * c[3]),
    )
}

impl PeriodicCurve {
    /// Samples `f(s) = (y, dy/ds)` at `nodes` uniform points `s_i = i P / nodes` of one period
    /// `period` (m, finite, > 0): a C1 curve without corners. `nodes` in
    /// `MIN_NODES..=MAX_NODES`; every value and slope must be finite.
    pub fn from_fn(
        period: f64,
        nodes: usize,
        mut f: impl FnMut(f64) -> (f64, f64),
    ) -> Result<Self, ProfileError> {
        if !(period.is_finite() && period > 0.0) {
            return Err(ProfileError::InvalidParameter {
                name: ProfileParam::CurvePeriod,
                value: period,
                message: "must be finite and > 0 m".to_string(),
            });
        }
        TrajectoryOptions {
            nodes,
            oversampling: 1,
        }
        .validate()?;
        let spacing = period / nodes as f64;
        let mut out = Vec::with_capacity(nodes + 1);
        for i in 0..nodes {
            let s = i as f64 * spacing;
            let (value, slope) = f(s);
            if !(value.is_finite() && slope.is_finite()) {
                return Err(ProfileError::InvalidParameter {
                    name: ProfileParam::CurveValue,
                    value: if value.is_finite() { slope } else { value },
                    message: format!("value {value} or slope {slope} at s = {s} m is not finite"),
                });
            }
            out.push(Node {
                value,
                slope_left: slope,
                slope_right: slope,
                corner: 0,
            });
        }
        Ok(Self::from_nodes(period, out, Vec::new()))
    }

    /// Completes `n` nodes with the wrap-around copy.
    fn from_nodes(period: f64, mut nodes: Vec<Node>, corners: Vec<Corner>) -> Self {
        let n = nodes.len();
        nodes.push(nodes[0]);
        let spacing = period / n as f64;
        let inverse_spacing = n as f64 / period;
        let mut split_cells = Vec::with_capacity(corners.len());
        let cells = (0..n)
            .map(|i| {
                let (a, b) = (&nodes[i], &nodes[i + 1]);
                let whole = cubic(spacing, a.value, a.slope_right, b.value, b.slope_left);
                if a.corner == 0 {
                    return CellCubic { c: whole, split: 0 };
                }
                let c = &corners[a.corner as usize - 1];
                let x0 = i as f64 * spacing;
                let at = (c.position - x0) * inverse_spacing;
                let (h_left, h_right) = (c.position - x0, (i + 1) as f64 * spacing - c.position);
                split_cells.push(SplitCell {
                    at,
                    left: cubic(h_left, a.value, a.slope_right, c.value, c.slope_left),
                    left_scale: 1.0 / at,
                    right: cubic(h_right, c.value, c.slope_right, b.value, b.slope_left),
                    right_scale: 1.0 / (1.0 - at),
                });
                CellCubic {
                    c: whole,
                    split: split_cells.len() as u32,
                }
            })
            .collect();
        let mut curve = Self {
            period,
            inverse_period: 1.0 / period,
            spacing,
            inverse_spacing,
            nodes,
            corners,
            cells,
            split_cells,
            index_mask: if n.is_power_of_two() { n as u64 - 1 } else { 0 },
            corner_positions: Vec::new(),
        };
        curve.corner_positions = curve.find_corners();
        curve
    }

    /// The period, m.
    pub fn period(&self) -> f64 {
        self.period
    }

    /// Number of nodes per period.
    pub fn node_count(&self) -> usize {
        self.nodes.len() - 1
    }

    /// Node spacing, m.
    pub fn spacing(&self) -> f64 {
        self.spacing
    }

    /// Positions (m, in `[0, P)`, increasing) of the corners: where the slope jumps.
    pub fn corners(&self) -> &[f64] {
        &self.corner_positions
    }

    /// The first corner strictly after `s` (m, any finite value): the smallest `c + k P > s`
    /// over the corners `c` and integers `k`; `f64::INFINITY` for a curve without corners
    /// or a non-finite `s`. O(log corners), no allocation.
    pub fn next_corner_after(&self, s: f64) -> f64 {
        if self.corner_positions.is_empty() || !s.is_finite() {
            return f64::INFINITY;
        }
        // Compared as `base + c`, the value returned, so that the result is > s exactly; the
        // period of `s` (rounded) and the next two, so that a corner on `s` itself, or a
        // `base` rounded a little below `s`, still finds the next one.
        let mut base = (s * self.inverse_period).floor() * self.period;
        for _ in 0..3 {
            let i = self.corner_positions.partition_point(|&c| base + c <= s);
            if let Some(&c) = self.corner_positions.get(i) {
                return base + c;
            }
            base += self.period;
        }
        // Only where a period is below the rounding of `s` (|s| >~ 2^52 P).
        f64::INFINITY
    }

    fn find_corners(&self) -> Vec<f64> {
        let n = self.node_count();
        let mut out = Vec::new();
        for (i, node) in self.nodes[..n].iter().enumerate() {
            if node.slope_left != node.slope_right {
                out.push(i as f64 * self.spacing);
            }
            if node.corner != 0 {
                let c = &self.corners[node.corner as usize - 1];
                if c.slope_left != c.slope_right {
                    out.push(c.position);
                }
            }
        }
        out
    }

    /// The values and slopes at the nodes: `(s_i, y_i, dy/ds left, dy/ds right)`.
    pub fn nodes(&self) -> impl Iterator<Item = (f64, f64, f64, f64)> + '_ {
        let h = self.spacing;
        self.nodes[..self.node_count()]
            .iter()
            .enumerate()
            .map(move |(i, n)| (i as f64 * h, n.value, n.slope_left, n.slope_right))
    }

    /// The cell of `s` and `s` wrapped into `[0, P)`; `None` for a non-finite `s`.
    #[inline(always)]
    fn cell(&self, s: f64) -> Option<(usize, f64)> {
        if !s.is_finite() {
            return None;
        }
        let x = wrap_periodic_fast(s, self.period, self.inverse_period);
        let n = self.nodes.len() - 1;
        // x >= 0, so truncation is the floor; clamped for x within rounding of P.
        let i = ((x * self.inverse_spacing) as usize).min(n - 1);
        Some((i, x))
    }

    /// The cell of `s` and the coordinate `t` in `[0, 1]` within it; `None` for a non-finite
    /// `s`. One multiplication: `u = s / h`, `t = u - floor(u)` (exact), the cell `floor(u)
    /// mod n`; beyond 2^52 cells (no fraction left) `s` is wrapped into one period first.
    #[inline(always)]
    fn locate(&self, s: f64) -> Option<(usize, f64)> {
        let u = s * self.inverse_spacing;
        if u.abs() < 4.0e15 {
            let k = u as i64;
            let k = k - i64::from(k as f64 > u);
            let t = u - k as f64;
            let i = if self.index_mask != 0 {
                (k as u64 & self.index_mask) as usize
            } else {
                k.rem_euclid(self.cells.len() as i64) as usize
            };
            return Some((i, t));
        }
        // Huge, infinite or NaN.
        self.locate_wrapped(s)
    }

    /// [`PeriodicCurve::locate`] for `|s / h| >= 4e15`: wrapped into `[0, P)` first.
    #[cold]
    fn locate_wrapped(&self, s: f64) -> Option<(usize, f64)> {
        let (i, x) = self.cell(s)?;
        Some((
            i,
            ((x - i as f64 * self.spacing) * self.inverse_spacing).clamp(0.0, 1.0),
        ))
    }

    /// `(y, dy/ds)` at `s` (m, any finite value; periodic). At a corner the slope is the one
    /// to its right. NaN for a non-finite `s`. O(1), no allocation: the cell's stored cubic
    /// ([`PeriodicCurve::evaluate_hermite`] to rounding).
    #[inline]
    pub fn evaluate(&self, s: f64) -> (f64, f64) {
        let Some((i, t)) = self.locate(s) else {
            return (f64::NAN, f64::NAN);
        };
        let cell = &self.cells[i];
        if cell.split == 0 {
            let (y, dy) = horner(&cell.c, t);
            return (y, dy * self.inverse_spacing);
        }
        let (y, dy, scale) = self.split_cell(cell.split, t);
        (y, dy * scale * self.inverse_spacing)
    }

    /// `y(s)`, m ([`PeriodicCurve::evaluate`] without the slope, for the hot path).
    #[inline]
    pub fn value(&self, s: f64) -> f64 {
        let Some((i, t)) = self.locate(s) else {
            return f64::NAN;
        };
        let cell = &self.cells[i];
        if cell.split == 0 {
            let c = &cell.c;
            return c[0] + t * (c[1] + t * (c[2] + t * c[3]));
        }
        self.split_cell(cell.split, t).0
    }

    /// The cubic of split cell `split` (1-based) at `t`: `(y, dy/dtau, dtau/dt)`.
    #[inline]
    fn split_cell(&self, split: u32, t: f64) -> (f64, f64, f64) {
        let c = &self.split_cells[split as usize - 1];
        let (cubic, tau, scale) = if t < c.at {
            (&c.left, t * c.left_scale, c.left_scale)
        } else {
            (&c.right, (t - c.at) * c.right_scale, c.right_scale)
        };
        let (y, dy) = horner(cubic, tau);
        (y, dy, scale)
    }

    /// The reference form of [`PeriodicCurve::evaluate`]: the cubic Hermite interpolant of
    /// the stored node (and corner) values and slopes, formed at each call from the period
    /// wrapped `s`. At a corner the slope is the one to its right; NaN for a non-finite `s`.
    /// Not on the hot path: it holds the stored cubics equal to the interpolant (tests).
    pub fn evaluate_hermite(&self, s: f64) -> (f64, f64) {
        let Some((i, x)) = self.cell(s) else {
            return (f64::NAN, f64::NAN);
        };
        let x0 = i as f64 * self.spacing;
        let (a, b) = (&self.nodes[i], &self.nodes[i + 1]);
        if a.corner == 0 {
            let t = (x - x0) * self.inverse_spacing;
            return hermite(
                t,
                self.spacing,
                self.inverse_spacing,
                a.value,
                a.slope_right,
                b.value,
                b.slope_left,
            );
        }
        let c = &self.corners[a.corner as usize - 1];
        let (x_a, y_a, m_a, x_b, y_b, m_b) = if x < c.position {
            (
                x0,
                a.value,
                a.slope_right,
                c.position,
                c.value,
                c.slope_left,
            )
        } else {
            let x1 = (i + 1) as f64 * self.spacing;
            (
                c.position,
                c.value,
                c.slope_right,
                x1,
                b.value,
                b.slope_left,
            )
        };
        let h = x_b - x_a;
        hermite((x - x_a) / h, h, 1.0 / h, y_a, m_a, y_b, m_b)
    }
}

/// `x` wrapped into one period `[0, period)` (`period` > 0; NaN stays NaN): `x` itself when
/// already there (the common case), else `rem_euclid`, whose rounding up to `period` itself
/// for tiny negative `x` is mapped to 0.
#[inline]
pub fn wrap_periodic(x: f64, period: f64) -> f64 {
    if (0.0..period).contains(&x) {
        return x;
    }
    let w = x.rem_euclid(period);
    if w >= period {
        0.0
    } else {
        w
    }
}

/// [`wrap_periodic`] with `1/period` given: within 2^40 periods by one multiplication and a
/// truncation (no libm call), checked, else `rem_euclid`.
#[inline(always)]
fn wrap_periodic_fast(x: f64, period: f64, inverse_period: f64) -> f64 {
    if (0.0..period).contains(&x) {
        return x;
    }
    let q = x * inverse_period;
    if q.abs() < 1e12 {
        // floor(q) for |q| < 2^53: truncate, then step down for negative non-integers.
        let t = q as i64 as f64;
        let floor = if t > q { t - 1.0 } else { t };
        let w = x - period * floor;
        if (0.0..period).contains(&w) {
            return w;
        }
    }
    wrap_periodic(x, period)
}

/// The cubic Hermite interpolant on a cell of length `h` (`inv_h = 1/h`) with values
/// `y0, y1` and slopes `m0, m1` at its ends, and its derivative, at `t = (x - x0)/h` in
/// `[0, 1]`: `y = y0 + c1 t + c2 t^2 + c3 t^3` with `c1 = h m0`, `c2 = 3 (y1 - y0) - h (2 m0 +
/// m1)`, `c3 = h (m0 + m1) - 2 (y1 - y0)` (the Hermite basis collected by powers of `t`);
/// exactly `y0` at `t = 0`.
#[inline(always)]
fn hermite(t: f64, h: f64, inv_h: f64, y0: f64, m0: f64, y1: f64, m1: f64) -> (f64, f64) {
    let (c1, c2, c3) = hermite_coefficients(h, y0, m0, y1, m1);
    let value = y0 + t * (c1 + t * (c2 + t * c3));
    let slope = (c1 + t * (2.0 * c2 + 3.0 * t * c3)) * inv_h;
    (value, slope)
}

/// The value of [`hermite`] alone.
#[inline(always)]
fn hermite_value(t: f64, h: f64, y0: f64, m0: f64, y1: f64, m1: f64) -> f64 {
    let (c1, c2, c3) = hermite_coefficients(h, y0, m0, y1, m1);
    y0 + t * (c1 + t * (c2 + t * c3))
}

#[inline(always)]
fn hermite_coefficients(h: f64, y0: f64, m0: f64, y1: f64, m1: f64) -> (f64, f64, f64) {
    let dy = y1 - y0;
    (
        h * m0,
        3.0 * dy - h * (2.0 * m0 + m1),
        h * (m0 + m1) - 2.0 * dy,
    )
}

/// The wheel-centre trajectory as an equivalent irregularity `eps_t(s)` (m, vs distance
/// rolled `s`, period `2 pi r`), with a few facts about the contact found on the way.
#[derive(Debug, Clone, PartialEq)]
pub struct Trajectory {
    curve: PeriodicCurve,
    radius: f64,
    max_contact_offset: f64,
}

impl Trajectory {
    /// `(eps_t, d eps_t / ds)` after rolling `s` m: m and m/m. O(1), no allocation; NaN for a
    /// non-finite `s`.
    #[inline]
    pub fn evaluate(&self, distance_rolled: f64) -> (f64, f64) {
        self.curve.evaluate(distance_rolled)
    }

    /// `eps_t` after rolling `s` m, m.
    #[inline]
    pub fn value(&self, distance_rolled: f64) -> f64 {
        self.curve.value(distance_rolled)
    }

    /// The stored curve.
    pub fn curve(&self) -> &PeriodicCurve {
        &self.curve
    }

    /// The stored curve, by value.
    pub fn into_curve(self) -> PeriodicCurve {
        self.curve
    }

    /// Wheel radius r, m.
    pub fn radius(&self) -> f64 {
        self.radius
    }

    /// The largest distance along the tread between the contact point and the point under
    /// the centre, `r |theta* - theta0|`, over the nodes, m (0 for a round wheel; about half
    /// the length of a new flat).
    pub fn max_contact_offset(&self) -> f64 {
        self.max_contact_offset
    }
}

/// The contact for one wheel angle: maximiser `theta* = theta0 + phi` and the centre height
/// `z_c = R(theta*) cos(phi)` above the rail.
#[derive(Debug, Clone, Copy)]
struct Contact {
    phi: f64,
    height: f64,
}

impl Contact {
    /// `d eps_t / d theta0 = -z_c tan(phi)`, m/rad.
    fn slope(&self) -> f64 {
        -self.height * self.phi.tan()
    }
}

/// The contact search over one revolution: the deviation sampled on a fine grid, then refined
/// on the function itself.
struct Search<'a, F> {
    radius: f64,
    deviation: &'a mut F,
    /// Search spacing, rad.
    step: f64,
    /// `R_j = r - eps(j step)`, m, for `j = -max_window .. m + max_window` (periodically
    /// extended, so that a window is one contiguous slice): `R_j` is entry `j + max_window`.
    radii: Vec<f64>,
    /// Number of search points per revolution, m.
    points: usize,
    /// Largest `R_j`, m.
    radius_max: f64,
    /// `cos(k step)` for `k = 0..=max_window`.
    cosines: Vec<f64>,
    /// `sin(k step)` for `k = 0..=max_window`.
    sines: Vec<f64>,
    /// The heights of one scan window (reused: allocated once, `2 max_window + 1`).
    heights: Vec<f64>,
    /// The largest of each block of [`RADIUS_BLOCK`] entries of `radii` (the last may be
    /// short), m.
    block_max: Vec<f64>,
    /// Skip the candidates that cannot touch ([`Search::contact`]) and place smooth maxima
    /// by the vertex early ([`Search::refine`]); `false` is the reference the pruned search
    /// is tested against ([`rolling_envelope_unpruned`]).
    pruned: bool,
}

/// Entries of `Search::radii` per block of `Search::block_max`.
const RADIUS_BLOCK: usize = 32;

/// Largest search step (rad) whose rotations [`rotated_cos`] serves; coarser grids call
/// `cos` (their series would not be exact to rounding).
const MAX_ROTATION: f64 = 0.01;

/// `cos(phi0 + d)` from `(cos phi0, sin phi0)` and a small `d` (`|d| <= 2 MAX_ROTATION`,
/// where the series' first omitted terms are below 1e-20): the angle-addition formula with the Taylor series of `cos d` and `sin d`
/// to the terms below rounding, so no libm call; clamped to 1 so that rounding never puts
/// a point of a round wheel above its centre's height.
#[inline(always)]
fn rotated_cos(cos0: f64, sin0: f64, d: f64) -> f64 {
    let d2 = d * d;
    let cos_d = 1.0 - d2 * (0.5 - d2 * (1.0 / 24.0 - d2 * (1.0 / 720.0)));
    let sin_d = d * (1.0 - d2 * (1.0 / 6.0 - d2 * (1.0 / 120.0 - d2 * (1.0 / 5040.0))));
    (cos0 * cos_d - sin0 * sin_d).min(1.0)
}

impl<F: FnMut(f64) -> f64> Search<'_, F> {
    /// `R(theta0 + phi) cos(phi)` with `cos(phi)` rotated from a reference angle
    /// `(cos phi0, sin phi0)` by `phi - phi0` ([`rotated_cos`]); NaN where the deviation is
    /// not finite.
    #[inline]
    fn height_near(&mut self, theta0: f64, phi: f64, phi0: f64, cos0: f64, sin0: f64) -> f64 {
        let d = phi - phi0;
        let cos = if d.abs() <= 2.0 * MAX_ROTATION {
            rotated_cos(cos0, sin0, d)
        } else {
            phi.cos()
        };
        (self.radius - (self.deviation)(theta0 + phi)) * cos
    }

    /// The half-width (in search steps) of the angles that can touch when the point under the
    /// centre is at radius `r0`: `R cos(phi) >= r0` needs `cos(phi) >= r0 / R_max`; two steps
    /// of margin for the peaks between samples, at most a quarter turn.
    fn window(&self, r0: f64) -> usize {
        self.window_below(r0, self.radius_max)
    }

    /// [`Search::window`] with `radius_max` (m) bounding the radii that may touch instead of
    /// the largest of the whole wheel.
    fn window_below(&self, r0: f64, radius_max: f64) -> usize {
        let limit = self.cosines.len() - 1;
        let ratio = (r0 / radius_max).min(1.0);
        if ratio.is_nan() || ratio <= 0.0 {
            return limit;
        }
        let steps = ratio.acos() / self.step;
        ((steps.ceil() as usize).saturating_add(2)).min(limit)
    }

    /// The largest radius (m) of the blocks of [`RADIUS_BLOCK`] entries of `radii` that hold
    /// entries `lo..=hi`: at least the largest of those entries.
    fn radius_max_between(&self, lo: usize, hi: usize) -> f64 {
        largest(&self.block_max[lo / RADIUS_BLOCK..=hi / RADIUS_BLOCK])
    }

    /// Maximises `g(phi) = R(theta0 + phi) cos(phi)` on `[phi_c - step, phi_c + step]` by
    /// golden section, starting from the known `(phi_c, g_c)`; only strictly better points
    /// replace it. `neighbours`: the sampled heights a step either side (pruned search): the
    /// vertex of their parabola is tried first ([`Search::vertex`] with the fit test), the
    /// section only where it does not fit.
    fn refine(
        &mut self,
        theta0: f64,
        phi_c: f64,
        g_c: f64,
        neighbours: Option<(f64, f64)>,
    ) -> Contact {
        let (sin_c, cos_c) = phi_c.sin_cos();
        let height = |s: &mut Self, phi: f64| s.height_near(theta0, phi, phi_c, cos_c, sin_c);
        let inv_golden = 0.5 * (5f64.sqrt() - 1.0);
        let mut best = Contact {
            phi: phi_c,
            height: g_c,
        };
        let delta = PARABOLA_SPACING.min(0.25 * self.step);
        if let Some((g_minus, g_plus)) = neighbours {
            let curvature = g_minus - 2.0 * g_c + g_plus;
            let shift = 0.5 * self.step * (g_minus - g_plus) / curvature;
            if curvature < 0.0 && shift.abs() < self.step {
                let phi = phi_c + shift;
                let guess = Contact {
                    phi,
                    height: height(self, phi),
                };
                let fit = EARLY_FIT * g_c.abs();
                let reference = (phi_c, cos_c, sin_c);
                if let Some(vertex) = self.vertex(theta0, guess, delta, reference, Some(fit)) {
                    if vertex.height > g_c {
                        return vertex;
                    }
                }
            }
        }
        let (mut a, mut b) = (phi_c - self.step, phi_c + self.step);
        let mut c = b - inv_golden * (b - a);
        let mut d = a + inv_golden * (b - a);
        let mut gc = height(self, c);
        let mut gd = height(self, d);
        let tolerance = 4.0 * f64::EPSILON * TAU;
        // Pruned: the section first stops at half the parabola's spacing, where a smooth
        // maximum is already as well placed as the heights' rounding allows (below); the
        // vertex then places it. Where it is not accepted (a kink), the section goes on to
        // the full tolerance, as the unpruned search does.
        let mut early = if self.pruned { 0.5 * delta } else { 0.0 };
        for _ in 0..MAX_GOLDEN_ITERATIONS {
            for (x, g) in [(c, gc), (d, gd)] {
                if g > best.height {
                    best = Contact { phi: x, height: g };
                }
            }
            if b - a < early {
                let fit = EARLY_FIT * best.height.abs();
                if let Some(vertex) =
                    self.vertex(theta0, best, delta, (phi_c, cos_c, sin_c), Some(fit))
                {
                    return vertex;
                }
                early = 0.0;
            }
            if b - a < tolerance {
                break;
            }
            // NaN compares false: the bracket then moves right, and NaN never becomes best.
            if gc > gd {
                b = d;
                d = c;
                gd = gc;
                c = b - inv_golden * (b - a);
                gc = height(self, c);
            } else {
                a = c;
                c = d;
                gc = gd;
                d = a + inv_golden * (b - a);
                gd = height(self, d);
            }
        }
        // The golden section pins a smooth maximum's location only to ~1e-8 rad (the heights
        // are flat to rounding there), which would cost the slope -z_c tan(phi) ~1e-8. The
        // vertex of the parabola through three points 1e-6 rad apart is ~100 times sharper;
        // it is kept only where the height there is as high (not at a kink, e.g. an edge).
        self.vertex(theta0, best, delta, (phi_c, cos_c, sin_c), None)
            .unwrap_or(best)
    }

    /// The vertex of the parabola through `best` and the heights `delta` either side, where
    /// it is a maximum within `delta` and its height is as high as `best`'s (`None`: a kink,
    /// e.g. an edge). `reference`: the angle `(phi, cos, sin)` the cosines are rotated from.
    /// `fit`: also require the height at the vertex to be the parabola's within `fit` (m):
    /// a smooth maximum is a parabola there to rounding, a kink (whose vertex may still
    /// come out higher when `best` is not yet on it) misses by about its slope change times
    /// `delta`.
    fn vertex(
        &mut self,
        theta0: f64,
        best: Contact,
        delta: f64,
        reference: (f64, f64, f64),
        fit: Option<f64>,
    ) -> Option<Contact> {
        let (phi_c, cos_c, sin_c) = reference;
        let mut height = |phi: f64| self.height_near(theta0, phi, phi_c, cos_c, sin_c);
        let g_minus = height(best.phi - delta);
        let g_plus = height(best.phi + delta);
        let curvature = g_minus - 2.0 * best.height + g_plus;
        if curvature < 0.0 {
            let shift = 0.5 * delta * (g_minus - g_plus) / curvature;
            if shift.abs() <= delta {
                let phi = best.phi + shift;
                let g = height(phi);
                let predicted = best.height - 0.125 * (g_plus - g_minus).powi(2) / curvature;
                let fits = fit.map_or(true, |fit| (g - predicted).abs() <= fit);
                if fits && g >= best.height - 2.0 * f64::EPSILON * best.height.abs() {
                    return Some(Contact {
                        phi,
                        height: g.max(best.height),
                    });
                }
            }
        }
        None
    }

    /// The contact at wheel angle `theta0` (rad). `aligned`: `theta0` is search point
    /// `aligned` (then the sampled radii and the cosine table serve the scan).
    fn contact(&mut self, theta0: f64, aligned: Option<usize>) -> Contact {
        let m = self.points as i64;
        let pad = self.cosines.len() - 1;
        let (j0, r0) = match aligned {
            Some(j) => (j as i64, self.radii[j + pad]),
            None => (
                (theta0 / self.step).round() as i64,
                self.radius - (self.deviation)(theta0),
            ),
        };
        // The point under the centre: a lower bound of the maximum.
        let mut best = Contact {
            phi: 0.0,
            height: if r0.is_finite() {
                r0
            } else {
                f64::NEG_INFINITY
            },
        };
        let mut window = self.window(r0);
        let centre = j0.rem_euclid(m) as usize + pad;
        // Pruned: the window of the largest radius around it rather than of the wheel's (the
        // same bound, tighter where the wheel's largest radius is elsewhere).
        let mut radius_max = self.radius_max;
        if self.pruned {
            radius_max = self.radius_max_between(centre - window, centre + window);
            window = window.min(self.window_below(r0, radius_max));
        }
        let w = window as i64;
        let step = self.step;
        let offset = move |k: i64| (j0 + k) as f64 * step - theta0;
        // The window's heights, once: `R_(j0+k) cos(offset(k))`, k = -w..=w. Off the grid,
        // `offset(k) = k step + d` with `|d| <= step/2`, rotated from the tables
        // ([`rotated_cos`]) where the step is small enough for its series.
        let radii = &self.radii[centre - window..=centre + window];
        let (cosines, sines) = (&self.cosines[..=window], &self.sines[..=window]);
        let mut heights = std::mem::take(&mut self.heights);
        heights.clear();
        heights.resize(2 * window + 1, 0.0);
        let (below, above) = heights.split_at_mut(window);
        let (radii_below, radii_above) = radii.split_at(window);
        match aligned {
            Some(_) => {
                // k = -w..-1 reads cos(|k| step) backwards, k = 0..=w forwards.
                for ((h, r), c) in below
                    .iter_mut()
                    .zip(radii_below)
                    .zip(cosines[1..].iter().rev())
                {
                    *h = r * c;
                }
                for ((h, r), c) in above.iter_mut().zip(radii_above).zip(cosines) {
                    *h = r * c;
                }
            }
            None if step <= MAX_ROTATION => {
                let d = offset(0);
                let (sin_d, cos_d) = d.sin_cos();
                let rotated = cosines[1..].iter().rev().zip(sines[1..].iter().rev());
                for ((h, r), (c, s)) in below.iter_mut().zip(radii_below).zip(rotated) {
                    *h = r * (c * cos_d + s * sin_d);
                }
                for ((h, r), (c, s)) in above
                    .iter_mut()
                    .zip(radii_above)
                    .zip(cosines.iter().zip(sines))
                {
                    *h = r * (c * cos_d - s * sin_d);
                }
            }
            None => {
                for (k, (h, r)) in heights.iter_mut().zip(radii).enumerate() {
                    *h = r * offset(k as i64 - w).cos();
                }
            }
        }
        let window = w;
        // The best sample, and the best other local maximum at least two steps from it (the
        // two sides of a pivot have nearly equal heights).
        let top = largest(&heights);
        let first = match heights.iter().position(|&h| h == top) {
            Some(i) => (i as i64 - window, top),
            None => (0i64, f64::NEG_INFINITY),
        };
        // Pruned: the window of the best sample instead of the point under the centre (the
        // same bound as `window`, with the higher lower bound `first`), and a second
        // candidate refined only where its peak may pass the best sample: within a step of a
        // sample the peak rises above it by at most its rise over the lower neighbour (a
        // straight flank continued to a kink), doubled, plus the cosine's `R step^2`.
        let reach = if self.pruned && first.1.is_finite() {
            window.min(self.window_below(first.1, radius_max) as i64)
        } else {
            window
        };
        let mut second = (0i64, f64::NEG_INFINITY, 0.0);
        if reach > 0 {
            // k = 1 - reach .. reach - 1 with both neighbours, as windows of three heights.
            let lo = (window + 1 - reach) as usize;
            let hi = (window + reach - 1) as usize;
            for (j, three) in heights[lo - 1..=hi + 1].windows(3).enumerate() {
                let (g_prev, g_here, g_next) = (three[0], three[1], three[2]);
                let k = (lo + j) as i64 - window;
                // The cheapest test first (it rejects most samples once a candidate is found).
                if g_here > second.1
                    && g_here >= g_prev
                    && g_here >= g_next
                    && (k - first.0).abs() >= 2
                {
                    second = (k, g_here, g_here - g_prev.min(g_next));
                }
            }
        }
        self.heights = heights;
        let hopeless =
            self.pruned && second.1 + 2.0 * second.2 + self.radius_max * step * step < first.1;
        let second = (second.0, if hopeless { f64::NAN } else { second.1 });
        for (k, g) in [first, second] {
            if g.is_finite() {
                let neighbours = (self.pruned && k.abs() < window).then(|| {
                    let i = (k + window) as usize;
                    (self.heights[i - 1], self.heights[i + 1])
                });
                let refined = self.refine(theta0, offset(k), g, neighbours);
                if refined.height > best.height {
                    best = refined;
                }
            }
        }
        best
    }
}

/// The largest of `values` (NaN ignored; `-inf` if none), in four independent lanes (the
/// maximum is exact, so the order does not matter; the lanes let the loop run in parallel).
fn largest(values: &[f64]) -> f64 {
    let mut lanes = [f64::NEG_INFINITY; 4];
    let chunks = values.chunks_exact(4);
    let rest = chunks.remainder();
    for chunk in chunks {
        for (lane, &v) in lanes.iter_mut().zip(chunk) {
            *lane = if v > *lane { v } else { *lane };
        }
    }
    for &v in rest {
        lanes[0] = if v > lanes[0] { v } else { lanes[0] };
    }
    lanes
        .into_iter()
        .fold(f64::NEG_INFINITY, |a, b| if b > a { b } else { a })
}

/// The wheel-centre trajectory of a rigid wheel of radius `radius` (m, finite, > 0) whose
/// radial deviation at wheel angle `theta` (rad, `[0, 2 pi)` and slightly beyond) is
/// `deviation(theta)` (m, positive = material missing; finite with `|eps| < min(0.05 m, r/2)`
/// on the search grid), as an equivalent irregularity vs distance rolled (module
/// documentation). Computed once: `nodes x oversampling` samples, a windowed search per node,
/// a bisection per contact jump.
pub fn rolling_envelope<F: FnMut(f64) -> f64>(
    radius: f64,
    options: TrajectoryOptions,
    deviation: F,
) -> Result<Trajectory, ProfileError> {
    envelope(radius, options, deviation, true)
}

/// [`rolling_envelope`] unpruned: the full window of each contact search, its second
/// candidate always refined, and each refinement a golden section to the full tolerance
/// before the vertex: the reference the pruned search is held equal to by the tests
/// (tests/model_trajectory.rs; docs/performance.md gives the differences); slower.
#[doc(hidden)]
pub fn rolling_envelope_unpruned<F: FnMut(f64) -> f64>(
    radius: f64,
    options: TrajectoryOptions,
    deviation: F,
) -> Result<Trajectory, ProfileError> {
    envelope(radius, options, deviation, false)
}

fn envelope<F: FnMut(f64) -> f64>(
    radius: f64,
    options: TrajectoryOptions,
    mut deviation: F,
    pruned: bool,
) -> Result<Trajectory, ProfileError> {
    if !(radius.is_finite() && radius > 0.0) {
        return Err(ProfileError::InvalidParameter {
            name: ProfileParam::Radius,
            value: radius,
            message: "must be finite and > 0 m".to_string(),
        });
    }
    options.validate()?;
    let n = options.nodes;
    let m = n * options.oversampling;
    let step = TAU / m as f64;
    let bound = MAX_DEVIATION.min(0.5 * radius);
    let mut radii = Vec::with_capacity(m);
    for j in 0..m {
        let theta = j as f64 * step;
        let eps = deviation(theta);
        if !(eps.is_finite() && eps.abs() < bound) {
            return Err(ProfileError::InvalidParameter {
                name: ProfileParam::Deviation,
                value: eps,
                message: format!(
                    "at wheel angle {theta} rad: must be finite with |deviation| < {bound} m"
                ),
            });
        }
        radii.push(radius - eps);
    }
    let radius_max = radii.iter().copied().fold(f64::MIN, f64::max);
    // R >= r/2 and R_max <= 3r/2 keep every touching angle within acos(1/3) < pi/2.
    let max_window = m / 4;
    // Periodic extension by a window either side (see `Search::radii`).
    let radii: Vec<f64> = (0..m + 2 * max_window)
        .map(|j| radii[(j + m - max_window % m) % m])
        .collect();
    let block_max = radii.chunks(RADIUS_BLOCK).map(largest).collect();
    let cosines = (0..=max_window).map(|k| (k as f64 * step).cos()).collect();
    let sines = (0..=max_window).map(|k| (k as f64 * step).sin()).collect();
    let mut search = Search {
        radius,
        deviation: &mut deviation,
        step,
        radii,
        points: m,
        radius_max,
        cosines,
        sines,
        heights: Vec::with_capacity(2 * max_window + 1),
        block_max,
        pruned,
    };

    let h = TAU / n as f64;
    let mut contacts = Vec::with_capacity(n);
    let mut nodes = Vec::with_capacity(n + 1);
    let mut max_offset = 0.0f64;
    for i in 0..n {
        let contact = search.contact(i as f64 * h, Some(i * options.oversampling));
        let slope = contact.slope() / radius;
        max_offset = max_offset.max(contact.phi.abs());
        contacts.push(contact);
        nodes.push(Node {
            value: radius - contact.height,
            slope_left: slope,
            slope_right: slope,
            corner: 0,
        });
    }

    // Corners: where the contact point jumps. Between two nodes it moves by about 1 node
    // while rolling over a round part and 0 while it stays on an edge; a cell where it moves
    // by more than 1.5 nodes, or whose interpolant misses the envelope at the middle, is
    // searched for a jump.
    let mut corners = Vec::new();
    for i in 0..n {
        let (theta_a, theta_b) = (i as f64 * h, (i + 1) as f64 * h);
        let p_a = theta_a + contacts[i].phi;
        let p_b = theta_b + contacts[(i + 1) % n].phi;
        if (p_b - p_a).abs() <= 1.5 * h {
            // No jump between the nodes, unless the cell hides a short one: the interpolant
            // then misses the envelope at the cell's middle.
            let (x_a, x_b) = (radius * theta_a, radius * theta_b);
            let (a, b) = (&nodes[i], &nodes[(i + 1) % n]);
            let predicted = hermite_value(
                0.5,
                x_b - x_a,
                a.value,
                a.slope_right,
                b.value,
                b.slope_left,
            );
            let actual = radius - search.contact(0.5 * (theta_a + theta_b), None).height;
            // A smooth envelope misses by ~h^4 |y''''| / 384, far below the slope change
            // across the cell times h; a hidden corner by ~h |slope change| / 8.
            let change = (b.slope_left - a.slope_right).abs() * (x_b - x_a);
            if (predicted - actual).abs() <= MIDPOINT_TOLERANCE.max(MIDPOINT_FRACTION * change) {
                continue;
            }
        }
        // Bisection on which side's contact the one at the midpoint is nearer to, until the
        // contacts at the bracket's ends are within one search step (no jump left that the
        // search resolves: a kink of a measured profile, for example, stops after a few
        // halvings) or the bracket is at the resolution of the angles.
        let (mut lo, mut hi) = (theta_a, theta_b);
        let (mut p_lo, mut p_hi) = (p_a, p_b);
        for _ in 0..BISECTION_STEPS {
            let mid = 0.5 * (lo + hi);
            if !(mid > lo && mid < hi) || (p_hi - p_lo).abs() <= step {
                break;
            }
            let p = mid + search.contact(mid, None).phi;
            if (p - p_a).abs() <= (p - p_b).abs() {
                (lo, p_lo) = (mid, p);
            } else {
                (hi, p_hi) = (mid, p);
            }
        }
        // The contacts just either side of the jump (not the nodes': at a node on the jump
        // itself, e.g. a new flat's centre, the whole cut touches and any point may win).
        let theta_c = 0.5 * (lo + hi);
        let delta = SIDE_OFFSET * h;
        let left = search.contact(theta_c - delta, None);
        let right = search.contact(theta_c + delta, None);
        let centre = search.contact(theta_c, None);
        let value = radius - centre.height;
        let (slope_left, slope_right) =
            if ((theta_c + delta + right.phi) - (theta_c - delta + left.phi)).abs() <= step {
                // The contact ran fast across a nearly straight part of the outline but did
                // not jump: no corner, but a knot with the envelope's own value and slope
                // where it runs, which the cell's interpolant alone would miss.
                let slope = centre.slope() / radius;
                (slope, slope)
            } else {
                (left.slope() / radius, right.slope() / radius)
            };
        let fraction = (theta_c - theta_a) / h;
        if !(value.is_finite() && slope_left.is_finite() && slope_right.is_finite()) {
            continue;
        }
        if fraction < SNAP_FRACTION {
            nodes[i].slope_left = slope_left;
            nodes[i].slope_right = slope_right;
        } else if fraction > 1.0 - SNAP_FRACTION {
            nodes[(i + 1) % n].slope_left = slope_left;
            nodes[(i + 1) % n].slope_right = slope_right;
        } else {
            corners.push(Corner {
                position: radius * theta_c,
                value,
                slope_left,
                slope_right,
            });
            nodes[i].corner = corners.len() as u32;
        }
    }
    for (i, node) in nodes.iter().enumerate() {
        if !(node.value.is_finite() && node.slope_left.is_finite() && node.slope_right.is_finite())
        {
            return Err(ProfileError::InvalidParameter {
                name: ProfileParam::Deviation,
                value: node.value,
                message: format!(
                    "the trajectory at wheel angle {} rad is not finite (is the deviation \
                     finite between the samples?)",
                    i as f64 * h
                ),
            });
        }
    }
    Ok(Trajectory {
        curve: PeriodicCurve::from_nodes(TAU * radius, nodes, corners),
        radius,
        max_contact_offset: radius * max_offset,
    })
}

/// [`rolling_envelope`] of a [`WheelProfile`] (its measured part, flat and polygon summed, as
/// [`WheelProfile::radial_deviation`] gives them).
pub fn profile_envelope(
    profile: &WheelProfile,
    options: TrajectoryOptions,
) -> Result<Trajectory, ProfileError> {
    let r = profile.radius;
    rolling_envelope(r, options, |theta| profile.radial_deviation(r * theta))
}

/// The contact-patch filter: `curve` averaged over a circular contact patch of radius
/// `half_length` (m; the semi-axis `a` along the rolling direction), the roughness assumed
/// fully correlated across the patch's width:
///
/// ```text
///     y_f(s) = int w(u) y(s - u) du,   w(u) = 2 sqrt(a^2 - u^2) / (pi a^2)   on |u| <= a,
/// ```
///
/// whose wavenumber response is `H(k) = 2 J1(k a) / (k a)` (docs/wheel_trajectory.md).
/// Evaluated with `u = a sin(phi)`, `w du = (2/pi) cos^2(phi) dphi`, by the midpoint rule
/// on `points` (`2..=MAX_FILTER_POINTS`) angles, weights normalised to sum to 1 (a constant
/// passes unchanged); slopes filtered the same way. The result has the nodes of `curve` and
/// no corners (averaging over a continuous weight makes a corner C1). `half_length` must be
/// finite, > 0 and below a quarter of the period.
pub fn contact_patch_filter(
    curve: &PeriodicCurve,
    half_length: f64,
    points: usize,
) -> Result<PeriodicCurve, ProfileError> {
    let period = curve.period();
    if !(half_length.is_finite() && half_length > 0.0 && half_length < 0.25 * period) {
        return Err(ProfileError::InvalidParameter {
            name: ProfileParam::ContactHalfLength,
            value: half_length,
            message: format!(
                "must be finite, > 0 and < {} m (a quarter turn)",
                0.25 * period
            ),
        });
    }
    if !(2..=MAX_FILTER_POINTS).contains(&points) {
        return Err(ProfileError::InvalidParameter {
            name: ProfileParam::FilterPoints,
            value: points as f64,
            message: format!("must be in [2, {MAX_FILTER_POINTS}]"),
        });
    }
    let dphi = PI / points as f64;
    let mut quadrature: Vec<(f64, f64)> = (0..points)
        .map(|k| {
            let phi = -0.5 * PI + (k as f64 + 0.5) * dphi;
            (half_length * phi.sin(), phi.cos().powi(2))
        })
        .collect();
    let total: f64 = quadrature.iter().map(|q| q.1).sum();
    for q in &mut quadrature {
        q.1 /= total;
    }
    PeriodicCurve::from_fn(period, curve.node_count(), |s| {
        let (mut value, mut slope) = (0.0, 0.0);
        for &(u, w) in &quadrature {
            let (y, dy) = curve.evaluate(s - u);
            value += w * y;
            slope += w * dy;
        }
        (value, slope)
    })
}
