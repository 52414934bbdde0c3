//! Adaptive Dormand-Prince 5(4) with error control.
//!
//! The explicit embedded pair of Dormand & Prince (1980), coefficients and controller as in
//! Hairer, Norsett & Wanner, *Solving Ordinary Differential Equations I*, 2nd ed. (HNW),
//! table II.5.2 (tableau), section II.4 (error norm, step-size control, initial step) and
//! their code `DOPRI5` (FSAL, PI control with beta = 0.04, "within 1 % of the end" rule).
//!
//! Seven stages; the seventh is `f(t + h, x_new)`, the first stage of the next step
//! ("first same as last", FSAL), so an accepted or rejected attempt costs 6 evaluations.
//! Each [`Dopri5::advance`] call evaluates `k1` afresh at its start (1 evaluation) because
//! the caller may have changed `(t, x)` or the system between calls (an FMU input changes
//! the right-hand side), and, when no step-size suggestion is available, spends one more
//! evaluation on the initial-step heuristic. Hence, over any sequence of calls that do work:
//! `rhs_evaluations = 6 (accepted + rejected) + calls + initial-step estimates`.
//! [`Dopri5::advance_from`] takes `k1` from a caller that knows nothing changed (the FSAL
//! stage it returned last time) and does not count it.

use nalgebra::SVector;

use super::{all_finite, check_interval, OdeSystem, SolverError};

// Butcher tableau (HNW table II.5.2).
const C2: f64 = 1.0 / 5.0;
const C3: f64 = 3.0 / 10.0;
const C4: f64 = 4.0 / 5.0;
const C5: f64 = 8.0 / 9.0;
const A21: f64 = 1.0 / 5.0;
const A31: f64 = 3.0 / 40.0;
const A32: f64 = 9.0 / 40.0;
const A41: f64 = 44.0 / 45.0;
const A42: f64 = -56.0 / 15.0;
const A43: f64 = 32.0 / 9.0;
const A51: f64 = 19372.0 / 6561.0;
const A52: f64 = -25360.0 / 2187.0;
const A53: f64 = 64448.0 / 6561.0;
const A54: f64 = -212.0 / 729.0;
const A61: f64 = 9017.0 / 3168.0;
const A62: f64 = -355.0 / 33.0;
const A63: f64 = 46732.0 / 5247.0;
const A64: f64 = 49.0 / 176.0;
const A65: f64 = -5103.0 / 18656.0;
// 5th-order weights b_i (= a_7i: FSAL).
const B1: f64 = 35.0 / 384.0;
const B3: f64 = 500.0 / 1113.0;
const B4: f64 = 125.0 / 192.0;
const B5: f64 = -2187.0 / 6784.0;
const B6: f64 = 11.0 / 84.0;
// e_i = b_i - b^_i (5th minus embedded 4th order weights), as in DOPRI5.
const E1: f64 = 71.0 / 57600.0;
const E3: f64 = -71.0 / 16695.0;
const E4: f64 = 71.0 / 1920.0;
const E5: f64 = -17253.0 / 339200.0;
const E6: f64 = 22.0 / 525.0;
const E7: f64 = -1.0 / 40.0;

/// Safety factor of the step-size controller (HNW II.4 eq. 4.13, DOPRI5 default 0.9).
const SAFETY: f64 = 0.9;
/// Smallest step-size change factor per step (DOPRI5 `FAC1` = 0.2).
const FACTOR_MIN: f64 = 0.2;
/// Largest step-size change factor per step (DOPRI5 `FAC2` = 10).
const FACTOR_MAX: f64 = 10.0;
/// PI-control exponent on the previous error (DOPRI5 `BETA` = 0.04; 0 = plain I control).
const BETA: f64 = 0.04;
/// Exponent on the current error: 1/5 - 0.75 beta (DOPRI5 `EXPO1`).
const EXPO1: f64 = 0.2 - BETA * 0.75;
/// Initial/floor value of the previous accepted error in the PI controller (DOPRI5).
const FACOLD_INIT: f64 = 1e-4;
/// Non-finite trial steps tolerated per `advance` call (each one retried with h * 0.2)
/// before `NonFiniteState` is reported.
const MAX_NONFINITE_RETRIES: u32 = 8;
/// Default cap on attempted steps per `advance` call.
const DEFAULT_MAX_STEPS: u64 = 1_000_000;

