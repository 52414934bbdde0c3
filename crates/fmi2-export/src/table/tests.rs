//! The table's construction checks, derived metadata, dispatch and state codec, on a small
//! test model.

use std::path::PathBuf;

use super::*;
use crate::instance::{Instance, InstantiateArgs};
use crate::slave::{Log, StepFailure, VariableAccess};
use crate::types::*;
use crate::vr_index::LOOKUPS;

const HEADER: ModelInfo = ModelInfo {
    model_name: "T",
    model_identifier: "T",
    max_output_derivative_order: 1,
    can_interpolate_inputs: true,
    ..crate::export::tests::EMPTY_HEADER
};

#[derive(Debug, Clone, PartialEq)]
struct T {
    time: f64,
    gain: f64,
    u: f64,
    du: f64,
    n: i32,
    on: bool,
    label: String,
}

/// The rows of a valid table (declared out of value-reference order on purpose).
fn valid(t: &mut Rows<T>) {
    t.real(3, "y", "gain u")
        .output()
        .depends_on(&[2])
        .get(|s| s.gain * s.u)
        .rate(|s| s.gain * s.du);
    t.real(1, "gain", "a gain")
        .parameter()
        .range(0.0, 10.0)
        .source("test")
        .tag(7)
        .access((
            |s| s.gain,
            |s, v| {
                s.gain = v;
                Ok(())
            },
        ));
    t.real(2, "u", "input")
        .input()
        .range(-5.0, 5.0)
        .access((
            |s| s.u,
            |s, v| {
                s.u = v;
                Ok(())
            },
        ))
        .input_rate(|s, d| {
            s.du = d;
            Ok(())
        });
    t.integer(10, "n", "count").tunable().range(0, 100).access((
        |s| s.n,
        |s, v| {
            s.n = v;
            Ok(())
        },
    ));
    t.boolean(11, "on", "switch").parameter().access((
        |s| s.on,
        |s, v| {
            s.on = v;
            Ok(())
        },
    ));
    t.string(12, "label", "text")
        .parameter()
        .start("t")
        .get(|s| s.label.clone())
        .set(|s, v| {
            s.label = v.to_owned();
            Ok(())
        });
    t.real(20, "twice", "2 gain")
        .calculated()
        .get(|s| 2.0 * s.gain);
    t.internal_real("time", |s| s.time, |s, v| s.time = v);
    t.internal_real("du", |s| s.du, |s, v| s.du = v);
}

static TABLE: Table<T> = Table::new(HEADER, valid);

impl CoSimSlave for T {
    fn table() -> &'static Table<Self> {
        &TABLE
    }
    fn instantiate(_: Option<PathBuf>) -> Result<Self, SlaveError> {
        Ok(Self {
            time: 0.0,
            gain: 2.0,
            u: 0.5,
            du: 0.0,
            n: 3,
            on: true,
            label: "t".into(),
        })
    }
    fn time(&self) -> f64 {
        self.time
    }
    fn do_step(&mut self, target: f64, _: &mut dyn Log) -> Result<(), StepFailure> {
        self.u += self.du * (target - self.time);
        self.time = target;
        Ok(())
    }
}

/// The panic message of building `table`.
fn build_failure(table: &'static Table<T>) -> String {
    let payload = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| table.info()))
        .expect_err("the table is invalid");
    payload
        .downcast_ref::<String>()
        .cloned()
        .unwrap_or_default()
}

