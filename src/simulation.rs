//! A model, an integrator and time bookkeeping: what the FMU steps and what the examples
//! and benches drive in-process.

use std::path::Path;
use std::sync::Arc;

use nalgebra::Complex;

use crate::model::equilibrium::static_equilibrium;
use crate::model::linear::jacobian;
use crate::model::outputs::Outputs;
use crate::model::params::{
    non_negative, positive, ParameterError, Parameters, Requirement, TrackModelKind,
};
use crate::model::profile::MeasuredProfile;
use crate::model::system::{Inputs, ModelError, RhsContext, State, WheelsetTrack};
use crate::model::track_coupling::DiscreteCoupling;
use crate::names::{ParamId, ParamNames, RustNames, Setting};
use crate::solver::{
    bounded_eigenvalues, rk4_max_stable_step, Dopri5, Rk4, SolverError, RK4_REAL_STABILITY_LIMIT,
};

/// Default cap on internal integrator steps per [`Simulation::advance_to`] call (one
/// fmi2DoStep): 10^6, i.e. a 10 s communication step at the default RK4 step of 1e-5 s,
/// about 1 s of wall time on one core (4 x 10^6 right-hand-side evaluations).
pub const DEFAULT_MAX_STEPS: u64 = 1_000_000;

/// Fraction of the largest stable RK4 step that [`Rk4Stability::suggested_step`] proposes:
/// the estimate is made at one state, and the creep damping grows with the contact area
/// `a b ~ N^(2/3)`, so a dynamic load factor of 2.8 (a wheel flat) doubles the stiffest
/// eigenvalue.
pub const RK4_STEP_SAFETY: f64 = 0.5;

/// Which integrator advances the model.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum IntegratorKind {
    /// Fixed-step classical Runge-Kutta, the seed's method.
    #[default]
    Rk4,
    /// Adaptive Dormand-Prince 5(4).
    Dopri5,
}

/// Default RK4 internal step, s ([`SolverSettings::rk4_step`]).
pub const DEFAULT_RK4_STEP: f64 = 1e-5;

/// The largest step of the automatic RK4 step (`rk4_step = 0`), s: with
/// [`SolverSettings::locate_events`] the peak normal force of the default passage and of a
/// 0.3 mm flat at 80 km/h within 0.1 % of a converged reference (docs/performance.md,
/// "Steps that end on the kinks").
pub const FAST_RK4_STEP: f64 = 1.25e-4;

/// The automatic RK4 step's resolution of the fastest mode: `h` at most this over the
/// spectral radius of the Jacobian at the static equilibrium (at least `2 pi / 0.6 = 10.5`
/// steps per period of the fastest oscillation; the default passage has 0.56 at
/// [`FAST_RK4_STEP`], its contact resonance at 4.5e3 rad/s).
pub const AUTO_STEP_RESOLUTION: f64 = 0.6;

/// Integrator settings.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SolverSettings {
    /// Integrator. Default RK4 (seed: "fourth order Runge-Kutta method").
    pub kind: IntegratorKind,
    /// RK4 internal step, s. Default [`DEFAULT_RK4_STEP`] = 1e-5 s, stable over every
    /// declared parameter range; with [`SolverSettings::locate_events`], 1.25e-4 s keeps
    /// the peak normal force of the default passage and of a 0.3 mm flat at 80 km/h within
    /// 0.1 % of a converged reference at ~600x real time (docs/performance.md, "Steps that
    /// end on the kinks"). Each communication step is split into equal steps of at most this.
    /// `0`: automatic ([`automatic_step`]: at most [`FAST_RK4_STEP`], finer where the
    /// fastest mode or the stability limit of the model linearised at the static
    /// equilibrium of the parameters needs it) (at the current speed: chosen again by
    /// [`Simulation::retune_automatic_step`] when it changes); the FMU's default.
    pub rk4_step: f64,
    /// DOPRI5 relative tolerance. Default 1e-6.
    pub relative_tolerance: f64,
    /// DOPRI5 absolute tolerance (m, rad, m/s, rad/s alike). Default 1e-10: the static
    /// contact approach is ~8e-5 m, so this resolves it to ~1e-6 relative.
    pub absolute_tolerance: f64,
    /// DOPRI5 largest step, s. Default 1e-3 s.
    pub max_step: f64,
    /// Cap on internal steps per [`Simulation::advance_to`] call (one fmi2DoStep), 1, >= 1.
    /// RK4: a call needing more steps is refused before any work; DOPRI5: attempted steps
    /// (accepted and rejected) are counted and the call stops at the last accepted point.
    /// Default [`DEFAULT_MAX_STEPS`] = 10^6 (a count, not a wall-time budget, so that the
    /// outcome is the same on every machine).
    pub max_steps: u64,
    /// Fixed step over the discretely supported track (`track_model` = discrete), s: the
    /// scheme of [`crate::model::track_coupling`], whose accuracy is set by the contact
    /// dynamics (the track is stepped exactly). Default 5e-5 s: the impact peak of a 0.3 mm
    /// flat at 80 km/h within 0.1 % of the converged one (docs/track.md, section 3.2).
    pub track_step: f64,
    /// On the lumped track, end the integrator's steps where the right-hand side has a
    /// kink: RK4 at each contact loss and recovery (a sign change of a penetration,
    /// located within the step) and, with DOPRI5 too, at each corner of the wheel-centre
    /// trajectory (known in advance). `false`: equal steps straight through them (the
    /// seed's). Default `true` (docs/performance.md, "Steps that end on the kinks").
    pub locate_events: bool,
}

