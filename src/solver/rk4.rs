//! Classical fixed-step fourth-order Runge-Kutta (the seed's integrator).
//!
//! One step of size `h` from `(t, x)` (Hairer, Norsett & Wanner, *Solving ODEs I*, 2nd ed.,
//! table II.1.1, "the" Runge-Kutta method):
//!
//! ```text
//! k1 = f(t,       x)
//! k2 = f(t + h/2, x + h/2 k1)
//! k3 = f(t + h/2, x + h/2 k2)
//! k4 = f(t + h,   x + h   k3)
//! x(t + h) = x + h/6 (k1 + 2 k2 + 2 k3 + k4)        local error O(h^5), global O(h^4)
//! ```
//!
//! [`Rk4::advance`] splits `[t, t_end]` into `n` equal steps, `n = ceil((t_end - t)/step)`,
//! so the nominal step is an upper bound and the last step lands on `t_end` exactly.

use nalgebra::{Complex, SVector};

use super::{all_finite, check_interval, OdeSystem, SolverError};

/// When `(t_end - t) / step` lies within this of an integer, that integer is the step count
/// (so that `advance` by one nominal step, with `t_end - t` off by rounding, takes one step
/// and not two).
const STEP_COUNT_SNAP: f64 = 1e-9;

/// Largest number of steps one `advance` call will take: `2^53`, beyond which `i * h` can no
/// longer index the steps exactly.
const MAX_STEPS: f64 = 9_007_199_254_740_992.0;

/// One classical RK4 step of size `h` from `(t, x)`: four right-hand-side evaluations.
/// Returns the state at `t + h`. (For benches and tests; [`Rk4::advance`] uses the same
/// formula and counts evaluations.)
pub fn rk4_step<S: OdeSystem<N>, const N: usize>(
    system: &S,
    t: f64,
    x: &SVector<f64, N>,
    h: f64,
) -> SVector<f64, N> {
    step_to(system, t, x, h, t + h)
}

/// One RK4 step from `t` to `t_next` where `h = t_next - t` as the caller computed it.
/// `t_next` is passed separately so that the last stage is evaluated at `t_next` itself,
/// never at a rounded `t + h` that could lie past it.
#[inline]
fn step_to<S: OdeSystem<N>, const N: usize>(
    system: &S,
    t: f64,
    x: &SVector<f64, N>,
    h: f64,
    t_next: f64,
) -> SVector<f64, N> {
    let half = 0.5 * h;
    // Midpoint time, clamped so that rounding can never put it past the step's end.
    let t_mid = (t + half).min(t_next);
    let k1 = system.rhs(t, x);
    let k2 = system.rhs(t_mid, &(x + k1 * half));
    let k3 = system.rhs(t_mid, &(x + k2 * half));
    let k4 = system.rhs(t_next, &(x + k3 * h));
    // x(t + h) = x + h/6 (k1 + 2 k2 + 2 k3 + k4)
    x + (k1 + (k2 + k3) * 2.0 + k4) * (h / 6.0)
}

/// The end of step `i` of `n` equal steps of `h` from `t0` to `t_end`: `t0 + (i+1) h` by
/// multiplication (no accumulated rounding), never past `t_end`, and `t_end` itself for the
/// last step.
#[inline]
pub(crate) fn step_end(t0: f64, h: f64, i: u64, n: u64, t_end: f64) -> f64 {
    if i + 1 == n {
        t_end
    } else {
        (t0 + (i + 1) as f64 * h).min(t_end)
    }
}

/// Fixed-step classical Runge-Kutta integrator.
///
/// `Clone + Debug + PartialEq`, and its fields are plain numbers, so that a simulation state
/// including the integrator can be saved and restored (FMU state snapshots).
#[derive(Debug, Clone, PartialEq)]
pub struct Rk4 {
    /// Nominal (largest) step, s. No default: the caller chooses (the seed does not state its
    /// step; the lead's simulation layer sets it).
    step: f64,
    /// Right-hand-side evaluations since construction (4 per step).
    rhs_evaluations: u64,
}

impl Rk4 {
    /// A new integrator with nominal step `step` (s), which must be finite and > 0.
    pub fn new(step: f64) -> Result<Self, SolverError> {
        check_step(step)?;
        Ok(Self {
            step,
            rhs_evaluations: 0,
        })
    }