#[test]
fn rows_become_the_model_description() {
    let info = TABLE.info();
    let names: Vec<_> = info.variables.iter().map(|v| v.name).collect();
    assert_eq!(names, ["gain", "u", "y", "n", "on", "label", "twice"]);
    let v = |name: &str| *info.variables.iter().find(|v| v.name == name).unwrap();
    // Start values from the default instance where FMI 2.0 requires one, none elsewhere.
    assert_eq!(
        v("gain").kind,
        VariableKind::Real {
            unit: None,
            start: Some(2.0),
            min: Some(0.0),
            max: Some(10.0),
            derivative_of: None,
        }
    );
    assert!(matches!(
        v("u").kind,
        VariableKind::Real {
            start: Some(0.5),
            ..
        }
    ));
    assert!(matches!(
        v("y").kind,
        VariableKind::Real { start: None, .. }
    ));
    assert!(matches!(
        v("n").kind,
        VariableKind::Integer { start: Some(3), .. }
    ));
    assert_eq!(v("on").kind, VariableKind::Boolean { start: Some(true) });
    assert_eq!(v("label").kind, VariableKind::String { start: Some("t") });
    // The FMI 2.0 default `initial` of each causality, written out; none for inputs.
    assert_eq!(v("gain").initial, Some(Initial::Exact));
    assert_eq!(v("u").initial, None);
    assert_eq!(v("y").initial, Some(Initial::Calculated));
    assert_eq!(v("twice").initial, Some(Initial::Calculated));
    assert_eq!(
        (v("y").variability, v("n").variability, v("on").variability),
        (
            Variability::Continuous,
            Variability::Tunable,
            Variability::Fixed
        )
    );
    assert_eq!(v("y").depends_on_inputs, &[2]);
    assert_eq!(v("gain").source, "test");
    assert!(TABLE.is_inline());
    assert_eq!(TABLE.fields().len(), 2);
    crate::description::validate_model_info(info).unwrap();
}

fn duplicate_vr(t: &mut Rows<T>) {
    valid(t);
    t.real(1, "other", "")
        .output()
        .get(|s| s.gain)
        .rate(|_| 0.0);
}
static DUPLICATE_VR: Table<T> = Table::new(HEADER, duplicate_vr);

fn duplicate_name(t: &mut Rows<T>) {
    valid(t);
    t.real(30, "gain", "")
        .output()
        .get(|s| s.gain)
        .rate(|_| 0.0);
}
static DUPLICATE_NAME: Table<T> = Table::new(HEADER, duplicate_name);

fn duplicate_tag(t: &mut Rows<T>) {
    valid(t);
    t.real(30, "other_gain", "")
        .output()
        .tag(7)
        .get(|s| s.gain)
        .rate(|_| 0.0);
}
static DUPLICATE_TAG: Table<T> = Table::new(HEADER, duplicate_tag);

fn start_outside_range(t: &mut Rows<T>) {
    valid(t);
    // The default instance's gain is 2.
    t.real(30, "small", "")
        .parameter()
        .range(0.0, 1.0)
        .access((|s| s.gain, |_, _| Ok(())));
}
static START_OUTSIDE_RANGE: Table<T> = Table::new(HEADER, start_outside_range);

fn parameter_without_setter(t: &mut Rows<T>) {
    valid(t);
    t.real(30, "fixed", "").parameter().get(|s| s.gain);
}
static PARAMETER_WITHOUT_SETTER: Table<T> = Table::new(HEADER, parameter_without_setter);

fn several_problems(t: &mut Rows<T>) {
    valid(t);
    t.real(30, "settable_output", "")
        .output()
        .access((|s| s.u, |_, _| Ok(())))
        .rate(|_| 0.0);
    t.real(31, "no_getter", "").output().rate(|_| 0.0);
    t.real(32, "no_rate", "").output().get(|s| s.u);
    t.real(33, "v", "").input().access((|s| s.u, |_, _| Ok(())));
    t.string(34, "text", "")
        .parameter()
        .start("other")
        .get(|s| s.label.clone())
        .set(|_, _| Ok(()));
    t.internal_real("time", |s| s.time, |s, v| s.time = v);
}
static SEVERAL_PROBLEMS: Table<T> = Table::new(HEADER, several_problems);

#[test]
fn construction_refuses_duplicate_value_references_and_names() {
    let m = build_failure(&DUPLICATE_VR);
    assert!(m.contains("model T is invalid"), "{m}");
    assert!(m.contains("value reference 1 is not unique"), "{m}");
    let m = build_failure(&DUPLICATE_NAME);
    assert!(m.contains("variable name \"gain\" is not unique"), "{m}");
}

