//! One generic function per FMI 2.0 function (common + Co-Simulation API, 34 in all, and
//! the ten of Model Exchange in `functions/model_exchange.rs`, re-exported here), with
//! the C signature of `fmi2FunctionTypes.h`. The `extern "C"` symbols made by
//! [`crate::export_fmi2!`] are one-line calls into these.
//!
//! Every body: a null / tag check of the instance; `catch_unwind` around everything (a
//! panic becomes `fmi2Error`, is logged, and the instance enters `Error`); the
//! state-machine check of [`Function::mask`] at the top, logging e.g. `fmi2DoStep: not
//! allowed in state Instantiated`; null checks of every pointer (a null array with
//! length 0 is fine); then the call on the safe [`Instance`].
//!
//! # Safety
//!
//! The functions are `unsafe` because they take raw pointers from C. Callers must pass
//! what FMI 2.0 specifies: `c` null or a live component from [`instantiate`] for the same
//! `S`; arrays null or valid for the given length; strings null or NUL-terminated;
//! FMU states any value (they are looked up in the instance's own registry, never
//! dereferenced). Null pointers, misaligned pointers, components whose tag does not match,
//! FMU states that are not the instance's, and a call made while another call on the same
//! instance is running are rejected with `fmi2Error` instead.

use std::any::Any;
use std::ffi::{c_char, CStr};
use std::panic::{catch_unwind, AssertUnwindSafe};
use std::sync::atomic::Ordering;

use super::instance::{CallError, CallResult, Instance, InstantiateArgs};
use super::logger::Sink;
use super::model_exchange::ModelExchangeInfo;
use super::slave::CoSimSlave;
use super::state::Function;
use super::types::*;

// The ten Model Exchange functions (`functions/model_exchange.rs`).
mod model_exchange;
pub use model_exchange::*;

/// The panic payload as text (also used by the FMI 3.0 layer, fmi3-export).
#[doc(hidden)]
pub fn panic_message(payload: &(dyn Any + Send)) -> String {
    if let Some(s) = payload.downcast_ref::<&str>() {
        (*s).to_owned()
    } else if let Some(s) = payload.downcast_ref::<String>() {
        s.clone()
    } else {
        "(non-text panic payload)".to_owned()
    }
}

/// The instance behind `c`, if `c` is non-null, aligned and tagged.
unsafe fn instance_ptr<S: CoSimSlave>(c: fmi2Component) -> Option<*mut Instance<S>> {
    let ptr = c as *mut Instance<S>;
    if ptr.is_null() || !ptr.is_aligned() {
        return None;
    }
    // SAFETY: non-null and aligned; per the contract above it points to an instance made
    // by `instantiate`, whose first field (`repr(C)`) is the tag; the tag guards against
    // the grossest misuse (a foreign or freed pointer).
    if (ptr as *const u64).read() == super::instance::INSTANCE_TAG {
        Some(ptr)
    } else {
        None
    }
}

/// Sets the instance's busy flag, or, when another call holds it, logs why this one is
/// refused and returns `false`. Only the flag and the logger's immutable fields are read,
/// through raw pointers: no reference to the instance is made while another call may
/// hold one.
unsafe fn enter<S: CoSimSlave>(ptr: *mut Instance<S>, function: Function) -> bool {
    // SAFETY: `ptr` passed `instance_ptr`; the flag is an atomic, shared by design.
    let busy = &*Instance::busy_flag(ptr);
    if !busy.swap(true, Ordering::Acquire) {
        return true;
    }
    let message = format!(
        "{}: another call on this instance is still running (concurrent calls from two \
         threads, or a call from inside the logger callback); FMI 2.0 forbids calling one \
         instance concurrently: this call was refused and changed nothing",
        function.c_name()
    );
    // SAFETY: see `Instance::logger_ptr`: `emit` reads only fields set once at
    // instantiation.
    let _ = catch_unwind(AssertUnwindSafe(|| {
        (*Instance::logger_ptr(ptr)).emit(fmi2Status::fmi2Error, "logStatusError", &message)
    }));
    false
}

