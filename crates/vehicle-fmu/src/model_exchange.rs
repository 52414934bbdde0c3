//! Vehicle.fmu's FMI 2.0 Model Exchange (docs/model_exchange.md, "Vehicle.fmu"): the
//! importer integrates the vehicle's six states with its own solver.
//!
//! Everything but the declaration and the nominals comes from the variable table: the
//! states are the rows `state.*` (getters and setters of the state vector), their
//! derivatives the rows `der(state.*)` (`VehicleDynamics::derivative` under the primary
//! forces as set), `fmi2SetTime` the setter of the row `time`; the trait's defaults read
//! and write them. No event indicators: the vehicle is linear (springs and dampers of
//! constant rate, forces as inputs), with nothing that switches.

use fmi2_export::model_exchange::{
    Dependencies, ModelExchange, ModelExchangeInfo, OutputDependencies,
};
use wheelrail::coupled::{PHI_B, VEHICLE_STATES, Z_B, Z_C};

use crate::slave::{vr, VehicleSlave};

/// Value reference of the row of state `x[k]` is `FIRST_STATE + k`.
pub const FIRST_STATE: u32 = 1200;
/// Value reference of the row of `der(x[k])` is `FIRST_DERIVATIVE + k`.
pub const FIRST_DERIVATIVE: u32 = 1220;

/// Index of the velocity of displacement `k` in the state vector.
const V: usize = 3;

/// Value reference of the state row of `x[k]`.
const fn x(k: usize) -> u32 {
    FIRST_STATE + k as u32
}

/// Value reference of the row of `der(x[k])`.
const fn der(k: usize) -> u32 {
    FIRST_DERIVATIVE + k as u32
}

/// The knowns of the car body's acceleration `z_c''`: the secondary springs' sum `Q_L +
/// Q_R = -2 k_2 (z_c - z_b) - 2 c_2 (v_c - v_b)`, in which the roll `+-d_2 phi_b` cancels.
const COACH: [u32; 4] = [x(Z_B), x(Z_C), x(V + Z_B), x(V + Z_C)];
/// The knowns of the bogie frame's bounce acceleration `z_b''`: those of the car body and
/// the primary forces.
const BOUNCE: [u32; 6] = [
    x(Z_B),
    x(Z_C),
    x(V + Z_B),
    x(V + Z_C),
    vr::F_LEFT,
    vr::F_RIGHT,
];
/// The knowns of the roll acceleration `phi_b''`: `d_s (F_L - F_R) - d_2 (Q_L - Q_R)`, in
/// which the bounces cancel.
const ROLL: [u32; 4] = [x(PHI_B), x(V + PHI_B), vr::F_LEFT, vr::F_RIGHT];
/// Every state (the secondary forces, each side, and the static forces).
const EVERY_STATE: [u32; VEHICLE_STATES] = [x(0), x(1), x(2), x(3), x(4), x(5)];

const fn dependencies(unknown: u32, knowns: &'static [u32]) -> Dependencies {
    Dependencies { unknown, knowns }
}

/// `ModelStructure/Derivatives` and `Outputs`: the structure of
/// `wheelrail::coupled::VehicleDynamics` (docs/coupling.md);
/// `tests/vehicle_model_exchange.rs` checks every entry by perturbation. No output
/// depends on an input (no direct feed-through).
static DEPENDENCIES: [Dependencies; 17] = [
    dependencies(der(Z_B), &[x(V + Z_B)]),
    dependencies(der(PHI_B), &[x(V + PHI_B)]),
    dependencies(der(Z_C), &[x(V + Z_C)]),
    dependencies(der(V + Z_B), &BOUNCE),
    dependencies(der(V + PHI_B), &ROLL),
    dependencies(der(V + Z_C), &COACH),
    dependencies(vr::BOGIE_LEFT_Z, &[x(Z_B), x(PHI_B)]),
    dependencies(vr::BOGIE_RIGHT_Z, &[x(Z_B), x(PHI_B)]),
    dependencies(vr::BOGIE_LEFT_V, &[x(V + Z_B), x(V + PHI_B)]),
    dependencies(vr::BOGIE_RIGHT_V, &[x(V + Z_B), x(V + PHI_B)]),
    dependencies(vr::BOGIE_Z, &[x(Z_B)]),
    dependencies(vr::BOGIE_PHI, &[x(PHI_B)]),
    dependencies(vr::COACH_Z, &[x(Z_C)]),
    dependencies(vr::SECONDARY_LEFT_F, &EVERY_STATE),
    dependencies(vr::SECONDARY_RIGHT_F, &EVERY_STATE),
    dependencies(vr::STATIC_LEFT_F, &EVERY_STATE),
    dependencies(vr::STATIC_RIGHT_F, &EVERY_STATE),
];

/// Vehicle.fmu's Model Exchange declaration: no event indicators, no
/// `fmi2CompletedIntegratorStep` needed, the dependencies of every derivative and output.
pub static MODEL_EXCHANGE: ModelExchangeInfo = ModelExchangeInfo {
    dependencies: &DEPENDENCIES,
    outputs: OutputDependencies::StatesAndDeclaredInputs,
    ..ModelExchangeInfo::new(0)
};

/// Nominal values of the six states, from the parameters alone (constant): the
/// displacements' scale is the static deflection of the secondary suspension under the
/// car body, `L = m_c g / (2 k_2)` (0.18 m with the defaults; the car body sits that far
/// below the bogie frame), the roll's `L / d_2`; the velocities' those times the car
/// body's bounce frequency on the secondary springs, `omega_c = sqrt(2 k_2 / m_c)` (7.3
/// rad/s): `L omega_c = g / omega_c` (1.34 m/s) is the speed the car body reaches when
/// dropped on its unloaded springs. An importer's absolute tolerance is `nominal x
/// relative tolerance` (FMI 2.0 section 3.2.2).
pub fn nominals(slave: &VehicleSlave, out: &mut [f64]) {
    let p = slave.parameters();
    let deflection = p.coach_mass * p.gravity / (2.0 * p.secondary_stiffness);
    let roll = deflection / p.secondary_half_distance;
    let omega = (2.0 * p.secondary_stiffness / p.coach_mass).sqrt();
    let scales = [deflection, roll, deflection];
    for (k, n) in out.iter_mut().enumerate().take(VEHICLE_STATES) {
        let scale = scales[k % V];
        let value = if k < V { scale } else { scale * omega };
        *n = if value.is_finite() && value > 0.0 {
            value
        } else {
            1.0
        };
    }
}

impl ModelExchange for VehicleSlave {
    fn model_exchange_info() -> &'static ModelExchangeInfo {
        &MODEL_EXCHANGE
    }

    fn nominals(&self, out: &mut [f64]) {
        nominals(self, out);
    }
}