/// A tag finds its row (and no other number does); two rows with one tag are refused.
#[test]
fn tags_find_their_row_and_are_unique() {
    assert_eq!(TABLE.by_tag(7).map(|r| r.meta.name), Some("gain"));
    assert!((0..7).chain(8..100).all(|k| TABLE.by_tag(k).is_none()));
    let m = build_failure(&DUPLICATE_TAG);
    assert!(
        m.contains("tag 7 is declared on both \"gain\" and \"other_gain\""),
        "{m}"
    );
}

#[test]
fn construction_refuses_a_start_outside_the_range() {
    let m = build_failure(&START_OUTSIDE_RANGE);
    assert!(
        m.contains("variable \"small\": start 2 is outside [0, 1]"),
        "{m}"
    );
}

#[test]
fn construction_refuses_a_parameter_without_setter() {
    let m = build_failure(&PARAMETER_WITHOUT_SETTER);
    assert!(
        m.contains("variable \"fixed\" is a settable Parameter but has no setter"),
        "{m}"
    );
}

/// Every problem is named at once, and a failed build fails again at the next use.
#[test]
fn construction_names_every_problem() {
    let m = build_failure(&SEVERAL_PROBLEMS);
    for needle in [
        "variable \"settable_output\" (Output, Continuous) can never be set but has a setter",
        "variable \"no_getter\" has no getter",
        "output \"no_rate\" declares no rate although the model's max_output_derivative_order is 1",
        "input \"v\" declares no input_rate although the model's can_interpolate_inputs is true",
        "String variable \"text\": declared start \"other\" differs from the default instance's value \"t\"",
        "internal state field \"time\" is declared twice",
    ] {
        assert!(m.contains(needle), "missing {needle:?} in:\n{m}");
    }
    assert_eq!(build_failure(&SEVERAL_PROBLEMS), m);
}

fn instance() -> Instance<T> {
    let guid = crate::guid::interface_guid(T::model_info());
    Instance::instantiate(InstantiateArgs {
        instance_name: Some("t"),
        fmu_type: fmi2CoSimulation,
        guid: Some(&guid),
        resource_location: None,
        sink: crate::logger::Sink::Rust(Box::new(|_, _, _| {})),
        visible: false,
        logging_on: false,
    })
    .expect("instantiates")
}

/// The layer resolves each value reference with one index lookup and then calls the row's
/// accessor: n lookups for n elements, for gets, sets (checked, then applied) and
/// derivatives alike; the table's own search is not used.
#[test]
fn the_layer_resolves_each_value_reference_once() {
    let mut fmu = instance();
    let lookups = |f: &mut dyn FnMut()| {
        LOOKUPS.with(|n| n.set(0));
        f();
        LOOKUPS.with(|n| n.get())
    };
    let vrs = [1, 2, 3, 20, 3];
    let mut values = [0.0; 5];
    assert_eq!(
        lookups(&mut || fmu.get_real(&vrs, &mut values).map(|_| ()).unwrap()),
        5
    );
    assert_eq!(values, [2.0, 0.5, 1.0, 4.0, 1.0]);
    let set = [1, 2];
    assert_eq!(
        lookups(&mut || fmu.set_real(&set, &[3.0, -1.0]).map(|_| ()).unwrap()),
        2
    );
    let mut i = [0];
    assert_eq!(
        lookups(&mut || fmu.get_integer(&[10], &mut i).map(|_| ()).unwrap()),
        1
    );
    assert_eq!(i, [3]);
    fmu.enter_initialization_mode().unwrap();
    fmu.exit_initialization_mode().unwrap();
    assert_eq!(
        lookups(&mut || fmu
            .set_real_input_derivatives(&[2], &[1], &[0.25])
            .map(|_| ())
            .unwrap()),
        1
    );
    let mut d = [0.0];
    assert_eq!(
        lookups(&mut || fmu
            .get_real_output_derivatives(&[3], &[1], &mut d)
            .map(|_| ())
            .unwrap()),
        1
    );
    assert_eq!(d, [3.0 * 0.25]);
    // A refused element stops the check pass: nothing was set.
    let e = fmu.set_real(&[2, 99], &[1.0, 1.0]).unwrap_err();
    assert!(e.message.contains("unknown value reference 99"), "{e}");
    let mut u = [0.0];
    fmu.get_real(&[2], &mut u).unwrap();
    assert_eq!(u, [-1.0]);
}

