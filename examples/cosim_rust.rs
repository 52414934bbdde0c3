//! Couples the packaged `Vehicle.fmu` and `WheelRail.fmu` with the Rust `fmi` importer
//! (rust-fmi 0.8, a dev-dependency) and compares the contact forces with the monolithic
//! reference (`wheelrail::coupled::Monolithic`, both models in one ODE, in process).
//!
//! rust-fmi 0.8's safe `Instance` API has no `fmi2SetRealInputDerivatives` /
//! `fmi2GetRealOutputDerivatives`, and its component pointer is private. The crate does
//! expose the raw layer, though: `fmi::fmi2::binding` (the bindgen `Fmi2Binding`, a struct of
//! all 44 FMI 2.0 function pointers loaded from the FMU's shared library, obtained with
//! `FmiImport::binding`), `FmiImport::canonical_resource_path_string` and
//! `fmi::fmi2::CallbackFunctions`. This master therefore uses `fmi` to unpack the FMU and
//! read its model description, and drives each instance through its raw binding
//! ([`RawSlave`]), so it can run Gauss-Seidel both with zero-order hold and with first-order
//! input interpolation (the scheme of `examples/cosim_fmpy.py`).
//!
//! ```text
//! cargo fmu && cargo fmu --vehicle
//! cargo run --release --example cosim_rust [-- STEP_S STOP_S]
//! ```
//! Prints the rest found in initialization mode, the contact forces every 10 ms of the
//! interpolating run, and the largest |N - N_monolithic| of both schemes.

use std::ffi::CString;
use std::path::PathBuf;

use fmi::fmi2::binding::{self, Fmi2Binding};
use fmi::fmi2::import::Fmi2Import;
use fmi::fmi2::CallbackFunctions;
use fmi::import;
use fmi::traits::FmiImport;
use wheelrail::coupled::{Monolithic, VehicleParameters};
use wheelrail::model::params::CouplingMode;
use wheelrail_fmu::variables::Config;

type Error = Box<dyn std::error::Error>;

/// One co-simulation instance driven through the raw FMI 2.0 function pointers.
struct RawSlave {
    name: String,
    binding: Fmi2Binding,
    component: binding::fmi2Component,
    /// Must outlive the instance (FMI 2.0, 2.1.5: the FMU may keep the pointer).
    _callbacks: Box<CallbackFunctions>,
}

impl RawSlave {
    fn instantiate(import: &Fmi2Import, name: &str) -> Result<Self, Error> {
        let md = import.model_description();
        let cs = md.co_simulation.as_ref().ok_or("not a co-simulation FMU")?;
        let binding = import.binding(&cs.model_identifier)?;
        let callbacks = Box::<CallbackFunctions>::default();
        let c_name = CString::new(name)?;
        let guid = CString::new(md.guid.as_bytes())?;
        let resources = CString::new(import.canonical_resource_path_string())?;
        // SAFETY: all strings are NUL-terminated and live across the call; `callbacks` is
        // boxed and kept in the returned struct for the instance's lifetime.
        let component = unsafe {
            binding.fmi2Instantiate(
                c_name.as_ptr(),
                binding::fmi2Type_fmi2CoSimulation,
                guid.as_ptr(),
                resources.as_ptr(),
                &*callbacks as *const CallbackFunctions as *const _,
                0,
                0,
            )
        };
        if component.is_null() {
            return Err(format!("fmi2Instantiate({name}) returned NULL").into());
        }
        Ok(Self {
            name: name.to_owned(),
            binding,
            component,
            _callbacks: callbacks,
        })
    }

    fn check(&self, what: &str, status: binding::fmi2Status) -> Result<(), Error> {
        if status == binding::fmi2Status_fmi2OK || status == binding::fmi2Status_fmi2Warning {
            Ok(())
        } else {
            Err(format!("{}: {what} returned status {status}", self.name).into())
        }
    }

    fn setup(&mut self, t0: f64) -> Result<(), Error> {
        // SAFETY: `component` is a live instance of this binding (here and below).
        let s = unsafe {
            self.binding
                .fmi2SetupExperiment(self.component, 0, 0.0, t0, 0, 0.0)
        };
        self.check("fmi2SetupExperiment", s)
    }