/// Clears the busy flag set by a successful [`enter`].
unsafe fn leave<S: CoSimSlave>(ptr: *mut Instance<S>) {
    // SAFETY: as in `enter`.
    (*Instance::busy_flag(ptr)).store(false, Ordering::Release);
}

/// Runs `body` on the instance behind `c` with the busy flag, the panic guard and the
/// state check.
unsafe fn guard<S: CoSimSlave>(
    c: fmi2Component,
    function: Function,
    body: impl FnOnce(&mut Instance<S>) -> CallResult,
) -> fmi2Status {
    let Some(ptr) = instance_ptr::<S>(c) else {
        return fmi2Status::fmi2Error;
    };
    if !enter(ptr, function) {
        return fmi2Status::fmi2Error;
    }
    let status = guarded(ptr, function, body);
    leave(ptr);
    status
}

unsafe fn guarded<S: CoSimSlave>(
    ptr: *mut Instance<S>,
    function: Function,
    body: impl FnOnce(&mut Instance<S>) -> CallResult,
) -> fmi2Status {
    // SAFETY: checked by `instance_ptr`; the busy flag held by `guard` makes this the only
    // reference.
    let instance = &mut *ptr;
    match guarded_call(instance, function, body) {
        Ok(success) => success.into(),
        Err(error) => error.failure.into(),
    }
}

/// What every call on an instance does around its body, on the C path and in
/// [`crate::in_process`] alike: the state-machine check of `function`, then `body`, both
/// under `catch_unwind`; a refusal or failure is logged (prefixed with the function's name)
/// and returned. A panic moves the instance to `Error` (`Fatal` when it came from
/// `fmi2Reset`) and comes back as the `fmi2Error` (`fmi2Fatal`) it was logged as. Logging
/// itself never unwinds out of here either (a Rust sink may panic).
pub fn guarded_call<S: CoSimSlave, T>(
    instance: &mut Instance<S>,
    function: Function,
    body: impl FnOnce(&mut Instance<S>) -> Result<T, CallError>,
) -> Result<T, CallError> {
    let result = catch_unwind(AssertUnwindSafe(|| {
        instance.check_state(function)?;
        body(instance)
    }));
    let error = match result {
        Ok(Ok(value)) => return Ok(value),
        Ok(Err(error)) => error,
        Err(payload) => instance.on_panic(function, &panic_message(payload.as_ref())),
    };
    let _ = catch_unwind(AssertUnwindSafe(|| instance.report(function, &error)));
    Err(error)
}

fn null(what: &str, n: usize) -> CallError {
    CallError::error(format!("{what} is a null pointer (n = {n})"))
}

/// `n` elements at `ptr`; null is fine when `n == 0`.
///
/// # Safety
/// See the module documentation (the pointer is valid for `n` elements or null).
#[doc(hidden)]
pub unsafe fn input<'a, T>(ptr: *const T, n: usize, what: &str) -> Result<&'a [T], CallError> {
    if n == 0 {
        return Ok(&[]);
    }
    if ptr.is_null() {
        return Err(null(what, n));
    }
    if !ptr.is_aligned() || n > isize::MAX as usize / std::mem::size_of::<T>().max(1) {
        return Err(CallError::error(format!(
            "{what} is misaligned or its length {n} is impossible"
        )));
    }
    // SAFETY: non-null, aligned, and (per the contract) valid for `n` elements.
    Ok(std::slice::from_raw_parts(ptr, n))
}

/// `n` writable elements at `ptr`; null is fine when `n == 0`.
///
/// # Safety
/// See the module documentation (the pointer is valid for `n` elements or null).
#[doc(hidden)]
pub unsafe fn output<'a, T>(ptr: *mut T, n: usize, what: &str) -> Result<&'a mut [T], CallError> {
    if n == 0 {
        return Ok(&mut []);
    }
    if ptr.is_null() {
        return Err(null(what, n));
    }
    if !ptr.is_aligned() || n > isize::MAX as usize / std::mem::size_of::<T>().max(1) {
        return Err(CallError::error(format!(
            "{what} is misaligned or its length {n} is impossible"
        )));
    }
    // SAFETY: as in `input`; the importer owns the memory and does not read it meanwhile.
    Ok(std::slice::from_raw_parts_mut(ptr, n))
}

