//! WheelRail's (and Vehicle's) FMI 3.0 C API, in-process, driven like a C importer: the
//! `fmi3*` functions `export_fmi3!` makes (expanded here without `#[no_mangle]`, the code
//! the shared library exports), checked against the FMI 2.0 functions of the same slave:
//! the same run gives the same outputs bit for bit, FMU states round-trip, hostile calls
//! are refused with a logged reason, and the FMI 3.0 model description matches the table.

mod fmi3_support;
mod hardening_support;

use std::ffi::{c_void, CString};
use std::ptr::{null, null_mut};

use fmi3_export::types::*;
use fmi3_support::{record, resources_path, Recorder};
use hardening_support::vr;

use fmi3Status::*;

// The expansions the shared libraries export (Co-Simulation and Model Exchange; the Model
// Exchange side is tests/fmi3_model_exchange.rs).
mod c3 {
    fmi3_export::export_fmi3!(@without_no_mangle wheelrail_fmu::WheelRailSlave, model_exchange);
}
mod v3 {
    fmi3_export::export_fmi3!(@without_no_mangle vehicle_fmu::VehicleSlave, model_exchange);
}

use c3::*;

fn wheelrail_token() -> String {
    fmi3_export::instantiation_token_with(
        wheelrail_fmu::variables::model_info(),
        Some(&wheelrail_fmu::variables::MODEL_EXCHANGE),
    )
}

fn vehicle_token() -> String {
    fmi3_export::instantiation_token_with(
        vehicle_fmu::model_info(),
        Some(&vehicle_fmu::MODEL_EXCHANGE),
    )
}

struct Fmu3 {
    c: fmi3Instance,
    recorder: Box<Recorder>,
}

impl Fmu3 {
    fn new(name: &str) -> Self {
        Self::with(name, &wheelrail_token(), false).expect("instantiates")
    }

    fn with(name: &str, token: &str, event_mode_used: bool) -> Result<Self, Box<Recorder>> {
        let recorder = Box::<Recorder>::default();
        let name = CString::new(name).unwrap();
        let token = CString::new(token).unwrap();
        let resources = CString::new(resources_path()).unwrap();
        let c = unsafe {
            fmi3InstantiateCoSimulation(
                name.as_ptr(),
                token.as_ptr(),
                resources.as_ptr(),
                0,
                0,
                u8::from(event_mode_used),
                0,
                null(),
                0,
                &*recorder as *const Recorder as *mut c_void,
                Some(record),
                None,
            )
        };
        if c.is_null() {
            Err(recorder)
        } else {
            Ok(Self { c, recorder })
        }
    }

    fn log(&self) -> Vec<(fmi3Status, String, String)> {
        self.recorder.entries.lock().unwrap().clone()
    }

    fn last(&self) -> String {
        self.log().last().map(|e| e.2.clone()).unwrap_or_default()
    }

    fn init(&self, t0: f64) -> fmi3Status {
        unsafe {
            let s = fmi3EnterInitializationMode(self.c, 0, 0.0, t0, 0, 0.0);
            if s != fmi3OK {
                return s;
            }
            fmi3ExitInitializationMode(self.c)
        }
    }

    fn step(&self, t: f64, h: f64) -> fmi3Status {
        let (mut event, mut terminate, mut early, mut last) = (true, true, true, f64::NAN);
        let s = unsafe {
            fmi3DoStep(
                self.c,
                t,
                h,
                1,
                &mut event,
                &mut terminate,
                &mut early,
                &mut last,
            )
        };
        if s == fmi3OK {
            assert!(!event && !terminate && !early);
            assert!((last - (t + h)).abs() <= 1e-12, "{last} vs {}", t + h);
        }
        s
    }

    fn get(&self, vrs: &[u32]) -> Vec<f64> {
        let mut out = vec![f64::NAN; vrs.len()];
        let s =
            unsafe { fmi3GetFloat64(self.c, vrs.as_ptr(), vrs.len(), out.as_mut_ptr(), vrs.len()) };
        assert_eq!(s, fmi3OK, "{:?}", self.log());
        out
    }

    fn set(&self, vr: u32, value: f64) -> fmi3Status {
        unsafe { fmi3SetFloat64(self.c, &vr, 1, &value, 1) }
    }
}

