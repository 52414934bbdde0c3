//! FMI 3.0 Model Exchange of WheelRail and Vehicle, in-process, driven like a C importer
//! through the `fmi3*` functions of `export_fmi3!(S, model_exchange)` (expanded here
//! without `#[no_mangle]`: the code the shared libraries export), checked against the FMI
//! 2.0 Model Exchange functions of the same slaves (`wheelrail_fmu::c_api`,
//! `vehicle_fmu::c_api`):
//!
//! - an importer-side fixed-step RK4 through the fmi3 functions equals the same RK4
//!   through the fmi2 functions bit for bit, and WheelRail's agrees with its FMI 3.0
//!   Co-Simulation run;
//! - the hostile calls of the FMI 2.0 Model Exchange tests, on the FMI 3.0 side: null
//!   instances, the other interface's functions, calls outside their states, wrong array
//!   lengths (also huge, with null and with real buffers), null arrays and out-pointers,
//!   non-finite time and states; each refused with `fmi3Error`, logged naming the FMI 3.0
//!   function, and changing nothing;
//! - FMU states saved and restored exactly (in memory and serialized), refused across
//!   interfaces; directional derivatives equal the FMI 2.0 ones;
//! - the description's `ModelExchange` element, derivatives, event indicators and their
//!   variables agree with the table and the `ModelExchange` declaration.

mod fmi3_support;
mod hardening_support;

use std::ffi::{c_void, CString};
use std::ptr::{null, null_mut};

use fmi2_export::model_exchange::{continuous_states, ModelExchange};
use fmi2_export::slave::{CoSimSlave, ModelInfo};
use fmi2_export::types::{fmi2Component, fmi2EventInfo, fmi2ModelExchange, fmi2Status};
use fmi3_export::types::*;
use fmi3_support::{record, resources_path, Recorder};
use hardening_support::{callbacks, resources_uri, rk4_step, Recorder as Recorder2};
use vehicle_fmu::VehicleSlave;
use wheelrail_fmu::WheelRailSlave;

use fmi3Status::*;

mod w3 {
    fmi3_export::export_fmi3!(@without_no_mangle wheelrail_fmu::WheelRailSlave, model_exchange);
}
mod v3 {
    fmi3_export::export_fmi3!(@without_no_mangle vehicle_fmu::VehicleSlave, model_exchange);
}
use vehicle_fmu::c_api as v2;
use wheelrail_fmu::c_api as w2;

/// Value reference of `name` in `info`'s table (or the description's synthetic variables).
fn vr_of(info: &ModelInfo, name: &str) -> u32 {
    if let Some(k) = name
        .strip_prefix("eventIndicator[")
        .and_then(|r| r.strip_suffix(']'))
    {
        let me = if info.model_identifier == "WheelRail" {
            WheelRailSlave::model_exchange_info()
        } else {
            VehicleSlave::model_exchange_info()
        };
        let range = fmi3_export::event_indicator_value_references(info, Some(me)).unwrap();
        return range.start + k.parse::<u32>().unwrap() - 1;
    }
    info.variables
        .iter()
        .find(|v| v.name == name)
        .unwrap_or_else(|| panic!("{} has no variable {name:?}", info.model_name))
        .value_reference
}

/// One FMI 3.0 instance (of either interface) and its log.
struct Fmu3 {
    c: fmi3Instance,
    recorder: Box<Recorder>,
    info: &'static ModelInfo,
}

impl Fmu3 {
    fn log(&self) -> Vec<(fmi3Status, String, String)> {
        self.recorder.entries.lock().unwrap().clone()
    }
    fn vr(&self, name: &str) -> u32 {
        vr_of(self.info, name)
    }
    /// Asserts `status` is `fmi3Error` and the last message names `function` and contains
    /// every one of `words`.
    fn refused(&self, status: fmi3Status, function: &str, words: &[&str]) {
        assert_eq!(status, fmi3Error, "{function}: {:?}", self.log());
        let (s, _, message) = self.log().last().cloned().expect("a message");
        assert_eq!(s, fmi3Error, "{message}");
        assert!(
            message.starts_with(&format!("{function}: ")),
            "{message} does not name {function}"
        );
        for w in words {
            assert!(message.contains(w), "{message:?} lacks {w:?}");
        }
        assert!(!message.contains("fmi2"), "FMI 2.0 terms in {message:?}");
    }
}

/// Instantiates, initializes and iterates an FMI 3.0 Model Exchange instance into
/// Continuous-Time Mode; the model's functions are the macro's `$m` module.
macro_rules! me3 {
    ($m:ident, $slave:ty) => {{
        let recorder = Box::<Recorder>::default();
        let info = <$slave as CoSimSlave>::model_info();
        let token = CString::new(fmi3_export::instantiation_token_with(
            info,
            Some(<$slave as ModelExchange>::model_exchange_info()),
        ))
        .unwrap();
        let name = CString::new("me3").unwrap();
        let resources = CString::new(resources_path()).unwrap();
        let c = unsafe {
            $m::fmi3InstantiateModelExchange(
                name.as_ptr(),
                token.as_ptr(),
                resources.as_ptr(),
                0,
                0,
                &*recorder as *const Recorder as *mut c_void,
                Some(record),
            )
        };
        assert!(!c.is_null(), "{:?}", recorder.entries);
        Fmu3 { c, recorder, info }
    }};
}