impl Default for SolverSettings {
    fn default() -> Self {
        Self {
            kind: IntegratorKind::Rk4,
            rk4_step: DEFAULT_RK4_STEP,
            relative_tolerance: 1e-6,
            absolute_tolerance: 1e-10,
            max_step: 1e-3,
            max_steps: DEFAULT_MAX_STEPS,
            track_step: 5e-5,
            locate_events: true,
        }
    }
}

/// The concrete integrator with its own bookkeeping (step history, counters).
#[derive(Debug, Clone, PartialEq)]
pub enum Integrator {
    Rk4(Rk4),
    Dopri5(Dopri5),
}

impl Integrator {
    pub fn new(settings: &SolverSettings) -> Result<Self, SolverError> {
        Ok(match settings.kind {
            IntegratorKind::Rk4 => Integrator::Rk4(Rk4::new(settings.rk4_step)?),
            IntegratorKind::Dopri5 => Integrator::Dopri5(
                Dopri5::new(settings.relative_tolerance, settings.absolute_tolerance)?
                    .with_max_step(settings.max_step)?
                    .with_max_steps(settings.max_steps)?,
            ),
        })
    }

    pub fn rhs_evaluations(&self) -> u64 {
        match self {
            Integrator::Rk4(i) => i.rhs_evaluations(),
            Integrator::Dopri5(i) => i.rhs_evaluations(),
        }
    }
}

impl SolverSettings {
    /// Checks the settings the chosen integrator uses; the error names the first bad one.
    pub fn validate(&self) -> Result<(), ParameterError> {
        match self.kind {
            // 0: the automatic step.
            IntegratorKind::Rk4 if self.rk4_step == 0.0 => {}
            IntegratorKind::Rk4 => positive(ParamId::Rk4Step, self.rk4_step)?,
            IntegratorKind::Dopri5 => {
                non_negative(ParamId::RelativeTolerance, self.relative_tolerance)?;
                non_negative(ParamId::AbsoluteTolerance, self.absolute_tolerance)?;
                if self.relative_tolerance == 0.0 && self.absolute_tolerance == 0.0 {
                    return Err(ParameterError {
                        param: ParamId::RelativeTolerance,
                        value: 0.0,
                        requirement: Requirement::NotBothTolerancesZero,
                    });
                }
                positive(ParamId::MaxStep, self.max_step)?;
            }
        }
        if self.max_steps == 0 {
            return Err(ParameterError {
                param: ParamId::MaxSteps,
                value: 0.0,
                requirement: Requirement::AtLeastOne,
            });
        }
        Ok(())
    }
}

/// The integrator for `settings`, which must be valid and allow at least one step; the
/// automatic RK4 step starts at [`FAST_RK4_STEP`] ([`Simulation::retune_automatic_step`]
/// sets it).
fn checked_integrator(settings: &SolverSettings) -> Result<Integrator, ModelError> {
    settings.validate()?;
    let settings = SolverSettings {
        rk4_step: if settings.rk4_step == 0.0 {
            FAST_RK4_STEP
        } else {
            settings.rk4_step
        },
        ..*settings
    };
    Integrator::new(&settings).map_err(ModelError::Integrator)
}

/// A running simulation of the wheelset-track model.
#[derive(Debug, Clone, PartialEq)]
pub struct Simulation {
    pub model: WheelsetTrack,
    pub integrator: Integrator,
    /// Cap on internal steps per [`Simulation::advance_to`] ([`SolverSettings::max_steps`]).
    max_steps: u64,
    /// [`SolverSettings::locate_events`].
    locate_events: bool,
    /// The RK4 step is the automatic one (`rk4_step = 0`, lumped track).
    automatic_step: bool,
    time: f64,
    state: State,
    /// The discretely supported track and the wheelset's fixed-step scheme over it
    /// (`track_model` = discrete); `None`: the lumped track, the state's own equations.
    pub track: Option<Box<DiscreteCoupling>>,
    /// DOPRI5's last stage at the end of the last `advance_to`, reused as the next call's
    /// first stage when nothing it depends on has changed.
    end_derivative: EndDerivative,
}

