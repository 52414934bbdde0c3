//! Time integrators over fixed-size `nalgebra` vectors. Nothing here allocates per step.
//!
//! Both integrators advance *exactly* to a requested time (the last internal step is
//! shortened, never overshooting) and count right-hand-side evaluations.

use nalgebra::SVector;

pub mod dopri5;
pub mod rk4;

pub use dopri5::{dopri5_step, Dopri5, Dopri5Step};
pub use rk4::{
    rk4_amplification, rk4_max_stable_step, rk4_stability_radius, rk4_step, Rk4,
    RK4_REAL_STABILITY_LIMIT,
};

/// An ODE system `dx/dt = f(t, x)` with `N` states.
pub trait OdeSystem<const N: usize> {
    fn rhs(&self, t: f64, x: &SVector<f64, N>) -> SVector<f64, N>;
}

/// Why an integration could not reach the requested time. In every case the integrator
/// leaves `t` and `x` at the last accepted (finite) point.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum SolverError {
    #[error("invalid integrator setting: {0}")]
    InvalidSetting(String),
    #[error("target time {target} lies before the current time {current}")]
    TargetInPast { current: f64, target: f64 },
    #[error("state became non-finite after t = {last_good_time} s")]
    NonFiniteState { last_good_time: f64 },
    /// The state (or its derivative) handed to `advance` was already non-finite at `time`.
    #[error("initial state or its derivative is non-finite at t = {time} s")]
    NonFiniteInitialState { time: f64 },
    /// `t` or `t_end` handed to `advance` is NaN or infinite.
    #[error("non-finite time: current {current}, target {target}")]
    NonFiniteTime { current: f64, target: f64 },
    #[error("step size underflow at t = {time} s (h = {step} s)")]
    StepSizeTooSmall { time: f64, step: f64 },
    #[error("more than {max_steps} steps needed to reach t = {target} s")]
    TooManySteps { max_steps: u64, target: f64 },
}

/// `true` if every component of `x` is finite (neither NaN nor infinite).
#[inline]
pub(crate) fn all_finite<const N: usize>(x: &SVector<f64, N>) -> bool {
    x.iter().all(|v| v.is_finite())
}

/// Checks the `(t, t_end)` pair handed to an `advance` call. `Ok(true)`: there is work to do;
/// `Ok(false)`: `t_end == t`, nothing to do.
pub(crate) fn check_interval(t: f64, t_end: f64) -> Result<bool, SolverError> {
    if !t.is_finite() || !t_end.is_finite() {
        return Err(SolverError::NonFiniteTime {
            current: t,
            target: t_end,
        });
    }
    if t_end < t {
        return Err(SolverError::TargetInPast {
            current: t,
            target: t_end,
        });
    }
    Ok(t_end > t)
}