/// `fmi3EnterInitializationMode` .. `fmi3EnterContinuousTimeMode` with one event
/// iteration, asserting each status.
macro_rules! start3 {
    ($m:ident, $fmu:expr, $stop:expr) => {{
        let f: &Fmu3 = $fmu;
        #[allow(unused_unsafe)]
        let () = unsafe {
            assert_eq!(
                $m::fmi3EnterInitializationMode(f.c, 0, 0.0, 0.0, 1, $stop),
                fmi3OK,
                "{:?}",
                f.log()
            );
            assert_eq!($m::fmi3ExitInitializationMode(f.c), fmi3OK, "{:?}", f.log());
            let mut flags = [true; 5];
            let mut next = f64::NAN;
            let [a, b, c, d, e] = &mut flags;
            assert_eq!(
                $m::fmi3UpdateDiscreteStates(f.c, a, b, c, d, e, &mut next),
                fmi3OK
            );
            assert_eq!(flags[..4], [false; 4], "no further update");
            // A time event (WheelRail: the next corner of the wheel-centre trajectory) is
            // ahead and finite; without one, nextEventTime is written as 0.
            if flags[4] {
                assert!(next.is_finite() && next > 0.0, "{next}");
            } else {
                assert_eq!(next, 0.0);
            }
            assert_eq!($m::fmi3EnterContinuousTimeMode(f.c), fmi3OK);
        };
    }};
}

/// An FMI 2.0 Model Exchange instance of the same model through `$m2`, in Continuous-Time
/// Mode.
macro_rules! me2 {
    ($m2:ident, $guid:expr, $recorder:expr, $stop:expr) => {{
        let name = CString::new("me2").unwrap();
        let guid = CString::new($guid).unwrap();
        let uri = CString::new(resources_uri()).unwrap();
        let cb = callbacks($recorder);
        unsafe {
            let c = $m2::fmi2Instantiate(
                name.as_ptr(),
                fmi2ModelExchange,
                guid.as_ptr(),
                uri.as_ptr(),
                &cb,
                0,
                0,
            );
            assert!(!c.is_null());
            assert_eq!(
                $m2::fmi2SetupExperiment(c, 0, 0.0, 0.0, 1, $stop),
                fmi2Status::fmi2OK
            );
            assert_eq!($m2::fmi2EnterInitializationMode(c), fmi2Status::fmi2OK);
            assert_eq!($m2::fmi2ExitInitializationMode(c), fmi2Status::fmi2OK);
            let mut event = fmi2EventInfo {
                newDiscreteStatesNeeded: 0,
                terminateSimulation: 0,
                nominalsOfContinuousStatesChanged: 0,
                valuesOfContinuousStatesChanged: 0,
                nextEventTimeDefined: 0,
                nextEventTime: 0.0,
            };
            assert_eq!(
                $m2::fmi2NewDiscreteStates(c, &mut event),
                fmi2Status::fmi2OK
            );
            assert_eq!($m2::fmi2EnterContinuousTimeMode(c), fmi2Status::fmi2OK);
            c
        }
    }};
}

/// The importer's fixed-step RK4 (steps `dt`, outputs every `h` up to `stop`) through the
/// FMI 3.0 functions of `$m3` and the FMI 2.0 functions of `$m2`: the state vectors and
/// `$output` at every communication point, per interface.
macro_rules! rk4_both {
    ($m3:ident, $m2:ident, $slave:ty, $guid:expr, $output:expr, $stop:expr, $h:expr, $dt:expr) => {{
        let (stop, h, dt): (f64, f64, f64) = ($stop, $h, $dt);
        let fmu = me3!($m3, $slave);
        start3!($m3, &fmu, stop);
        let mut nx = usize::MAX;
        assert_eq!(
            unsafe { $m3::fmi3GetNumberOfContinuousStates(fmu.c, &mut nx) },
            fmi3OK
        );
        let info = <$slave as CoSimSlave>::model_info();
        assert_eq!(nx, continuous_states(info).count());
        let out = fmu.vr($output);
        let recorder2 = Recorder2::default();
        let c2: fmi2Component = me2!($m2, $guid, &recorder2, stop);

        let mut x3 = vec![f64::NAN; nx];
        let mut x2 = vec![f64::NAN; nx];
        unsafe {
            assert_eq!(
                $m3::fmi3GetContinuousStates(fmu.c, x3.as_mut_ptr(), nx),
                fmi3OK
            );
            assert_eq!(
                $m2::fmi2GetContinuousStates(c2, x2.as_mut_ptr(), nx),
                fmi2Status::fmi2OK
            );
        }
        let rhs3 = |t: f64, x: &[f64]| unsafe {
            assert_eq!($m3::fmi3SetTime(fmu.c, t), fmi3OK);
            assert_eq!(
                $m3::fmi3SetContinuousStates(fmu.c, x.as_ptr(), x.len()),
                fmi3OK
            );
            let mut dx = vec![f64::NAN; x.len()];
            assert_eq!(
                $m3::fmi3GetContinuousStateDerivatives(fmu.c, dx.as_mut_ptr(), dx.len()),
                fmi3OK,
                "{:?}",
                fmu.log()
            );
            dx
        };
        let rhs2 = |t: f64, x: &[f64]| unsafe {
            assert_eq!($m2::fmi2SetTime(c2, t), fmi2Status::fmi2OK);
            assert_eq!(
                $m2::fmi2SetContinuousStates(c2, x.as_ptr(), x.len()),
                fmi2Status::fmi2OK
            );
            let mut dx = vec![f64::NAN; x.len()];
            assert_eq!(
                $m2::fmi2GetDerivatives(c2, dx.as_mut_ptr(), dx.len()),
                fmi2Status::fmi2OK
            );
            dx
        };
        let get3 = |vr: u32| unsafe {
            let mut v = f64::NAN;
            assert_eq!($m3::fmi3GetFloat64(fmu.c, &vr, 1, &mut v, 1), fmi3OK);
            v
        };
        let get2 = |vr: u32| unsafe {
            let mut v = f64::NAN;
            assert_eq!($m2::fmi2GetReal(c2, &vr, 1, &mut v), fmi2Status::fmi2OK);
            v
        };
        let (mut xs3, mut xs2) = (vec![x3.clone()], vec![x2.clone()]);
        let (mut ys3, mut ys2) = (vec![get3(out)], vec![get2(out)]);
        let steps = (stop / h).round() as usize;
        let substeps = (h / dt).round() as usize;
        for k in 0..steps {
            for j in 0..substeps {
                let t = k as f64 * h + j as f64 * dt;
                rk4_step(&rhs3, t, &mut x3, dt);
                rk4_step(&rhs2, t, &mut x2, dt);
            }
            let t = (k + 1) as f64 * h;
            unsafe {
                assert_eq!($m3::fmi3SetTime(fmu.c, t), fmi3OK);
                assert_eq!($m3::fmi3SetContinuousStates(fmu.c, x3.as_ptr(), nx), fmi3OK);
                let (mut enter, mut terminate) = (true, true);
                assert_eq!(
                    $m3::fmi3CompletedIntegratorStep(fmu.c, 1, &mut enter, &mut terminate),
                    fmi3OK
                );
                assert!(!enter && !terminate);
                assert_eq!($m2::fmi2SetTime(c2, t), fmi2Status::fmi2OK);
                assert_eq!(
                    $m2::fmi2SetContinuousStates(c2, x2.as_ptr(), nx),
                    fmi2Status::fmi2OK
                );
            }
            xs3.push(x3.clone());
            xs2.push(x2.clone());
            ys3.push(get3(out));
            ys2.push(get2(out));
        }
        unsafe {
            assert_eq!($m3::fmi3Terminate(fmu.c), fmi3OK);
            $m3::fmi3FreeInstance(fmu.c);
            $m2::fmi2FreeInstance(c2);
        }
        (xs3, xs2, ys3, ys2)
    }};
}