/// One out-parameter.
///
/// # Safety
/// See the module documentation (the pointer is valid for `n` elements or null).
#[doc(hidden)]
pub unsafe fn out_ref<'a, T>(ptr: *mut T, what: &str) -> Result<&'a mut T, CallError> {
    Ok(&mut output(ptr, 1, what)?[0])
}

/// A C string as UTF-8; `None` for a null pointer.
///
/// # Safety
/// See the module documentation (the pointer is valid for `n` elements or null).
#[doc(hidden)]
pub unsafe fn c_str<'a>(ptr: fmi2String, what: &str) -> Result<Option<&'a str>, CallError> {
    if ptr.is_null() {
        return Ok(None);
    }
    // SAFETY: non-null and, per the contract, NUL-terminated.
    CStr::from_ptr(ptr)
        .to_str()
        .map(Some)
        .map_err(|e| CallError::error(format!("{what} is not UTF-8: {e}")))
}

/// Each element of a string array, all non-null.
///
/// # Safety
/// See the module documentation (the pointer is valid for `n` elements or null).
#[doc(hidden)]
pub unsafe fn c_strs<'a>(
    ptr: *const fmi2String,
    n: usize,
    what: &str,
) -> Result<Vec<&'a str>, CallError> {
    let pointers = input(ptr, n, what)?;
    // Grown per checked element, never sized by the importer's count `n`.
    let mut out = Vec::new();
    for (i, &p) in pointers.iter().enumerate() {
        let item = format!("{what}[{i}]");
        match c_str(p, &item)? {
            Some(s) => out.push(s),
            None => return Err(CallError::error(format!("{item} is a null pointer"))),
        }
    }
    Ok(out)
}

// ---------------------------------------------------------------------- no instance

/// `fmi2GetTypesPlatform`: `"default"`.
pub fn get_types_platform() -> *const c_char {
    fmi2TypesPlatform.as_ptr()
}

/// `fmi2GetVersion`: `"2.0"`.
pub fn get_version() -> *const c_char {
    fmi2Version.as_ptr()
}

/// `fmi2Instantiate`. Returns null (after logging why, when a logger was given) for a
/// null or empty name, a type other than Co-Simulation, a null callbacks struct or
/// logger, a null or wrong GUID, or a failing `S::instantiate`. A null or unparsable
/// resource location only logs a warning.
///
/// # Safety
/// See the module documentation.
#[allow(clippy::too_many_arguments)]
pub unsafe fn instantiate<S: CoSimSlave>(
    instance_name: fmi2String,
    fmu_type: fmi2Type,
    fmu_guid: fmi2String,
    fmu_resource_location: fmi2String,
    functions: *const fmi2CallbackFunctions,
    visible: fmi2Boolean,
    logging_on: fmi2Boolean,
) -> fmi2Component {
    instantiate_with::<S>(
        instance_name,
        fmu_type,
        fmu_guid,
        fmu_resource_location,
        functions,
        visible,
        logging_on,
        None,
    )
}

/// [`instantiate`], also accepting `fmi2ModelExchange` when `model_exchange` is given
/// (the `fmi2Instantiate` of `export_fmi2!(S, model_exchange)`, which passes
/// `Some(S::model_exchange_info())`).
///
/// # Safety
/// See the module documentation.
#[allow(clippy::too_many_arguments)]
pub unsafe fn instantiate_with<S: CoSimSlave>(
    instance_name: fmi2String,
    fmu_type: fmi2Type,
    fmu_guid: fmi2String,
    fmu_resource_location: fmi2String,
    functions: *const fmi2CallbackFunctions,
    visible: fmi2Boolean,
    logging_on: fmi2Boolean,
    model_exchange: Option<&'static ModelExchangeInfo>,
) -> fmi2Component {
    let result = catch_unwind(AssertUnwindSafe(|| {
        if functions.is_null() || !functions.is_aligned() {
            return std::ptr::null_mut();
        }
        // Copy what we keep: the struct need not outlive this call.
        let callbacks = *functions;
        let Some(logger) = callbacks.logger else {
            return std::ptr::null_mut();
        };
        let environment = callbacks.componentEnvironment;
        let name = c_str(instance_name, "instanceName").ok().flatten();
        let guid = c_str(fmu_guid, "fmuGUID").ok().flatten();
        let resources = c_str(fmu_resource_location, "fmuResourceLocation")
            .ok()
            .flatten();
        let args = InstantiateArgs {
            instance_name: name,
            fmu_type,
            guid,
            resource_location: resources,
            sink: Sink::C {
                callback: logger,
                environment,
            },
            visible: visible != 0,
            logging_on: logging_on != 0,
        };
        match Instance::<S>::instantiate_with(args, model_exchange) {
            Ok(instance) => Box::into_raw(Box::new(instance)) as fmi2Component,
            Err(_) => std::ptr::null_mut(),
        }
    }));
    result.unwrap_or(std::ptr::null_mut())
}

