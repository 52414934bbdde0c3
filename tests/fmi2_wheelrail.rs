//! WheelRail's exported C API, in-process, driven like a C importer: the legal sequence,
//! equality with the in-process library, illegal calls, bad values, parameters after
//! initialization, state serialization, reset, derivatives, resources.
//!
//! The generic layer's own tests (`crates/fmi2-export/tests/fmi2_generic.rs`) cover every
//! state-machine rule and the panic guard with a dummy model; here the real model is
//! behind the same layer.

mod hardening_support;

use std::ffi::{c_char, c_void, CStr, CString};
use std::ptr::{null, null_mut};
use std::sync::Mutex;

use fmi2_export::types::*;
use wheelrail::simulation::Simulation;
use wheelrail_fmu::c_api::*;
use wheelrail_fmu::variables::Config;

use fmi2Status::*;
use hardening_support::vr;

#[derive(Default)]
struct Recorder {
    entries: Mutex<Vec<(fmi2Status, String, String)>>,
}

unsafe fn text(p: *const c_char) -> String {
    if p.is_null() {
        "<null>".into()
    } else {
        CStr::from_ptr(p).to_string_lossy().into_owned()
    }
}

/// Non-variadic logger reading the one argument after `"%s"`; calling it through the
/// variadic pointer type is sound on x86-64 System V and AArch64 Linux (variadic
/// arguments travel in the same registers as fixed ones).
unsafe extern "C" fn record(
    env: fmi2ComponentEnvironment,
    _name: fmi2String,
    status: fmi2Status,
    category: fmi2String,
    format: fmi2String,
    arg: *const c_char,
) {
    let recorder = &*(env as *const Recorder);
    assert_eq!(
        text(format),
        "%s",
        "the logger is always called with \"%s\""
    );
    recorder
        .entries
        .lock()
        .unwrap()
        .push((status, text(category), text(arg)));
}

type FixedLogger = unsafe extern "C" fn(
    fmi2ComponentEnvironment,
    fmi2String,
    fmi2Status,
    fmi2String,
    fmi2String,
    *const c_char,
);

fn resources_uri() -> String {
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("resources");
    // Percent-encode nothing special: the repo path has no spaces in CI; the URI decoder
    // itself is tested with spaces in fmi2_generic.rs.
    format!("file://{}/", dir.display())
}

struct Fmu {
    c: fmi2Component,
    recorder: Box<Recorder>,
}

impl Fmu {
    fn new(name: &str) -> Self {
        Self::with_guid(name, &wheelrail_fmu::guid()).expect("instantiates")
    }

    fn with_guid(name: &str, guid: &str) -> Option<Self> {
        let recorder = Box::<Recorder>::default();
        let name = CString::new(name).unwrap();
        let guid = CString::new(guid).unwrap();
        let resources = CString::new(resources_uri()).unwrap();
        let callbacks = fmi2CallbackFunctions {
            logger: Some(unsafe {
                std::mem::transmute::<FixedLogger, fmi2CallbackLogger>(record as FixedLogger)
            }),
            allocateMemory: None,
            freeMemory: None,
            stepFinished: None,
            componentEnvironment: &*recorder as *const Recorder as *mut c_void,
        };
        let c = unsafe {
            fmi2Instantiate(
                name.as_ptr(),
                fmi2CoSimulation,
                guid.as_ptr(),
                resources.as_ptr(),
                &callbacks,
                fmi2False,
                fmi2False,
            )
        };
        (!c.is_null()).then_some(Self { c, recorder })
    }

    fn log(&self) -> Vec<(fmi2Status, String, String)> {
        self.recorder.entries.lock().unwrap().clone()
    }

    fn logged(&self, needle: &str) -> bool {
        self.log().iter().any(|e| e.2.contains(needle))
    }

    fn set_real(&self, vr: u32, value: f64) -> fmi2Status {
        unsafe { fmi2SetReal(self.c, &vr, 1, &value) }
    }

    fn set_integer(&self, vr: u32, value: i32) -> fmi2Status {
        unsafe { fmi2SetInteger(self.c, &vr, 1, &value) }
    }

