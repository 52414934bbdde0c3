//! The physics core: pure Rust, no FFI, usable as a library.
//!
//! - [`params`]: every parameter with unit, default and source.
//! - [`hertz`]: normal contact (seed eq. 1) and the contact ellipse.
//! - [`creep`]: creepages and creep forces (seed eq. 2-9, 15-17).
//! - [`profile`]: wheel irregularities (seed fig. 4).
//! - [`flat`]: the new, sharp-edged (chord) wheel flat.
//! - [`trajectory`]: the wheel-centre trajectory (rolling envelope) and the contact-patch filter.
//! - [`system`]: the equations of motion (seed eq. 10-20, corrected).
//! - [`equilibrium`]: the static equilibrium every run starts from.
//! - [`outputs`]: the per-instant outputs (seed fig. 5-10).
//! - [`linear`]: linearisation and natural frequencies.
//! - [`track`]: the discretely supported track; [`track_coupling`]: the wheelset over it.

pub mod creep;
pub mod equilibrium;
pub mod flat;
pub mod hertz;
pub mod linear;
pub mod outputs;
pub mod params;
pub mod profile;
pub mod system;
pub mod track;
pub mod track_coupling;
pub mod trajectory;

pub use equilibrium::{quasi_static_state, static_equilibrium, Equilibrium};
pub use outputs::{Outputs, WheelOutputs};
pub use params::{
    CurveDirection, IrregularityInput, IrregularitySpec, Parameters, StaticLoads, WheelParameters,
};
pub use system::{ModelError, State, WheelsetTrack, STATES};
