//! `Vehicle.so` (built as `libvehicle_cdylib.so`; `cargo fmu --vehicle` packages it): the 44
//! FMI 2.0 C symbols (Co-Simulation and Model Exchange) for [`vehicle_fmu::VehicleSlave`]. Only this crate is a `cdylib`, and
//! nothing links it as a library, so the symbols never meet another FMU's.

fmi2_export::export_fmi2!(vehicle_fmu::VehicleSlave, model_exchange);