/// `fmi2FreeInstance`: drops everything, the FMU states the importer did not free
/// included; null is a no-op. While another call on the instance runs, nothing is freed
/// (the error is logged): freeing then would pull the instance from under that call.
///
/// # Safety
/// See the module documentation; `c` is dangling afterwards.
pub unsafe fn free_instance<S: CoSimSlave>(c: fmi2Component) {
    let Some(ptr) = instance_ptr::<S>(c) else {
        return;
    };
    if !enter(ptr, Function::FreeInstance) {
        return;
    }
    let _ = catch_unwind(AssertUnwindSafe(|| {
        // SAFETY: made by `Box::into_raw` in `instantiate`; freed exactly once.
        let mut instance = Box::from_raw(ptr);
        instance.invalidate();
        drop(instance);
    }));
}

// ---------------------------------------------------------------------- common API

/// `fmi2SetDebugLogging`.
///
/// # Safety
/// See the module documentation.
pub unsafe fn set_debug_logging<S: CoSimSlave>(
    c: fmi2Component,
    logging_on: fmi2Boolean,
    n_categories: usize,
    categories: *const fmi2String,
) -> fmi2Status {
    guard::<S>(c, Function::SetDebugLogging, |i| {
        let categories = c_strs(categories, n_categories, "categories")?;
        i.set_debug_logging(logging_on != 0, &categories)
    })
}

/// `fmi2SetupExperiment`.
///
/// # Safety
/// See the module documentation.
pub unsafe fn setup_experiment<S: CoSimSlave>(
    c: fmi2Component,
    tolerance_defined: fmi2Boolean,
    tolerance: fmi2Real,
    start_time: fmi2Real,
    stop_time_defined: fmi2Boolean,
    stop_time: fmi2Real,
) -> fmi2Status {
    guard::<S>(c, Function::SetupExperiment, |i| {
        i.setup_experiment(
            (tolerance_defined != 0).then_some(tolerance),
            start_time,
            (stop_time_defined != 0).then_some(stop_time),
        )
    })
}

/// `fmi2EnterInitializationMode`.
///
/// # Safety
/// See the module documentation.
pub unsafe fn enter_initialization_mode<S: CoSimSlave>(c: fmi2Component) -> fmi2Status {
    guard::<S>(c, Function::EnterInitializationMode, |i| {
        i.enter_initialization_mode()
    })
}

/// `fmi2ExitInitializationMode`.
///
/// # Safety
/// See the module documentation.
pub unsafe fn exit_initialization_mode<S: CoSimSlave>(c: fmi2Component) -> fmi2Status {
    guard::<S>(c, Function::ExitInitializationMode, |i| {
        i.exit_initialization_mode()
    })
}

/// `fmi2Terminate`.
///
/// # Safety
/// See the module documentation.
pub unsafe fn terminate<S: CoSimSlave>(c: fmi2Component) -> fmi2Status {
    guard::<S>(c, Function::Terminate, |i| i.terminate())
}

/// `fmi2Reset`.
///
/// # Safety
/// See the module documentation.
pub unsafe fn reset<S: CoSimSlave>(c: fmi2Component) -> fmi2Status {
    guard::<S>(c, Function::Reset, |i| i.reset())
}