/// Result of one attempted Dormand-Prince step ([`dopri5_step`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Dopri5Step<const N: usize> {
    /// 5th-order solution at `t + h`.
    pub x_new: SVector<f64, N>,
    /// Local error estimate, 5th minus embedded 4th order solution.
    pub error: SVector<f64, N>,
    /// `f(t + h, x_new)`: the FSAL derivative, first stage of the next step.
    pub k_last: SVector<f64, N>,
}

/// One Dormand-Prince 5(4) step of size `h` from `(t, x)` with `k1 = f(t, x)` given:
/// six right-hand-side evaluations, no step-size control.
pub fn dopri5_step<S: OdeSystem<N>, const N: usize>(
    system: &S,
    t: f64,
    x: &SVector<f64, N>,
    k1: &SVector<f64, N>,
    h: f64,
) -> Dopri5Step<N> {
    step_to(system, t, x, k1, h, t + h)
}

/// One step from `t` to `t_new` (with `h = t_new - t` as the caller computed it). Stage
/// times are clamped to `t_new` so that rounding never evaluates the system past it.
#[inline]
fn step_to<S: OdeSystem<N>, const N: usize>(
    system: &S,
    t: f64,
    x: &SVector<f64, N>,
    k1: &SVector<f64, N>,
    h: f64,
    t_new: f64,
) -> Dopri5Step<N> {
    let at = |c: f64| (t + c * h).min(t_new);
    // k_i = f(t + c_i h, x + h sum_j a_ij k_j)   (HNW eq. II.1.8)
    let k2 = system.rhs(at(C2), &(x + k1 * (h * A21)));
    let k3 = system.rhs(at(C3), &(x + (k1 * A31 + k2 * A32) * h));
    let k4 = system.rhs(at(C4), &(x + (k1 * A41 + k2 * A42 + k3 * A43) * h));
    let k5 = system.rhs(
        at(C5),
        &(x + (k1 * A51 + k2 * A52 + k3 * A53 + k4 * A54) * h),
    );
    let k6 = system.rhs(
        t_new,
        &(x + (k1 * A61 + k2 * A62 + k3 * A63 + k4 * A64 + k5 * A65) * h),
    );
    // x_new = x + h sum_i b_i k_i   (b_2 = b_7 = 0)
    let x_new = x + (k1 * B1 + k3 * B3 + k4 * B4 + k5 * B5 + k6 * B6) * h;
    let k7 = system.rhs(t_new, &x_new);
    // err = h sum_i (b_i - b^_i) k_i
    let error = (k1 * E1 + k3 * E3 + k4 * E4 + k5 * E5 + k6 * E6 + k7 * E7) * h;
    Dopri5Step {
        x_new,
        error,
        k_last: k7,
    }
}

/// Adaptive Dormand-Prince 5(4) integrator with error control.
///
/// `Clone + Debug + PartialEq`, with plain-number fields, so it can be saved and restored
/// with the simulation state (FMU state snapshots): a restored copy continues bit-for-bit
/// like the original.
#[derive(Debug, Clone, PartialEq)]
pub struct Dopri5 {
    /// Relative tolerance (1). Set by [`Dopri5::new`]; must be finite, >= 0.
    relative_tolerance: f64,
    /// Absolute tolerance (state units). Set by [`Dopri5::new`]; must be finite, >= 0, and
    /// not both tolerances 0.
    absolute_tolerance: f64,
    /// Largest step, s. Default: no cap (`f64::INFINITY`).
    max_step: f64,
    /// Smallest step, s, below which [`SolverError::StepSizeTooSmall`] is returned.
    /// Default 0 (only the roundoff floor `|h| <= 10 eps |t|` of DOPRI5 applies).
    min_step: f64,
    /// Cap on attempted steps per `advance` call. Default 1 000 000.
    max_steps: u64,
    /// Step the next attempt starts with, s; `None`: use the initial-step heuristic.
    suggested_step: Option<f64>,
    /// Error norm of the last accepted step (PI controller memory; DOPRI5 `FACOLD`).
    previous_error: f64,
    /// `ln(previous_error)`, kept with it (the controller works with logarithms).
    previous_error_log: f64,
    rhs_evaluations: u64,
    accepted_steps: u64,
    rejected_steps: u64,
}

