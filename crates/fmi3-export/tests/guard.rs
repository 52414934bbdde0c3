//! The FMI 3.0 layer's guard on a toy slave: a panic in the model becomes `fmi3Error`
//! (logged, instance in its error state, `fmi3Reset` recovers), a call from inside the
//! logger callback is refused as concurrent, and the typed accessors check their counts.

use std::cell::RefCell;
use std::ffi::{c_void, CStr, CString};
use std::path::PathBuf;
use std::ptr::{null, null_mut};

use fmi2_export::prelude::*;
use fmi3Status::*;
use fmi3_export::types::*;

static TABLE: Table<Toy> = Table::new(
    ModelInfo {
        default_experiment: DefaultExperiment::new(0.0, 1.0, 1e-6, 0.1),
        ..ModelInfo::new("Toy", "A slave that panics on request")
    },
    |t| {
        t.real(1, "k", "Gain; 13 makes the step panic")
            .parameter()
            .tunable()
            .access((
                |s: &Toy| s.k,
                |s: &mut Toy, v| {
                    s.k = v;
                    Ok(())
                },
            ));
        t.real(2, "y", "k t").output().get(|s: &Toy| s.k * s.t);
        t.boolean(3, "flag", "").parameter().access((
            |s: &Toy| s.flag,
            |s: &mut Toy, v| {
                s.flag = v;
                Ok(())
            },
        ));
    },
);

#[derive(Clone)]
struct Toy {
    t: f64,
    k: f64,
    flag: bool,
}

impl CoSimSlave for Toy {
    fn table() -> &'static Table<Self> {
        &TABLE
    }
    fn instantiate(_: Option<PathBuf>) -> Result<Self, SlaveError> {
        Ok(Toy {
            t: 0.0,
            k: 1.0,
            flag: false,
        })
    }
    fn setup_experiment(
        &mut self,
        _: Option<f64>,
        start: f64,
        _: Option<f64>,
    ) -> Result<(), SlaveError> {
        self.t = start;
        Ok(())
    }
    fn time(&self) -> f64 {
        self.t
    }
    fn do_step(&mut self, target: f64, _: &mut dyn Log) -> Result<(), StepFailure> {
        assert!(self.k != 13.0, "unlucky gain");
        self.t = target;
        Ok(())
    }
}

mod c {
    fmi3_export::export_fmi3!(@without_no_mangle super::Toy);
}
use c::*;

#[derive(Default)]
struct Env {
    instance: RefCell<Option<usize>>,
    messages: RefCell<Vec<(fmi3Status, String)>>,
    /// Status of the call the logger made back into the instance.
    reentrant: RefCell<Option<fmi3Status>>,
}

unsafe extern "C" fn log(env: *mut c_void, status: fmi3Status, _: fmi3String, message: fmi3String) {
    let env = &*(env as *const Env);
    let text = CStr::from_ptr(message).to_string_lossy().into_owned();
    env.messages.borrow_mut().push((status, text.clone()));
    if text.contains("reenter") {
        if let Some(i) = *env.instance.borrow() {
            let s = fmi3Terminate(i as fmi3Instance);
            *env.reentrant.borrow_mut() = Some(s);
        }
    }
}

fn instantiate(env: &Env) -> fmi3Instance {
    let name = CString::new("toy").unwrap();
    let token = CString::new(fmi3_export::instantiation_token(Toy::model_info())).unwrap();
    let i = unsafe {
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
            env as *const Env as *mut c_void,
            Some(log),
            None,
        )
    };
    assert!(!i.is_null());
    *env.instance.borrow_mut() = Some(i as usize);
    i
}

fn step(i: fmi3Instance, t: f64, h: f64) -> fmi3Status {
    let (mut a, mut b, mut c, mut last) = (false, false, false, 0.0);
    unsafe { fmi3DoStep(i, t, h, 1, &mut a, &mut b, &mut c, &mut last) }
}