#[test]
fn wheelrail_rk4_through_fmi3_equals_fmi2_model_exchange_and_agrees_with_co_simulation() {
    let (stop, h, dt) = (0.03, 1e-4, 1e-5);
    let n_left = "contact.left.N";
    let (xs3, xs2, ys3, ys2) = rk4_both!(
        w3,
        w2,
        WheelRailSlave,
        wheelrail_fmu::guid(),
        n_left,
        stop,
        h,
        dt
    );
    // The same model code behind both layers, the same RK4: bit for bit.
    assert_eq!(xs3, xs2, "states");
    assert_eq!(ys3, ys2, "{n_left}");

    // FMI 3.0 Co-Simulation of the same FMU (the same token) over the same grid.
    let info = wheelrail_fmu::model_info();
    let cs = wheelrail_cs();
    let c = cs.c;
    let vr = vr_of(info, n_left);
    let mut worst: f64 = 0.0;
    unsafe {
        // The importer's RK4 step inside Co-Simulation too (the default is automatic).
        let step = vr_of(info, "solver.rk4_step");
        assert_eq!(w3::fmi3SetFloat64(c, &step, 1, &dt, 1), fmi3OK);
        assert_eq!(
            w3::fmi3EnterInitializationMode(c, 0, 0.0, 0.0, 1, stop),
            fmi3OK
        );
        assert_eq!(w3::fmi3ExitInitializationMode(c), fmi3OK);
        let steps = (stop / h).round() as usize;
        for k in 0..=steps {
            if k > 0 {
                let (mut e, mut t, mut r, mut last) = (true, true, true, 0.0);
                let s = w3::fmi3DoStep(
                    c,
                    (k - 1) as f64 * h,
                    h,
                    1,
                    &mut e,
                    &mut t,
                    &mut r,
                    &mut last,
                );
                assert_eq!(s, fmi3OK);
            }
            let mut n = f64::NAN;
            assert_eq!(w3::fmi3GetFloat64(c, &vr, 1, &mut n, 1), fmi3OK);
            worst = worst.max((n - ys3[k]).abs() / ys3[0]);
        }
        w3::fmi3FreeInstance(c);
    }
    println!(
        "WheelRail FMI 3.0 ME (importer RK4, dt {dt} s) vs FMI 3.0 CS, {} points: largest \
         |N_left difference| / static load = {worst:e}",
        ys3.len()
    );
    // As on the FMI 2.0 side: the same RK4 of the same right-hand side with the same
    // steps; only the rounding of the times and of the update's summation order differ.
    assert!(worst <= 1e-9, "{worst:e}");
}

#[test]
fn vehicle_rk4_through_fmi3_equals_fmi2_model_exchange() {
    let (xs3, xs2, ys3, ys2) = rk4_both!(
        v3,
        v2,
        VehicleSlave,
        fmi2_export::guid::interface_guid_with(
            vehicle_fmu::model_info(),
            Some(VehicleSlave::model_exchange_info())
        ),
        "bogie.left.z",
        0.05,
        1e-3,
        1e-4
    );
    assert_eq!(xs3, xs2, "states");
    assert_eq!(ys3, ys2, "bogie.left.z");
    assert!(
        xs3.first() != xs3.last(),
        "the states move: {:?}",
        xs3.last()
    );
}

/// A WheelRail FMI 3.0 Model Exchange instance.
fn wheelrail_me() -> Fmu3 {
    me3!(w3, WheelRailSlave)
}