impl Dopri5 {
    /// A new integrator. `relative_tolerance` (1) and `absolute_tolerance` (state units)
    /// must be finite and >= 0, not both 0. The error of each step is measured in the
    /// scaled RMS norm `sqrt(1/N sum (err_i / sc_i)^2)`, `sc_i = atol + rtol max(|x_i|,
    /// |x_new_i|)` (HNW eq. II.4.10-11); a step is accepted when that norm is <= 1.
    pub fn new(relative_tolerance: f64, absolute_tolerance: f64) -> Result<Self, SolverError> {
        let ok = |v: f64| v.is_finite() && v >= 0.0;
        if !ok(relative_tolerance) || !ok(absolute_tolerance) {
            return Err(SolverError::InvalidSetting(format!(
                "DOPRI5 tolerances must be finite and >= 0, got rtol = {relative_tolerance}, \
                 atol = {absolute_tolerance}"
            )));
        }
        if relative_tolerance == 0.0 && absolute_tolerance == 0.0 {
            return Err(SolverError::InvalidSetting(
                "DOPRI5 tolerances must not both be 0".to_string(),
            ));
        }
        Ok(Self {
            relative_tolerance,
            absolute_tolerance,
            max_step: f64::INFINITY,
            min_step: 0.0,
            max_steps: DEFAULT_MAX_STEPS,
            suggested_step: None,
            previous_error: FACOLD_INIT,
            previous_error_log: FACOLD_INIT.ln(),
            rhs_evaluations: 0,
            accepted_steps: 0,
            rejected_steps: 0,
        })
    }

    /// Caps the step at `h_max` s (finite, > 0). Use it to keep the integrator from
    /// stepping over short excitations (a wheel flat passes in a few milliseconds).
    pub fn with_max_step(mut self, h_max: f64) -> Result<Self, SolverError> {
        if !(h_max.is_finite() && h_max > 0.0) {
            return Err(SolverError::InvalidSetting(format!(
                "DOPRI5 maximum step must be finite and > 0 s, got {h_max}"
            )));
        }
        self.max_step = h_max;
        Ok(self)
    }

    /// Sets the smallest allowed step, s (finite, >= 0; default 0).
    pub fn with_min_step(mut self, h_min: f64) -> Result<Self, SolverError> {
        if !(h_min.is_finite() && h_min >= 0.0) {
            return Err(SolverError::InvalidSetting(format!(
                "DOPRI5 minimum step must be finite and >= 0 s, got {h_min}"
            )));
        }
        self.min_step = h_min;
        Ok(self)
    }

    /// Sets the cap on attempted steps per `advance` call (>= 1; default 1 000 000).
    pub fn with_max_steps(mut self, max_steps: u64) -> Result<Self, SolverError> {
        if max_steps == 0 {
            return Err(SolverError::InvalidSetting(
                "DOPRI5 max_steps must be >= 1".to_string(),
            ));
        }
        self.max_steps = max_steps;
        Ok(self)
    }

    pub fn relative_tolerance(&self) -> f64 {
        self.relative_tolerance
    }
    pub fn absolute_tolerance(&self) -> f64 {
        self.absolute_tolerance
    }
    /// Step cap, s (`f64::INFINITY` when none).
    pub fn max_step(&self) -> f64 {
        self.max_step
    }
    /// Right-hand-side evaluations since construction.
    pub fn rhs_evaluations(&self) -> u64 {
        self.rhs_evaluations
    }
    /// Accepted steps since construction.
    pub fn accepted_steps(&self) -> u64 {
        self.accepted_steps
    }
    /// Rejected step attempts since construction (error too large, or non-finite trial).
    pub fn rejected_steps(&self) -> u64 {
        self.rejected_steps
    }