/// The derivative at the point an `advance_to` reached, with the time, state and
/// [`RhsContext`] it was computed at. A cache: reused only when all three are bit-identical
/// at the next call's start (then `rhs` would return it bit for bit), so it never changes a
/// result, and it takes no part in comparing simulations.
#[derive(Debug, Clone, Default)]
struct EndDerivative(Option<(f64, State, RhsContext, State)>);

impl PartialEq for EndDerivative {
    fn eq(&self, _: &Self) -> bool {
        true
    }
}

impl EndDerivative {
    /// The stored derivative if it was computed at `(time, state)` with `model`'s current
    /// context; the cache is emptied either way.
    fn take_valid(&mut self, model: &WheelsetTrack, time: f64, state: &State) -> Option<State> {
        let (t, x, context, k) = self.0.take()?;
        let same_state = x
            .iter()
            .zip(state.iter())
            .all(|(a, b)| a.to_bits() == b.to_bits());
        (t.to_bits() == time.to_bits() && same_state && context == model.rhs_context(time))
            .then_some(k)
    }
}

/// The integrator for the discrete track: its step counter is the fixed track step's.
fn discrete_integrator(settings: &SolverSettings) -> Result<Integrator, ModelError> {
    if settings.kind == IntegratorKind::Dopri5 {
        return Err(ModelError::Dopri5OverDiscreteTrack);
    }
    positive(ParamId::TrackStep, settings.track_step)?;
    checked_integrator(&SolverSettings {
        rk4_step: settings.track_step,
        ..*settings
    })
}

impl Simulation {
    /// Builds the model, computes its static equilibrium at `start_time` and starts there,
    /// at rest. Relative profile paths resolve against `resource_dir`.
    pub fn new(
        parameters: Parameters,
        settings: &SolverSettings,
        resource_dir: Option<&Path>,
        start_time: f64,
    ) -> Result<Self, ModelError> {
        Self::with_inputs(
            parameters,
            settings,
            resource_dir,
            start_time,
            Inputs::default(),
        )
    }

    /// As [`Simulation::new`], with the coupling inputs given at `start_time` (the
    /// equilibrium is computed for them).
    pub fn with_inputs(
        parameters: Parameters,
        settings: &SolverSettings,
        resource_dir: Option<&Path>,
        start_time: f64,
        inputs: Inputs,
    ) -> Result<Self, ModelError> {
        let mut model = WheelsetTrack::new(parameters, resource_dir)?;
        model.set_distance_rolled(start_time, 0.0);
        model.inputs = Inputs {
            reference_time: start_time,
            ..inputs
        };
        if model.parameters.track_model == TrackModelKind::Discrete {
            let integrator = discrete_integrator(settings)?;
            let (coupling, state) = DiscreteCoupling::at_rest(&mut model, start_time)?;
            return Ok(Self {
                model,
                integrator,
                max_steps: settings.max_steps,
                locate_events: settings.locate_events,
                automatic_step: false,
                time: start_time,
                state,
                track: Some(Box::new(coupling)),
                end_derivative: EndDerivative::default(),
            });
        }
        let equilibrium = static_equilibrium(&mut model, start_time)?;
        let integrator = checked_integrator(settings)?;
        let mut sim = Self {
            model,
            integrator,
            max_steps: settings.max_steps,
            locate_events: settings.locate_events,
            automatic_step: settings.kind == IntegratorKind::Rk4 && settings.rk4_step == 0.0,
            time: start_time,
            state: equilibrium.state,
            track: None,
            end_derivative: EndDerivative::default(),
        };
        sim.retune_automatic_step()?;
        Ok(sim)
    }

    /// With the automatic RK4 step (`rk4_step = 0`): sets the step to [`automatic_step`]
    /// of the model linearised at the static equilibrium of its parameters
    /// (the model at `t = 0`, distance 0, no inputs, its own time, distance, inputs and
    /// suspension reference put back after: a function of the parameters alone, so that a
    /// restored FMU state gets the same step). Called at construction, on
    /// restore and after a speed change; a no-op otherwise. Returns the step in use, if RK4.
    pub fn retune_automatic_step(&mut self) -> Result<Option<f64>, ModelError> {
        let Integrator::Rk4(rk4) = &mut self.integrator else {
            return Ok(None);
        };
        if !self.automatic_step {
            return Ok(Some(rk4.step_size()));
        }
        // In place, without a copy of the model (its trajectories are ~130 kB a wheel):
        // the equilibrium changes only the suspension reference, which is put back with
        // the distance and the inputs whatever the outcome.
        let model = &mut self.model;
        let saved = (
            model.distance_reference(),
            model.inputs,
            model.suspension_reference,
        );
        model.set_distance_rolled(0.0, 0.0);
        model.inputs = Inputs::default();
        let stability = static_equilibrium(model, 0.0).and_then(|equilibrium| {
            rk4_stability_at(model, 0.0, &equilibrium.state, FAST_RK4_STEP)
                .map_err(ModelError::Integrator)
        });
        let ((s0, t0), inputs, reference) = saved;
        model.set_distance_rolled(t0, s0);
        model.inputs = inputs;
        model.suspension_reference = reference;
        let step = automatic_step(&stability?);
        rk4.set_step_size(step).map_err(ModelError::Integrator)?;
        Ok(Some(step))
    }