/// A WheelRail FMI 3.0 Co-Simulation instance of the same FMU (same token).
fn wheelrail_cs() -> Fmu3 {
    let recorder = Box::<Recorder>::default();
    let info = wheelrail_fmu::model_info();
    let token = CString::new(fmi3_export::instantiation_token_with(
        info,
        Some(WheelRailSlave::model_exchange_info()),
    ))
    .unwrap();
    let (name, resources) = (
        CString::new("cs3").unwrap(),
        CString::new(resources_path()).unwrap(),
    );
    let c = unsafe {
        w3::fmi3InstantiateCoSimulation(
            name.as_ptr(),
            token.as_ptr(),
            resources.as_ptr(),
            0,
            0,
            0,
            0,
            null(),
            0,
            &*recorder as *const Recorder as *mut c_void,
            Some(record),
            None,
        )
    };
    assert!(!c.is_null(), "{:?}", recorder.entries);
    Fmu3 { c, recorder, info }
}

const NX: usize = 12;
const NZ: usize = 2;

unsafe fn read(
    f: unsafe extern "C" fn(fmi3Instance, *mut f64, usize) -> fmi3Status,
    c: fmi3Instance,
    n: usize,
) -> (fmi3Status, Vec<f64>) {
    let mut v = vec![-7.0; n];
    let s = f(c, v.as_mut_ptr(), n);
    (s, v)
}

#[test]
fn instantiation_checks_the_token_and_the_counts_are_the_models() {
    let info = wheelrail_fmu::model_info();
    // The Co-Simulation-only token is not this FMU's (its description has Model Exchange).
    let recorder = Box::<Recorder>::default();
    let bad = CString::new(fmi3_export::instantiation_token(info)).unwrap();
    let name = CString::new("x").unwrap();
    let c = unsafe {
        w3::fmi3InstantiateModelExchange(
            name.as_ptr(),
            bad.as_ptr(),
            null(),
            0,
            0,
            &*recorder as *const Recorder as *mut c_void,
            Some(record),
        )
    };
    assert!(c.is_null());
    let log = recorder.entries.lock().unwrap().clone();
    let message = &log.last().unwrap().2;
    assert!(
        message.starts_with("fmi3InstantiateModelExchange: instantiationToken"),
        "{message}"
    );
    // Empty name, null token.
    for (name, token) in [(c"", bad.as_c_str()), (c"x", c"")] {
        let token = if token.is_empty() {
            null()
        } else {
            token.as_ptr()
        };
        let c = unsafe {
            w3::fmi3InstantiateModelExchange(name.as_ptr(), token, null(), 0, 0, null_mut(), None)
        };
        assert!(c.is_null());
    }

    let fmu = wheelrail_me();
    let (mut nx, mut nz) = (0usize, 0usize);
    unsafe {
        assert_eq!(w3::fmi3GetNumberOfContinuousStates(fmu.c, &mut nx), fmi3OK);
        assert_eq!(w3::fmi3GetNumberOfEventIndicators(fmu.c, &mut nz), fmi3OK);
        assert_eq!((nx, nz), (NX, NZ));
        fmu.refused(
            w3::fmi3GetNumberOfContinuousStates(fmu.c, null_mut()),
            "fmi3GetNumberOfContinuousStates",
            &["null"],
        );
        // Nominals before initialization, as in FMI 2.0: the model's, finite and > 0.
        let (s, nominals) = read(w3::fmi3GetNominalsOfContinuousStates, fmu.c, NX);
        assert_eq!(s, fmi3OK);
        assert!(
            nominals.iter().all(|n| n.is_finite() && *n > 0.0),
            "{nominals:?}"
        );
        w3::fmi3FreeInstance(fmu.c);
    }
}

#[test]
fn each_interface_refuses_the_other_ones_functions() {
    let me = wheelrail_me();
    let cs = wheelrail_cs();
    unsafe {
        // Model Exchange functions on the Co-Simulation instance.
        assert_eq!(
            w3::fmi3EnterInitializationMode(cs.c, 0, 0.0, 0.0, 0, 0.0),
            fmi3OK
        );
        assert_eq!(w3::fmi3ExitInitializationMode(cs.c), fmi3OK);
        let words = ["Model Exchange function", "fmi3InstantiateCoSimulation"];
        cs.refused(w3::fmi3SetTime(cs.c, 0.0), "fmi3SetTime", &words);
        let (s, _) = read(w3::fmi3GetContinuousStateDerivatives, cs.c, NX);
        cs.refused(s, "fmi3GetContinuousStateDerivatives", &words);
        let (s, _) = read(w3::fmi3GetEventIndicators, cs.c, NZ);
        cs.refused(s, "fmi3GetEventIndicators", &words);
        let mut n = 99usize;
        cs.refused(
            w3::fmi3GetNumberOfContinuousStates(cs.c, &mut n),
            "fmi3GetNumberOfContinuousStates",
            &words,
        );
        assert_eq!(n, 99, "nothing written");
        cs.refused(
            w3::fmi3EnterContinuousTimeMode(cs.c),
            "fmi3EnterContinuousTimeMode",
            &words,
        );
        cs.refused(
            w3::fmi3EnterEventMode(cs.c),
            "fmi3EnterEventMode",
            &["no Event Mode", "hasEventMode = false"],
        );
        let mut f = [false; 5];
        let mut next = 0.0;
        let [a, b, c, d, e] = &mut f;
        cs.refused(
            w3::fmi3UpdateDiscreteStates(cs.c, a, b, c, d, e, &mut next),
            "fmi3UpdateDiscreteStates",
            &["no Event Mode"],
        );
        // Co-Simulation functions on the Model Exchange instance.
        start3!(w3, &me, 1.0);
        let (mut e, mut t, mut r, mut last) = (false, false, false, -1.0);
        let words = ["Co-Simulation function", "fmi3InstantiateModelExchange"];
        me.refused(
            w3::fmi3DoStep(me.c, 0.0, 1e-4, 1, &mut e, &mut t, &mut r, &mut last),
            "fmi3DoStep",
            &words,
        );
        assert_eq!(last, -1.0, "nothing written");
        let vr = me.vr("contact.left.N");
        let (order, mut value) = (1, f64::NAN);
        me.refused(
            w3::fmi3GetOutputDerivatives(me.c, &vr, 1, &order, &mut value, 1),
            "fmi3GetOutputDerivatives",
            &words,
        );
        // The Co-Simulation instance still steps, the Model Exchange one still evaluates.
        assert_eq!(
            w3::fmi3DoStep(cs.c, 0.0, 1e-4, 1, &mut e, &mut t, &mut r, &mut last),
            fmi3OK
        );
        assert_eq!(
            read(w3::fmi3GetContinuousStateDerivatives, me.c, NX).0,
            fmi3OK
        );
        // The description's event-indicator variables are served in Co-Simulation too.
        let vrs = [
            cs.vr("eventIndicator[2]"),
            cs.vr("contact.right.penetration"),
        ];
        let mut v = [f64::NAN; 2];
        assert_eq!(
            w3::fmi3GetFloat64(cs.c, vrs.as_ptr(), 2, v.as_mut_ptr(), 2),
            fmi3OK
        );
        assert!(v[0].is_finite() && v[0] == v[1], "{v:?}");
        w3::fmi3FreeInstance(cs.c);
        w3::fmi3FreeInstance(me.c);
    }
}