    /// Forgets the step-size history (suggested step and PI memory), e.g. after a jump in
    /// the state or the inputs; the next `advance` estimates its first step afresh.
    /// Counters are kept.
    pub fn reset(&mut self) {
        self.suggested_step = None;
        self.set_previous_error(FACOLD_INIT);
    }

    /// Sets the PI controller's memory and its logarithm.
    fn set_previous_error(&mut self, error: f64) {
        self.previous_error = error;
        self.previous_error_log = error.ln();
    }

    /// Step (s) the next `advance` tries first; `None` before the first step or after
    /// [`Dopri5::reset`].
    pub fn suggested_step(&self) -> Option<f64> {
        self.suggested_step
    }

    /// Sets the step the next `advance` tries first (for state restore). A non-finite or
    /// non-positive value means `None`.
    pub fn set_suggested_step(&mut self, h: Option<f64>) {
        self.suggested_step = h.filter(|h| h.is_finite() && *h > 0.0);
    }

    /// Length of [`Dopri5::to_words`].
    pub const STATE_WORDS: usize = 11;

    /// The integrator's whole state as plain 64-bit words (f64 as IEEE bits), for FMU state
    /// serialization: `[rtol, atol, max_step, min_step, max_steps, has_suggestion,
    /// suggested_step, previous_error, rhs_evaluations, accepted, rejected]`.
    /// [`Dopri5::from_words`] restores it exactly (a restored copy continues bit-for-bit).
    pub fn to_words(&self) -> [u64; Self::STATE_WORDS] {
        [
            self.relative_tolerance.to_bits(),
            self.absolute_tolerance.to_bits(),
            self.max_step.to_bits(),
            self.min_step.to_bits(),
            self.max_steps,
            u64::from(self.suggested_step.is_some()),
            self.suggested_step.unwrap_or(0.0).to_bits(),
            self.previous_error.to_bits(),
            self.rhs_evaluations,
            self.accepted_steps,
            self.rejected_steps,
        ]
    }

    /// Restores an integrator saved with [`Dopri5::to_words`], validating every setting.
    pub fn from_words(words: &[u64]) -> Result<Self, SolverError> {
        let &[rtol, atol, max_step, min_step, max_steps, has_h, h, previous_error, rhs, acc, rej] =
            words
        else {
            return Err(SolverError::InvalidSetting(format!(
                "DOPRI5 state needs {} words, got {}",
                Self::STATE_WORDS,
                words.len()
            )));
        };
        let f = f64::from_bits;
        let mut d = Self::new(f(rtol), f(atol))?
            .with_min_step(f(min_step))?
            .with_max_steps(max_steps)?;
        let max_step = f(max_step);
        if max_step != f64::INFINITY {
            d = d.with_max_step(max_step)?;
        }
        let previous_error = f(previous_error);
        if !(previous_error.is_finite() && previous_error > 0.0) || has_h > 1 {
            return Err(SolverError::InvalidSetting(
                "DOPRI5 state: corrupt controller memory".to_string(),
            ));
        }
        d.set_previous_error(previous_error);
        d.set_suggested_step((has_h == 1).then(|| f(h)));
        if has_h == 1 && d.suggested_step.is_none() {
            return Err(SolverError::InvalidSetting(format!(
                "DOPRI5 state: invalid suggested step {}",
                f(h)
            )));
        }
        d.rhs_evaluations = rhs;
        d.accepted_steps = acc;
        d.rejected_steps = rej;
        Ok(d)
    }

    /// Scaled RMS norm of the error (HNW eq. II.4.11):
    /// `sqrt(1/N sum_i (err_i / sc_i)^2)`, `sc_i = atol + rtol max(|x_i|, |x_new_i|)`.
    fn error_norm<const N: usize>(
        &self,
        x: &SVector<f64, N>,
        x_new: &SVector<f64, N>,
        error: &SVector<f64, N>,
    ) -> f64 {
        if N == 0 {
            return 0.0;
        }
        let mut sum = 0.0;
        for i in 0..N {
            let sc =
                self.absolute_tolerance + self.relative_tolerance * x[i].abs().max(x_new[i].abs());
            let r = error[i] / sc;
            sum += r * r;
        }
        (sum / N as f64).sqrt()
    }

