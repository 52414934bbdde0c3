//! A minimal wheel per rail (mass, static load, Hertz spring, irregularity) rolling over a
//! [`TrackModel`], stepped with a fixed step: the runner of the track's checks and benches
//! (docs/track.md, section 5).
//!
//! **Scheme.** Per step `h`: the track is advanced exactly to the step's end
//! ([`TrackModel::prepare_step`]: the rail under each wheel is `w = w_0 - G N` in the loads
//! `N` at the end); each wheel mass by the trapezoidal rule (Newmark's average acceleration,
//! unconditionally stable, second order, no numerical damping),
//! `z = z_n + h v_n + h^2/4 (a_n + a)`, `a = (N - P)/m`, so `z = z* + h^2/(4m) (N - P)`;
//! and the Hertz law `N_i = K_H max(0, w_i - z_i - eps_i)^(3/2)` is solved for the two
//! loads at the step's end (an implicit, monotone 2 x 2 problem: nonlinear Gauss-Seidel,
//! each scalar equation by Newton from the side where it converges monotonically). Nothing
//! is allocated per step.

use std::sync::Arc;

use super::{TrackError, TrackModel};
use crate::model::hertz::{hertz_contact, ContactGeometry};
use crate::model::params::Parameters;
use crate::model::profile::WheelProfile;

/// The radial irregularity under a wheel, m (positive = the wheel's radius or the rail top
/// is lower there: the penetration is reduced by it), as a function of the distance rolled.
#[derive(Clone, Default)]
pub enum Irregularity {
    /// A perfectly round wheel on a perfectly straight rail.
    #[default]
    None,
    /// A wheel's tread (flat, polygon, measured profile): periodic in the circumference.
    Wheel(WheelProfile),
    /// Any function of the distance rolled (e.g. a rail dip at a fixed place), m -> m.
    Function(Arc<dyn Fn(f64) -> f64 + Send + Sync>),
}

impl std::fmt::Debug for Irregularity {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Self::None => write!(f, "None"),
            Self::Wheel(p) => write!(f, "Wheel({p:?})"),
            Self::Function(_) => write!(f, "Function(..)"),
        }
    }
}

impl Irregularity {
    /// A dipped joint on the rail: from `start` (m rolled) the rail top descends at
    /// `total_angle / 2` (rad) for `ramp` m and rises back at the same angle over the next
    /// `ramp` m, so that the wheel's path turns by `total_angle` at the bottom (Jenkins'
    /// `2 alpha`).
    pub fn dip(start: f64, ramp: f64, total_angle: f64) -> Self {
        let half = 0.5 * total_angle;
        let (bottom, end) = (start + ramp, start + 2.0 * ramp);
        Self::Function(Arc::new(move |x: f64| {
            if x <= start || x >= end {
                0.0
            } else if x < bottom {
                half * (x - start)
            } else {
                half * (end - x)
            }
        }))
    }

    /// The irregularity after rolling `s` m, m.
    #[inline]
    pub fn at(&self, s: f64) -> f64 {
        match self {
            Self::None => 0.0,
            Self::Wheel(p) => p.radial_deviation(s),
            Self::Function(f) => f(s),
        }
    }
}

/// One wheel: half a wheelset on its rail.
#[derive(Debug, Clone)]
pub struct MinimalWheel {
    /// Mass moving with the wheel (unsprung), kg. Default 600 kg: half the model's 1200 kg
    /// wheelset (docs/parameters.md).
    pub mass: f64,
    /// Constant downward force on the wheel (its weight and the share of the coach), N.
    /// Default `(M_c / 8 + m_w / 2) g = 64 724 N` for the model's coach and wheelset on
    /// straight track.
    pub static_load: f64,
    /// Hertz constant K_H, N/m^1.5. Default the model's default wheel (r = 0.43 m on a
    /// 0.30 m crown, E = 210 GPa, nu = 0.324: 9.40e10; docs/model.md, section 2.1).
    pub hertz_constant: f64,
    /// The irregularity under the wheel. Default none.
    pub irregularity: Irregularity,
}

