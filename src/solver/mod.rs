//! Time integrators over fixed-size `nalgebra` vectors. Nothing here allocates per step.
//!
//! Both integrators advance *exactly* to a requested time (the last internal step is
//! shortened, never overshooting) and count right-hand-side evaluations.

use nalgebra::{Complex, SMatrix, SVector};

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
    /// The eigenvalues of a Jacobian could not be computed: an entry is not finite, or the
    /// Schur decomposition did not converge within [`MAX_SCHUR_ITERATIONS_PER_ROW`] x n
    /// iterations.
    #[error("eigenvalues of the Jacobian not computed: {0}")]
    Eigenvalues(String),
    /// A step over the discretely supported track failed after `time` (the track or the
    /// wheelset's implicit contact solve refused it).
    #[error("step over the discrete track after t = {time} s: {message}")]
    Track { time: f64, message: String },
}

/// Cap on the QR iterations of [`bounded_eigenvalues`], per row of the matrix. LAPACK's
/// `dhseqr` allows 30 per eigenvalue; a finite, well-scaled 12 x 12 Jacobian converges in a
/// few per eigenvalue, so 100 leaves a wide margin while bounding the work.
pub const MAX_SCHUR_ITERATIONS_PER_ROW: usize = 100;

/// The complex eigenvalues of `j`, computed with a bounded number of iterations: refuses a
/// matrix with a NaN or infinite entry before it starts (the shifted QR iteration never
/// converges on one), and gives up after [`MAX_SCHUR_ITERATIONS_PER_ROW`] x `N` iterations
/// instead of looping.
pub fn bounded_eigenvalues<const N: usize>(
    j: &SMatrix<f64, N, N>,
) -> Result<Vec<Complex<f64>>, SolverError> {
    if let Some(k) = j.iter().position(|v| !v.is_finite()) {
        return Err(SolverError::Eigenvalues(format!(
            "entry ({}, {}) of the {N} x {N} Jacobian is {}",
            k % N,
            k / N,
            j.as_slice()[k]
        )));
    }
    let cap = MAX_SCHUR_ITERATIONS_PER_ROW * N.max(1);
    // Dynamic storage: one small allocation per check (made at initialization and after
    // a speed change or a state restore, not per step).
    let dynamic = nalgebra::DMatrix::from_column_slice(N, N, j.as_slice());
    let schur = nalgebra::linalg::Schur::try_new(dynamic, f64::EPSILON, cap).ok_or_else(|| {
        SolverError::Eigenvalues(format!(
            "the Schur decomposition did not converge within {cap} iterations"
        ))
    })?;
    Ok(schur.complex_eigenvalues().iter().copied().collect())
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