    /// Whether the RK4 step is the automatic one ([`SolverSettings::rk4_step`] = 0).
    pub fn has_automatic_step(&self) -> bool {
        self.automatic_step
    }

    /// A simulation rebuilt from saved parts (a deserialized FMU state): the measured
    /// profiles are given, so no file is read, and no equilibrium is solved; time, state,
    /// suspension reference and distance rolled are set by the caller.
    pub fn restored(
        parameters: Parameters,
        settings: &SolverSettings,
        measured: [Option<Arc<MeasuredProfile>>; 2],
        time: f64,
        state: State,
    ) -> Result<Self, ModelError> {
        // The contact inputs (trajectories) are rebuilt from the whole profile, as at
        // construction: a deterministic function of the parameters and the samples.
        let model = WheelsetTrack::with_measured_profiles(parameters, measured)?;
        if model.parameters.track_model == TrackModelKind::Discrete {
            // The track is built at rest; the caller restores its state
            // ([`DiscreteCoupling::restore`]).
            let integrator = discrete_integrator(settings)?;
            let track = crate::model::track::DiscreteTrack::new(
                model.parameters.discrete_track_parameters(),
            )?;
            return Ok(Self {
                model,
                integrator,
                max_steps: settings.max_steps,
                locate_events: settings.locate_events,
                automatic_step: false,
                time,
                state,
                track: Some(Box::new(DiscreteCoupling::from_track(track))),
                end_derivative: EndDerivative::default(),
            });
        }
        let integrator = checked_integrator(settings)?;
        let mut sim = Self {
            model,
            integrator,
            max_steps: settings.max_steps,
            locate_events: settings.locate_events,
            automatic_step: settings.kind == IntegratorKind::Rk4 && settings.rk4_step == 0.0,
            time,
            state,
            track: None,
            end_derivative: EndDerivative::default(),
        };
        sim.retune_automatic_step()?;
        Ok(sim)
    }

    pub fn time(&self) -> f64 {
        self.time
    }

    pub fn state(&self) -> &State {
        &self.state
    }

    /// Replaces time and state (state restore). The caller keeps model and integrator
    /// consistent with them.
    pub fn set_time_and_state(&mut self, time: f64, state: State) {
        self.time = time;
        self.state = state;
    }

    /// Cap on internal steps per [`Simulation::advance_to`] call.
    pub fn max_steps(&self) -> u64 {
        self.max_steps
    }

