//! WheelRail's FMI 2.0 Model Exchange (docs/model_exchange.md): the importer integrates the
//! model's twelve states with its own solver.
//!
//! The state vector is the model's own, `x` of `wheelrail::model::system` (wheelset bounce
//! and roll, both rails, sleeper bounce and roll, then their velocities), exposed as the
//! rows `state.*` with their derivatives `der(state.*)` (the block "Model Exchange" of
//! `rows.rs`). The derivatives are `WheelsetTrack::derivative` of the running
//! `Simulation` at the time and states the importer set, with the inputs as set (no
//! extrapolation: Model Exchange inputs are continuous-time values the importer sets at
//! every evaluation); the distance rolled is the function of time `s(t)` the model keeps
//! in both interfaces. Event indicators: the two contact penetrations, so that an importer
//! stops at every loss and recovery of contact (where the normal force `K_H delta^(3/2)`
//! has a kink).
//!
//! The state count is fixed at 12 by the model description. A track model with another
//! number of states is offered through Co-Simulation only (docs/model_exchange.md).

use fmi2_export::model_exchange::{
    Dependencies, EventInfo, ModelExchange, ModelExchangeInfo, OutputDependencies,
};
use fmi2_export::slave::{Interface, Log, SlaveError};
use wheelrail::model::system::{State, DOF, PHI_S, PHI_W, STATES, Z_RL, Z_RR, Z_S, Z_W};

use super::{vr, WheelRailSlave};

/// Value reference of the row of state `x[k]` is `FIRST_STATE + k`.
pub const FIRST_STATE: u32 = 1200;
/// Value reference of the row of `der(x[k])` is `FIRST_DERIVATIVE + k`.
pub const FIRST_DERIVATIVE: u32 = 1220;

/// Value reference of the state row of `x[k]`.
const fn x(k: usize) -> u32 {
    FIRST_STATE + k as u32
}

/// Value reference of the row of `der(x[k])`.
const fn der(k: usize) -> u32 {
    FIRST_DERIVATIVE + k as u32
}

/// The six inputs (bogie z and v, external force, left and right).
const INPUTS: [u32; 6] = [
    vr::BOGIE_LEFT_Z,
    vr::BOGIE_RIGHT_Z,
    vr::BOGIE_LEFT_V,
    vr::BOGIE_RIGHT_V,
    vr::SUSPENSION_LEFT_F_EXT,
    vr::SUSPENSION_RIGHT_F_EXT,
];

/// The knowns of the wheelset's accelerations besides `own_velocity`: its displacements
/// (suspension, curve term, contacts), both rails (contacts) and the inputs (suspension).
/// The suspensions act at `+-d_s` with equal stiffness and damping, so the roll rate
/// cancels from the bounce and the bounce velocity from the roll: the bounce depends on
/// its own velocity only, the roll on its rate only (which the creepages add).
const fn wheelset_knowns(own_velocity: usize) -> [u32; 11] {
    [
        x(Z_W),
        x(PHI_W),
        x(Z_RL),
        x(Z_RR),
        x(DOF + own_velocity),
        INPUTS[0],
        INPUTS[1],
        INPUTS[2],
        INPUTS[3],
        INPUTS[4],
        INPUTS[5],
    ]
}

const BOUNCE_KNOWNS: [u32; 11] = wheelset_knowns(Z_W);
const ROLL_KNOWNS: [u32; 11] = wheelset_knowns(PHI_W);

/// The knowns of rail `i`'s acceleration: the contact (wheelset displacements and the
/// rail), the pad (rail and sleeper, displacements and velocities).
const fn rail_knowns(i: usize) -> [u32; 8] {
    [
        x(Z_W),
        x(PHI_W),
        x(Z_RL + i),
        x(Z_S),
        x(PHI_S),
        x(DOF + Z_RL + i),
        x(DOF + Z_S),
        x(DOF + PHI_S),
    ]
}

/// The knowns of the sleeper's bounce (`own` = `Z_S`) or roll (`PHI_S`) acceleration:
/// both rails through the pads, and its own displacement and velocity of that motion (the
/// pads and ballast springs act in symmetric pairs, so the other motion cancels).
const fn sleeper_knowns(own: usize) -> [u32; 6] {
    [
        x(Z_RL),
        x(Z_RR),
        x(own),
        x(DOF + Z_RL),
        x(DOF + Z_RR),
        x(DOF + own),
    ]
}

