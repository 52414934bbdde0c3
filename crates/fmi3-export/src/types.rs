//! The C types of the FMI 3.0 headers (`fmi3PlatformTypes.h`, `fmi3FunctionTypes.h`) this
//! layer needs, written by hand (FMI 3.0 section 2.2.2 "Platform Dependent Definitions").
//!
//! `fmi3Boolean` is C `bool`. Arguments and arrays of it that come *from* the importer are
//! read as bytes ([`fmi3BooleanByte`], ABI-identical to `bool`), so that a byte other than
//! 0 or 1 is read as "true" instead of being undefined behaviour in Rust; what this layer
//! writes is always `true` or `false`.

#![allow(non_camel_case_types, non_upper_case_globals)]

use std::ffi::{c_char, c_void};

/// `fmi3Instance`: the FMU's pointer to one instance.
pub type fmi3Instance = *mut c_void;
/// `fmi3InstanceEnvironment`: the importer's pointer, handed back to its logger.
pub type fmi3InstanceEnvironment = *mut c_void;
/// `fmi3FMUState`: an FMU state owned by an instance.
pub type fmi3FMUState = *mut c_void;
pub type fmi3ValueReference = u32;
pub type fmi3Float32 = f32;
pub type fmi3Float64 = f64;
pub type fmi3Int8 = i8;
pub type fmi3UInt8 = u8;
pub type fmi3Int16 = i16;
pub type fmi3UInt16 = u16;
pub type fmi3Int32 = i32;
pub type fmi3UInt32 = u32;
pub type fmi3Int64 = i64;
pub type fmi3UInt64 = u64;
/// `fmi3Boolean` as written by the FMU.
pub type fmi3Boolean = bool;
/// `fmi3Boolean` as read from the importer: one byte, any nonzero value is true.
pub type fmi3BooleanByte = u8;
pub type fmi3Char = c_char;
pub type fmi3String = *const fmi3Char;
pub type fmi3Byte = u8;
pub type fmi3Binary = *const fmi3Byte;
/// `fmi3Clock` (a `bool`); read as a byte, like [`fmi3BooleanByte`].
pub type fmi3Clock = u8;

/// `fmi3Version` returned by `fmi3GetVersion`.
pub const fmi3Version: &std::ffi::CStr = c"3.0";

/// `fmi3Status` (FMI 3.0 section 2.2.3 "Status Returned by Functions").
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum fmi3Status {
    fmi3OK = 0,
    fmi3Warning = 1,
    fmi3Discard = 2,
    fmi3Error = 3,
    fmi3Fatal = 4,
}

/// `fmi3DependencyKind`.
pub type fmi3DependencyKind = i32;
/// `fmi3IntervalQualifier`.
pub type fmi3IntervalQualifier = i32;

/// `fmi3LogMessageCallback`: `void logMessage(instanceEnvironment, status, category,
/// message)`. Not variadic: the message is plain text.
pub type fmi3LogMessageCallback =
    unsafe extern "C" fn(fmi3InstanceEnvironment, fmi3Status, fmi3String, fmi3String);

/// `fmi3IntermediateUpdateCallback` (never called: `providesIntermediateUpdate = false`).
pub type fmi3IntermediateUpdateCallback = unsafe extern "C" fn(
    fmi3InstanceEnvironment,
    fmi3Float64,
    fmi3Boolean,
    fmi3Boolean,
    fmi3Boolean,
    fmi3Boolean,
    *mut fmi3Boolean,
    *mut fmi3Float64,
);

/// `fmi3ClockUpdateCallback` (Scheduled Execution, not offered).
pub type fmi3ClockUpdateCallback = unsafe extern "C" fn(fmi3InstanceEnvironment);
/// `fmi3LockPreemptionCallback` (Scheduled Execution, not offered).
pub type fmi3LockPreemptionCallback = unsafe extern "C" fn();
/// `fmi3UnlockPreemptionCallback` (Scheduled Execution, not offered).
pub type fmi3UnlockPreemptionCallback = unsafe extern "C" fn();

impl From<fmi2_export::types::Success> for fmi3Status {
    fn from(s: fmi2_export::types::Success) -> Self {
        use fmi2_export::types::Success;
        match s {
            Success::Ok => fmi3Status::fmi3OK,
            Success::Warning => fmi3Status::fmi3Warning,
            // Never produced: no call of this layer runs asynchronously.
            Success::Pending => fmi3Status::fmi3Error,
        }
    }
}

impl From<fmi2_export::types::Failure> for fmi3Status {
    fn from(f: fmi2_export::types::Failure) -> Self {
        use fmi2_export::types::Failure;
        match f {
            Failure::Discard => fmi3Status::fmi3Discard,
            Failure::Error => fmi3Status::fmi3Error,
            Failure::Fatal => fmi3Status::fmi3Fatal,
        }
    }
}

/// The status the shared logger reports, as `fmi3Status` (`fmi2Pending` is never logged).
pub fn status_of(status: fmi2_export::types::fmi2Status) -> fmi3Status {
    use fmi2_export::types::fmi2Status;
    match status {
        fmi2Status::fmi2OK | fmi2Status::fmi2Pending => fmi3Status::fmi3OK,
        fmi2Status::fmi2Warning => fmi3Status::fmi3Warning,
        fmi2Status::fmi2Discard => fmi3Status::fmi3Discard,
        fmi2Status::fmi2Error => fmi3Status::fmi3Error,
        fmi2Status::fmi2Fatal => fmi3Status::fmi3Fatal,
    }
}