    fn set_string(&self, vr: u32, value: &str) -> fmi2Status {
        let s = CString::new(value).unwrap();
        let p = s.as_ptr();
        unsafe { fmi2SetString(self.c, &vr, 1, &p) }
    }

    fn get_reals(&self, vrs: &[u32]) -> Vec<f64> {
        let mut out = vec![f64::NAN; vrs.len()];
        let s = unsafe { fmi2GetReal(self.c, vrs.as_ptr(), vrs.len(), out.as_mut_ptr()) };
        assert_eq!(s, fmi2OK, "{:?}", self.log());
        out
    }

    fn get_real(&self, vr: u32) -> f64 {
        self.get_reals(&[vr])[0]
    }

    fn init(&self, stop: f64) -> fmi2Status {
        unsafe {
            assert_eq!(
                fmi2SetupExperiment(self.c, fmi2False, 0.0, 0.0, fmi2True, stop),
                fmi2OK
            );
            assert_eq!(fmi2EnterInitializationMode(self.c), fmi2OK);
            fmi2ExitInitializationMode(self.c)
        }
    }

    fn step(&self, t: f64, h: f64) -> fmi2Status {
        unsafe { fmi2DoStep(self.c, t, h, fmi2True) }
    }

    /// `n` steps of `h` from `t0`, returning (N_L, N_R, wheel.left.z) after each.
    fn run(&self, t0: f64, n: usize, h: f64) -> Vec<[f64; 3]> {
        (0..n)
            .map(|k| {
                let t = t0 + k as f64 * h;
                assert_eq!(self.step(t, h), fmi2OK, "{:?}", self.log());
                let v = self.get_reals(&[
                    vr("contact.left.N"),
                    vr("contact.right.N"),
                    vr("wheel.left.z"),
                ]);
                [v[0], v[1], v[2]]
            })
            .collect()
    }
}

impl Drop for Fmu {
    fn drop(&mut self) {
        unsafe { fmi2FreeInstance(self.c) };
    }
}

#[test]
fn default_scenario_equals_the_in_process_library_bit_for_bit() {
    let fmu = Fmu::new("a");
    assert_eq!(fmu.init(1.0), fmi2OK, "{:?}", fmu.log());
    let h = 1e-4;
    let via_fmi = fmu.run(0.0, 300, h);

    let resources = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("resources");
    let config = Config::default();
    let mut sim = Simulation::new(
        config.effective_parameters(),
        &config.solver,
        Some(&resources),
        0.0,
    )
    .unwrap();
    for (k, row) in via_fmi.iter().enumerate() {
        sim.advance_to(k as f64 * h + h).unwrap();
        let o = sim.outputs();
        let direct = [
            o.wheels[0].normal_force,
            o.wheels[1].normal_force,
            o.wheels[0].wheel_z,
        ];
        for j in 0..3 {
            assert_eq!(
                row[j].to_bits(),
                direct[j].to_bits(),
                "step {k}, output {j}"
            );
        }
    }
    // The shipped profiles excite the model: the forces move.
    let n_left: Vec<f64> = via_fmi.iter().map(|r| r[0]).collect();
    let spread = n_left.iter().cloned().fold(f64::MIN, f64::max)
        - n_left.iter().cloned().fold(f64::MAX, f64::min);
    assert!(spread > 1e3, "spread {spread}");
}

#[test]
fn without_irregularity_the_normal_forces_stay_static() {
    let fmu = Fmu::new("smooth");
    assert_eq!(fmu.set_string(vr("wheel.left.profile_file"), ""), fmi2OK);
    assert_eq!(fmu.set_string(vr("wheel.right.profile_file"), ""), fmi2OK);
    assert_eq!(fmu.init(1.0), fmi2OK, "{:?}", fmu.log());
    let n0 = fmu.get_reals(&[vr("contact.left.N"), vr("contact.right.N")]);
    assert!(
        n0[0] > n0[1],
        "inner (left) wheel carries more below balance speed"
    );
    for row in fmu.run(0.0, 200, 5e-4) {
        assert!(
            (row[0] - n0[0]).abs() <= 1e-9 * n0[0],
            "{} vs {}",
            row[0],
            n0[0]
        );
        assert!((row[1] - n0[1]).abs() <= 1e-9 * n0[1]);
    }
}