const SLEEPER_BOUNCE_KNOWNS: [u32; 6] = sleeper_knowns(Z_S);
const SLEEPER_ROLL_KNOWNS: [u32; 6] = sleeper_knowns(PHI_S);

const RAIL_LEFT_KNOWNS: [u32; 8] = rail_knowns(0);
const RAIL_RIGHT_KNOWNS: [u32; 8] = rail_knowns(1);

/// `ModelStructure/Derivatives`: `der(x[k]) = x[k + 6]` for the displacements; the
/// accelerations as below (the structure of `WheelsetTrack::derivative`, docs/model.md
/// section 3; `tests/fmi2_model_exchange.rs` checks it against the model by perturbation).
static DEPENDENCIES: [Dependencies; STATES] = [
    Dependencies {
        unknown: der(Z_W),
        knowns: &[x(DOF + Z_W)],
    },
    Dependencies {
        unknown: der(PHI_W),
        knowns: &[x(DOF + PHI_W)],
    },
    Dependencies {
        unknown: der(Z_RL),
        knowns: &[x(DOF + Z_RL)],
    },
    Dependencies {
        unknown: der(Z_RR),
        knowns: &[x(DOF + Z_RR)],
    },
    Dependencies {
        unknown: der(Z_S),
        knowns: &[x(DOF + Z_S)],
    },
    Dependencies {
        unknown: der(PHI_S),
        knowns: &[x(DOF + PHI_S)],
    },
    Dependencies {
        unknown: der(DOF + Z_W),
        knowns: &BOUNCE_KNOWNS,
    },
    Dependencies {
        unknown: der(DOF + PHI_W),
        knowns: &ROLL_KNOWNS,
    },
    Dependencies {
        unknown: der(DOF + Z_RL),
        knowns: &RAIL_LEFT_KNOWNS,
    },
    Dependencies {
        unknown: der(DOF + Z_RR),
        knowns: &RAIL_RIGHT_KNOWNS,
    },
    Dependencies {
        unknown: der(DOF + Z_S),
        knowns: &SLEEPER_BOUNCE_KNOWNS,
    },
    Dependencies {
        unknown: der(DOF + PHI_S),
        knowns: &SLEEPER_ROLL_KNOWNS,
    },
];

/// WheelRail's Model Exchange declaration: two event indicators (the penetrations), no
/// `fmi2CompletedIntegratorStep` needed, the derivatives' dependencies; every output may
/// depend on every state and on the inputs it feeds through directly in Co-Simulation
/// (`suspension.*.F` on `bogie.*.z/v`), so the direct feed-through a Co-Simulation master
/// reads stays what it was.
pub static MODEL_EXCHANGE: ModelExchangeInfo = ModelExchangeInfo {
    dependencies: &DEPENDENCIES,
    outputs: OutputDependencies::StatesAndDeclaredInputs,
    ..ModelExchangeInfo::new(2)
};

/// Nominal values of the twelve states (`fmi2GetNominalsOfContinuousStates`), from the
/// parameters alone (so they exist before the simulation is built and never change): the
/// displacements' scale is the static deflection of the rail under one wheel's load,
/// `L = W (1/k_pad + 1/k_ballast)` with `W` the static load per wheel (suspension loads and
/// the wheelset's weight, halved), ~1.5 mm with the defaults (docs/results.md); the rolls'
/// scale `L / d_r` (the roll that moves a rail seat by `L`); the velocities' scale `L
/// omega_pad` with `omega_pad = sqrt(k_pad / M_r)`, the rail's natural frequency on its pad
/// (~960 rad/s), the fastest mode that moves the rail by `L`. An importer's absolute
/// tolerance is `nominal x relative tolerance` (FMI 2.0 section 3.2.2).
pub(super) fn nominals(slave: &WheelRailSlave, out: &mut [f64]) {
    let p = slave.config.effective_parameters();
    let (fa, fb) = p.static_suspension_loads();
    let load = 0.5 * (fa + fb + p.wheelset_weight());
    // Floors for a degenerate configuration: a deflection of at least 1 um.
    let deflection = (load * (1.0 / p.pad_stiffness + 1.0 / p.ballast_stiffness)).max(1e-6);
    let roll = deflection / p.rail_seat_half_distance;
    let omega = (p.pad_stiffness / p.rail_mass).sqrt();
    let scales = [deflection, roll, deflection, deflection, deflection, roll];
    for (k, n) in out.iter_mut().enumerate().take(STATES) {
        let scale = scales[k % DOF];
        *n = if k < DOF { scale } else { scale * omega };
        if !(n.is_finite() && *n > 0.0) {
            *n = 1.0;
        }
    }
}