#[test]
fn by_value_reference_access_goes_through_the_rows() {
    let mut s = T::instantiate(None).unwrap();
    assert_eq!(s.get_real(20), Ok(4.0));
    assert_eq!(s.set_real(1, 3.0), Ok(()));
    assert_eq!(s.get_real(20), Ok(6.0));
    assert_eq!(s.get_string(12), Ok("t".to_owned()));
    assert_eq!(
        s.get_integer(1),
        Err(AccessError::WrongType {
            name: "gain",
            vr: 1
        })
    );
    assert_eq!(s.get_real(4), Err(AccessError::UnknownValueReference(4)));
    assert!(matches!(
        s.set_real(20, 1.0),
        Err(AccessError::Refused { name: "twice", .. })
    ));
    assert!(matches!(
        s.set_input_derivative(2, 2, 1.0),
        Err(AccessError::Refused { name: "u", ref reason }) if reason.contains("order 2")
    ));
    assert!(matches!(
        s.get_output_derivative(20, 1),
        Err(AccessError::Refused { name: "twice", ref reason }) if reason == "is not an output"
    ));
}

/// The serialized state is the settable rows in table order, then the fields, behind the
/// version and layout hash; it round-trips, and every malformed variant is refused with
/// the slave unchanged.
#[test]
fn state_is_derived_from_the_table() {
    let mut a = T::instantiate(None).unwrap();
    a.gain = 1.5;
    a.u = -2.0;
    a.n = 7;
    a.on = false;
    a.label = "saved".into();
    a.time = 0.75;
    a.du = 0.125;
    let bytes = a.save_state();
    let mut expected = Vec::new();
    expected.extend_from_slice(&1u32.to_le_bytes());
    expected.extend_from_slice(&TABLE.layout_hash().to_le_bytes());
    expected.extend_from_slice(&1.5f64.to_le_bytes()); // gain (vr 1)
    expected.extend_from_slice(&(-2.0f64).to_le_bytes()); // u (vr 2)
    expected.extend_from_slice(&7i32.to_le_bytes()); // n
    expected.push(0); // on
    expected.extend_from_slice(&5u32.to_le_bytes());
    expected.extend_from_slice(b"saved");
    expected.extend_from_slice(&0.75f64.to_le_bytes()); // field time
    expected.extend_from_slice(&0.125f64.to_le_bytes()); // field du
    assert_eq!(bytes, expected);

    let mut b = T::instantiate(None).unwrap();
    b.restore_state(&bytes).unwrap();
    assert_eq!(b, a);

    let fresh = T::instantiate(None).unwrap();
    let refused = |payload: &[u8], needle: &str| {
        let mut c = fresh.clone();
        let e = c.restore_state(payload).unwrap_err();
        assert!(e.message.contains(needle), "{needle:?}: {e}");
        assert_eq!(c, fresh);
    };
    let patched = |at: usize, with: &[u8]| {
        let mut p = bytes.clone();
        p[at..at + with.len()].copy_from_slice(with);
        p
    };
    refused(&patched(0, &2u32.to_le_bytes()), "version 2, expected 1");
    refused(&patched(4, &0u64.to_le_bytes()), "layout");
    refused(
        &patched(12, &f64::NAN.to_le_bytes()),
        "gain: holds a non-finite value",
    );
    refused(
        &patched(12, &11.0f64.to_le_bytes()),
        "gain: value 11 is outside",
    );
    refused(
        &patched(28, &101i32.to_le_bytes()),
        "n: value 101 is outside",
    );
    refused(&patched(32, &[2]), "Boolean byte 2");
    refused(&patched(33, &99u32.to_le_bytes()), "string of 99 bytes");
    refused(&patched(37, &[0xff]), "not UTF-8");
    refused(
        &patched(42, &f64::INFINITY.to_le_bytes()),
        "time: holds a non-finite",
    );
    refused(&bytes[..bytes.len() - 1], "truncated");
    let mut longer = bytes.clone();
    longer.push(0);
    refused(&longer, "1 unexpected trailing bytes");
}

