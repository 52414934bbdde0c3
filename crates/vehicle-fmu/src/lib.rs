//! # Vehicle.fmu
//!
//! The partner model of WheelRail (`docs/coupling.md`): the share of a railway vehicle that
//! one wheelset carries above its primary suspension (half a bogie frame in bounce and roll,
//! a quarter of the car body in bounce on the secondary suspension; Manchester benchmark
//! vehicle parameters). Its physics is [`wheelrail::coupled::VehicleDynamics`]; this crate
//! only adds the variable table and the [`CoSimSlave`](fmi2_export::slave::CoSimSlave)
//! implementation, exported through the same generic FMI 2.0 layer as WheelRail.fmu
//! (`fmi2-export`, which knows nothing about railways).
//!
//! Both FMI 2.0 interfaces: Co-Simulation (the FMU's own RK4) and Model Exchange (the
//! importer's solver, [`model_exchange`]; docs/model_exchange.md), from the one table.
//!
//! This library carries no C symbols, so it links next to WheelRail's slave (the coupled
//! tests, the packager). The shared library `Vehicle.so` is the one-line crate in `cdylib/`
//! (`fmi2_export::export_fmi2!(vehicle_fmu::VehicleSlave, model_exchange);`).

pub mod model_exchange;
mod slave;

pub use model_exchange::MODEL_EXCHANGE;
pub use slave::{model_info, VehicleSlave};

/// The 44 FMI 2.0 functions (Co-Simulation and Model Exchange) for [`VehicleSlave`], the
/// very code `Vehicle.so` exports (the same [`export_fmi2!`](fmi2_export::export_fmi2)
/// expansion), here without `#[no_mangle]`: Rust-callable, for tests that call the C API
/// as an importer would.
pub mod c_api {
    fmi2_export::export_fmi2!(@without_no_mangle crate::VehicleSlave, model_exchange);
}