    /// Nominal (largest) step, s.
    pub fn step_size(&self) -> f64 {
        self.step
    }

    /// Changes the nominal step (s, finite and > 0). On error the old step is kept.
    pub fn set_step_size(&mut self, step: f64) -> Result<(), SolverError> {
        check_step(step)?;
        self.step = step;
        Ok(())
    }

    /// Right-hand-side evaluations since construction (4 per step taken).
    pub fn rhs_evaluations(&self) -> u64 {
        self.rhs_evaluations
    }

    /// Number of steps `advance` takes over an interval of length `span` > 0:
    /// `n = ceil(span / step)`, or `round(span / step)` if that ratio is within 1e-9 of an
    /// integer; at least 1.
    pub fn steps_for(&self, span: f64) -> Result<u64, SolverError> {
        let ratio = span / self.step;
        let nearest = ratio.round();
        let n = if (ratio - nearest).abs() <= STEP_COUNT_SNAP * nearest.max(1.0) {
            nearest
        } else {
            ratio.ceil()
        }
        .max(1.0);
        if n.is_nan() || n > MAX_STEPS {
            return Err(SolverError::TooManySteps {
                max_steps: MAX_STEPS as u64,
                target: span,
            });
        }
        Ok(n as u64)
    }

    /// One step from `(t, x)` to `t_next` (`h = t_next - t`), counted: the building block
    /// of a caller that places the steps itself (the simulation layer's located events).
    #[inline]
    pub fn step<S: OdeSystem<N>, const N: usize>(
        &mut self,
        system: &S,
        t: f64,
        x: &SVector<f64, N>,
        t_next: f64,
    ) -> SVector<f64, N> {
        self.rhs_evaluations += 4;
        step_to(system, t, x, t_next - t, t_next)
    }

    /// Advances `(t, x)` exactly to `t_end`.
    ///
    /// The interval is split into `n` equal steps ([`Rk4::steps_for`]), `h = (t_end - t)/n`;
    /// the internal times are `t0 + i h`, computed by multiplication (no accumulated
    /// rounding), and the last one is `t_end` itself, so on success `*t == t_end` bitwise.
    /// The right-hand side is never evaluated at a time after `t_end`.
    ///
    /// * `t_end == *t`: no-op.
    /// * `t_end < *t`: [`SolverError::TargetInPast`], nothing changed.
    /// * `t` or `t_end` NaN or infinite: [`SolverError::NonFiniteTime`].
    /// * non-finite initial state: [`SolverError::NonFiniteInitialState`].
    /// * a step produces a non-finite state: `(t, x)` are left at the last finite point
    ///   and [`SolverError::NonFiniteState`] gives that time.
    pub fn advance<S: OdeSystem<N>, const N: usize>(
        &mut self,
        system: &S,
        t: &mut f64,
        x: &mut SVector<f64, N>,
        t_end: f64,
    ) -> Result<(), SolverError> {
        if !check_interval(*t, t_end)? {
            return Ok(());
        }
        if !all_finite(x) {
            return Err(SolverError::NonFiniteInitialState { time: *t });
        }
        let t0 = *t;
        let span = t_end - t0;
        let n = self.steps_for(span)?;
        let h = span / n as f64;
        for i in 0..n {
            let t_i = *t;
            let t_next = step_end(t0, h, i, n, t_end);
            let x_next = step_to(system, t_i, x, t_next - t_i, t_next);
            self.rhs_evaluations += 4;
            if !all_finite(&x_next) {
                return Err(SolverError::NonFiniteState {
                    last_good_time: t_i,
                });
            }
            *x = x_next;
            *t = t_next;
        }
        Ok(())
    }
}

impl Rk4 {
    /// Length of [`Rk4::to_words`].
    pub const STATE_WORDS: usize = 2;

    /// The integrator's whole state as plain 64-bit words (f64 as IEEE bits), for FMU state
    /// serialization: `[step bits, rhs_evaluations]`. [`Rk4::from_words`] restores it
    /// exactly.
    pub fn to_words(&self) -> [u64; Self::STATE_WORDS] {
        [self.step.to_bits(), self.rhs_evaluations]
    }