impl Drop for Fmu3 {
    fn drop(&mut self) {
        unsafe { fmi3FreeInstance(self.c) }
    }
}

/// Every Real output of WheelRail, by the table.
fn real_outputs() -> Vec<u32> {
    wheelrail_fmu::variables::model_info()
        .variables
        .iter()
        .filter(|v| {
            v.causality == fmi2_export::slave::Causality::Output
                && matches!(v.kind, fmi2_export::slave::VariableKind::Real { .. })
        })
        .map(|v| v.value_reference)
        .collect()
}

#[test]
fn the_fmi3_run_equals_the_fmi2_run_bit_for_bit() {
    let outputs = real_outputs();
    assert!(outputs.len() > 10);
    let speed = vr("vehicle.speed");
    let fmu3 = Fmu3::new("three");
    assert_eq!(fmu3.set(speed, 60.0 / 3.6), fmi3OK);
    assert_eq!(fmu3.init(0.0), fmi3OK, "{:?}", fmu3.log());
    let fmu2 = hardening_support::Fmu::new("two");
    assert_eq!(fmu2.set_real(speed, 60.0 / 3.6), hardening_support::fmi2OK);
    assert_eq!(fmu2.init_at(0.0), hardening_support::fmi2OK);
    let h = 1e-4;
    let mut t = 0.0;
    let mut max_n: f64 = 0.0;
    for k in 0..200 {
        assert_eq!(fmu3.step(t, h), fmi3OK, "step {k}: {:?}", fmu3.log());
        assert_eq!(fmu2.step(t, h), hardening_support::fmi2OK);
        t += h;
        let a = fmu3.get(&outputs);
        let b = fmu2.get_reals(&outputs).unwrap();
        assert_eq!(
            a.iter().map(|x| x.to_bits()).collect::<Vec<_>>(),
            b.iter().map(|x| x.to_bits()).collect::<Vec<_>>(),
            "outputs differ after step {k}"
        );
        max_n = max_n.max(
            a[outputs
                .iter()
                .position(|&v| v == vr("contact.left.N"))
                .unwrap()],
        );
    }
    assert!(max_n > 1e4, "the wheel carries load: N = {max_n}");
    // The independent variable `time` (synthesized: the table has none) is the FMU's time.
    let time = fmi3_export::independent_value_reference(wheelrail_fmu::variables::model_info())
        .expect("WheelRail's table has no independent variable");
    assert!((fmu3.get(&[time])[0] - t).abs() < 1e-12);
    assert_eq!(unsafe { fmi3Terminate(fmu3.c) }, fmi3OK);
}