    fn enter_initialization(&mut self) -> Result<(), Error> {
        let s = unsafe { self.binding.fmi2EnterInitializationMode(self.component) };
        self.check("fmi2EnterInitializationMode", s)
    }

    fn exit_initialization(&mut self) -> Result<(), Error> {
        let s = unsafe { self.binding.fmi2ExitInitializationMode(self.component) };
        self.check("fmi2ExitInitializationMode", s)
    }

    fn set_integer(&mut self, vr: &[u32], v: &[i32]) -> Result<(), Error> {
        assert_eq!(vr.len(), v.len());
        let s = unsafe {
            self.binding
                .fmi2SetInteger(self.component, vr.as_ptr(), vr.len(), v.as_ptr())
        };
        self.check("fmi2SetInteger", s)
    }

    fn set_real(&mut self, vr: &[u32], v: &[f64]) -> Result<(), Error> {
        assert_eq!(vr.len(), v.len());
        let s = unsafe {
            self.binding
                .fmi2SetReal(self.component, vr.as_ptr(), vr.len(), v.as_ptr())
        };
        self.check("fmi2SetReal", s)
    }

    fn get_real<const N: usize>(&mut self, vr: &[u32; N]) -> Result<[f64; N], Error> {
        let mut v = [0.0; N];
        let s = unsafe {
            self.binding
                .fmi2GetReal(self.component, vr.as_ptr(), N, v.as_mut_ptr())
        };
        self.check("fmi2GetReal", s)?;
        Ok(v)
    }

    /// First derivatives of real inputs (order 1): the FMU uses `u + u' (t - t_n)` over
    /// the next step.
    fn set_input_derivatives(&mut self, vr: &[u32], dv: &[f64]) -> Result<(), Error> {
        assert_eq!(vr.len(), dv.len());
        let order = vec![1; vr.len()];
        let s = unsafe {
            self.binding.fmi2SetRealInputDerivatives(
                self.component,
                vr.as_ptr(),
                vr.len(),
                order.as_ptr(),
                dv.as_ptr(),
            )
        };
        self.check("fmi2SetRealInputDerivatives", s)
    }

    /// First time derivatives of real outputs at the current communication point.
    fn output_derivatives<const N: usize>(&mut self, vr: &[u32; N]) -> Result<[f64; N], Error> {
        let order = [1; N];
        let mut v = [0.0; N];
        let s = unsafe {
            self.binding.fmi2GetRealOutputDerivatives(
                self.component,
                vr.as_ptr(),
                N,
                order.as_ptr(),
                v.as_mut_ptr(),
            )
        };
        self.check("fmi2GetRealOutputDerivatives", s)?;
        Ok(v)
    }

    fn do_step(&mut self, t: f64, h: f64) -> Result<(), Error> {
        let s = unsafe { self.binding.fmi2DoStep(self.component, t, h, 1) };
        self.check("fmi2DoStep", s)
    }
}

impl Drop for RawSlave {
    fn drop(&mut self) {
        // SAFETY: the instance is freed once, here; the library stays loaded (the
        // binding holds it) until after this call.
        unsafe {
            self.binding.fmi2Terminate(self.component);
            self.binding.fmi2FreeInstance(self.component);
        }
    }
}

fn vr(import: &Fmi2Import, name: &str) -> Result<u32, Error> {
    import
        .model_description()
        .model_variables
        .variables
        .iter()
        .find(|v| v.name == name)
        .map(|v| v.value_reference)
        .ok_or_else(|| format!("{name} not in the model description").into())
}

/// Value references of the exchanged variables.
struct Refs {
    wr_z: [u32; 2],
    wr_v: [u32; 2],
    wr_f: [u32; 2],
    wr_n: [u32; 2],
    wr_k: [u32; 1],
    wr_mode: u32,
    wr_step: u32,
    ve_z: [u32; 2],
    ve_v: [u32; 2],
    ve_f: [u32; 2],
    ve_init: [u32; 2],
    ve_static: [u32; 2],
}