#[test]
fn reader_counts_are_checked_against_the_bytes_left() {
    let mut w = StateWriter::default();
    w.u64(3);
    w.f64(1.0);
    w.f64(2.0);
    let bytes = w.into_bytes();
    let mut r = StateReader::new(&bytes);
    let e = r.count(8, "samples").unwrap_err();
    assert!(
        e.contains("samples of 3 elements exceeds the 16 bytes left"),
        "{e}"
    );
    let mut r = StateReader::new(&bytes);
    assert_eq!(r.count(4, "words"), Ok(3));
    assert_eq!(r.remaining(), 16);
}

#[test]
fn unit_names_give_their_si_exponents() {
    let form = |name| UnitDefinition::parse(name).map(|u| [u.kg, u.m, u.s, u.rad]);
    assert_eq!(form("m/s2"), Ok([0, 1, -2, 0]));
    assert_eq!(form("N.s/m"), Ok([1, 0, -1, 0]));
    assert_eq!(form("kg.m2"), Ok([1, 2, 0, 0]));
    assert_eq!(form("1/m"), Ok([0, -1, 0, 0]));
    assert_eq!(form("rad/s2"), Ok([0, 0, -2, 1]));
    assert_eq!(form("Pa"), Ok([1, -1, -2, 0]));
    assert_eq!(form("Hz"), Ok([0, 0, -1, 0]));
    assert!(UnitDefinition::parse("m/s2").unwrap().base_unit);
    for bad in ["N/m1.5", "m/N(1/3)", "furlong", "m0", "m/s/s", ""] {
        let e = form(bad).unwrap_err();
        assert!(e.contains(&format!("unit {bad:?}")), "{e}");
    }
}

#[derive(Debug, Clone)]
struct Clock {
    t: f64,
}

/// A table without declared units, with a settable time row.
fn clock_rows(t: &mut Rows<Clock>) {
    t.real(0, "time", "")
        .independent()
        .unit("s")
        .get(|c| c.t)
        .set(|c, t| {
            c.t = t;
            Ok(())
        });
    t.real(1, "speed", "")
        .output()
        .unit("m/s")
        .get(|_| 1.0)
        .rate(|_| 0.0);
}
static CLOCK: Table<Clock> = Table::new(HEADER, clock_rows);

impl CoSimSlave for Clock {
    fn table() -> &'static Table<Self> {
        &CLOCK
    }
    fn instantiate(_: Option<PathBuf>) -> Result<Self, SlaveError> {
        Ok(Self { t: 0.5 })
    }
    fn do_step(&mut self, target: f64, _: &mut dyn Log) -> Result<(), StepFailure> {
        self.t = target;
        Ok(())
    }
}

/// Without declared units the table derives them from the rows; the independent row is
/// the time of `time()` and `setup_experiment`, and part of the saved state.
#[test]
fn the_time_row_and_derived_units() {
    let info = Clock::model_info();
    let units: Vec<_> = info.units.iter().map(|u| (u.name, u.m, u.s)).collect();
    assert_eq!(units, vec![("m/s", 1, -1), ("s", 0, 1)]);
    assert!(CLOCK.is_inline());
    let mut c = Clock::instantiate(None).unwrap();
    assert_eq!(c.time(), 0.5);
    c.setup_experiment(None, 2.0, None).unwrap();
    assert_eq!(c.time(), 2.0);
    let saved = c.save_state();
    c.t = 7.0;
    c.restore_state(&saved).unwrap();
    assert_eq!(c.time(), 2.0);
    // The layer never lets an importer set it.
    for state in [
        crate::state::State::Instantiated,
        crate::state::State::StepComplete,
    ] {
        let row = CLOCK.time().unwrap();
        assert!(crate::instance::check_settable(&row.meta, state).is_err());
    }
}