    /// Restores an integrator saved with [`Rk4::to_words`]; validates the step.
    pub fn from_words(words: &[u64]) -> Result<Self, SolverError> {
        let &[step, rhs_evaluations] = words else {
            return Err(SolverError::InvalidSetting(format!(
                "RK4 state needs {} words, got {}",
                Self::STATE_WORDS,
                words.len()
            )));
        };
        let mut rk = Self::new(f64::from_bits(step))?;
        rk.rhs_evaluations = rhs_evaluations;
        Ok(rk)
    }
}

/// Stability limit of classical RK4 on the negative real axis: `|R(z)| <= 1` for real
/// `z` in `[-RK4_REAL_STABILITY_LIMIT, 0]`. `R(z) = 1` there gives
/// `z (1 + z/2 + z^2/6 + z^3/24) = 0`, and the limit is minus the real root of
/// `z^3 + 4 z^2 + 12 z + 24 = 0` (HNW I, section IV.2, fig. 2.1: "-2.78").
pub const RK4_REAL_STABILITY_LIMIT: f64 = 2.785_293_563_405_282;

/// RK4's stability function `R(z) = 1 + z + z^2/2 + z^3/6 + z^4/24` (HNW II, eq. IV.2.3):
/// one step of size `h` multiplies a mode `y' = lambda y` by `R(h lambda)`. The step is
/// stable for that mode when `|R(h lambda)| <= 1`.
pub fn rk4_amplification(z: Complex<f64>) -> Complex<f64> {
    // Horner: 1 + z (1 + z/2 (1 + z/3 (1 + z/4)))
    let one = Complex::new(1.0, 0.0);
    one + z * (one + z * 0.5 * (one + z / 3.0 * (one + z * 0.25)))
}

/// `|R(z)|^2 <= 1` with a rounding allowance (on the imaginary axis `|R(iy)|^2 = 1 - y^6/72
/// + y^8/576` differs from 1 by less than an ulp for small `y`).
fn inside(z: Complex<f64>) -> bool {
    rk4_amplification(z).norm_sqr() <= 1.0 + 1e-12
}