/// K_H of the model's default wheel (docs/model.md, section 2.1), N/m^1.5.
pub fn default_hertz_constant() -> f64 {
    let p = Parameters::default();
    hertz_contact(
        &ContactGeometry {
            wheel_rolling_radius: p.left.rolling_radius,
            wheel_transverse_radius: p.left.transverse_radius,
            rail_rolling_radius: f64::INFINITY,
            rail_crown_radius: p.left.rail_crown_radius,
        },
        p.young_modulus,
        p.poisson_ratio(),
    )
    .map(|h| h.k_h)
    .unwrap_or(f64::NAN)
}

impl Default for MinimalWheel {
    fn default() -> Self {
        let p = Parameters::default();
        let mass = 0.5 * p.wheelset_mass;
        Self {
            mass,
            static_load: (p.coach_mass / 8.0 + mass) * p.gravity,
            hertz_constant: default_hertz_constant(),
            irregularity: Irregularity::None,
        }
    }
}

impl MinimalWheel {
    fn validate(&self, side: &str) -> Result<(), TrackError> {
        let bad = |what: &str, value: f64| {
            Err(TrackError::Step(format!(
                "{side} wheel: {what} = {value} must be finite and > 0"
            )))
        };
        if !(self.mass.is_finite() && self.mass > 0.0) {
            return bad("mass", self.mass);
        }
        if !(self.static_load.is_finite() && self.static_load > 0.0) {
            return bad("static_load", self.static_load);
        }
        if !(self.hertz_constant.is_finite() && self.hertz_constant > 0.0) {
            return bad("hertz_constant", self.hertz_constant);
        }
        Ok(())
    }
}

/// Largest number of sweeps of the contact solve (it converges in a few).
const CONTACT_SWEEPS: usize = 200;

/// Solves `delta + a K delta^(3/2) = r` for `delta` in `(0, r]` (r > 0), as `s = sqrt(delta)`
/// the root of `f(s) = s^2 + a K s^3 - r`, by Newton from `guess` (a previous `s`) if it
/// is positive, else from `sqrt(r)`: `f` is convex and increasing in `s > 0`, so a step
/// from the left of the root lands on its right, and from there Newton decreases
/// monotonically to it (in `s` an iteration needs no square root). Returns `(delta, s)`.
fn hertz_root(k: f64, a: f64, r: f64, guess: f64) -> (f64, f64) {
    let ak = a * k;
    let f = |s: f64| s * s * (1.0 + ak * s) - r;
    let mut s = if guess > 0.0 && guess.is_finite() {
        guess
    } else {
        r.sqrt()
    };
    for _ in 0..100 {
        let value = f(s);
        let slope = s * (2.0 + 3.0 * ak * s);
        let next = s - value / slope;
        if next.is_nan() || next <= 0.0 {
            // Cannot happen from the right of the root; stay positive regardless.
            s *= 0.5;
            continue;
        }
        // The change of delta = s^2 is (s - next)(s + next).
        let done = (s - next).abs() * (s + next) <= 1e-15 * r + 1e-14 * next * next;
        s = next;
        if done {
            break;
        }
    }
    (s * s, s)
}

/// The loads `N_i = K_i max(0, d_i - sum_j A_ij N_j)^(3/2)` (module documentation).
pub(crate) fn solve_contact(
    k: [f64; 2],
    d: [f64; 2],
    a: [[f64; 2]; 2],
    guess: [f64; 2],
) -> Result<([f64; 2], [f64; 2]), TrackError> {
    let mut n = guess.map(|g| if g > 0.0 { g } else { 0.0 });
    let mut delta = [0.0; 2];
    // The square roots of the penetrations, Newton's starting points.
    let mut root = [0.0; 2];
    for i in 0..2 {
        root[i] = (n[i] / k[i]).cbrt();
    }
    for _ in 0..CONTACT_SWEEPS {
        let mut change: f64 = 0.0;
        for i in 0..2 {
            let j = 1 - i;
            let r = d[i] - a[i][j] * n[j];
            let (di, si, ni) = if r > 0.0 {
                let (di, si) = hertz_root(k[i], a[i][i], r, root[i]);
                (di, si, k[i] * di * si)
            } else {
                (r, 0.0, 0.0)
            };
            change = change.max((ni - n[i]).abs());
            n[i] = ni;
            delta[i] = di;
            root[i] = si;
        }
        let scale = n[0].abs() + n[1].abs() + 1.0;
        if change <= 1e-12 * scale {
            return Ok((n, delta));
        }
    }
    Err(TrackError::Contact(format!(
        "loads did not converge in {CONTACT_SWEEPS} sweeps (d = {d:?}, A = {a:?}, N = {n:?})"
    )))
}