#[test]
fn wrong_guid_returns_null() {
    assert!(Fmu::with_guid("x", "{00000000-0000-0000-0000-000000000000}").is_none());
}

#[test]
fn bad_values_are_refused_and_the_old_value_kept() {
    let fmu = Fmu::new("bad");
    for bad in [f64::NAN, f64::INFINITY, -1.0, 1e9] {
        assert_eq!(
            fmu.set_real(vr("vehicle.speed"), bad),
            fmi2Error,
            "speed {bad}"
        );
    }
    assert_eq!(fmu.set_real(vr("vehicle.coach_mass"), f64::NAN), fmi2Error);
    assert_eq!(fmu.init(1.0), fmi2OK);
    assert_eq!(fmu.get_real(vr("vehicle.speed")), 50.0 / 3.6);
    // Unknown value reference.
    let mut v = 0.0;
    let unknown = 77_777u32;
    assert_eq!(
        unsafe { fmi2GetReal(fmu.c, &unknown, 1, &mut v) },
        fmi2Error
    );
    assert!(fmu.logged("77777"));
    // Null array with n > 0.
    assert_eq!(unsafe { fmi2GetReal(fmu.c, null(), 1, &mut v) }, fmi2Error);
    // Still usable.
    assert_eq!(fmu.step(0.0, 1e-3), fmi2OK);
}

#[test]
fn fixed_parameters_are_refused_after_initialization_tunable_speed_acts() {
    let fmu = Fmu::new("tune");
    assert_eq!(fmu.init(1.0), fmi2OK);
    fmu.run(0.0, 10, 1e-3);
    assert_eq!(fmu.set_real(vr("vehicle.coach_mass"), 40_000.0), fmi2Error);
    assert!(fmu.logged("vehicle.coach_mass"));
    let s0 = fmu.get_real(vr("track.distance"));
    assert_eq!(
        fmu.set_real(vr("vehicle.speed"), 20.0),
        fmi2OK,
        "{:?}",
        fmu.log()
    );
    assert_eq!(
        fmu.get_real(vr("track.distance")),
        s0,
        "distance continuous across a speed change"
    );
    fmu.run(0.01, 10, 1e-3);
    let s1 = fmu.get_real(vr("track.distance"));
    assert!((s1 - (s0 + 20.0 * 0.01)).abs() < 1e-12, "{s1}");
}

#[test]
fn missing_profile_file_fails_initialization_naming_the_file() {
    let fmu = Fmu::new("missing");
    assert_eq!(
        fmu.set_string(vr("wheel.left.profile_file"), "profiles/no_such_file.csv"),
        fmi2OK
    );
    assert_eq!(fmu.init(1.0), fmi2Error);
    assert!(fmu.logged("no_such_file.csv"), "{:?}", fmu.log());
    // Reset brings it back to a usable instance with the defaults.
    assert_eq!(unsafe { fmi2Reset(fmu.c) }, fmi2OK);
    assert_eq!(fmu.init(1.0), fmi2OK, "{:?}", fmu.log());
}