    /// Integrates to `t_end` exactly. On error the simulation stays at the last accepted
    /// (finite) point, which [`Simulation::time`] reports.
    ///
    /// At most [`SolverSettings::max_steps`] internal steps: RK4 needs
    /// `n = ceil((t_end - t) / rk4_step)` steps, known in advance, and refuses a call with
    /// `n > max_steps` before any work ([`SolverError::TooManySteps`], time unchanged);
    /// DOPRI5 stops after `max_steps` attempts at its last accepted point.
    ///
    /// On the lumped track both integrators end a step on each corner of a contact input
    /// inside the interval ([`WheelsetTrack::next_input_corner`]): RK4 splits the interval
    /// there into segments of equal steps (one step more per corner, at most `max_steps`
    /// corners per call, else refused before any work), DOPRI5 lands on each corner within
    /// the same budget of attempts. Corners within 1 % of a step (RK4) or 10 ns (DOPRI5) of
    /// a segment's ends are stepped over.
    pub fn advance_to(&mut self, t_end: f64) -> Result<(), SolverError> {
        let Self {
            model,
            integrator,
            max_steps,
            locate_events,
            time,
            state,
            track,
            end_derivative,
            ..
        } = self;
        if let (Some(coupling), Integrator::Rk4(rk4)) = (track.as_mut(), &*integrator) {
            if !(t_end.is_finite() && time.is_finite()) {
                return Err(SolverError::NonFiniteTime {
                    current: *time,
                    target: t_end,
                });
            }
            if t_end < *time {
                return Err(SolverError::TargetInPast {
                    current: *time,
                    target: t_end,
                });
            }
            if t_end == *time {
                return Ok(());
            }
            let n = rk4.steps_for(t_end - *time)?;
            if n > *max_steps {
                return Err(SolverError::TooManySteps {
                    max_steps: *max_steps,
                    target: t_end,
                });
            }
            return coupling.advance(model, time, state, t_end, n, rk4.step_size());
        }
        match integrator {
            Integrator::Rk4(rk4) => {
                if !(t_end.is_finite() && time.is_finite() && t_end > *time) {
                    // The integrator's own refusal (or the no-op at t_end == time).
                    return rk4.advance(&*model, time, state, t_end);
                }
                let n = rk4.steps_for(t_end - *time)?;
                let too_many = SolverError::TooManySteps {
                    max_steps: *max_steps,
                    target: t_end,
                };
                if n > *max_steps {
                    return Err(too_many);
                }
                if !*locate_events {
                    return rk4.advance(&*model, time, state, t_end);
                }
                // Each corner inside adds at most one step; at most `max_steps` corners per
                // call, counted before any work, so that a refused call changes nothing.
                let gap = corner_gap(CORNER_GAP * rk4.step_size(), t_end);
                let (mut t, mut corners) = (*time, 0u64);
                loop {
                    t = segment_end(model, t, t_end, gap);
                    if t >= t_end {
                        break;
                    }
                    corners += 1;
                    if corners > *max_steps {
                        return Err(too_many);
                    }
                }
                let mut events = MAX_LOCATED_EVENTS;
                while *time < t_end {
                    let end = segment_end(model, *time, t_end, gap);
                    rk4_segment(rk4, model, time, state, end, &mut events)?;
                }
                Ok(())
            }
            Integrator::Dopri5(dp) => {
                let mut k1 = end_derivative.take_valid(model, *time, state);
                if !(*locate_events && t_end.is_finite() && time.is_finite() && t_end > *time) {
                    let end = dp.advance_from(&*model, time, state, t_end, k1)?;
                    end_derivative.0 = end.map(|k| (*time, *state, model.rhs_context(*time), k));
                    return Ok(());
                }
                // The segments share the call's budget of attempted steps.
                let mut attempts = 0;
                while *time < t_end {
                    let end =
                        segment_end(model, *time, t_end, corner_gap(DOPRI5_CORNER_GAP, t_end));
                    k1 = dp.advance_counted(&*model, time, state, end, k1, &mut attempts)?;
                }
                end_derivative.0 = k1.map(|k| (*time, *state, model.rhs_context(*time), k));
                Ok(())
            }
        }
    }

    /// The next corner of a contact input after the current time (more than 10 ns after
    /// it), s, or `None` (none ahead, or [`SolverSettings::locate_events`] off): where [`Simulation::advance_to`] ends a step, offered to an
    /// importer that integrates the model itself (a Model Exchange time event) so that its
    /// integrator restarts there too.
    pub fn next_corner_time(&self) -> Option<f64> {
        if !self.locate_events {
            return None;
        }
        let gap = corner_gap(DOPRI5_CORNER_GAP, self.time);
        let corner = self.model.next_input_corner(self.time + gap);
        corner.is_finite().then_some(corner)
    }

    /// Outputs at the current time.
    pub fn outputs(&self) -> Outputs {
        self.model.outputs(self.time, &self.state)
    }

    /// Right-hand-side evaluations so far.
    pub fn rhs_evaluations(&self) -> u64 {
        self.integrator.rhs_evaluations()
    }

    /// Changes the speed from now on (the distance rolled stays continuous).
    pub fn set_speed(&mut self, speed: f64) -> Result<(), ModelError> {
        self.model.set_speed(self.time, speed)?;
        Ok(())
    }
}

/// Corners of the contact input closer than this fraction of the RK4 step to a segment's
/// start or to the target are stepped over, not stopped at (their effect is of the order
/// of that offset; stopping would cost a step).
const CORNER_GAP: f64 = 1e-2;

/// The same for DOPRI5, s: corners within 10 ns of a segment's ends are stepped over.
const DOPRI5_CORNER_GAP: f64 = 1e-8;

/// `gap` (s), but at least 1000 roundings of `t`: no segment so short that the
/// integrator's time cannot resolve it.
fn corner_gap(gap: f64, t: f64) -> f64 {
    gap.max(1e3 * f64::EPSILON * t.abs())
}