impl Refs {
    fn new(wr: &Fmi2Import, ve: &Fmi2Import) -> Result<Self, Error> {
        let w = |a: &str, b: &str| -> Result<[u32; 2], Error> { Ok([vr(wr, a)?, vr(wr, b)?]) };
        let v = |a: &str, b: &str| -> Result<[u32; 2], Error> { Ok([vr(ve, a)?, vr(ve, b)?]) };
        Ok(Self {
            wr_z: w("bogie.left.z", "bogie.right.z")?,
            wr_v: w("bogie.left.v", "bogie.right.v")?,
            wr_f: w("suspension.left.F", "suspension.right.F")?,
            wr_n: w("contact.left.N", "contact.right.N")?,
            wr_k: [vr(wr, "suspension.stiffness")?],
            wr_mode: vr(wr, "coupling.mode")?,
            wr_step: vr(wr, "solver.rk4_step")?,
            ve_z: v("bogie.left.z", "bogie.right.z")?,
            ve_v: v("bogie.left.v", "bogie.right.v")?,
            ve_f: v("suspension.left.F", "suspension.right.F")?,
            ve_init: v("init.bogie.left.z", "init.bogie.right.z")?,
            ve_static: v("static.left.F", "static.right.F")?,
        })
    }
}

/// Runs the pair for `stop` s at communication step `step`; returns the contact forces
/// (N) at t = 0, H, 2H, ..., stop and the number of initialization iterations.
fn cosimulate(
    wr_import: &Fmi2Import,
    ve_import: &Fmi2Import,
    r: &Refs,
    step: f64,
    stop: f64,
    interpolate: bool,
) -> Result<(Vec<[f64; 2]>, usize), Error> {
    let mut wr = RawSlave::instantiate(wr_import, "wheelrail")?;
    let mut ve = RawSlave::instantiate(ve_import, "vehicle")?;
    wr.set_integer(&[r.wr_mode], &[1])?;
    // The reference's RK4 step inside WheelRail (the default is automatic, 1.25e-4 s), so
    // that the comparison measures the coupling's error, not the subsystem integrator's.
    wr.set_real(&[r.wr_step], &[1e-5])?;
    for s in [&mut wr, &mut ve] {
        s.setup(0.0)?;
        s.enter_initialization()?;
    }
    // fmi2GetReal is not allowed before initialization mode (FMI 2.0, 4.2.4).
    let k = wr.get_real(&r.wr_k)?[0];

    // Rest position: the fixed point of docs/coupling.md, "Initialization".
    let mut z = [-0.04; 2];
    let mut iterations = 0;
    loop {
        ve.set_real(&r.ve_init, &z)?;
        wr.set_real(&r.wr_z, &ve.get_real(&r.ve_z)?)?;
        wr.set_real(&r.wr_v, &ve.get_real(&r.ve_v)?)?;
        let f = wr.get_real(&r.wr_f)?;
        let target = ve.get_real(&r.ve_static)?;
        let worst = (f[0] - target[0]).abs().max((f[1] - target[1]).abs());
        if worst < 1e-9 * (target[0] + target[1]) {
            break;
        }
        if iterations > 50 {
            return Err(format!("initialization did not converge ({worst} N)").into());
        }
        for i in 0..2 {
            z[i] += (f[i] - target[i]) / k;
        }
        iterations += 1;
    }
    for s in [&mut wr, &mut ve] {
        s.exit_initialization()?;
    }

    let n_steps = (stop / step).round() as usize;
    let mut forces = Vec::with_capacity(n_steps + 1);
    for s in 0..n_steps {
        let t = s as f64 * step;
        // Exchange at t_n: vehicle (no feed-through) to WheelRail, WheelRail's forces back.
        let z0 = ve.get_real(&r.ve_z)?;
        let v0 = ve.get_real(&r.ve_v)?;
        wr.set_real(&r.wr_z, &z0)?;
        wr.set_real(&r.wr_v, &v0)?;
        ve.set_real(&r.ve_f, &wr.get_real(&r.wr_f)?)?;
        if interpolate {
            // The vehicle's accelerations need the forces at t_n (set just above);
            // WheelRail's dF/dt needs the bogie accelerations.
            wr.set_input_derivatives(&r.wr_z, &ve.output_derivatives(&r.ve_z)?)?;
            wr.set_input_derivatives(&r.wr_v, &ve.output_derivatives(&r.ve_v)?)?;
            ve.set_input_derivatives(&r.ve_f, &wr.output_derivatives(&r.wr_f)?)?;
        }
        forces.push(wr.get_real(&r.wr_n)?);
        // Gauss-Seidel: the vehicle first ...
        ve.do_step(t, step)?;
        let z1 = ve.get_real(&r.ve_z)?;
        let v1 = ve.get_real(&r.ve_v)?;
        // ... then WheelRail, its inputs either held at the vehicle's t_{n+1} values
        // (zero-order hold) or interpolated linearly from t_n to them.
        if interpolate {
            let slope = |a: [f64; 2], b: [f64; 2]| [(b[0] - a[0]) / step, (b[1] - a[1]) / step];
            wr.set_input_derivatives(&r.wr_z, &slope(z0, z1))?;
            wr.set_input_derivatives(&r.wr_v, &slope(v0, v1))?;
        } else {
            wr.set_real(&r.wr_z, &z1)?;
            wr.set_real(&r.wr_v, &v1)?;
        }
        wr.do_step(t, step)?;
    }
    forces.push(wr.get_real(&r.wr_n)?);
    Ok((forces, iterations))
}