/// The model reports a refused parameter by its typed id; the importer reads the FMU
/// variable's name (and a choice's Integer code), never the model's Rust field names.
#[test]
fn refused_parameters_are_logged_with_the_variable_names() {
    // (what is refused, Integer and Real settings, what the fmi2Error log must say)
    type Case<'a> = (
        &'a str,
        &'a [(&'a str, i32)],
        &'a [(&'a str, f64)],
        &'a [&'a str],
    );
    let cases: [Case; 4] = [
        (
            "a parameter against another: straight track with cant",
            &[("track.curve_direction", 0)],
            &[],
            &["parameter track.cant = 0.12: must be 0 on straight track \
               (track.curve_direction = 0)"],
        ),
        (
            "a cross constraint naming a second variable: Poisson's ratio below 0",
            &[],
            &[
                ("material.young_modulus", 1.6e11),
                ("material.shear_modulus", 1.0e11),
            ],
            &[
                "parameter material.shear_modulus = 100000000000: cross-constraint",
                "with material.young_modulus must lie in [0, 0.5)",
            ],
        ),
        (
            "a per-wheel parameter: a chord flat whose depth and length disagree",
            &[("wheel.right.flat.shape", 1)],
            &[
                ("wheel.right.flat.depth", 3e-4),
                ("wheel.right.flat.length", 0.03),
            ],
            &[
                "parameter wheel.right.flat.length = 0.03: (cross-constraint chord flat)",
                "with wheel.right.flat.depth given too",
            ],
        ),
        (
            "the contact patch: settings by their codes, the Hertz override by its variable",
            &[("contact.irregularity_input", 2)],
            &[
                ("wheel.left.radius", 0.1),
                ("wheel.left.hertz.K_H", 9e10),
                ("wheel.left.hertz.a1", 1e-2),
                ("wheel.left.hertz.b1", 1e-2),
            ],
            &[
                "contact filter of the left wheel (contact.irregularity_input = 2)",
                "use contact.irregularity_input = 1, or a smaller wheel.left.hertz.a1",
            ],
        ),
    ];
    for (what, integers, reals, needles) in cases {
        let fmu = Fmu::new(what);
        for &(name, value) in integers {
            assert_eq!(fmu.set_integer(vr(name), value), fmi2OK, "{what}: {name}");
        }
        for &(name, value) in reals {
            assert_eq!(fmu.set_real(vr(name), value), fmi2OK, "{what}: {name}");
        }
        assert_eq!(fmu.init(1.0), fmi2Error, "{what}");
        for needle in needles {
            assert!(
                fmu.logged(needle),
                "{what}: {needle:?} not in {:?}",
                fmu.log()
            );
        }
        let rust = fmu
            .log()
            .into_iter()
            .find(|e| e.2.contains("Parameters::") || e.2.contains("SolverSettings::"));
        assert!(rust.is_none(), "{what}: {rust:?}");
    }
}

#[test]
fn reset_then_rerun_and_interleaved_instances_are_identical() {
    let a = Fmu::new("a");
    a.set_real(vr("wheel.left.flat.depth"), 0.2e-3);
    assert_eq!(a.init(1.0), fmi2OK);
    let first = a.run(0.0, 100, 1e-4);
    assert_eq!(unsafe { fmi2Reset(a.c) }, fmi2OK);
    a.set_real(vr("wheel.left.flat.depth"), 0.2e-3);
    assert_eq!(a.init(1.0), fmi2OK);
    let b = Fmu::new("b");
    b.set_real(vr("wheel.left.flat.depth"), 0.2e-3);
    assert_eq!(b.init(1.0), fmi2OK);
    for k in 0..100 {
        let t = k as f64 * 1e-4;
        let ra = a.run(t, 1, 1e-4)[0];
        let rb = b.run(t, 1, 1e-4)[0];
        for j in 0..3 {
            assert_eq!(ra[j].to_bits(), first[k][j].to_bits());
            assert_eq!(rb[j].to_bits(), first[k][j].to_bits());
        }
    }
}

#[test]
fn serialized_state_continues_bit_identically_in_a_fresh_instance() {
    let a = Fmu::new("a");
    a.set_real(vr("wheel.left.flat.depth"), 0.2e-3);
    assert_eq!(a.init(1.0), fmi2OK);
    a.run(0.0, 50, 1e-4);
    assert_eq!(a.set_real(vr("vehicle.speed"), 16.0), fmi2OK);
    let mut state: fmi2FMUstate = null_mut();
    assert_eq!(unsafe { fmi2GetFMUstate(a.c, &mut state) }, fmi2OK);
    let mut size = 0usize;
    assert_eq!(
        unsafe { fmi2SerializedFMUstateSize(a.c, state, &mut size) },
        fmi2OK
    );
    let mut bytes = vec![0u8; size];
    assert_eq!(
        unsafe { fmi2SerializeFMUstate(a.c, state, bytes.as_mut_ptr() as *mut fmi2Byte, size) },
        fmi2OK
    );
    unsafe { fmi2FreeFMUstate(a.c, &mut state) };
    let expected = a.run(50e-4, 50, 1e-4);

    let b = Fmu::new("b");
    assert_eq!(b.init(1.0), fmi2OK);
    let mut restored: fmi2FMUstate = null_mut();
    assert_eq!(
        unsafe {
            fmi2DeSerializeFMUstate(b.c, bytes.as_ptr() as *const fmi2Byte, size, &mut restored)
        },
        fmi2OK,
        "{:?}",
        b.log()
    );
    assert_eq!(
        unsafe { fmi2SetFMUstate(b.c, restored) },
        fmi2OK,
        "{:?}",
        b.log()
    );
    unsafe { fmi2FreeFMUstate(b.c, &mut restored) };
    assert_eq!(b.get_real(vr("vehicle.speed")), 16.0);
    let continued = b.run(50e-4, 50, 1e-4);
    for (x, y) in expected.iter().zip(&continued) {
        for j in 0..3 {
            assert_eq!(x[j].to_bits(), y[j].to_bits());
        }
    }
    // A corrupted buffer is refused.
    let mut corrupted = bytes.clone();
    let middle = corrupted.len() / 2;
    corrupted[middle] ^= 0x40;
    let mut s: fmi2FMUstate = null_mut();
    assert_eq!(
        unsafe {
            fmi2DeSerializeFMUstate(b.c, corrupted.as_ptr() as *const fmi2Byte, size, &mut s)
        },
        fmi2Error
    );
    assert!(s.is_null());
}