/// Where the RK4 segment from `t` towards `t_end` ends: the first corner of a contact input
/// after `t + gap` ([`WheelsetTrack::next_input_corner`]) if it lies before `t_end - gap`,
/// else `t_end`. Always `> t` for `t < t_end`, so a loop over segments ends.
fn segment_end(model: &WheelsetTrack, t: f64, t_end: f64, gap: f64) -> f64 {
    let corner = model.next_input_corner(t + gap);
    if corner > t && corner < t_end - gap {
        corner
    } else {
        t_end
    }
}

/// Contact losses and recoveries located per [`Simulation::advance_to`] call at most; past
/// it the steps go on through them unlocated (bounded work: each costs at most
/// `EVENT_ITERATIONS + 1` extra steps).
const MAX_LOCATED_EVENTS: u32 = 64;
/// Regula falsi (Illinois) iterations at most per located event.
const EVENT_ITERATIONS: u32 = 8;
/// A root within this fraction of the step of either end is left where it is.
const EVENT_EDGE: f64 = 1e-3;

/// RK4 from `*time` to `end` in equal steps of at most the nominal step (as
/// [`Rk4::advance`]), ending a step at each sign change of a penetration inside a step
/// (a contact loss or recovery, located by regula falsi on single RK4 steps from the
/// step's start), after which the rest of the segment is split again into equal steps.
fn rk4_segment(
    rk4: &mut Rk4,
    model: &WheelsetTrack,
    time: &mut f64,
    state: &mut State,
    end: f64,
    events: &mut u32,
) -> Result<(), SolverError> {
    'segment: loop {
        let t0 = *time;
        if end <= t0 {
            return Ok(());
        }
        if !crate::solver::all_finite(state) {
            return Err(SolverError::NonFiniteInitialState { time: t0 });
        }
        let span = end - t0;
        let n = rk4.steps_for(span)?;
        let h = span / n as f64;
        let mut delta = model.penetrations(t0, state);
        for i in 0..n {
            let t_i = *time;
            let t_next = crate::solver::rk4::step_end(t0, h, i, n, end);
            let x_next = rk4.step(model, t_i, state, t_next);
            if !crate::solver::all_finite(&x_next) {
                return Err(SolverError::NonFiniteState {
                    last_good_time: t_i,
                });
            }
            let d_next = model.penetrations(t_next, &x_next);
            if *events > 0 {
                if let Some((t_star, x_star)) =
                    locate_contact_change(rk4, model, t_i, state, delta, t_next, d_next)
                {
                    *events -= 1;
                    *state = x_star;
                    *time = t_star;
                    continue 'segment;
                }
            }
            *state = x_next;
            *time = t_next;
            delta = d_next;
        }
        return Ok(());
    }
}

/// The first sign change of a penetration between `(t, x)` (penetrations `d0`) and the
/// step's end `t1` (`d1`): the point just past the root, `(t*, x(t*))`, by the Illinois
/// form of regula falsi on `g(tau) = delta_k(RK4 step of tau from (t, x))`; `None`
/// without a sign change, for a root within [`EVENT_EDGE`] of the step's ends, or a
/// non-finite trial.
fn locate_contact_change(
    rk4: &mut Rk4,
    model: &WheelsetTrack,
    t: f64,
    x: &State,
    d0: [f64; 2],
    t1: f64,
    d1: [f64; 2],
) -> Option<(f64, State)> {
    let h = t1 - t;
    // The wheel whose linearly interpolated crossing comes first.
    let mut first: Option<(usize, f64)> = None;
    for k in 0..2 {
        if (d0[k] > 0.0) != (d1[k] > 0.0) {
            let tau = h * d0[k] / (d0[k] - d1[k]);
            if first.map_or(true, |(_, f)| tau < f) {
                first = Some((k, tau));
            }
        }
    }
    let (k, _) = first?;
    let (mut a, mut ga) = (0.0, d0[k]);
    let (mut b, mut gb) = (h, d1[k]);
    let mut past: Option<(f64, State)> = None;
    let mut side = 0i8;
    for _ in 0..EVENT_ITERATIONS {
        let tau = (b - gb * (b - a) / (gb - ga)).clamp(a, b);
        if !(tau > a && tau < b) {
            break;
        }
        let t_tau = t + tau;
        let x_tau = rk4.step(model, t, x, t_tau);
        if !crate::solver::all_finite(&x_tau) {
            return None;
        }
        let g = model.penetrations(t_tau, &x_tau)[k];
        if (g > 0.0) == (ga > 0.0) {
            (a, ga) = (tau, g);
            if side == -1 {
                gb *= 0.5;
            }
            side = -1;
        } else {
            (b, gb) = (tau, g);
            past = Some((t_tau, x_tau));
            if side == 1 {
                ga *= 0.5;
            }
            side = 1;
        }
        if b - a <= 1e-6 * h {
            break;
        }
    }
    let (t_star, x_star) = past?;
    let tau = t_star - t;
    if tau < EVENT_EDGE * h || tau > (1.0 - EVENT_EDGE) * h {
        return None;
    }
    Some((t_star, x_star))
}