#[test]
fn the_fmi3_model_exchange_state_machine_is_enforced() {
    let fmu = wheelrail_me();
    let c = fmu.c;
    let x = [0.0; NX];
    let (mut enter, mut terminate) = (false, false);
    let mut f = [false; 5];
    let mut next = 0.0;
    unsafe {
        // Instantiated.
        let state = ["not allowed in state Instantiated"];
        fmu.refused(w3::fmi3SetTime(c, 0.0), "fmi3SetTime", &state);
        fmu.refused(
            w3::fmi3SetContinuousStates(c, x.as_ptr(), NX),
            "fmi3SetContinuousStates",
            &state,
        );
        let (s, dx) = read(w3::fmi3GetContinuousStateDerivatives, c, NX);
        fmu.refused(s, "fmi3GetContinuousStateDerivatives", &state);
        assert!(dx.iter().all(|v| *v == -7.0), "nothing written");
        fmu.refused(w3::fmi3EnterEventMode(c), "fmi3EnterEventMode", &state);
        fmu.refused(
            w3::fmi3EnterContinuousTimeMode(c),
            "fmi3EnterContinuousTimeMode",
            &state,
        );
        fmu.refused(
            w3::fmi3CompletedIntegratorStep(c, 1, &mut enter, &mut terminate),
            "fmi3CompletedIntegratorStep",
            &state,
        );
        {
            let [a, b, cc, d, e] = &mut f;
            fmu.refused(
                w3::fmi3UpdateDiscreteStates(c, a, b, cc, d, e, &mut next),
                "fmi3UpdateDiscreteStates",
                &state,
            );
        }
        // Initialization Mode: states can be read, not set.
        assert_eq!(
            w3::fmi3EnterInitializationMode(c, 0, 0.0, 0.0, 0, 0.0),
            fmi3OK
        );
        assert_eq!(read(w3::fmi3GetContinuousStates, c, NX).0, fmi3OK);
        fmu.refused(
            w3::fmi3SetContinuousStates(c, x.as_ptr(), NX),
            "fmi3SetContinuousStates",
            &["not allowed in state Initialization Mode"],
        );
        // Event Mode after initialization.
        assert_eq!(w3::fmi3ExitInitializationMode(c), fmi3OK);
        let event = ["not allowed in state Event Mode"];
        fmu.refused(
            w3::fmi3SetContinuousStates(c, x.as_ptr(), NX),
            "fmi3SetContinuousStates",
            &event,
        );
        fmu.refused(
            w3::fmi3CompletedIntegratorStep(c, 1, &mut enter, &mut terminate),
            "fmi3CompletedIntegratorStep",
            &event,
        );
        fmu.refused(
            w3::fmi3EnterEventMode(c),
            "fmi3EnterEventMode",
            &["Event Mode", "from Continuous-Time Mode"],
        );
        assert_eq!(w3::fmi3SetTime(c, 0.0), fmi3OK);
        {
            let [a, b, cc, d, e] = &mut f;
            assert_eq!(
                w3::fmi3UpdateDiscreteStates(c, a, b, cc, d, e, &mut next),
                fmi3OK
            );
        }
        assert_eq!(w3::fmi3EnterContinuousTimeMode(c), fmi3OK);
        // Continuous-Time Mode.
        let ct = ["not allowed in state Continuous-Time Mode"];
        fmu.refused(
            w3::fmi3EnterContinuousTimeMode(c),
            "fmi3EnterContinuousTimeMode",
            &ct,
        );
        {
            let [a, b, cc, d, e] = &mut f;
            fmu.refused(
                w3::fmi3UpdateDiscreteStates(c, a, b, cc, d, e, &mut next),
                "fmi3UpdateDiscreteStates",
                &ct,
            );
        }
        // A fixed parameter cannot be set in Continuous-Time Mode.
        let speed = fmu.vr("vehicle.speed");
        fmu.refused(
            w3::fmi3SetFloat64(c, &speed, 1, &20.0, 1),
            "fmi3SetFloat64",
            &["vehicle.speed", "Continuous-Time Mode"],
        );
        // To Event Mode and back, then Terminated.
        assert_eq!(w3::fmi3EnterEventMode(c), fmi3OK);
        assert_eq!(w3::fmi3EnterContinuousTimeMode(c), fmi3OK);
        assert_eq!(w3::fmi3Terminate(c), fmi3OK);
        fmu.refused(
            w3::fmi3SetTime(c, 0.0),
            "fmi3SetTime",
            &["not allowed in state Terminated"],
        );
        // Reset returns to Instantiated.
        assert_eq!(w3::fmi3Reset(c), fmi3OK);
        fmu.refused(
            w3::fmi3SetTime(c, 0.0),
            "fmi3SetTime",
            &["not allowed in state Instantiated"],
        );
        // Null instances.
        assert_eq!(w3::fmi3SetTime(null_mut(), 0.0), fmi3Error);
        assert_eq!(w3::fmi3EnterEventMode(null_mut()), fmi3Error);
        assert_eq!(
            read(w3::fmi3GetContinuousStates, null_mut(), NX).0,
            fmi3Error
        );
        let mut n = 0usize;
        assert_eq!(
            w3::fmi3GetNumberOfEventIndicators(null_mut(), &mut n),
            fmi3Error
        );
        w3::fmi3FreeInstance(c);
    }
}

