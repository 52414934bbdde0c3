//! A minimal C-side driver of WheelRail's exported FMI 2.0 API, shared by the hardening
//! tests (`stress.rs`, `extreme.rs`) and the call-sequence fuzzer (`fuzz/`). It calls the
//! `fmi2*` functions exactly as a C importer would (`wheelrail_fmu::c_api`, the expansion
//! `WheelRail.so` exports): raw pointers, a logger callback, an explicit `fmi2FreeInstance`.
#![allow(dead_code)]

use std::ffi::{c_char, c_void, CStr, CString};
use std::ptr::null_mut;
use std::sync::Mutex;

use fmi2_export::types::*;
use wheelrail_fmu::c_api::*;
use wheelrail_fmu::variables::model_info;

pub use fmi2Status::*;

/// Value reference of WheelRail's variable `name`, looked up in its variable table
/// (`model_info().variables`, the source of the model description). Panics naming the
/// variable if the table has none of that name.
pub fn vr(name: &str) -> u32 {
    model_info()
        .variables
        .iter()
        .find(|v| v.name == name)
        .unwrap_or_else(|| panic!("WheelRail has no variable named {name:?}"))
        .value_reference
}

/// Log messages as (status, category, text).
#[derive(Default)]
pub struct Recorder {
    pub entries: Mutex<Vec<(fmi2Status, String, String)>>,
}

unsafe fn text(p: *const c_char) -> String {
    if p.is_null() {
        "<null>".into()
    } else {
        CStr::from_ptr(p).to_string_lossy().into_owned()
    }
}

/// Non-variadic logger reading the one argument after `"%s"` (the layer always logs with
/// `"%s"`); calling it through the variadic pointer type is sound on x86-64 System V and
/// AArch64 Linux, where variadic arguments travel in the same registers as fixed ones.
unsafe extern "C" fn record(
    env: fmi2ComponentEnvironment,
    _name: fmi2String,
    status: fmi2Status,
    category: fmi2String,
    _format: fmi2String,
    arg: *const c_char,
) {
    if env.is_null() {
        return;
    }
    let recorder = &*(env as *const Recorder);
    // The per-step solver statistics would flood a long run's log.
    if status == fmi2OK && text(category) == "logSolver" {
        return;
    }
    if let Ok(mut e) = recorder.entries.lock() {
        // Bounded: a long fuzz run must not grow the log without end.
        if e.len() > 256 {
            e.clear();
        }
        e.push((status, text(category), text(arg)));
    }
}

/// The non-variadic logger signature the tests implement (see `record`).
pub type FixedLogger = unsafe extern "C" fn(
    fmi2ComponentEnvironment,
    fmi2String,
    fmi2Status,
    fmi2String,
    fmi2String,
    *const c_char,
);

/// The logger callback to hand to `fmi2Instantiate`.
pub fn logger() -> Option<fmi2CallbackLogger> {
    Some(unsafe { std::mem::transmute::<FixedLogger, fmi2CallbackLogger>(record as FixedLogger) })
}

/// The callbacks to hand to `fmi2Instantiate`: the recording logger writing into
/// `recorder` (which must outlive the instance), no memory functions.
pub fn callbacks(recorder: &Recorder) -> fmi2CallbackFunctions {
    fmi2CallbackFunctions {
        logger: logger(),
        allocateMemory: None,
        freeMemory: None,
        stepFinished: None,
        componentEnvironment: recorder as *const Recorder as *mut c_void,
    }
}

/// `file:` URI of the crate's `resources/` directory.
pub fn resources_uri() -> String {
    // The crate root, also when compiled into the fuzz crate (`fuzz/`, one level below).
    let here = std::path::Path::new(env!("CARGO_MANIFEST_DIR"));
    let root = if here.join("resources").is_dir() {
        here
    } else {
        here.parent().unwrap()
    };
    let dir = root.join("resources");
    format!("file://{}/", dir.display())
}

/// WheelRail's GUID (with Model Exchange, as `wheelrail_fmu::c_api` exports it).
pub fn guid() -> String {
    wheelrail_fmu::guid()
}

/// One instance behind the C API. `Send`: FMI 2.0 lets an importer call an instance from
/// any thread as long as calls do not overlap, and `stress.rs` moves instances between
/// threads.
pub struct Fmu {
    pub c: fmi2Component,
    pub recorder: Box<Recorder>,
}

unsafe impl Send for Fmu {}

impl Fmu {
    pub fn new(name: &str) -> Self {
        Self::with_resources(name, Some(&resources_uri())).expect("fmi2Instantiate returned null")
    }

    pub fn with_resources(name: &str, resources: Option<&str>) -> Option<Self> {
        let recorder = Box::<Recorder>::default();
        let name = CString::new(name).unwrap();
        let guid = CString::new(guid()).unwrap();
        let resources = resources.map(|r| CString::new(r).unwrap());
        let callbacks = callbacks(&recorder);
        let c = unsafe {
            fmi2Instantiate(
                name.as_ptr(),
                fmi2CoSimulation,
                guid.as_ptr(),
                resources.as_ref().map_or(std::ptr::null(), |r| r.as_ptr()),
                &callbacks,
                fmi2False,
                fmi2True,
            )
        };
        (!c.is_null()).then_some(Self { c, recorder })
    }

    pub fn log(&self) -> Vec<(fmi2Status, String, String)> {
        self.recorder.entries.lock().unwrap().clone()
    }