/// Linear stability of the fixed RK4 step at one state of the simulation
/// ([`Simulation::rk4_stability`]).
///
/// Linearised about the state, each mode `lambda` (eigenvalue of the Jacobian `df/dx`,
/// 1/s) is multiplied per RK4 step by `R(h lambda)`, `R(z) = 1 + z + z^2/2 + z^3/6 +
/// z^4/24`; the step is stable when `|R(h lambda)| <= 1` for every decaying mode, i.e.
/// `h <= max_stable_step`. On the negative real axis that is `h |lambda| <= 2.7853`.
///
/// Why the Jacobian and not only the cheap bound [`creep_roll_rate`]: the bound describes
/// the stiff mode at low speed (creep damping of the wheelset roll) but not the contact
/// and pad modes that limit the step at high speed; the Jacobian (24 right-hand-side
/// evaluations and a 12 x 12 eigenvalue problem, ~10 us) covers both, and complex modes.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Rk4Stability {
    /// Nominal RK4 step checked, s (the largest step `advance_to` takes).
    pub step: f64,
    /// Forward speed at the check, m/s.
    pub speed: f64,
    /// Time of the state linearised about, s.
    pub time: f64,
    /// Eigenvalue that limits the step (smallest `radius / |lambda|`), 1/s.
    pub limiting_eigenvalue: Complex<f64>,
    /// Largest stable step for the linearised system, s.
    pub max_stable_step: f64,
    /// `|R(step lambda)|` of the limiting eigenvalue (1: on the boundary; > 1: unstable).
    pub amplification: f64,
    /// Spectral radius of the Jacobian (largest `|lambda|`), 1/s.
    pub spectral_radius: f64,
    /// The cheap bound [`creep_roll_rate`] at the same state, 1/s.
    pub creep_roll_rate: f64,
}

impl Rk4Stability {
    /// `true` when the step is stable for every decaying mode of the linearised system.
    pub fn is_stable(&self) -> bool {
        self.step <= self.max_stable_step
    }

    /// A step to propose: [`RK4_STEP_SAFETY`] x the largest stable step, rounded down to
    /// two significant digits, s.
    pub fn suggested_step(&self) -> f64 {
        let h = RK4_STEP_SAFETY * self.max_stable_step;
        if !(h.is_finite() && h > 0.0) {
            return h;
        }
        let scale = 10f64.powi(h.log10().floor() as i32 - 1);
        (h / scale).floor() * scale
    }

    /// The message for the user when the step is unstable: the step, the limit, the speed
    /// and the fixes, the settings named by their Rust field paths.
    pub fn message(&self) -> String {
        self.describe(&RustNames)
    }

    /// [`Rk4Stability::message`] with the settings spelled by `names`.
    pub fn describe(&self, names: &dyn ParamNames) -> String {
        let l = self.limiting_eigenvalue;
        // Name the mode: the creep-damped roll when the cheap bound explains the eigenvalue.
        let mode = if self.creep_roll_rate >= 0.5 * l.norm() {
            format!(
                "wheelset roll damped by the creep forces, G a b C22 r^2 / (I_wx v) = {:.4e} \
                 1/s, grows as 1/v",
                self.creep_roll_rate
            )
        } else {
            format!(
                "a contact/track mode; the creep damping of the roll is only {:.4e} 1/s",
                self.creep_roll_rate
            )
        };
        format!(
            "{step} = {:.3e} s is unstable at {speed} = {} m/s (t = {} s): the stiffest mode \
             of the linearised model, lambda = {:.4e}{:+.4e}i 1/s ({mode}), needs \
             |R(h lambda)| <= 1, RK4's stability limit (h |lambda| <= {:.4} on the negative \
             real axis); here h |lambda| = {:.4} and |R| = {:.4}, so the largest stable step \
             is {:.4e} s. Fixes: set {step} <= {:.2e} s (half the limit, a margin for load \
             peaks), or {dopri5} (DOPRI5, which adapts its step to the stiffness), or a \
             higher {speed}.",
            self.step,
            self.speed,
            self.time,
            l.re,
            l.im,
            RK4_REAL_STABILITY_LIMIT,
            self.step * l.norm(),
            self.amplification,
            self.max_stable_step,
            self.suggested_step(),
            step = names.name(ParamId::Rk4Step),
            speed = names.name(ParamId::Speed),
            dopri5 = names.setting(Setting::SolverMethod(IntegratorKind::Dopri5)),
        )
    }
}