/// Two minimal wheels (left and right rail) rolling at constant speed over a track,
/// stepped with a fixed step (module documentation). Starts in static equilibrium.
#[derive(Debug, Clone)]
pub struct WheelsOnTrack<T: TrackModel> {
    pub track: T,
    wheels: [MinimalWheel; 2],
    speed: f64,
    h: f64,
    time: f64,
    distance: f64,
    z: [f64; 2],
    v: [f64; 2],
    a: [f64; 2],
    loads: [f64; 2],
    penetration: [f64; 2],
    /// `int N v dw/dx dt` summed over both wheels, J (the work of the rolling on the
    /// track's slope: docs/track.md, section 4.5).
    rolling_work: f64,
    slope_power: f64,
    /// Whether `rolling_work` is kept (one more pass over the track's modes per step).
    account_work: bool,
}

impl<T: TrackModel> WheelsOnTrack<T> {
    /// Puts the wheels in static equilibrium on `track` at distance 0, to roll at `speed`
    /// (m/s, >= 0) with step `h` (s).
    pub fn new(
        mut track: T,
        wheels: [MinimalWheel; 2],
        speed: f64,
        h: f64,
    ) -> Result<Self, TrackError> {
        wheels[0].validate("left")?;
        wheels[1].validate("right")?;
        if !(speed.is_finite() && speed >= 0.0) {
            return Err(TrackError::Step(format!(
                "speed = {speed} m/s must be finite and >= 0"
            )));
        }
        if !(h.is_finite() && h > 0.0) {
            return Err(TrackError::Step(format!(
                "step h = {h} s must be finite and > 0"
            )));
        }
        let loads = [wheels[0].static_load, wheels[1].static_load];
        let rails = track.set_static(0.0, loads)?;
        let mut z = [0.0; 2];
        let mut penetration = [0.0; 2];
        for i in 0..2 {
            penetration[i] = (loads[i] / wheels[i].hertz_constant).powf(2.0 / 3.0);
            z[i] = rails[i] - penetration[i] - wheels[i].irregularity.at(0.0);
        }
        Ok(Self {
            track,
            wheels,
            speed,
            h,
            time: 0.0,
            distance: 0.0,
            z,
            v: [0.0; 2],
            a: [0.0; 2],
            loads,
            penetration,
            rolling_work: 0.0,
            slope_power: 0.0,
            account_work: false,
        })
    }

    /// Keeps [`Self::rolling_work`] from now on (for energy balances; costs one more pass
    /// over the track's modes per step).
    pub fn with_work_accounting(mut self) -> Self {
        self.account_work = true;
        self.slope_power = self.current_slope_power();
        self
    }

    fn current_slope_power(&self) -> f64 {
        let slope = self.track.rail_slope_under_wheels();
        self.speed * (self.loads[0] * slope[0] + self.loads[1] * slope[1])
    }

    /// One step; returns the contact loads at its end, N.
    pub fn step(&mut self) -> Result<[f64; 2], TrackError> {
        let h = self.h;
        let next = self.distance + self.speed * h;
        let prediction = self.track.prepare_step(h, next)?;
        let mut k = [0.0; 2];
        let mut d = [0.0; 2];
        let mut a = prediction.compliance;
        let mut z_star = [0.0; 2];
        for i in 0..2 {
            let w = &self.wheels[i];
            let beta = h * h / (4.0 * w.mass);
            z_star[i] = self.z[i] + h * self.v[i] + 0.25 * h * h * self.a[i];
            k[i] = w.hertz_constant;
            d[i] =
                prediction.unloaded[i] - z_star[i] + beta * w.static_load - w.irregularity.at(next);
            a[i][i] += beta;
        }
        let (loads, delta) = solve_contact(k, d, a, self.loads)?;
        self.track.finish_step(loads)?;
        for i in 0..2 {
            let w = &self.wheels[i];
            let acc = (loads[i] - w.static_load) / w.mass;
            self.z[i] = z_star[i] + 0.25 * h * h * acc;
            self.v[i] += 0.5 * h * (self.a[i] + acc);
            self.a[i] = acc;
        }
        self.loads = loads;
        self.penetration = delta;
        self.time += h;
        self.distance = next;
        if self.account_work {
            let power = self.current_slope_power();
            self.rolling_work += 0.5 * h * (self.slope_power + power);
            self.slope_power = power;
        }
        Ok(loads)
    }