fn main() -> Result<(), Error> {
    let args: Vec<f64> = std::env::args()
        .skip(1)
        .filter_map(|a| a.parse().ok())
        .collect();
    let step = args.first().copied().unwrap_or(2e-4);
    let stop = args.get(1).copied().unwrap_or(0.1);
    let root = PathBuf::from(env!("CARGO_MANIFEST_DIR"));
    let fmu_dir = root.join("target/fmu");
    let wr_import: Fmi2Import = import::from_path(fmu_dir.join("WheelRail.fmu"))?;
    let ve_import: Fmi2Import = import::from_path(fmu_dir.join("Vehicle.fmu"))?;
    let refs = Refs::new(&wr_import, &ve_import)?;

    // Monolithic reference at the communication points (RK4 at 1e-5 s, as tests/coupling.rs).
    let mut p = Config::default().effective_parameters();
    p.coupling_mode = CouplingMode::Coupled;
    let (mono, x0) = Monolithic::new(
        p,
        VehicleParameters::default(),
        Some(&root.join("resources")),
    )?;
    let reference: Vec<[f64; 2]> = mono
        .run(x0, 1e-5, step, stop)?
        .iter()
        .map(|(t, x)| mono.normal_forces(*t, x))
        .collect();

    let report = ((0.01 / step).round() as usize).max(1);
    let mut errors = Vec::new();
    for interpolate in [false, true] {
        let (forces, iterations) =
            cosimulate(&wr_import, &ve_import, &refs, step, stop, interpolate)?;
        if forces.len() != reference.len() {
            return Err(format!(
                "{} co-simulation points vs {} monolithic",
                forces.len(),
                reference.len()
            )
            .into());
        }
        if interpolate {
            println!(
                "rest found in {iterations} iterations: N = {:.3?} N",
                forces[0]
            );
            println!("Gauss-Seidel + interpolation, H = {step:e} s");
            println!("t (s)    N_left (N)    N_right (N)   N_left - N_left,monolithic (N)");
            for (s, (n, m)) in forces.iter().zip(&reference).enumerate() {
                if s % report == 0 || s + 1 == forces.len() {
                    let t = s as f64 * step;
                    println!("{t:.4}  {:.6e}  {:.6e}  {:+.3e}", n[0], n[1], n[0] - m[0]);
                }
            }
        }
        let worst = forces
            .iter()
            .zip(&reference)
            .map(|(n, m)| (n[0] - m[0]).abs().max((n[1] - m[1]).abs()))
            .fold(0.0f64, f64::max);
        errors.push(worst);
    }
    println!(
        "largest |N - N_monolithic| over [0, {stop}] s at H = {step:e} s: \
         Gauss-Seidel zero-order hold {:.3e} N, Gauss-Seidel + interpolation {:.3e} N",
        errors[0], errors[1]
    );
    // In the asymptotic range (H <= 4e-4 s for this scenario, docs/coupling.md section 6)
    // the second-order scheme must win; at 8e-4 s it does not yet (9.3 N vs 2.9 N).
    if step <= 4e-4 && errors[1] >= errors[0] {
        return Err("input interpolation did not reduce the coupling error".into());
    }
    Ok(())
}