/// Cheap bound on the stiff eigenvalue at low speed, 1/s: the creep damping of the
/// wheelset roll,
///
/// ```text
/// sum over wheels in contact of  G a b C22 r^2 / (I_wx v)
/// ```
///
/// The lateral creepage is `nu_y = r phi_w' / v` (docs/model.md 2.2), the lateral creep force
/// `F_y = -G a b C22 nu_y - ...` (seed eq. 3-4) acts at the arm `r` (seed eq. 12), so
/// `d phi_w'' / d phi_w' = -sum G a b C22 r^2 / (v I_wx)` from the creep alone: the diagonal
/// element of the Jacobian that goes to infinity as `v -> 0`. It ignores the primary damping
/// (`2 c_cz d_s^2 / I_wx`, ~50 1/s) and saturation (which lowers the slope), so it is the
/// stiff eigenvalue's magnitude to within a few percent once it dominates (below ~1 m/s;
/// `tests/solver_stability.rs` measures the ratio).
pub fn creep_roll_rate(model: &WheelsetTrack, t: f64, x: &State) -> f64 {
    let p = &model.parameters;
    let forces = model.forces(t, x);
    let mut sum = 0.0;
    for (wheel, contact) in model.wheels.iter().zip(forces.contact.iter()) {
        if contact.in_contact() {
            sum += wheel.creep.shear_modulus
                * contact.semi_axis_a
                * contact.semi_axis_b
                * wheel.creep.coefficients.c22
                * wheel.radius
                * wheel.radius;
        }
    }
    sum / (model.speed() * p.wheelset_roll_inertia)
}

impl Simulation {
    /// Linear stability of the RK4 step at the current state and speed (`None` with
    /// DOPRI5, which adapts its step, and when the eigenvalues cannot be computed: see
    /// [`Simulation::checked_rk4_stability`]). See [`Rk4Stability`].
    pub fn rk4_stability(&self) -> Option<Rk4Stability> {
        self.checked_rk4_stability().ok().flatten()
    }

    /// As [`Simulation::rk4_stability`], with the reason when the check cannot be made: a
    /// non-finite time, state or Jacobian entry is refused before the eigenvalue iteration
    /// starts, and that iteration is bounded ([`crate::solver::bounded_eigenvalues`]).
    pub fn checked_rk4_stability(&self) -> Result<Option<Rk4Stability>, SolverError> {
        let Integrator::Rk4(rk4) = &self.integrator else {
            return Ok(None);
        };
        if self.track.is_some() {
            // The discrete track is stepped exactly and the wheelset implicitly: no RK4
            // stability limit (docs/track.md, section 8).
            return Ok(None);
        }
        rk4_stability_at(&self.model, self.time, &self.state, rk4.step_size()).map(Some)
    }
}

/// The automatic RK4 step for the model linearised at its static equilibrium: the
/// smallest of [`FAST_RK4_STEP`], [`AUTO_STEP_RESOLUTION`] over the spectral radius (the
/// fastest mode resolved as finely as in the default passage at [`FAST_RK4_STEP`], where the
/// peak normal forces are within 0.1 %) and the suggested step of the stability check (half
/// the limit); each bound that is not finite and positive is left out.
pub fn automatic_step(stability: &Rk4Stability) -> f64 {
    let resolution = AUTO_STEP_RESOLUTION / stability.spectral_radius;
    [resolution, stability.suggested_step()]
        .into_iter()
        .filter(|h| h.is_finite() && *h > 0.0)
        .fold(FAST_RK4_STEP, f64::min)
}

/// [`Rk4Stability`] of step `step` (s) for `model` linearised at `(t, x)`. Refuses a
/// non-finite `t` or `x` ([`SolverError::NonFiniteInitialState`]) and a Jacobian that is
/// not finite or whose eigenvalues do not converge ([`SolverError::Eigenvalues`]).
pub fn rk4_stability_at(
    model: &WheelsetTrack,
    t: f64,
    x: &State,
    step: f64,
) -> Result<Rk4Stability, SolverError> {
    if !t.is_finite() || x.iter().any(|v| !v.is_finite()) {
        return Err(SolverError::NonFiniteInitialState { time: t });
    }
    let j = jacobian(model, t, x);
    let eigenvalues = bounded_eigenvalues(&j)?;
    let (max_stable_step, limiting) = rk4_max_stable_step(eigenvalues.iter().copied());
    let limiting = limiting.unwrap_or_default();
    let spectral_radius = eigenvalues.iter().map(|l| l.norm()).fold(0.0, f64::max);
    Ok(Rk4Stability {
        step,
        speed: model.speed(),
        time: t,
        limiting_eigenvalue: limiting,
        max_stable_step,
        amplification: crate::solver::rk4_amplification(limiting * step).norm(),
        spectral_radius,
        creep_roll_rate: creep_roll_rate(model, t, x),
    })
}