#[test]
fn fmu_states_round_trip_in_memory_and_serialized() {
    let outputs = real_outputs();
    let fmu = Fmu3::new("state");
    assert_eq!(fmu.init(0.0), fmi3OK);
    for k in 0..20 {
        assert_eq!(fmu.step(k as f64 * 1e-4, 1e-4), fmi3OK);
    }
    let mut state: fmi3FMUState = null_mut();
    assert_eq!(unsafe { fmi3GetFMUState(fmu.c, &mut state) }, fmi3OK);
    assert!(!state.is_null());
    let mut size = 0usize;
    assert_eq!(
        unsafe { fmi3SerializedFMUStateSize(fmu.c, state, &mut size) },
        fmi3OK
    );
    let mut bytes = vec![0u8; size];
    assert_eq!(
        unsafe { fmi3SerializeFMUState(fmu.c, state, bytes.as_mut_ptr(), size) },
        fmi3OK
    );
    // A wrong size is refused, naming the FMI 3.0 function.
    assert_eq!(
        unsafe { fmi3SerializeFMUState(fmu.c, state, bytes.as_mut_ptr(), size - 1) },
        fmi3Error
    );
    assert!(
        fmu.last().contains("fmi3SerializedFMUStateSize"),
        "{}",
        fmu.last()
    );
    for k in 20..40 {
        assert_eq!(fmu.step(k as f64 * 1e-4, 1e-4), fmi3OK);
    }
    let reference = fmu.get(&outputs);
    // Back to t = 2 ms in memory, then the same 20 steps again: the same outputs.
    assert_eq!(unsafe { fmi3SetFMUState(fmu.c, state) }, fmi3OK);
    for k in 20..40 {
        assert_eq!(fmu.step(k as f64 * 1e-4, 1e-4), fmi3OK);
    }
    assert_eq!(fmu.get(&outputs), reference);
    // The serialized state into a second instance: the same again.
    let other = Fmu3::new("other");
    let mut restored: fmi3FMUState = null_mut();
    assert_eq!(
        unsafe { fmi3DeserializeFMUState(other.c, bytes.as_ptr(), size, &mut restored) },
        fmi3OK,
        "{:?}",
        other.log()
    );
    assert_eq!(unsafe { fmi3SetFMUState(other.c, restored) }, fmi3OK);
    for k in 20..40 {
        assert_eq!(other.step(k as f64 * 1e-4, 1e-4), fmi3OK);
    }
    assert_eq!(other.get(&outputs), reference);
    // A corrupted buffer is refused and leaves nothing behind.
    let mut corrupted = bytes.clone();
    corrupted[size / 2] ^= 0x40;
    let mut s: fmi3FMUState = null_mut();
    assert_eq!(
        unsafe { fmi3DeserializeFMUState(other.c, corrupted.as_ptr(), size, &mut s) },
        fmi3Error
    );
    assert!(s.is_null());
    // One instance's state is not another's; a forged pointer is never dereferenced.
    assert_eq!(unsafe { fmi3SetFMUState(other.c, state) }, fmi3Error);
    assert!(other.last().contains("not an FMU state of this instance"));
    let mut junk = [0xA5u8; 64];
    assert_eq!(
        unsafe { fmi3SetFMUState(fmu.c, junk.as_mut_ptr() as fmi3FMUState) },
        fmi3Error
    );
    assert!(junk.iter().all(|&b| b == 0xA5));
    assert_eq!(unsafe { fmi3FreeFMUState(fmu.c, &mut state) }, fmi3OK);
    assert!(state.is_null());
    assert_eq!(unsafe { fmi3FreeFMUState(other.c, &mut restored) }, fmi3OK);
}

#[test]
fn instantiation_refuses_what_this_fmu_does_not_offer() {
    // A wrong token, an empty name, Event Mode: null, with the reason logged.
    let wrong = Fmu3::with("w", "{00000000-0000-0000-0000-000000000000}", false)
        .err()
        .expect("a wrong token is refused");
    let log = wrong.entries.lock().unwrap().clone();
    assert!(
        log.iter().any(|e| e.0 == fmi3Error
            && e.2
                .starts_with("fmi3InstantiateCoSimulation: instantiationToken")),
        "{log:?}"
    );
    let empty = Fmu3::with(" ", &wheelrail_token(), false)
        .err()
        .expect("refused");
    assert!(format!("{:?}", empty.entries.lock().unwrap()).contains("instanceName"));
    let events = Fmu3::with("e", &wheelrail_token(), true)
        .err()
        .expect("refused");
    assert!(format!("{:?}", events.entries.lock().unwrap()).contains("hasEventMode = false"));
    // Scheduled Execution is not offered through FMI 3.0.
    let recorder = Box::<Recorder>::default();
    let env = &*recorder as *const Recorder as *mut c_void;
    let name = CString::new("me").unwrap();
    let token = CString::new(wheelrail_token()).unwrap();
    let c = unsafe {
        fmi3InstantiateScheduledExecution(
            name.as_ptr(),
            token.as_ptr(),
            null(),
            0,
            0,
            env,
            Some(record),
            None,
            None,
            None,
        )
    };
    assert!(c.is_null());
    assert!(format!("{:?}", recorder.entries.lock().unwrap()).contains("does not offer it"));
    // The Co-Simulation-only token is not this FMU's (its description has Model Exchange).
    let stale = fmi3_export::instantiation_token(wheelrail_fmu::variables::model_info());
    assert!(Fmu3::with("old", &stale, false).is_err());
    // A null logger is allowed: the instance just cannot tell why it refuses.
    let c = unsafe {
        fmi3InstantiateCoSimulation(
            name.as_ptr(),
            token.as_ptr(),
            null(),
            0,
            0,
            0,
            0,
            null(),
            0,
            null_mut(),
            None,
            None,
        )
    };
    assert!(!c.is_null());
    let x = [0u32];
    let mut v = [0.0f64];
    assert_eq!(
        unsafe { fmi3GetFloat64(c, x.as_ptr(), 1, v.as_mut_ptr(), 2) },
        fmi3Error
    );
    unsafe { fmi3FreeInstance(c) };
}

