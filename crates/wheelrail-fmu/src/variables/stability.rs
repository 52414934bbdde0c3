//! WheelRail's RK4 stability policy (docs/model.md, section 6.1) and the message of a
//! step that needs more internal steps than `solver.max_steps`.

use fmi2_export::slave::{Log, Severity, SlaveError, StepFailure};
use wheelrail::simulation::{Integrator, IntegratorKind, SolverSettings};

use super::errors::FmiNames;
use super::WheelRailSlave;

impl WheelRailSlave {
    /// At the end of initialization: a fixed RK4 step that is unstable for the linearised
    /// model at the initial state diverges within milliseconds (the creep damping of the
    /// roll makes the model stiff as v -> 0): say so now, with the fixes, rather than run
    /// into a fmi2Discard "non-finite state" later. An error, not a warning: nothing is
    /// lost yet, the cure is a fixed parameter (solver.*), set after fmi2Reset. A step
    /// above half the limit is a warning.
    pub(super) fn check_rk4_at_initialization(
        &mut self,
        log: &mut dyn Log,
    ) -> Result<(), SlaveError> {
        let sim = self.ensure_simulation()?;
        if sim.has_automatic_step() {
            if let Integrator::Rk4(rk4) = &sim.integrator {
                log.log(
                    Severity::Info,
                    "logSolver",
                    &format!(
                        "solver.rk4_step = 0 (automatic): RK4 steps of at most {:.4e} s",
                        rk4.step_size()
                    ),
                );
            }
        }
        let stability = self
            .ensure_simulation()?
            .checked_rk4_stability()
            .map_err(|e| {
                SlaveError::new(format!(
                    "the RK4 stability check at the initial state could not be made: {e}"
                ))
            })?;
        self.rk4_stable_at_speed = None;
        let Some(stability) = stability else {
            return Ok(());
        };
        if !stability.is_stable() {
            return Err(SlaveError::new(stability.describe(&FmiNames)));
        }
        // The suggested step prints with 3 digits: the same value read back from the
        // message must not warn (rounding of suggested_step's last bit).
        if stability.step > stability.suggested_step() * (1.0 + 1e-12) {
            log.log(
                Severity::Warning,
                "logSolver",
                &format!(
                    "solver.rk4_step = {:.3e} s is stable at the initial state but above half \
                     the stability limit {:.4e} s at vehicle.speed = {} m/s; load peaks \
                     (creep damping ~ N^(2/3)) may push it over: consider solver.rk4_step \
                     <= {:.2e} s or solver.method = 2 (DOPRI5)",
                    stability.step,
                    stability.max_stable_step,
                    stability.speed,
                    stability.suggested_step()
                ),
            );
        }
        self.rk4_stable_at_speed = Some(stability.speed);
        Ok(())
    }

    /// Before a step, after a speed change during the run (vehicle.speed is tunable): the
    /// RK4 step is checked again at the current state. If it is unstable the step is
    /// refused before any work: fmi2Discard, the state stays at the current (good) time,
    /// getReal reads it, and the master can go back to a saved FMU state
    /// (fmi2SetFMUstate) or reset. A Discard and not an fmi2Error from the setter: the
    /// value is legal, the setter cannot log the reason, and fmi2Error would end the run
    /// (FMI 2.0, 2.1.3).
    pub(super) fn recheck_rk4_before_step(&mut self) -> Result<(), StepFailure> {
        let checked = self.rk4_stable_at_speed;
        let Some(sim) = self.simulation.as_mut() else {
            return Ok(());
        };
        if checked == Some(sim.model.speed()) {
            return Ok(());
        }
        // The automatic step is chosen again for the new speed.
        if let Err(e) = sim.retune_automatic_step() {
            return Err(StepFailure::Discard {
                last_successful_time: sim.time(),
                message: format!(
                    "step refused at t = {} s (no integration done): the automatic RK4 step \
                     could not be chosen at vehicle.speed = {} m/s: {e}",
                    sim.time(),
                    sim.model.speed()
                ),
            });
        }
        // Bounded, and refused before it starts on a non-finite state or Jacobian.
        let stability = sim
            .checked_rk4_stability()
            .map_err(|e| StepFailure::Discard {
                last_successful_time: sim.time(),
                message: format!(
                    "step refused at t = {} s (no integration done): the RK4 stability \
                     check could not be made: {e}",
                    sim.time()
                ),
            })?;
        if let Some(stability) = stability {
            if !stability.is_stable() {
                return Err(StepFailure::Discard {
                    last_successful_time: sim.time(),
                    message: format!(
                        "step refused at t = {} s (no integration done): {}",
                        sim.time(),
                        stability.describe(&FmiNames)
                    ),
                });
            }
            self.rk4_stable_at_speed = Some(stability.speed);
        }
        Ok(())
    }
}

/// The fmi2Discard message when one fmi2DoStep from `start` to `target` would need more
/// than `max_steps` internal steps: the limit, the time reached, what to do.
pub(super) fn too_many_steps_message(
    settings: &SolverSettings,
    max_steps: u64,
    start: f64,
    target: f64,
    reached: f64,
) -> String {
    match settings.kind {
        IntegratorKind::Rk4 => {
            let needed = ((target - start) / settings.rk4_step).ceil();
            format!(
                "doStep from t = {start} s to {target} s needs {needed:.0} RK4 steps of \
                 solver.rk4_step = {:e} s, more than solver.max_steps = {max_steps}: refused \
                 before any work, the state stays at t = {reached} s. Use communication steps \
                 <= {} s, or raise solver.max_steps (each RK4 step is 4 right-hand-side \
                 evaluations, ~1.5 us on one core).",
                settings.rk4_step,
                round_to_6_digits(max_steps as f64 * settings.rk4_step),
            )
        }
        IntegratorKind::Dopri5 => format!(
            "doStep from t = {start} s to {target} s stopped at t = {reached} s after \
             solver.max_steps = {max_steps} DOPRI5 step attempts (tolerances rtol = {:e}, \
             atol = {:e}); the state is the last accepted one, at t = {reached} s. Use a \
             shorter communication step, looser solver.relative_tolerance / \
             solver.absolute_tolerance, or raise solver.max_steps.",
            settings.relative_tolerance, settings.absolute_tolerance,
        ),
    }
}

/// `x` rounded to 6 significant digits, so that it prints short (1e6 x 1e-5 s as 10).
fn round_to_6_digits(x: f64) -> f64 {
    format!("{x:.5e}").parse().unwrap_or(x)
}