    /// Time since the start, s.
    pub fn time(&self) -> f64 {
        self.time
    }

    /// Distance rolled, m.
    pub fn distance(&self) -> f64 {
        self.distance
    }

    /// The step, s.
    pub fn step_size(&self) -> f64 {
        self.h
    }

    /// Contact loads at the last step's end, N.
    pub fn loads(&self) -> [f64; 2] {
        self.loads
    }

    /// Penetrations `w - z - eps` (negative: the wheel has lifted), m.
    pub fn penetrations(&self) -> [f64; 2] {
        self.penetration
    }

    /// Wheel displacements (upward), m, and velocities, m/s.
    pub fn wheel_displacements(&self) -> [f64; 2] {
        self.z
    }

    pub fn wheel_velocities(&self) -> [f64; 2] {
        self.v
    }

    /// The wheels.
    pub fn wheels(&self) -> &[MinimalWheel; 2] {
        &self.wheels
    }

    /// Changes the static load of wheel `i` from the next step on (e.g. a slowly varying
    /// load), N.
    pub fn set_static_load(&mut self, i: usize, load: f64) {
        self.wheels[i].static_load = load;
    }

    /// Total mechanical energy, J: the track's, the wheels' kinetic energy, the Hertz
    /// springs' `(2/5) K_H delta^(5/2)` and the static loads' potential `P z`.
    pub fn energy(&self) -> f64 {
        let mut e = self.track.energy();
        for i in 0..2 {
            let w = &self.wheels[i];
            e += 0.5 * w.mass * self.v[i] * self.v[i] + w.static_load * self.z[i];
            let d = self.penetration[i];
            if d > 0.0 {
                e += 0.4 * w.hertz_constant * d * d * d.sqrt();
            }
        }
        e
    }

    /// `int sum N v dw/dx dt`, J: the work the constant speed does on the rail's slope
    /// (kept after [`Self::with_work_accounting`], else 0).
    pub fn rolling_work(&self) -> f64 {
        self.rolling_work
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn hertz_root_solves_the_scalar_contact() {
        for (k, a, r) in [
            (9.4e10, 1e-9, 8e-5),
            (9.4e10, 1e-12, 1e-4),
            (1e11, 1e-6, 1e-3),
        ] {
            for guess in [0.0, 0.5 * r, r, 2.0 * r].map(f64::sqrt) {
                let (d, s) = hertz_root(k, a, r, guess);
                assert_eq!(s * s, d);
                let residual = d + a * k * d * d.sqrt() - r;
                assert!(residual.abs() <= 1e-13 * r, "{k} {a} {r}: {residual:e}");
                assert!(d > 0.0 && d <= r);
            }
        }
    }

    #[test]
    fn contact_solve_is_consistent_and_handles_lift_off() {
        let k = [9.4e10, 9.4e10];
        let a = [[3e-9, 4e-10], [4e-10, 3e-9]];
        let (n, delta) = solve_contact(k, [3e-4, 2e-4], a, [0.0; 2]).unwrap();
        for i in 0..2 {
            let j = 1 - i;
            let expect = 3e-4 - 1e-4 * i as f64 - a[i][i] * n[i] - a[i][j] * n[j];
            assert!((delta[i] - expect).abs() < 1e-16, "{delta:?}");
            assert!((n[i] - k[i] * delta[i].powf(1.5)).abs() < 1e-6 * n[i]);
        }
        // The right wheel lifts: its load is 0 and its penetration negative.
        let (n, delta) = solve_contact(k, [3e-4, -1e-4], a, [6e4, 6e4]).unwrap();
        assert_eq!(n[1], 0.0);
        assert!(delta[1] < 0.0);
        assert!(n[0] > 0.0);
    }

    #[test]
    fn default_wheel() {
        let w = MinimalWheel::default();
        assert!(
            (w.hertz_constant - 9.4002e10).abs() < 1e7,
            "{}",
            w.hertz_constant
        );
        assert!((w.static_load - 64_723.9).abs() < 1.0, "{}", w.static_load);
        assert_eq!(w.mass, 600.0);
    }
}