#[test]
fn hostile_calls_are_refused_with_a_reason_and_change_nothing() {
    // Null and foreign instances.
    assert_eq!(unsafe { fmi3Terminate(null_mut()) }, fmi3Error);
    let mut junk = [0u64; 8];
    assert_eq!(
        unsafe { fmi3Reset(junk.as_mut_ptr() as fmi3Instance) },
        fmi3Error
    );
    unsafe { fmi3FreeInstance(null_mut()) };

    let fmu = Fmu3::new("hostile");
    let speed = vr("vehicle.speed");
    // The state machine: no step before initialization, no initialization twice.
    assert_eq!(fmu.step(0.0, 1e-4), fmi3Error);
    assert!(
        fmu.last()
            .contains("fmi3DoStep: not allowed in state Instantiated"),
        "{}",
        fmu.last()
    );
    // Bad values: NaN, out of range, wrong type, unknown reference, count mismatch.
    assert_eq!(fmu.set(speed, f64::NAN), fmi3Error);
    assert!(fmu.last().contains("not finite"));
    assert_eq!(fmu.set(speed, -1.0), fmi3Error);
    assert!(fmu.last().contains("outside"), "{}", fmu.last());
    assert_eq!(
        unsafe { fmi3SetFloat64(fmu.c, &speed, 1, &1.0, 3) },
        fmi3Error
    );
    assert!(fmu.last().contains("nValues = 3"));
    // The instance still initializes (getters are allowed from Initialization Mode on).
    assert_eq!(fmu.init(0.0), fmi3OK);
    let n_vr = vr("solver.method");
    let mut value = [0.0];
    assert_eq!(
        unsafe { fmi3GetFloat64(fmu.c, &n_vr, 1, value.as_mut_ptr(), 1) },
        fmi3Error
    );
    assert!(
        fmu.last().contains("is of type Int32, not Float64"),
        "{}",
        fmu.last()
    );
    let unknown = 999_999u32;
    let mut i = [0i32];
    assert_eq!(
        unsafe { fmi3GetInt32(fmu.c, &unknown, 1, i.as_mut_ptr(), 1) },
        fmi3Error
    );
    assert!(fmu.last().contains("unknown value reference 999999"));
    let mut f = [0.0f32];
    assert_eq!(
        unsafe { fmi3GetFloat32(fmu.c, &speed, 1, f.as_mut_ptr(), 1) },
        fmi3Error
    );
    assert!(
        fmu.last().contains("is of type Float64, not Float32"),
        "{}",
        fmu.last()
    );
    // A huge count with a bad first element: refused before anything is allocated.
    let bad = [u32::MAX];
    let mut s: fmi3String = null();
    assert_eq!(
        unsafe { fmi3GetString(fmu.c, bad.as_ptr(), 1 << 35, &mut s, 1 << 35) },
        fmi3Error
    );
    assert!(fmu.last().contains("unknown value reference"));
    // Nothing changed: the default speed.
    let default = fmu.get(&[speed])[0];
    assert!((default - 50.0 / 3.6).abs() < 0.01, "{default}");
    assert_eq!(
        unsafe { fmi3EnterInitializationMode(fmu.c, 0, 0.0, 0.0, 0, 0.0) },
        fmi3Error
    );
    // Null out-arguments of fmi3DoStep: refused, time unchanged.
    let mut b = false;
    assert_eq!(
        unsafe { fmi3DoStep(fmu.c, 0.0, 1e-4, 1, &mut b, null_mut(), &mut b, null_mut()) },
        fmi3Error
    );
    assert!(fmu.last().contains("null pointer"));
    assert_eq!(fmu.step(0.0, 1e-4), fmi3OK, "{:?}", fmu.log());
    // A fixed parameter after initialization, a wrong communication point, a bad step.
    assert_eq!(fmu.set(vr("track.cant"), 0.1), fmi3Error);
    assert!(
        fmu.last().contains("cannot be set in state Step Mode"),
        "{}",
        fmu.last()
    );
    assert_eq!(fmu.step(0.5, 1e-4), fmi3Error);
    assert!(fmu.last().contains("does not match the FMU's time"));
    assert_eq!(fmu.step(1e-4, f64::INFINITY), fmi3Error);
    // Functions of what is not offered: refused with the reason.
    assert_eq!(unsafe { fmi3EnterEventMode(fmu.c) }, fmi3Error);
    assert!(fmu.last().contains("no Event Mode"));
    assert_eq!(unsafe { fmi3EnterContinuousTimeMode(fmu.c) }, fmi3Error);
    assert!(fmu.last().contains("a Model Exchange function"));
    assert_eq!(unsafe { fmi3EnterConfigurationMode(fmu.c) }, fmi3Error);
    let mut n = 0usize;
    assert_eq!(
        unsafe { fmi3GetNumberOfContinuousStates(fmu.c, &mut n) },
        fmi3Error
    );
    // Still fine afterwards.
    assert_eq!(fmu.step(1e-4, 1e-4), fmi3OK);
    // Every refusal was logged as an error, every message naming an fmi3 function.
    let errors: Vec<_> = fmu.log().into_iter().filter(|e| e.0 == fmi3Error).collect();
    assert!(errors.len() >= 15, "{errors:?}");
    assert!(
        errors
            .iter()
            .all(|e| e.2.starts_with("fmi3") && !e.2.contains("fmi2")),
        "{errors:?}"
    );
}