/// Distance from the origin to the boundary of RK4's stability region along the ray of
/// `direction` (any complex number with `Re <= 0`; its length does not matter): the
/// largest `rho` with `|R(s u)| <= 1` for every `s` in `[0, rho]`, `u = direction /
/// |direction|`. 2.7853 on the negative real axis, `2 sqrt(2)` on the imaginary axis;
/// 0 for a direction with `Re > 1e-12 |direction|` or zero. Found by a scan in steps of 1e-2 (the region
/// lies inside `|z| < 3.1`; its boundary is smooth, with no spike thinner than that) and
/// bisection to ~1e-15.
pub fn rk4_stability_radius(direction: Complex<f64>) -> f64 {
    let norm = direction.norm();
    // Re > 0 beyond rounding (a ray at exactly 90 degrees from `from_polar` has Re ~ 6e-17).
    if !(norm.is_finite() && norm > 0.0) || direction.re > 1e-12 * norm {
        return 0.0;
    }
    let u = Complex::new(direction.re.min(0.0), direction.im) / norm;
    let ds = 1e-2;
    let mut lo = 0.0;
    let mut k = 1;
    loop {
        let s = k as f64 * ds;
        if !inside(u * s) {
            break;
        }
        lo = s;
        k += 1;
        if s > 4.0 {
            return lo; // not reached for Re(u) <= 0; a guard against an endless loop
        }
    }
    let mut hi = lo + ds;
    for _ in 0..60 {
        let mid = 0.5 * (lo + hi);
        if inside(u * mid) {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    lo
}

/// Largest RK4 step, s, that is stable for every mode `lambda` (1/s) of a linear(ised)
/// system: `min over lambda of rk4_stability_radius(lambda) / |lambda|`. Modes with
/// `Re lambda > 0` (the exact solution grows: no step can make them decay) count as
/// neutral oscillations at their frequency `Im lambda` (limit `2 sqrt(2) / |Im lambda|`);
/// growing real modes are skipped. Eigenvalues with `Im < 0` are skipped too (for a real
/// system each has its conjugate, same limit). `f64::INFINITY` when no mode limits the step.
/// Returns the step and the limiting eigenvalue.
pub fn rk4_max_stable_step<I>(eigenvalues: I) -> (f64, Option<Complex<f64>>)
where
    I: IntoIterator<Item = Complex<f64>>,
{
    let mut best = (f64::INFINITY, None);
    for lambda in eigenvalues {
        if lambda.im < 0.0 {
            continue; // a real system's eigenvalues come in conjugate pairs: same limit
        }
        let direction = Complex::new(lambda.re.min(0.0), lambda.im);
        let magnitude = direction.norm();
        if !(magnitude.is_finite() && magnitude > 0.0) {
            continue;
        }
        let h = rk4_stability_radius(direction) / magnitude;
        if h < best.0 {
            best = (h, Some(lambda));
        }
    }
    best
}

fn check_step(step: f64) -> Result<(), SolverError> {
    if step.is_finite() && step > 0.0 {
        Ok(())
    } else {
        Err(SolverError::InvalidSetting(format!(
            "RK4 step must be finite and > 0 s, got {step}"
        )))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::Vector1;

    struct Decay;
    impl OdeSystem<1> for Decay {
        fn rhs(&self, _t: f64, x: &SVector<f64, 1>) -> SVector<f64, 1> {
            -x
        }
    }

    #[test]
    fn rejects_bad_steps() {
        for bad in [0.0, -1e-3, f64::NAN, f64::INFINITY] {
            assert!(matches!(Rk4::new(bad), Err(SolverError::InvalidSetting(_))));
        }
        let mut rk = Rk4::new(1e-3).unwrap();
        assert!(rk.set_step_size(f64::NAN).is_err());
        assert_eq!(rk.step_size(), 1e-3);
    }

    #[test]
    fn step_count_rounding() {
        let rk = Rk4::new(1e-5).unwrap();
        // 0.1 / 1e-5 = 10000.000000000002 in floating point: snapped to 10000, not 10001.
        assert_eq!(rk.steps_for(0.1).unwrap(), 10_000);
        assert_eq!(rk.steps_for(0.100_01).unwrap(), 10_001);
        assert_eq!(rk.steps_for(1e-9).unwrap(), 1);
    }

    #[test]
    fn words_round_trip() {
        let mut rk = Rk4::new(1.0 / 3.0).unwrap();
        let (mut t, mut x) = (0.0, Vector1::new(1.0));
        rk.advance(&Decay, &mut t, &mut x, 1.0).unwrap();
        assert_eq!(Rk4::from_words(&rk.to_words()).unwrap(), rk);
        assert!(Rk4::from_words(&[0, 0]).is_err());
        assert!(Rk4::from_words(&[1]).is_err());
    }

    #[test]
    fn real_axis_limit_is_the_root_of_the_cubic() {
        // z^3 + 4 z^2 + 12 z + 24 = 0 at z = -limit, to rounding.
        let z = -RK4_REAL_STABILITY_LIMIT;
        let cubic = z * z * z + 4.0 * z * z + 12.0 * z + 24.0;
        assert!(cubic.abs() < 1e-13, "{cubic}");
        let r = rk4_amplification(Complex::new(z, 0.0));
        assert!((r.re - 1.0).abs() < 1e-14 && r.im == 0.0, "{r}");
        let radius = rk4_stability_radius(Complex::new(-1.0, 0.0));
        assert!(
            (radius - RK4_REAL_STABILITY_LIMIT).abs() < 1e-12,
            "{radius}"
        );
        // Imaginary axis: |R(iy)| = 1 at y = 2 sqrt(2) (|R(iy)|^2 = 1 - y^6/72 + y^8/576).
        let radius = rk4_stability_radius(Complex::new(0.0, 1.0));
        assert!((radius - 8f64.sqrt()).abs() < 1e-6, "{radius}");
        assert_eq!(rk4_stability_radius(Complex::new(1e-3, 1.0)), 0.0);
    }

    #[test]
    fn one_step_matches_taylor() {
        // For y' = -y the RK4 step multiplies by 1 - h + h^2/2 - h^3/6 + h^4/24 exactly.
        let h = 0.1;
        let y = rk4_step(&Decay, 0.0, &Vector1::new(1.0), h)[0];
        let p = 1.0 - h + h * h / 2.0 - h.powi(3) / 6.0 + h.powi(4) / 24.0;
        assert!((y - p).abs() <= 4.0 * f64::EPSILON, "{y} vs {p}");
    }
}