    /// Hairer's initial step heuristic (HNW II.4, "starting step size"; DOPRI5 `HINIT`),
    /// limited to `span` so that the Euler probe never evaluates past `t_end`.
    /// One right-hand-side evaluation.
    fn initial_step<S: OdeSystem<N>, const N: usize>(
        &mut self,
        system: &S,
        t: f64,
        x: &SVector<f64, N>,
        f0: &SVector<f64, N>,
        span: f64,
    ) -> f64 {
        // d0 = ||x||, d1 = ||f0|| with sk_i = atol + rtol |x_i| (sums of squares, as DOPRI5)
        let mut dnf = 0.0;
        let mut dny = 0.0;
        for i in 0..N {
            let sk = self.absolute_tolerance + self.relative_tolerance * x[i].abs();
            dnf += (f0[i] / sk).powi(2);
            dny += (x[i] / sk).powi(2);
        }
        // h0 = 0.01 d0/d1, or 1e-6 if either is tiny
        let mut h = if dnf <= 1e-10 || dny <= 1e-10 {
            1e-6
        } else {
            (dny / dnf).sqrt() * 0.01
        };
        h = h.min(self.max_step).min(span);
        // Explicit Euler probe: x1 = x + h f0, f1 = f(t + h, x1)
        let t1 = (t + h).min(t + span);
        let f1 = system.rhs(t1, &(x + f0 * h));
        self.rhs_evaluations += 1;
        // d2 = ||f1 - f0|| / h, an estimate of the second derivative
        let mut der2 = 0.0;
        for i in 0..N {
            let sk = self.absolute_tolerance + self.relative_tolerance * x[i].abs();
            der2 += ((f1[i] - f0[i]) / sk).powi(2);
        }
        let der2 = der2.sqrt() / h;
        // h1 such that h1^5 max(d1, d2) = 0.01
        let der12 = der2.abs().max(dnf.sqrt());
        let h1 = if !der12.is_finite() {
            h * 1e-3
        } else if der12 <= 1e-15 {
            (h * 1e-3).max(1e-6)
        } else {
            (0.01 / der12).powf(0.2)
        };
        // h = min(100 h0, h1, h_max)
        let h = (100.0 * h).min(h1).min(self.max_step);
        if h.is_finite() && h > 0.0 {
            h
        } else {
            1e-6_f64.min(span)
        }
    }

    /// Advances `(t, x)` exactly to `t_end` with adaptive steps.
    ///
    /// Same contract as [`super::Rk4::advance`]: on success `*t == t_end` bitwise (the last
    /// step is shortened, never overshooting; within 1 % of the end the step is stretched to
    /// land on it, as DOPRI5 does); the system is never evaluated at a time after `t_end`;
    /// on error `(t, x)` hold the last accepted, finite point.
    ///
    /// Step-size control (HNW eq. II.4.13 with DOPRI5's PI extension):
    /// `h_new = h / clamp(err^(0.2 - 0.75 beta) / err_prev^beta / 0.9, 1/10, 1/0.2)`, so
    /// the step changes by a factor in [0.2, 10]; after a rejection the step may not grow.
    /// A trial step with a non-finite result is rejected and retried with `h * 0.2`; after
    /// 8 such trials in one call (or a step underflow following one),
    /// [`SolverError::NonFiniteState`] is returned.
    pub fn advance<S: OdeSystem<N>, const N: usize>(
        &mut self,
        system: &S,
        t: &mut f64,
        x: &mut SVector<f64, N>,
        t_end: f64,
    ) -> Result<(), SolverError> {
        self.advance_from(system, t, x, t_end, None).map(|_| ())
    }