#[test]
fn a_discarded_step_reports_the_last_successful_time() {
    let fmu = Fmu3::new("discard");
    // At most 10 internal RK4 steps (of 1e-5 s) per fmi3DoStep: a step of 1 ms is discarded.
    let max_steps = vr("solver.max_steps");
    assert_eq!(
        unsafe { fmi3SetInt32(fmu.c, &max_steps, 1, &10, 1) },
        fmi3OK
    );
    let step = vr("solver.rk4_step");
    assert_eq!(unsafe { fmi3SetFloat64(fmu.c, &step, 1, &1e-5, 1) }, fmi3OK);
    assert_eq!(fmu.init(0.0), fmi3OK);
    assert_eq!(fmu.step(0.0, 1e-4), fmi3OK, "{:?}", fmu.log());
    let (mut e, mut t, mut r, mut last) = (true, true, true, f64::NAN);
    let status = unsafe { fmi3DoStep(fmu.c, 1e-4, 1e-3, 1, &mut e, &mut t, &mut r, &mut last) };
    assert_eq!(status, fmi3Discard, "{:?}", fmu.log());
    assert!(fmu
        .log()
        .iter()
        .any(|m| m.0 == fmi3Discard && m.2.starts_with("fmi3DoStep: ")));
    assert!(last.is_finite() && (1e-4..1.1e-3).contains(&last), "{last}");
    assert!(!e && !t && !r);
    // Only restore, terminate, reset or getters now; a further step is refused.
    assert_eq!(fmu.step(last, 1e-4), fmi3Error);
    assert!(fmu.last().contains("discarded"), "{}", fmu.last());
    let n = fmu.get(&[vr("contact.left.N")])[0];
    assert!(n.is_finite());
    assert_eq!(unsafe { fmi3Reset(fmu.c) }, fmi3OK);
    assert_eq!(fmu.init(0.0), fmi3OK);
    assert_eq!(fmu.step(0.0, 1e-4), fmi3OK);
}