#[test]
fn wrong_array_lengths_null_arrays_and_non_finite_values_are_refused() {
    let fmu = wheelrail_me();
    let c = fmu.c;
    start3!(w3, &fmu, 1.0);
    unsafe {
        let (s, x0) = read(w3::fmi3GetContinuousStates, c, NX);
        assert_eq!(s, fmi3OK);
        // Every array function, lengths off by one and huge, with a real buffer of the
        // wrong length and with null: refused before any element is touched.
        type Getter = unsafe extern "C" fn(fmi3Instance, *mut f64, usize) -> fmi3Status;
        let getters: [(Getter, &str, &str, usize); 4] = [
            (
                w3::fmi3GetContinuousStates,
                "fmi3GetContinuousStates",
                "nContinuousStates",
                NX,
            ),
            (
                w3::fmi3GetContinuousStateDerivatives,
                "fmi3GetContinuousStateDerivatives",
                "nContinuousStates",
                NX,
            ),
            (
                w3::fmi3GetNominalsOfContinuousStates,
                "fmi3GetNominalsOfContinuousStates",
                "nContinuousStates",
                NX,
            ),
            (
                w3::fmi3GetEventIndicators,
                "fmi3GetEventIndicators",
                "nEventIndicators",
                NZ,
            ),
        ];
        for (f, name, count, n) in getters {
            for wrong in [n - 1, n + 1, usize::MAX] {
                let mut buffer = vec![-7.0; n + 1];
                fmu.refused(
                    f(c, buffer.as_mut_ptr(), wrong),
                    name,
                    &[&format!("{count} = {wrong}"), &format!("the model has {n}")],
                );
                assert!(buffer.iter().all(|v| *v == -7.0), "{name} wrote");
                fmu.refused(f(c, null_mut(), wrong), name, &[count]);
            }
            fmu.refused(f(c, null_mut(), n), name, &["null"]);
        }
        for wrong in [NX - 1, NX + 1, usize::MAX] {
            let x = [1.0; NX + 1];
            fmu.refused(
                w3::fmi3SetContinuousStates(c, x.as_ptr(), wrong),
                "fmi3SetContinuousStates",
                &[&format!("nContinuousStates = {wrong}")],
            );
        }
        fmu.refused(
            w3::fmi3SetContinuousStates(c, null(), NX),
            "fmi3SetContinuousStates",
            &["null"],
        );
        // Non-finite states and time: nothing changes.
        for bad in [f64::NAN, f64::INFINITY] {
            let mut x = x0.clone();
            x[3] = bad;
            fmu.refused(
                w3::fmi3SetContinuousStates(c, x.as_ptr(), NX),
                "fmi3SetContinuousStates",
                &["x[3]", "not finite"],
            );
            fmu.refused(w3::fmi3SetTime(c, bad), "fmi3SetTime", &["not finite"]);
        }
        assert_eq!(
            read(w3::fmi3GetContinuousStates, c, NX).1,
            x0,
            "states unchanged"
        );
        // Null out-pointers.
        let mut b = false;
        fmu.refused(
            w3::fmi3CompletedIntegratorStep(c, 1, null_mut(), &mut b),
            "fmi3CompletedIntegratorStep",
            &["enterEventMode"],
        );
        assert_eq!(w3::fmi3EnterEventMode(c), fmi3OK);
        let mut f = [false; 5];
        let [a, bb, cc, d, _] = &mut f;
        fmu.refused(
            w3::fmi3UpdateDiscreteStates(c, a, bb, cc, d, null_mut(), null_mut()),
            "fmi3UpdateDiscreteStates",
            &["nextEventTimeDefined"],
        );
        // The instance still works.
        assert_eq!(w3::fmi3EnterContinuousTimeMode(c), fmi3OK);
        assert_eq!(read(w3::fmi3GetContinuousStateDerivatives, c, NX).0, fmi3OK);
        w3::fmi3FreeInstance(c);
    }
}