    /// [`Dopri5::advance`] with the derivative at the start given when the caller has it:
    /// `k1` must be `system.rhs(*t, x)` bit for bit (e.g. the FSAL stage this method
    /// returned at the end of the previous call, when neither the point nor the system has
    /// changed since); it is then not evaluated again, nor counted. Returns the derivative
    /// at the point reached (`k1` itself when `t_end == *t`), for the next call.
    pub fn advance_from<S: OdeSystem<N>, const N: usize>(
        &mut self,
        system: &S,
        t: &mut f64,
        x: &mut SVector<f64, N>,
        t_end: f64,
        k1: Option<SVector<f64, N>>,
    ) -> Result<Option<SVector<f64, N>>, SolverError> {
        let mut attempts = 0;
        self.advance_counted(system, t, x, t_end, k1, &mut attempts)
    }

    /// [`Dopri5::advance_from`] with the attempted steps counted in `attempts`, which may
    /// carry the count of earlier calls: the cap of [`Dopri5::with_max_steps`] applies to
    /// the total, so that several calls in a row (one interval split at known kinks of the
    /// system) share one budget.
    pub fn advance_counted<S: OdeSystem<N>, const N: usize>(
        &mut self,
        system: &S,
        t: &mut f64,
        x: &mut SVector<f64, N>,
        t_end: f64,
        k1: Option<SVector<f64, N>>,
        attempts: &mut u64,
    ) -> Result<Option<SVector<f64, N>>, SolverError> {
        if !check_interval(*t, t_end)? {
            return Ok(k1);
        }
        if !all_finite(x) {
            return Err(SolverError::NonFiniteInitialState { time: *t });
        }
        let mut k1 = match k1 {
            Some(k1) => k1,
            None => {
                self.rhs_evaluations += 1;
                system.rhs(*t, x)
            }
        };
        if !all_finite(&k1) {
            return Err(SolverError::NonFiniteInitialState { time: *t });
        }
        let mut h = match self.suggested_step {
            Some(h) => h.min(self.max_step),
            None => self.initial_step(system, *t, x, &k1, t_end - *t),
        };
        let mut last_rejected = false;
        let mut nonfinite_trials: u32 = 0;
        loop {
            let span = t_end - *t;
            // Land on t_end: shorten the step, or stretch it if within 1 % of the end.
            let (h_try, t_new, last) = if *t + 1.01 * h >= t_end {
                (span, t_end, true)
            } else {
                (h, *t + h, false)
            };
            // Roundoff floor (DOPRI5: 0.1 |h| <= |t| uround) and the user's minimum step.
            if 0.1 * h_try.abs() <= t.abs() * f64::EPSILON
                || (h_try < self.min_step && !last)
                || h_try <= 0.0
            {
                if nonfinite_trials > 0 {
                    // The step shrank because trials went non-finite: that is the cause.
                    return Err(SolverError::NonFiniteState { last_good_time: *t });
                }
                return Err(SolverError::StepSizeTooSmall {
                    time: *t,
                    step: h_try,
                });
            }
            if *attempts >= self.max_steps {
                return Err(SolverError::TooManySteps {
                    max_steps: self.max_steps,
                    target: t_end,
                });
            }
            *attempts += 1;

            let step = step_to(system, *t, x, &k1, h_try, t_new);
            self.rhs_evaluations += 6;
            let err = self.error_norm(x, &step.x_new, &step.error);

            if !(err.is_finite() && all_finite(&step.x_new) && all_finite(&step.k_last)) {
                self.rejected_steps += 1;
                nonfinite_trials += 1;
                if nonfinite_trials > MAX_NONFINITE_RETRIES {
                    return Err(SolverError::NonFiniteState { last_good_time: *t });
                }
                h = h_try * FACTOR_MIN;
                last_rejected = true;
                continue;
            }

            // fac11 = err^expo1; fac = fac11 / err_prev^beta, bounded, divided by safety:
            // the powers as exp(expo1 ln err - beta ln err_prev), one logarithm and one
            // exponential per attempt (a `powf` costs about both; the factors differ from
            // the powers' by a few ulps, which moves step sizes by as much).
            let log_err = err.ln();
            if err <= 1.0 {
                let fac = ((EXPO1 * log_err - BETA * self.previous_error_log).exp() / SAFETY)
                    .clamp(1.0 / FACTOR_MAX, 1.0 / FACTOR_MIN);
                let mut h_new = h_try / fac;
                if last_rejected {
                    h_new = h_new.min(h_try);
                }
                if err > FACOLD_INIT {
                    (self.previous_error, self.previous_error_log) = (err, log_err);
                } else {
                    self.set_previous_error(FACOLD_INIT);
                }
                self.accepted_steps += 1;
                last_rejected = false;
                *x = step.x_new;
                *t = t_new;
                k1 = step.k_last;
                if last {
                    // A shortened last step says little about the step the solution allows:
                    // keep the larger of its proposal and the step it was cut from.
                    let keep = h_new.max(h).min(self.max_step);
                    self.suggested_step = Some(keep);
                    return Ok(Some(k1));
                }
                h = h_new.min(self.max_step);
            } else {
                // Rejected: shrink by err^(1/5)/0.9, at most by FACTOR_MIN.
                let fac11 = (EXPO1 * log_err).exp();
                let h_new = h_try / (fac11 / SAFETY).min(1.0 / FACTOR_MIN);
                self.rejected_steps += 1;
                last_rejected = true;
                h = h_new;
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::Vector1;

    #[test]
    fn tableau_is_consistent() {
        // Row sums of A equal c (HNW eq. II.1.9), weights sum to 1, error weights to 0.
        let rows = [
            (A21, C2),
            (A31 + A32, C3),
            (A41 + A42 + A43, C4),
            (A51 + A52 + A53 + A54, C5),
            (A61 + A62 + A63 + A64 + A65, 1.0),
        ];
        for (sum, c) in rows {
            assert!((sum - c).abs() < 1e-14, "{sum} vs {c}");
        }
        assert!((B1 + B3 + B4 + B5 + B6 - 1.0).abs() < 1e-15);
        assert!((E1 + E3 + E4 + E5 + E6 + E7).abs() < 1e-16);
    }

    struct Decay;
    impl OdeSystem<1> for Decay {
        fn rhs(&self, _t: f64, x: &SVector<f64, 1>) -> SVector<f64, 1> {
            -x
        }
    }

    #[test]
    fn one_step_is_fifth_order_on_decay() {
        // For y' = -y the 5th-order solution is exp(-h) + O(h^6).
        for h in [0.1, 0.05] {
            let x = Vector1::new(1.0);
            let k1 = Decay.rhs(0.0, &x);
            let s = dopri5_step(&Decay, 0.0, &x, &k1, h);
            let local = (s.x_new[0] - (-h).exp()).abs();
            assert!(local < 2e-3 * h.powi(6), "h = {h}: local error {local}");
            // The error estimate is O(h^5) and not zero.
            assert!(s.error[0].abs() > 0.0 && s.error[0].abs() < 1e-3 * h.powi(5));
        }
    }

    #[test]
    fn words_round_trip() {
        let mut d = Dopri5::new(1e-7, 1e-9).unwrap().with_max_step(0.3).unwrap();
        assert_eq!(Dopri5::from_words(&d.to_words()).unwrap(), d);
        let (mut t, mut x) = (0.0, Vector1::new(1.0));
        d.advance(&Decay, &mut t, &mut x, 1.0).unwrap();
        let restored = Dopri5::from_words(&d.to_words()).unwrap();
        assert_eq!(restored, d);
        let mut w = d.to_words();
        w[7] = f64::NAN.to_bits();
        assert!(Dopri5::from_words(&w).is_err());
        assert!(Dopri5::from_words(&w[..3]).is_err());
    }

    #[test]
    fn rejects_bad_settings() {
        assert!(Dopri5::new(-1.0, 1e-6).is_err());
        assert!(Dopri5::new(0.0, 0.0).is_err());
        assert!(Dopri5::new(f64::NAN, 1e-6).is_err());
        assert!(Dopri5::new(1e-6, 1e-6).unwrap().with_max_step(0.0).is_err());
        assert!(Dopri5::new(1e-6, 1e-6).unwrap().with_max_steps(0).is_err());
    }
}