#[test]
fn directional_and_output_derivatives() {
    let fmu = Fmu::new("d");
    assert_eq!(fmu.init(1.0), fmi2OK);
    fmu.run(0.0, 20, 1e-4);
    let unknowns = [vr("suspension.left.F"), vr("contact.left.N")];
    let knowns = [vr("bogie.left.z")];
    let dv_known = [1.0];
    let mut dv = [f64::NAN; 2];
    assert_eq!(
        unsafe {
            fmi2GetDirectionalDerivative(
                fmu.c,
                unknowns.as_ptr(),
                2,
                knowns.as_ptr(),
                1,
                dv_known.as_ptr(),
                dv.as_mut_ptr(),
            )
        },
        fmi2OK,
        "{:?}",
        fmu.log()
    );
    // Force on the bogie: F_A + k (z_susp - z_b - ref) + c (...): d/dz_b = -k_cz.
    let k_cz = fmu.get_real(vr("suspension.stiffness"));
    assert!((dv[0] + k_cz).abs() < 1e-6 * k_cz, "{} vs {}", dv[0], -k_cz);
    // The contact force does not feed through from the bogie (only through the states).
    assert!(dv[1].abs() < 1e-6, "{}", dv[1]);
    // Output derivative of a displacement is the matching velocity.
    let order = 1;
    let mut rate = f64::NAN;
    assert_eq!(
        unsafe { fmi2GetRealOutputDerivatives(fmu.c, &vr("wheel.left.z"), 1, &order, &mut rate) },
        fmi2OK
    );
    assert_eq!(rate, fmu.get_real(vr("wheel.left.v")));
    // dN/dt against a finite difference of two short steps.
    let mut dn = f64::NAN;
    assert_eq!(
        unsafe { fmi2GetRealOutputDerivatives(fmu.c, &vr("contact.left.N"), 1, &order, &mut dn) },
        fmi2OK
    );
    let t = 20e-4;
    let n0 = fmu.get_real(vr("contact.left.N"));
    fmu.run(t, 1, 1e-7);
    let n1 = fmu.get_real(vr("contact.left.N"));
    let fd = (n1 - n0) / 1e-7;
    assert!((dn - fd).abs() < 1e-3 * dn.abs().max(1e3), "{dn} vs {fd}");
}

#[test]
fn bogie_input_moves_the_suspension_force_directly() {
    let fmu = Fmu::new("bogie");
    assert_eq!(fmu.init(1.0), fmi2OK);
    let f0 = fmu.get_real(vr("suspension.left.F"));
    assert_eq!(fmu.set_real(vr("bogie.left.z"), -1e-3), fmi2OK);
    let f1 = fmu.get_real(vr("suspension.left.F"));
    let k_cz = fmu.get_real(vr("suspension.stiffness"));
    // Pushing the bogie down by 1 mm compresses the spring: +k_cz * 1 mm on the bogie.
    assert!(
        ((f1 - f0) - k_cz * 1e-3).abs() < 1e-6 * k_cz,
        "{f0} -> {f1}"
    );
}