#[test]
fn directional_and_adjoint_derivatives_agree_with_fmi2() {
    let fmu = Fmu3::new("d");
    assert_eq!(fmu.init(0.0), fmi3OK);
    for k in 0..20 {
        assert_eq!(fmu.step(k as f64 * 1e-4, 1e-4), fmi3OK);
    }
    let unknowns = [vr("suspension.left.F"), vr("contact.left.N")];
    let knowns = [vr("bogie.left.z"), vr("bogie.left.v")];
    let mut columns = [[f64::NAN; 2]; 2];
    for (j, column) in columns.iter_mut().enumerate() {
        let mut seed = [0.0; 2];
        seed[j] = 1.0;
        assert_eq!(
            unsafe {
                fmi3GetDirectionalDerivative(
                    fmu.c,
                    unknowns.as_ptr(),
                    2,
                    knowns.as_ptr(),
                    2,
                    seed.as_ptr(),
                    2,
                    column.as_mut_ptr(),
                    2,
                )
            },
            fmi3OK,
            "{:?}",
            fmu.log()
        );
    }
    assert!(columns.iter().flatten().all(|x| x.is_finite()));
    assert!(
        columns[0][0] != 0.0,
        "the suspension force depends on the bogie displacement"
    );
    // The FMI 2.0 function of the same slave at the same state gives the same column.
    let fmu2 = hardening_support::Fmu::new("d2");
    assert_eq!(fmu2.init_at(0.0), hardening_support::fmi2OK);
    for k in 0..20 {
        assert_eq!(fmu2.step(k as f64 * 1e-4, 1e-4), hardening_support::fmi2OK);
    }
    let mut dv = [f64::NAN; 2];
    assert_eq!(
        unsafe {
            wheelrail_fmu::c_api::fmi2GetDirectionalDerivative(
                fmu2.c,
                unknowns.as_ptr(),
                2,
                knowns.as_ptr(),
                1,
                [1.0].as_ptr(),
                dv.as_mut_ptr(),
            )
        },
        hardening_support::fmi2OK
    );
    assert_eq!(dv, columns[0]);
    // Adjoint: sensitivity = seed^T J, from the same columns.
    let seed = [2.0, -0.5];
    let mut sensitivity = [f64::NAN; 2];
    assert_eq!(
        unsafe {
            fmi3GetAdjointDerivative(
                fmu.c,
                unknowns.as_ptr(),
                2,
                knowns.as_ptr(),
                2,
                seed.as_ptr(),
                2,
                sensitivity.as_mut_ptr(),
                2,
            )
        },
        fmi3OK
    );
    for j in 0..2 {
        let expected = seed[0] * columns[j][0] + seed[1] * columns[j][1];
        assert!(
            (sensitivity[j] - expected).abs() <= 1e-9 * expected.abs().max(1.0),
            "{j}: {} vs {expected}",
            sensitivity[j]
        );
    }
    // Wrong counts are refused.
    assert_eq!(
        unsafe {
            fmi3GetAdjointDerivative(
                fmu.c,
                unknowns.as_ptr(),
                2,
                knowns.as_ptr(),
                2,
                seed.as_ptr(),
                1,
                sensitivity.as_mut_ptr(),
                2,
            )
        },
        fmi3Error
    );
    assert!(fmu.last().contains("nSeed = 1"));
}

#[test]
fn the_fmi3_description_follows_the_table() {
    for (info, me) in [
        (
            wheelrail_fmu::variables::model_info(),
            &wheelrail_fmu::variables::MODEL_EXCHANGE,
        ),
        (vehicle_fmu::model_info(), &vehicle_fmu::MODEL_EXCHANGE),
    ] {
        let xml = fmi3_export::model_description_xml3_with(info, Some(me));
        let doc = roxmltree_free_parse(&xml);
        assert_eq!(
            doc.attr("fmiModelDescription", "fmiVersion"),
            Some("3.0".into())
        );
        assert_eq!(
            doc.attr("fmiModelDescription", "instantiationToken"),
            Some(fmi3_export::instantiation_token_with(info, Some(me)))
        );
        assert_eq!(
            doc.attr("CoSimulation", "modelIdentifier"),
            Some(info.model_identifier.to_owned())
        );
        assert_eq!(
            doc.attr("CoSimulation", "hasEventMode"),
            Some("false".into())
        );
        assert_eq!(
            doc.attr("CoSimulation", "canGetAndSetFMUState"),
            Some("true".into())
        );
        // Every table variable once, typed, plus the independent variable when the table
        // declares none and one variable per event indicator.
        let typed = ["Float64", "Int32", "Boolean", "String"];
        let variables: Vec<&(String, Vec<(String, String)>)> = doc
            .elements
            .iter()
            .filter(|(tag, attrs)| {
                typed.contains(&tag.as_str()) && attrs.iter().any(|(k, _)| k == "valueReference")
            })
            .collect();
        let synthetic = fmi3_export::description::independent_value_reference(info).is_some();
        assert_eq!(
            variables.len(),
            info.variables.len() + usize::from(synthetic) + me.number_of_event_indicators
        );
        let independent = variables
            .iter()
            .filter(|(_, a)| {
                a.iter()
                    .any(|(k, v)| k == "causality" && v == "independent")
            })
            .count();
        assert_eq!(independent, 1);
        for v in info.variables {
            let name = v.name.to_owned();
            let (tag, _) = variables
                .iter()
                .find(|(_, a)| a.iter().any(|(k, x)| k == "name" && *x == name))
                .unwrap_or_else(|| panic!("{} missing", v.name));
            assert_eq!(tag, fmi3_export::functions::type_name(&v.kind));
        }
        let outputs = info
            .variables
            .iter()
            .filter(|v| v.causality == fmi2_export::slave::Causality::Output)
            .count();
        assert_eq!(doc.count("Output"), outputs);
        assert!(doc.count("InitialUnknown") > 0);
    }
}