#[test]
fn a_panic_in_the_model_is_an_error_and_reset_recovers() {
    let env = Env::default();
    let i = instantiate(&env);
    unsafe {
        assert_eq!(fmi3EnterInitializationMode(i, 0, 0.0, 0.0, 0, 0.0), fmi3OK);
        assert_eq!(fmi3ExitInitializationMode(i), fmi3OK);
        assert_eq!(step(i, 0.0, 0.1), fmi3OK);
        assert_eq!(fmi3SetFloat64(i, &1, 1, &13.0, 1), fmi3OK);
        assert_eq!(step(i, 0.1, 0.1), fmi3Error);
        let last = env.messages.borrow().last().cloned().unwrap();
        assert_eq!(last.0, fmi3Error);
        assert!(
            last.1
                .starts_with("fmi3DoStep: the model panicked: unlucky gain"),
            "{last:?}"
        );
        // The error state: no step, getters and reset remain.
        assert_eq!(step(i, 0.1, 0.1), fmi3Error);
        assert!(env
            .messages
            .borrow()
            .last()
            .unwrap()
            .1
            .contains("not allowed in state Error"));
        let mut y = [f64::NAN];
        assert_eq!(fmi3GetFloat64(i, &2, 1, y.as_mut_ptr(), 1), fmi3OK);
        assert_eq!(y[0], 13.0 * 0.1);
        assert_eq!(fmi3Reset(i), fmi3OK);
        assert_eq!(fmi3EnterInitializationMode(i, 0, 0.0, 0.0, 0, 0.0), fmi3OK);
        assert_eq!(fmi3ExitInitializationMode(i), fmi3OK);
        assert_eq!(step(i, 0.0, 0.1), fmi3OK);
        fmi3FreeInstance(i);
    }
}

#[test]
fn a_call_from_inside_the_logger_is_refused_as_concurrent() {
    let env = Env::default();
    let i = instantiate(&env);
    unsafe {
        // A refused call logs; the logger calls fmi3Terminate on the same instance.
        let bad = CString::new("reenter").unwrap();
        let categories = [bad.as_ptr()];
        assert_eq!(fmi3SetDebugLogging(i, 1, 1, categories.as_ptr()), fmi3Error);
        assert_eq!(*env.reentrant.borrow(), Some(fmi3Error));
        assert!(env.messages.borrow().iter().any(|m| m
            .1
            .starts_with("fmi3Terminate: another call on this instance")));
        // Nothing was terminated: the instance still initializes.
        assert_eq!(fmi3EnterInitializationMode(i, 0, 0.0, 0.0, 0, 0.0), fmi3OK);
        fmi3FreeInstance(i);
    }
}

#[test]
fn booleans_are_read_as_bytes_and_counts_are_checked() {
    let env = Env::default();
    let i = instantiate(&env);
    unsafe {
        // Any nonzero byte is true (a C bool holding 2 is not undefined behaviour here).
        let two = [2u8];
        assert_eq!(fmi3SetBoolean(i, &3, 1, two.as_ptr(), 1), fmi3OK);
        assert_eq!(fmi3EnterInitializationMode(i, 0, 0.0, 0.0, 0, 0.0), fmi3OK);
        let mut b = [false];
        assert_eq!(fmi3GetBoolean(i, &3, 1, b.as_mut_ptr(), 1), fmi3OK);
        assert!(b[0]);
        // nValues must equal nValueReferences; null arrays with a nonzero count are refused.
        assert_eq!(fmi3GetBoolean(i, &3, 1, b.as_mut_ptr(), 2), fmi3Error);
        assert_eq!(fmi3GetFloat64(i, null(), 1, null_mut(), 1), fmi3Error);
        assert!(env
            .messages
            .borrow()
            .last()
            .unwrap()
            .1
            .contains("null pointer"));
        // Empty requests are fine, also with null arrays.
        assert_eq!(fmi3GetFloat64(i, null(), 0, null_mut(), 0), fmi3OK);
        assert_eq!(fmi3GetInt64(i, null(), 0, null_mut(), 0), fmi3OK);
        // The toy has no independent variable: `time` is synthesized at the first free
        // value reference (0) and reads the slave's time.
        assert_eq!(
            fmi3_export::independent_value_reference(Toy::model_info()),
            Some(0)
        );
        let mut t = [f64::NAN];
        assert_eq!(fmi3GetFloat64(i, &0, 1, t.as_mut_ptr(), 1), fmi3OK);
        assert_eq!(t[0], 0.0);
        assert_eq!(fmi3SetFloat64(i, &0, 1, &1.0, 1), fmi3Error);
        fmi3FreeInstance(i);
    }
}
