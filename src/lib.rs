//! # WheelRail
//!
//! Vertical/roll dynamics of one wheelset on a curved, ballasted track with nonlinear Hertz
//! normal contact and Kalker creep forces, after Otero Yugat, Martinez Miralles and De los
//! Santos (2009), formulated as `docs/model.md` derives. This crate is the model alone, a
//! pure library (no FFI); the workspace packages it as an FMI 2.0 Co-Simulation FMU
//! (`crates/wheelrail-fmu`, through the generic exporter `crates/fmi2-export`).
//!
//! Layers, data flowing one way:
//! - [`model`]: the physics core (pure Rust, no FFI): parameters, Hertz, creep, wheel
//!   profiles, equations of motion, static equilibrium, outputs.
//! - [`solver`]: RK4 and Dormand-Prince 5(4) over fixed-size vectors, no allocation per step.
//! - [`simulation`]: a model plus an integrator plus time bookkeeping; what the FMU steps.
//! - [`coupled`]: a partner vehicle model and the monolithic vehicle + track reference.
//! - [`names`]: the typed ids ([`names::ParamId`]) by which errors name parameters; a
//!   wrapper spells them with its own names (the FMU: its variable names).
//!
//! Outside this crate: `fmi2-export` (the generic FMI 2.0 layer and the model-description
//! writers), `wheelrail-fmu` and `vehicle-fmu` (each FMU's variable table and slave, and a
//! one-line `cdylib` crate exporting its C symbols).

pub mod coupled;
pub mod model;
pub mod names;
pub mod simulation;
pub mod solver;