/// A flat list of (tag, attributes) of every element start, by quick-xml.
struct Flat {
    elements: Vec<(String, Vec<(String, String)>)>,
}

impl Flat {
    fn attr(&self, tag: &str, key: &str) -> Option<String> {
        self.elements
            .iter()
            .find(|(t, _)| t == tag)
            .and_then(|(_, a)| a.iter().find(|(k, _)| k == key).map(|(_, v)| v.clone()))
    }
    fn count(&self, tag: &str) -> usize {
        self.elements.iter().filter(|(t, _)| t == tag).count()
    }
}

fn roxmltree_free_parse(xml: &str) -> Flat {
    use quick_xml::events::Event;
    let mut reader = quick_xml::Reader::from_str(xml);
    let mut elements = Vec::new();
    loop {
        match reader.read_event().expect("well-formed XML") {
            Event::Start(e) | Event::Empty(e) => {
                let tag = e.name().as_ref().to_owned();
                let attrs = e
                    .attributes()
                    .map(|a| {
                        let a = a.unwrap();
                        (
                            a.key.as_ref().to_owned(),
                            a.normalized_value(quick_xml::XmlVersion::Implicit1_0)
                                .unwrap()
                                .into_owned(),
                        )
                    })
                    .collect();
                elements.push((tag, attrs));
            }
            Event::Eof => break,
            _ => {}
        }
    }
    Flat { elements }
}

#[test]
fn vehicle_runs_through_fmi3() {
    let info = vehicle_fmu::model_info();
    let token = CString::new(vehicle_token()).unwrap();
    let recorder = Box::<Recorder>::default();
    let name = CString::new("vehicle").unwrap();
    let c = unsafe {
        v3::fmi3InstantiateCoSimulation(
            name.as_ptr(),
            token.as_ptr(),
            null(),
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
    assert!(!c.is_null(), "{:?}", recorder.entries.lock().unwrap());
    // The same token is WheelRail's? No: each model has its own.
    assert_ne!(vehicle_token(), wheelrail_token());
    unsafe {
        assert_eq!(
            v3::fmi3EnterInitializationMode(c, 0, 0.0, 0.0, 1, 1.0),
            fmi3OK
        );
        assert_eq!(v3::fmi3ExitInitializationMode(c), fmi3OK);
        let outputs: Vec<u32> = info
            .variables
            .iter()
            .filter(|v| v.causality == fmi2_export::slave::Causality::Output)
            .map(|v| v.value_reference)
            .collect();
        let mut t = 0.0;
        let (mut e, mut term, mut r, mut last) = (false, false, false, 0.0);
        for _ in 0..50 {
            assert_eq!(
                v3::fmi3DoStep(c, t, 1e-3, 1, &mut e, &mut term, &mut r, &mut last),
                fmi3OK
            );
            t += 1e-3;
        }
        let mut values = vec![f64::NAN; outputs.len()];
        assert_eq!(
            v3::fmi3GetFloat64(
                c,
                outputs.as_ptr(),
                outputs.len(),
                values.as_mut_ptr(),
                values.len()
            ),
            fmi3OK
        );
        assert!(values.iter().all(|x| x.is_finite()), "{values:?}");
        // Past stopTime: refused.
        assert_eq!(
            v3::fmi3DoStep(c, t, 2.0, 1, &mut e, &mut term, &mut r, &mut last),
            fmi3Error
        );
        v3::fmi3FreeInstance(c);
    }
}