#[test]
fn fmu_states_restore_exactly_and_stay_within_their_interface() {
    let fmu = wheelrail_me();
    let c = fmu.c;
    start3!(w3, &fmu, 1.0);
    unsafe {
        let (_, x0) = read(w3::fmi3GetContinuousStates, c, NX);
        let (_, dx0) = read(w3::fmi3GetContinuousStateDerivatives, c, NX);
        let mut state: fmi3FMUState = null_mut();
        assert_eq!(w3::fmi3GetFMUState(c, &mut state), fmi3OK);
        // Move the instance: another time and perturbed states.
        let mut x = x0.clone();
        x[0] += 1e-4;
        assert_eq!(w3::fmi3SetTime(c, 0.01), fmi3OK);
        assert_eq!(w3::fmi3SetContinuousStates(c, x.as_ptr(), NX), fmi3OK);
        assert_ne!(read(w3::fmi3GetContinuousStateDerivatives, c, NX).1, dx0);
        assert_eq!(w3::fmi3SetFMUState(c, state), fmi3OK);
        assert_eq!(read(w3::fmi3GetContinuousStates, c, NX).1, x0);
        assert_eq!(read(w3::fmi3GetContinuousStateDerivatives, c, NX).1, dx0);
        let time = fmi3_export::independent_value_reference(fmu.info).unwrap();
        let mut t = f64::NAN;
        assert_eq!(w3::fmi3GetFloat64(c, &time, 1, &mut t, 1), fmi3OK);
        assert_eq!(t, 0.0, "the time is restored too");

        // Serialized into a second Model Exchange instance: the same derivatives.
        let mut size = 0usize;
        assert_eq!(w3::fmi3SerializedFMUStateSize(c, state, &mut size), fmi3OK);
        let mut bytes = vec![0u8; size];
        assert_eq!(
            w3::fmi3SerializeFMUState(c, state, bytes.as_mut_ptr(), size),
            fmi3OK
        );
        let other = wheelrail_me();
        let mut restored: fmi3FMUState = null_mut();
        assert_eq!(
            w3::fmi3DeserializeFMUState(other.c, bytes.as_ptr(), size, &mut restored),
            fmi3OK,
            "{:?}",
            other.log()
        );
        assert_eq!(w3::fmi3SetFMUState(other.c, restored), fmi3OK);
        assert_eq!(read(w3::fmi3GetContinuousStates, other.c, NX).1, x0);
        assert_eq!(
            read(w3::fmi3GetContinuousStateDerivatives, other.c, NX).1,
            dx0
        );

        // A Co-Simulation instance refuses a state saved in Continuous-Time Mode.
        let cs = wheelrail_cs();
        let mut foreign: fmi3FMUState = null_mut();
        cs.refused(
            w3::fmi3DeserializeFMUState(cs.c, bytes.as_ptr(), size, &mut foreign),
            "fmi3DeserializeFMUState",
            &["Continuous-Time Mode", "Co-Simulation"],
        );
        assert!(foreign.is_null());
        // Another instance's in-memory state is refused.
        fmu.refused(w3::fmi3SetFMUState(c, restored), "fmi3SetFMUState", &[]);
        assert_eq!(w3::fmi3FreeFMUState(c, &mut state), fmi3OK);
        assert!(state.is_null());
        w3::fmi3FreeInstance(cs.c);
        w3::fmi3FreeInstance(other.c);
        w3::fmi3FreeInstance(c);
    }
}

#[test]
fn directional_derivatives_and_event_indicator_variables_match_fmi2_and_the_model() {
    let info = wheelrail_fmu::model_info();
    let fmu = wheelrail_me();
    let c = fmu.c;
    start3!(w3, &fmu, 1.0);
    let recorder2 = Recorder2::default();
    let c2 = me2!(w2, wheelrail_fmu::guid(), &recorder2, 1.0);
    let states: Vec<(u32, u32)> = continuous_states(info)
        .map(|cs| (cs.state, cs.derivative))
        .collect();
    let knowns: Vec<u32> = states.iter().map(|s| s.0).collect();
    let unknowns: Vec<u32> = states.iter().map(|s| s.1).collect();
    unsafe {
        for j in 0..NX {
            let mut seed = [0.0; NX];
            seed[j] = 1.0;
            let (mut j3, mut j2) = (vec![f64::NAN; NX], vec![f64::NAN; NX]);
            assert_eq!(
                w3::fmi3GetDirectionalDerivative(
                    c,
                    unknowns.as_ptr(),
                    NX,
                    knowns.as_ptr(),
                    NX,
                    seed.as_ptr(),
                    NX,
                    j3.as_mut_ptr(),
                    NX
                ),
                fmi3OK,
                "{:?}",
                fmu.log()
            );
            assert_eq!(
                w2::fmi2GetDirectionalDerivative(
                    c2,
                    unknowns.as_ptr(),
                    NX,
                    knowns.as_ptr(),
                    NX,
                    seed.as_ptr(),
                    j2.as_mut_ptr()
                ),
                fmi2Status::fmi2OK
            );
            assert_eq!(j3, j2, "column {j}");
        }
        // The synthetic event-indicator variables read the model's indicators.
        let (s, z) = read(w3::fmi3GetEventIndicators, c, NZ);
        assert_eq!(s, fmi3OK);
        let vrs = [
            fmu.vr("eventIndicator[1]"),
            fmu.vr("eventIndicator[2]"),
            fmu.vr("contact.left.penetration"),
        ];
        let mut v = [f64::NAN; 3];
        assert_eq!(
            w3::fmi3GetFloat64(c, vrs.as_ptr(), 3, v.as_mut_ptr(), 3),
            fmi3OK
        );
        assert_eq!(v[..2], z[..]);
        assert_eq!(v[0], v[2], "indicator 1 is the left penetration");
        fmu.refused(
            w3::fmi3SetFloat64(c, &vrs[0], 1, &0.0, 1),
            "fmi3SetFloat64",
            &["eventIndicator[1]", "cannot be set"],
        );
        let mut i = 0;
        fmu.refused(
            w3::fmi3GetInt32(c, &vrs[0], 1, &mut i, 1),
            "fmi3GetInt32",
            &["unknown value reference"],
        );
        w3::fmi3FreeInstance(c);
        w2::fmi2FreeInstance(c2);
    }
}