impl WheelRailSlave {
    /// `x[k]` of the running simulation (built first when needed, see `prepare`).
    pub(super) fn state_value(&self, k: usize) -> f64 {
        self.simulation
            .as_ref()
            .map_or(f64::NAN, |sim| sim.state()[k])
    }

    /// `der(x[k])`: `WheelsetTrack::derivative` at the simulation's time and state, with
    /// the inputs synchronized by `prepare`.
    pub(super) fn state_derivative(&self, k: usize) -> f64 {
        self.simulation.as_ref().map_or(f64::NAN, |sim| {
            sim.model.derivative(sim.time(), sim.state())[k]
        })
    }

    /// The simulation with the inputs as set now, at its own time (what the derivatives
    /// and the event indicators read).
    fn synchronized(&mut self) -> Result<&mut wheelrail::simulation::Simulation, SlaveError> {
        let inputs = self.inputs;
        let sim = self.ensure_simulation()?;
        sim.model.inputs = wheelrail::model::system::Inputs {
            reference_time: sim.time(),
            ..inputs
        };
        Ok(sim)
    }

    /// Logs a change of contact since the last event (category logContact), as
    /// Co-Simulation does after a step.
    fn log_contact_changes(&mut self, log: &mut dyn Log) -> Result<(), SlaveError> {
        let sim = self.synchronized()?;
        let t = sim.time();
        let forces = sim.model.forces(t, sim.state());
        let contact = [
            forces.contact[0].in_contact(),
            forces.contact[1].in_contact(),
        ];
        self.record_contact(contact, || format!("at t = {t} s"), log);
        Ok(())
    }

    /// Whether this instance serves Model Exchange.
    pub(super) fn is_model_exchange(&self) -> bool {
        self.interface == Interface::ModelExchange
    }
}

impl ModelExchange for WheelRailSlave {
    fn model_exchange_info() -> &'static ModelExchangeInfo {
        &MODEL_EXCHANGE
    }

    fn set_time(&mut self, time: f64) -> Result<(), SlaveError> {
        let sim = self.ensure_simulation()?;
        let state = *sim.state();
        sim.set_time_and_state(time, state);
        self.cached = None;
        Ok(())
    }

    fn continuous_states(&mut self, x: &mut [f64]) -> Result<(), SlaveError> {
        let sim = self.ensure_simulation()?;
        x.copy_from_slice(sim.state().as_slice());
        Ok(())
    }

    fn set_continuous_states(&mut self, x: &[f64]) -> Result<(), SlaveError> {
        let sim = self.ensure_simulation()?;
        let time = sim.time();
        sim.set_time_and_state(time, State::from_column_slice(x));
        self.cached = None;
        Ok(())
    }

    fn derivatives(&mut self, dx: &mut [f64]) -> Result<(), SlaveError> {
        let sim = self.synchronized()?;
        dx.copy_from_slice(sim.model.derivative(sim.time(), sim.state()).as_slice());
        Ok(())
    }

    /// The penetrations `delta = z_r - z_wheel - eps` of the left and right contact
    /// (`contact.*.penetration`): positive in contact, a sign change at contact loss and
    /// recovery.
    fn event_indicators(&mut self, z: &mut [f64]) -> Result<(), SlaveError> {
        let sim = self.synchronized()?;
        let forces = sim.model.forces(sim.time(), sim.state());
        z[0] = forces.contact[0].penetration;
        z[1] = forces.contact[1].penetration;
        Ok(())
    }

    fn nominals(&self, out: &mut [f64]) {
        nominals(self, out);
    }

    /// An event is a contact change (or an input or parameter change the importer makes in
    /// Event Mode): nothing is discrete, no state jumps; the contact change is logged.
    /// The next time event is the next corner of a contact input (the wheel-centre
    /// trajectory's slope jumps, known in advance: docs/model_exchange.md), where the
    /// right-hand side has a kink and Co-Simulation ends a step too.
    fn new_discrete_states(&mut self, log: &mut dyn Log) -> Result<EventInfo, SlaveError> {
        self.log_contact_changes(log)?;
        let next_event_time = self.ensure_simulation()?.next_corner_time();
        Ok(EventInfo {
            next_event_time,
            ..EventInfo::done(false)
        })
    }
}