    pub fn log_text(&self) -> String {
        self.log()
            .iter()
            .map(|e| format!("[{:?}] {}\n", e.0, e.2))
            .collect()
    }

    pub fn set_real(&self, vr: u32, value: f64) -> fmi2Status {
        unsafe { fmi2SetReal(self.c, &vr, 1, &value) }
    }

    pub fn set_boolean(&self, vr: u32, value: bool) -> fmi2Status {
        let v = fmi2Boolean::from(value);
        unsafe { fmi2SetBoolean(self.c, &vr, 1, &v) }
    }

    pub fn set_string(&self, vr: u32, value: &str) -> fmi2Status {
        let s = CString::new(value).unwrap();
        let p = s.as_ptr();
        unsafe { fmi2SetString(self.c, &vr, 1, &p) }
    }

    pub fn get_reals(&self, vrs: &[u32]) -> Result<Vec<f64>, fmi2Status> {
        let mut out = vec![f64::NAN; vrs.len()];
        let s = unsafe { fmi2GetReal(self.c, vrs.as_ptr(), vrs.len(), out.as_mut_ptr()) };
        if s == fmi2OK {
            Ok(out)
        } else {
            Err(s)
        }
    }

    pub fn get_real(&self, vr: u32) -> f64 {
        self.get_reals(&[vr]).expect("fmi2GetReal")[0]
    }

    /// Setup (start `t0`, no stop time), enter and exit initialization; the status of
    /// `fmi2ExitInitializationMode` (the earlier two must be fmi2OK).
    pub fn init_at(&self, t0: f64) -> fmi2Status {
        unsafe {
            let s = fmi2SetupExperiment(self.c, fmi2False, 0.0, t0, fmi2False, 0.0);
            if s != fmi2OK {
                return s;
            }
            let s = fmi2EnterInitializationMode(self.c);
            if s != fmi2OK {
                return s;
            }
            fmi2ExitInitializationMode(self.c)
        }
    }

    pub fn step(&self, t: f64, h: f64) -> fmi2Status {
        unsafe { fmi2DoStep(self.c, t, h, fmi2True) }
    }

    pub fn reset(&self) -> fmi2Status {
        unsafe { fmi2Reset(self.c) }
    }

    /// `n` steps of `h` from `t0` (communication points `t0 + k h`), folding the bits of
    /// (N_L, N_R, wheel.left.z) after each step into an FNV-1a hash, and returning the hash
    /// and the last outputs. Panics with the log on a status other than fmi2OK.
    pub fn run_hash(&self, t0: f64, n: usize, h: f64) -> (u64, [f64; 3]) {
        let mut hash = 0xcbf2_9ce4_8422_2325u64;
        let mut last = [0.0; 3];
        let vrs = [
            vr("contact.left.N"),
            vr("contact.right.N"),
            vr("wheel.left.z"),
        ];
        for k in 0..n {
            let t = t0 + k as f64 * h;
            let s = self.step(t, h);
            assert_eq!(s, fmi2OK, "step {k}: {}", self.log_text());
            let v = self.get_reals(&vrs).expect("outputs");
            for x in &v {
                for b in x.to_bits().to_le_bytes() {
                    hash ^= b as u64;
                    hash = hash.wrapping_mul(0x0000_0100_0000_01b3);
                }
            }
            last = [v[0], v[1], v[2]];
        }
        (hash, last)
    }
}

impl Drop for Fmu {
    fn drop(&mut self) {
        unsafe { fmi2FreeInstance(self.c) };
        self.c = null_mut();
    }
}

/// Resident set size of this process, bytes (`/proc/self/statm`, second field, pages).
pub fn rss_bytes() -> u64 {
    let statm = std::fs::read_to_string("/proc/self/statm").expect("/proc/self/statm");
    let pages: u64 = statm
        .split_whitespace()
        .nth(1)
        .and_then(|f| f.parse().ok())
        .expect("statm field 2");
    // The page size of x86-64 and most AArch64 Linux kernels.
    pages * 4096
}

/// One classic RK4 step (Hairer, Norsett, Wanner I, II.1 table 1.2) of `dt` from `(t, x)`
/// with the right-hand side `rhs` (an importer's own integrator over Model Exchange's
/// fmi2GetDerivatives); `x` becomes the state at `t + dt`.
pub fn rk4_step(rhs: &dyn Fn(f64, &[f64]) -> Vec<f64>, t: f64, x: &mut [f64], dt: f64) {
    let add = |x: &[f64], d: &[f64], c: f64| -> Vec<f64> {
        x.iter().zip(d).map(|(x, d)| x + c * d).collect()
    };
    let k1 = rhs(t, x);
    let k2 = rhs(t + dt / 2.0, &add(x, &k1, dt / 2.0));
    let k3 = rhs(t + dt / 2.0, &add(x, &k2, dt / 2.0));
    let k4 = rhs(t + dt, &add(x, &k3, dt));
    for (i, x) in x.iter_mut().enumerate() {
        *x += dt / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
    }
}

/// An `fmi2EventInfo` with every flag set and a NaN next event time, for
/// `fmi2NewDiscreteStates` to overwrite (a field it leaves alone shows).
pub fn poisoned_event_info() -> fmi2EventInfo {
    fmi2EventInfo {
        newDiscreteStatesNeeded: fmi2True,
        terminateSimulation: fmi2True,
        nominalsOfContinuousStatesChanged: fmi2True,
        valuesOfContinuousStatesChanged: fmi2True,
        nextEventTimeDefined: fmi2True,
        nextEventTime: f64::NAN,
    }
}