/// Attributes of every element named `tag` in `xml`, in document order (the writer puts
/// each element's attributes as `key="value"` on its start tag; values are unescaped for
/// the entities quick-xml writes).
fn elements(xml: &str, tag: &str) -> Vec<Vec<(String, String)>> {
    let open = format!("<{tag}");
    let mut out = Vec::new();
    let mut rest = xml;
    while let Some(at) = rest.find(&open) {
        let after = &rest[at + open.len()..];
        rest = after;
        if !after.starts_with([' ', '/', '>', '\n']) {
            continue; // a longer tag name
        }
        let head = &after[..after.find('>').unwrap()];
        let mut attributes = Vec::new();
        let mut h = head;
        while let Some(eq) = h.find("=\"") {
            let key = h[..eq].trim().to_owned();
            let value_end = h[eq + 2..].find('"').unwrap();
            let value = h[eq + 2..eq + 2 + value_end]
                .replace("&quot;", "\"")
                .replace("&lt;", "<")
                .replace("&gt;", ">")
                .replace("&apos;", "'")
                .replace("&amp;", "&");
            attributes.push((key, value));
            h = &h[eq + 2 + value_end + 1..];
        }
        out.push(attributes);
    }
    out
}

fn attr<'a>(element: &'a [(String, String)], key: &str) -> Option<&'a str> {
    element
        .iter()
        .find(|(k, _)| k == key)
        .map(|(_, v)| v.as_str())
}

#[test]
fn the_description_declares_model_exchange_from_the_same_declaration() {
    for (info, me) in [
        (
            wheelrail_fmu::model_info(),
            WheelRailSlave::model_exchange_info(),
        ),
        (
            vehicle_fmu::model_info(),
            VehicleSlave::model_exchange_info(),
        ),
    ] {
        let xml = fmi3_export::model_description_xml3_with(info, Some(me));
        let root = &elements(&xml, "fmiModelDescription")[0];
        assert_eq!(
            attr(root, "instantiationToken"),
            Some(fmi3_export::instantiation_token_with(info, Some(me)).as_str())
        );
        let element = &elements(&xml, "ModelExchange")[0];
        assert_eq!(
            attr(element, "modelIdentifier"),
            Some(info.model_identifier)
        );
        assert_eq!(
            attr(element, "needsCompletedIntegratorStep"),
            Some(if me.completed_integrator_step_not_needed {
                "false"
            } else {
                "true"
            })
        );
        assert_eq!(attr(element, "canGetAndSetFMUState"), Some("true"));
        assert_eq!(attr(element, "canSerializeFMUState"), Some("true"));
        assert_eq!(
            attr(element, "providesDirectionalDerivatives"),
            Some(if info.provides_directional_derivative {
                "true"
            } else {
                "false"
            })
        );
        assert_eq!(elements(&xml, "CoSimulation").len(), 1);
        // One ContinuousStateDerivative per state, in state-vector order, with the
        // declared dependencies as value references.
        let derivatives = elements(&xml, "ContinuousStateDerivative");
        let states: Vec<_> = continuous_states(info).collect();
        assert_eq!(derivatives.len(), states.len());
        for (d, cs) in derivatives.iter().zip(&states) {
            assert_eq!(
                attr(d, "valueReference"),
                Some(cs.derivative.to_string().as_str())
            );
            let declared = me.dependencies_of(cs.derivative).map(|k| {
                let mut k = k.to_vec();
                k.sort_unstable();
                k.dedup();
                k.iter().map(u32::to_string).collect::<Vec<_>>().join(" ")
            });
            assert_eq!(attr(d, "dependencies").map(str::to_owned), declared);
        }
        // The derivative rows name their state by value reference.
        let floats = elements(&xml, "Float64");
        for cs in &states {
            let row = floats
                .iter()
                .find(|f| attr(f, "valueReference") == Some(cs.derivative.to_string().as_str()))
                .unwrap();
            assert_eq!(attr(row, "derivative"), Some(cs.state.to_string().as_str()));
        }
        // One EventIndicator per indicator, each a Float64 variable of the description.
        let indicators = elements(&xml, "EventIndicator");
        assert_eq!(indicators.len(), me.number_of_event_indicators);
        for (k, z) in indicators.iter().enumerate() {
            let vr = attr(z, "valueReference").unwrap();
            let variable = floats
                .iter()
                .find(|f| attr(f, "valueReference") == Some(vr))
                .expect("the indicator's variable");
            assert_eq!(
                attr(variable, "name"),
                Some(format!("eventIndicator[{}]", k + 1).as_str())
            );
            assert_eq!(attr(variable, "variability"), Some("continuous"));
        }
        // Value references stay unique.
        let others = [
            elements(&xml, "Int32"),
            elements(&xml, "Boolean"),
            elements(&xml, "String"),
        ];
        let mut vrs: Vec<&str> = floats
            .iter()
            .chain(others.iter().flatten())
            .filter_map(|v| attr(v, "valueReference"))
            .collect();
        let n = vrs.len();
        vrs.sort_unstable();
        vrs.dedup();
        assert_eq!(vrs.len(), n, "unique value references");
        // Outputs keep one entry each; states and derivatives with initial approx or
        // calculated are initial unknowns, as in the FMI 2.0 description.
        let outputs = info
            .variables
            .iter()
            .filter(|v| v.causality == fmi2_export::slave::Causality::Output)
            .count();
        assert_eq!(elements(&xml, "Output").len(), outputs);
        let initial: Vec<String> = elements(&xml, "InitialUnknown")
            .iter()
            .map(|u| attr(u, "valueReference").unwrap().to_owned())
            .collect();
        for v in info
            .variables
            .iter()
            .filter(|v| fmi2_export::description::is_initial_unknown_with_states(v, info, Some(me)))
        {
            assert!(
                initial.contains(&v.value_reference.to_string()),
                "{}",
                v.name
            );
        }
    }
}