macro_rules! getter {
    ($(#[$doc:meta])* $name:ident, $function:ident, $t:ty, $method:ident) => {
        $(#[$doc])*
        ///
        /// # Safety
        /// See the module documentation.
        pub unsafe fn $name<S: CoSimSlave>(
            c: fmi2Component,
            vr: *const fmi2ValueReference,
            nvr: usize,
            value: *mut $t,
        ) -> fmi2Status {
            guard::<S>(c, Function::$function, |i| {
                let vr = input(vr, nvr, "vr")?;
                let value = output(value, nvr, "value")?;
                i.$method(vr, value)
            })
        }
    };
}

getter!(
    /// `fmi2GetReal`.
    get_real, GetReal, fmi2Real, get_real
);
getter!(
    /// `fmi2GetInteger`.
    get_integer, GetInteger, fmi2Integer, get_integer
);
getter!(
    /// `fmi2GetBoolean`: writes 0 or 1.
    get_boolean, GetBoolean, fmi2Boolean, get_boolean
);
getter!(
    /// `fmi2GetString`: the strings stay valid until the next `fmi2GetString`,
    /// `fmi2Reset` or `fmi2FreeInstance` of this instance.
    get_string, GetString, fmi2String, get_string
);

macro_rules! setter {
    ($(#[$doc:meta])* $name:ident, $function:ident, $t:ty, $method:ident) => {
        $(#[$doc])*
        ///
        /// # Safety
        /// See the module documentation.
        pub unsafe fn $name<S: CoSimSlave>(
            c: fmi2Component,
            vr: *const fmi2ValueReference,
            nvr: usize,
            value: *const $t,
        ) -> fmi2Status {
            guard::<S>(c, Function::$function, |i| {
                let vr = input(vr, nvr, "vr")?;
                let value = input(value, nvr, "value")?;
                i.$method(vr, value)
            })
        }
    };
}

setter!(
    /// `fmi2SetReal`: all-or-nothing; NaN, inf or out of `[min, max]` is `fmi2Error`.
    set_real, SetReal, fmi2Real, set_real
);
setter!(
    /// `fmi2SetInteger`: all-or-nothing; out of `[min, max]` is `fmi2Error`.
    set_integer, SetInteger, fmi2Integer, set_integer
);
setter!(
    /// `fmi2SetBoolean`: any nonzero value is true.
    set_boolean, SetBoolean, fmi2Boolean, set_boolean
);

/// `fmi2SetString`: a null element or one that is not UTF-8 is `fmi2Error`, nothing set.
///
/// # Safety
/// See the module documentation.
pub unsafe fn set_string<S: CoSimSlave>(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *const fmi2String,
) -> fmi2Status {
    guard::<S>(c, Function::SetString, |i| {
        let vr = input(vr, nvr, "vr")?;
        let value = c_strs(value, nvr, "value")?;
        i.set_string(vr, &value)
    })
}

/// `fmi2GetFMUstate`: a new FMU state owned by the instance, or overwrites `*fmu_state`
/// in place when it is already one of this instance's states.
///
/// # Safety
/// See the module documentation.
pub unsafe fn get_fmu_state<S: CoSimSlave>(
    c: fmi2Component,
    fmu_state: *mut fmi2FMUstate,
) -> fmi2Status {
    guard::<S>(c, Function::GetFMUstate, |i| {
        let target = out_ref(fmu_state, "FMUstate")?;
        i.get_fmu_state(target)
    })
}

/// `fmi2SetFMUstate`: only a state of this instance is accepted (looked up by address,
/// never dereferenced otherwise).
///
/// # Safety
/// See the module documentation.
pub unsafe fn set_fmu_state<S: CoSimSlave>(
    c: fmi2Component,
    fmu_state: fmi2FMUstate,
) -> fmi2Status {
    guard::<S>(c, Function::SetFMUstate, |i| i.set_fmu_state(fmu_state))
}

/// `fmi2FreeFMUstate`: frees `*fmu_state` and sets it to null; null is a no-op.
///
/// # Safety
/// See the module documentation.
pub unsafe fn free_fmu_state<S: CoSimSlave>(
    c: fmi2Component,
    fmu_state: *mut fmi2FMUstate,
) -> fmi2Status {
    guard::<S>(c, Function::FreeFMUstate, |i| {
        if fmu_state.is_null() {
            return Ok(Success::Ok);
        }
        let target = out_ref(fmu_state, "FMUstate")?;
        i.free_fmu_state(target)
    })
}

/// `fmi2SerializedFMUstateSize`.
///
/// # Safety
/// See the module documentation.
pub unsafe fn serialized_fmu_state_size<S: CoSimSlave>(
    c: fmi2Component,
    fmu_state: fmi2FMUstate,
    size: *mut usize,
) -> fmi2Status {
    guard::<S>(c, Function::SerializedFMUstateSize, |i| {
        let bytes = i.serialize(fmu_state)?;
        *out_ref(size, "size")? = bytes.len();
        Ok(Success::Ok)
    })
}

/// `fmi2SerializeFMUstate`: `size` must be what `fmi2SerializedFMUstateSize` returned.
///
/// # Safety
/// See the module documentation.
pub unsafe fn serialize_fmu_state<S: CoSimSlave>(
    c: fmi2Component,
    fmu_state: fmi2FMUstate,
    serialized_state: *mut fmi2Byte,
    size: usize,
) -> fmi2Status {
    guard::<S>(c, Function::SerializeFMUstate, |i| {
        let bytes = i.serialize(fmu_state)?;
        if size != bytes.len() {
            return Err(CallError::error(format!(
                "size {size} differs from fmi2SerializedFMUstateSize = {}",
                bytes.len()
            )));
        }
        let buffer = output(serialized_state as *mut u8, size, "serializedState")?;
        buffer.copy_from_slice(&bytes);
        Ok(Success::Ok)
    })
}

/// `fmi2DeSerializeFMUstate`: checks magic, version, length, checksum, state code, GUID
/// and model, lets the model validate its payload, then stores a new FMU state at
/// `*fmu_state` (in place when it already is one of this instance's).
///
/// # Safety
/// See the module documentation.
pub unsafe fn de_serialize_fmu_state<S: CoSimSlave>(
    c: fmi2Component,
    serialized_state: *const fmi2Byte,
    size: usize,
    fmu_state: *mut fmi2FMUstate,
) -> fmi2Status {
    guard::<S>(c, Function::DeSerializeFMUstate, |i| {
        let bytes = input(serialized_state as *const u8, size, "serializedState")?;
        let target = out_ref(fmu_state, "FMUstate")?;
        i.deserialize(bytes, target)
    })
}

/// `fmi2GetDirectionalDerivative`.
///
/// # Safety
/// See the module documentation.
pub unsafe fn get_directional_derivative<S: CoSimSlave>(
    c: fmi2Component,
    v_unknown_ref: *const fmi2ValueReference,
    n_unknown: usize,
    v_known_ref: *const fmi2ValueReference,
    n_known: usize,
    dv_known: *const fmi2Real,
    dv_unknown: *mut fmi2Real,
) -> fmi2Status {
    guard::<S>(c, Function::GetDirectionalDerivative, |i| {
        let unknowns = input(v_unknown_ref, n_unknown, "vUnknown_ref")?;
        let knowns = input(v_known_ref, n_known, "vKnown_ref")?;
        let dv_known = input(dv_known, n_known, "dvKnown")?;
        let dv_unknown = output(dv_unknown, n_unknown, "dvUnknown")?;
        i.directional_derivative(unknowns, knowns, dv_known, dv_unknown)
    })
}

// ---------------------------------------------------------------------- CS API

/// `fmi2SetRealInputDerivatives`.
///
/// # Safety
/// See the module documentation.
pub unsafe fn set_real_input_derivatives<S: CoSimSlave>(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    order: *const fmi2Integer,
    value: *const fmi2Real,
) -> fmi2Status {
    guard::<S>(c, Function::SetRealInputDerivatives, |i| {
        let vr = input(vr, nvr, "vr")?;
        let order = input(order, nvr, "order")?;
        let value = input(value, nvr, "value")?;
        i.set_real_input_derivatives(vr, order, value)
    })
}

/// `fmi2GetRealOutputDerivatives`.
///
/// # Safety
/// See the module documentation.
pub unsafe fn get_real_output_derivatives<S: CoSimSlave>(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    order: *const fmi2Integer,
    value: *mut fmi2Real,
) -> fmi2Status {
    guard::<S>(c, Function::GetRealOutputDerivatives, |i| {
        let vr = input(vr, nvr, "vr")?;
        let order = input(order, nvr, "order")?;
        let value = output(value, nvr, "value")?;
        i.get_real_output_derivatives(vr, order, value)
    })
}

/// `fmi2DoStep` (synchronous).
///
/// # Safety
/// See the module documentation.
pub unsafe fn do_step<S: CoSimSlave>(
    c: fmi2Component,
    current_communication_point: fmi2Real,
    communication_step_size: fmi2Real,
    no_set_fmu_state_prior_to_current_point: fmi2Boolean,
) -> fmi2Status {
    guard::<S>(c, Function::DoStep, |i| {
        i.do_step(
            current_communication_point,
            communication_step_size,
            no_set_fmu_state_prior_to_current_point != 0,
        )
    })
}

/// `fmi2CancelStep`: always `fmi2Error` (no asynchronous step is ever running).
///
/// # Safety
/// See the module documentation.
pub unsafe fn cancel_step<S: CoSimSlave>(c: fmi2Component) -> fmi2Status {
    guard::<S>(c, Function::CancelStep, |_| Ok(Success::Ok))
}

/// `fmi2GetStatus`: `fmi2Discard` for every kind (nothing is ever pending).
///
/// # Safety
/// See the module documentation.
pub unsafe fn get_status<S: CoSimSlave>(
    c: fmi2Component,
    s: fmi2StatusKind,
    value: *mut fmi2Status,
) -> fmi2Status {
    guard::<S>(c, Function::GetStatus, |i| {
        let value = out_ref(value, "value")?;
        *value = i.get_status(s)?;
        Ok(Success::Ok)
    })
}

/// `fmi2GetRealStatus`: `fmi2LastSuccessfulTime` gives the slave's time, s.
///
/// # Safety
/// See the module documentation.
pub unsafe fn get_real_status<S: CoSimSlave>(
    c: fmi2Component,
    s: fmi2StatusKind,
    value: *mut fmi2Real,
) -> fmi2Status {
    guard::<S>(c, Function::GetRealStatus, |i| {
        let value = out_ref(value, "value")?;
        *value = i.get_real_status(s)?;
        Ok(Success::Ok)
    })
}

/// `fmi2GetIntegerStatus`: `fmi2Discard` (FMI 2.0 defines no Integer status).
///
/// # Safety
/// See the module documentation.
pub unsafe fn get_integer_status<S: CoSimSlave>(
    c: fmi2Component,
    s: fmi2StatusKind,
    value: *mut fmi2Integer,
) -> fmi2Status {
    guard::<S>(c, Function::GetIntegerStatus, |i| {
        let value = out_ref(value, "value")?;
        *value = i.get_integer_status(s)?;
        Ok(Success::Ok)
    })
}

/// `fmi2GetBooleanStatus`: `fmi2Terminated` is false.
///
/// # Safety
/// See the module documentation.
pub unsafe fn get_boolean_status<S: CoSimSlave>(
    c: fmi2Component,
    s: fmi2StatusKind,
    value: *mut fmi2Boolean,
) -> fmi2Status {
    guard::<S>(c, Function::GetBooleanStatus, |i| {
        let value = out_ref(value, "value")?;
        *value = if i.get_boolean_status(s)? {
            fmi2True
        } else {
            fmi2False
        };
        Ok(Success::Ok)
    })
}

/// `fmi2GetStringStatus`: `fmi2Discard` (nothing is ever pending).
///
/// # Safety
/// See the module documentation.
pub unsafe fn get_string_status<S: CoSimSlave>(
    c: fmi2Component,
    s: fmi2StatusKind,
    value: *mut fmi2String,
) -> fmi2Status {
    guard::<S>(c, Function::GetStringStatus, |i| {
        let _value = out_ref(value, "value")?;
        i.get_string_status(s)?;
        Ok(Success::Ok)
    })
}
