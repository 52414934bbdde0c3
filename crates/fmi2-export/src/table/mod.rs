//! A model's variable table: one declaration per variable, from which the FMI layer derives
//! everything else.
//!
//! A [`Table`] is a `static` of the model, built at first use from the model's `declare`
//! function. Each row is one declaration: a constructor naming the type, value reference,
//! name and description, then what differs from the defaults, then the typed accessors:
//!
//! ```ignore
//! t.real(1000, "contact.left.N", "Normal contact force (seed eq. 1, fig. 8).")
//!     .output().unit("N")
//!     .get(|s| s.out().wheels[0].normal_force)
//!     .rate(|s| s.rates().wheels[0].normal_force);
//! ```
//!
//! From the rows the layer derives: the [`ScalarVariable`]s of [`ModelInfo::variables`]
//! (model description, documentation page, GUID), the start values (read through the
//! getters from a default instance, `S::instantiate(None)`), get/set dispatch by row (the
//! layer resolves a value reference to a row once, then calls the row's accessor),
//! `fmi2GetRealOutputDerivatives` (a row's `rate`), `fmi2SetRealInputDerivatives` (a
//! row's `input_rate`) and the serialized FMU state (see [`Table::save`]).
//!
//! Defaults of a row: causality local; variability continuous for a Real, discrete
//! otherwise; `initial` the FMI 2.0 default for its causality and variability (section
//! 2.2.7; omitted for inputs and the independent variable); no unit, range, source,
//! feed-through or derivative. Causality shorthands: [`Decl::parameter`] (fixed),
//! [`Decl::tunable`], [`Decl::calculated`], [`Decl::input`], [`Decl::output`],
//! [`Decl::independent`].
//!
//! Checked when the table is built (a panic naming every problem, at first use; each
//! model's tests build its table): the FMI 2.0 rules of
//! [`validate_model_info`](crate::description::validate_model_info) (unique names and
//! value references, start inside `[min, max]`, legal causality/variability/initial,
//! declared units, ...), and the table's own: every row has a getter; every parameter
//! and input has a setter and no output (unless its `initial` is exact or approx) or
//! calculated parameter has one (the independent variable may: it is the model's time,
//! see [`Table::time`]); `rate` only on continuous Real outputs, all of them when the model declares
//! `max_output_derivative_order` 1, none when 0 (and no higher order); `input_rate` only on Real inputs,
//! all of them exactly when the model declares `can_interpolate_inputs`; a String start
//! value declared exactly where FMI 2.0 requires one and equal to the default instance's
//! value; internal state fields with unique names; unique [`Decl::tag`]s.

use std::sync::OnceLock;

use super::slave::{
    AccessError, Causality, CoSimSlave, Initial, ModelInfo, ScalarVariable, SlaveError,
    UnitDefinition, Variability, VariableKind,
};
use super::static_table::StaticTable;

mod codec;
mod declare;

pub use codec::{StateReader, StateWriter};
pub use declare::{Boolean, Decl, Integer, Real, Rows, Text};

/// Most rows a table keeps in static storage (more spill to a leaked heap block, see
/// [`StaticTable`]; [`Table::is_inline`] tells).
pub const CAPACITY: usize = 256;
/// Most internal state fields a table keeps in static storage.
pub const FIELD_CAPACITY: usize = 64;
/// Most units a table derives from its rows in static storage.
pub const UNIT_CAPACITY: usize = 32;

/// Reads a value from the model.
pub type Getter<S, T> = fn(&S) -> T;
/// Writes a value; `Err` (a reason) refuses it.
pub type Setter<S, T> = fn(&mut S, T) -> Result<(), String>;
/// Writes a String value; `Err` (a reason) refuses it.
pub type StrSetter<S> = for<'a> fn(&mut S, &'a str) -> Result<(), String>;

/// The typed accessors of a row.
pub enum Access<S: 'static> {
    Real {
        get: Option<Getter<S, f64>>,
        set: Option<Setter<S, f64>>,
        /// First time derivative of an output (`fmi2GetRealOutputDerivatives`).
        rate: Option<Getter<S, f64>>,
        /// Takes the first time derivative of an input (`fmi2SetRealInputDerivatives`).
        input_rate: Option<Setter<S, f64>>,
    },
    Integer {
        get: Option<Getter<S, i32>>,
        set: Option<Setter<S, i32>>,
    },
    Boolean {
        get: Option<Getter<S, bool>>,
        set: Option<Setter<S, bool>>,
    },
    String {
        get: Option<Getter<S, String>>,
        set: Option<StrSetter<S>>,
    },
}

/// One row: the variable's description and its accessors.
pub struct Variable<S: 'static> {
    pub meta: ScalarVariable,
    pub access: Access<S>,
    /// The model's own key for the row ([`Decl::tag`]), opaque to this crate: e.g. the id
    /// by which the model's errors name what the row sets. Unique within a table.
    pub tag: Option<u32>,
}

/// Why the layer reads a row (see [`CoSimSlave::prepare`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Purpose {
    /// Its value (`fmi2Get*`).
    Value,
    /// Its time derivative (`fmi2GetRealOutputDerivatives`).
    Rate,
}

/// A piece of the model's state that is no variable (e.g. the positions and velocities of
/// an integrated ODE, the time, a flag): saved and restored with the FMU state after the
/// rows, in declaration order. The setter cannot refuse; a Real must be finite.
pub enum Field<S: 'static> {
    Real(&'static str, Getter<S, f64>, fn(&mut S, f64)),
    Integer(&'static str, Getter<S, i64>, fn(&mut S, i64)),
    Boolean(&'static str, Getter<S, bool>, fn(&mut S, bool)),
}

impl<S> Field<S> {
    pub fn name(&self) -> &'static str {
        match self {
            Field::Real(name, ..) | Field::Integer(name, ..) | Field::Boolean(name, ..) => name,
        }
    }
    fn type_code(&self) -> u8 {
        match self {
            Field::Real(..) => b'R',
            Field::Integer(..) => b'I',
            Field::Boolean(..) => b'B',
        }
    }
}

// ------------------------------------------------------------------------ the table

/// What building the table produced besides the rows.
struct Layout {
    info: ModelInfo,
    hash: u64,
    version: u32,
    /// Index of the independent Real row (the model's time), if any.
    time: Option<usize>,
}

/// A model's variable table (a `static` of the model): see the module documentation.
pub struct Table<S: 'static> {
    header: ModelInfo,
    declare: fn(&mut Rows<S>),
    layout: OnceLock<Layout>,
    rows: StaticTable<Variable<S>, CAPACITY>,
    variables: StaticTable<ScalarVariable, CAPACITY>,
    fields: StaticTable<Field<S>, FIELD_CAPACITY>,
    /// The units derived from the rows when the header declares none.
    units: StaticTable<UnitDefinition, UNIT_CAPACITY>,
}

impl<S: 'static> Table<S> {
    /// The table of a model described by `header` (whose `variables` are ignored: they
    /// come from the rows) with the rows `declare` adds, built at first use.
    pub const fn new(header: ModelInfo, declare: fn(&mut Rows<S>)) -> Self {
        Self {
            header,
            declare,
            layout: OnceLock::new(),
            rows: StaticTable::new(Vec::new),
            variables: StaticTable::new(Vec::new),
            fields: StaticTable::new(Vec::new),
            units: StaticTable::new(Vec::new),
        }
    }
}

/// FNV-1a, 64 bits.
fn fnv1a(hash: u64, bytes: &[u8]) -> u64 {
    bytes.iter().fold(hash, |h, &b| {
        (h ^ u64::from(b)).wrapping_mul(0x0000_0100_0000_01b3)
    })
}

fn type_code(kind: &VariableKind) -> u8 {
    match kind {
        VariableKind::Real { .. } => b'R',
        VariableKind::Integer { .. } => b'I',
        VariableKind::Boolean { .. } => b'B',
        VariableKind::String { .. } => b'S',
    }
}

/// The `initial` a row gets when it declares none (FMI 2.0 section 2.2.7): none for
/// inputs and the independent variable, else the default of the causality/variability.
fn default_initial(meta: &ScalarVariable) -> Option<Initial> {
    ScalarVariable {
        initial: None,
        ..*meta
    }
    .effective_initial()
}

/// Whether FMI 2.0 requires a start value (initial exact or approx, or an input).
fn needs_start(meta: &ScalarVariable) -> bool {
    meta.causality == Causality::Input
        || matches!(
            meta.effective_initial(),
            Some(Initial::Exact) | Some(Initial::Approx)
        )
}

impl<S: 'static> Variable<S> {
    fn has_getter(&self) -> bool {
        match &self.access {
            Access::Real { get, .. } => get.is_some(),
            Access::Integer { get, .. } => get.is_some(),
            Access::Boolean { get, .. } => get.is_some(),
            Access::String { get, .. } => get.is_some(),
        }
    }

    /// Whether the row has a setter.
    pub fn settable(&self) -> bool {
        match &self.access {
            Access::Real { set, .. } => set.is_some(),
            Access::Integer { set, .. } => set.is_some(),
            Access::Boolean { set, .. } => set.is_some(),
            Access::String { set, .. } => set.is_some(),
        }
    }

    /// Whether the row is part of the serialized FMU state: it has a getter and a setter
    /// (parameters, inputs, settable locals).
    pub fn is_state(&self) -> bool {
        self.has_getter() && self.settable()
    }

    /// The Real getter, if this is a Real row with one.
    pub fn real_getter(&self) -> Option<Getter<S, f64>> {
        match self.access {
            Access::Real { get, .. } => get,
            _ => None,
        }
    }

    /// The Real setter, if this is a Real row with one.
    pub fn real_setter(&self) -> Option<Setter<S, f64>> {
        match self.access {
            Access::Real { set, .. } => set,
            _ => None,
        }
    }

    /// The table's own problems with this row (besides the FMI 2.0 rules).
    fn problems(&self, info: &ModelInfo, out: &mut Vec<String>) {
        let m = &self.meta;
        let name = m.name;
        if !self.has_getter() {
            out.push(format!("variable {name:?} has no getter"));
        }
        let needs_setter = matches!(m.causality, Causality::Parameter | Causality::Input)
            && m.variability != Variability::Constant;
        // An output with initial exact or approx (e.g. a Model Exchange state with a start
        // value) may be set before initialization (FMI 2.0 section 2.2.7); other outputs
        // never.
        let settable_output = matches!(
            m.effective_initial(),
            Some(Initial::Exact | Initial::Approx)
        );
        // The independent variable's setter is the model's time, which the layer sets
        // (fmi2SetupExperiment's start time, fmi2SetTime), never an importer's fmi2SetReal.
        let no_setter = (m.causality == Causality::Output && !settable_output)
            || m.causality == Causality::CalculatedParameter
            || m.variability == Variability::Constant;
        if needs_setter && !self.settable() {
            out.push(format!(
                "variable {name:?} is a settable {:?} but has no setter",
                m.causality
            ));
        }
        if no_setter && self.settable() {
            out.push(format!(
                "variable {name:?} ({:?}, {:?}) can never be set but has a setter",
                m.causality, m.variability
            ));
        }
        if let Access::Real {
            rate, input_rate, ..
        } = &self.access
        {
            let continuous_output =
                m.causality == Causality::Output && m.variability == Variability::Continuous;
            let real_input =
                m.causality == Causality::Input && m.variability != Variability::Constant;
            let wants_rate = continuous_output && info.max_output_derivative_order >= 1;
            match (rate.is_some(), wants_rate, continuous_output) {
                (true, _, false) => out.push(format!(
                    "variable {name:?} declares a rate but is not a continuous output"
                )),
                (true, false, true) => out.push(format!(
                    "variable {name:?} declares a rate but the model's \
                     max_output_derivative_order is 0"
                )),
                (false, true, _) => out.push(format!(
                    "output {name:?} declares no rate although the model's \
                     max_output_derivative_order is {}",
                    info.max_output_derivative_order
                )),
                _ => {}
            }
            match (
                input_rate.is_some(),
                real_input,
                info.can_interpolate_inputs,
            ) {
                (true, false, _) => out.push(format!(
                    "variable {name:?} declares an input_rate but is not an input"
                )),
                (true, true, false) => out.push(format!(
                    "input {name:?} declares an input_rate but the model's \
                     can_interpolate_inputs is false"
                )),
                (false, true, true) => out.push(format!(
                    "input {name:?} declares no input_rate although the model's \
                     can_interpolate_inputs is true"
                )),
                _ => {}
            }
        }
    }
}

impl<S: CoSimSlave> Table<S> {
    fn layout(&'static self) -> &'static Layout {
        self.layout.get_or_init(|| self.build())
    }

    /// Runs `declare`, completes the rows (initial, start values) and checks them; panics
    /// naming every problem.
    fn build(&'static self) -> Layout {
        let model = self.header.model_name;
        let mut declared = Rows {
            rows: Vec::new(),
            fields: Vec::new(),
            state_version: 1,
        };
        (self.declare)(&mut declared);
        let Rows {
            mut rows,
            fields,
            state_version,
        } = declared;
        // Stable: duplicates keep their declaration order (and are reported below).
        rows.sort_by_key(|r| r.meta.value_reference);
        let defaults = S::instantiate(None).unwrap_or_else(|e| {
            panic!(
                "variable table of model {model}: the default instance that gives the \
                 start values cannot be made: {e}"
            )
        });
        let mut problems = Vec::new();
        for row in &mut rows {
            if row.meta.initial.is_none() {
                row.meta.initial = default_initial(&row.meta);
            }
            let needs = needs_start(&row.meta);
            let name = row.meta.name;
            match (&mut row.meta.kind, &row.access) {
                (VariableKind::Real { start, .. }, Access::Real { get, .. }) => {
                    *start = get.filter(|_| needs).map(|g| g(&defaults));
                }
                (VariableKind::Integer { start, .. }, Access::Integer { get, .. }) => {
                    *start = get.filter(|_| needs).map(|g| g(&defaults));
                }
                (VariableKind::Boolean { start }, Access::Boolean { get, .. }) => {
                    *start = get.filter(|_| needs).map(|g| g(&defaults));
                }
                (VariableKind::String { start }, Access::String { get, .. }) => {
                    match (*start, needs, get) {
                        (None, true, _) => problems.push(format!(
                            "String variable {name:?} needs a declared start value"
                        )),
                        (Some(_), false, _) => problems.push(format!(
                            "String variable {name:?} declares a start value but FMI 2.0 \
                             allows none for its causality and initial"
                        )),
                        (Some(declared), true, Some(get)) => {
                            let actual = get(&defaults);
                            if actual != declared {
                                problems.push(format!(
                                    "String variable {name:?}: declared start {declared:?} \
                                     differs from the default instance's value {actual:?}"
                                ));
                            }
                        }
                        _ => {}
                    }
                }
                _ => problems.push(format!("variable {name:?}: accessors of another type")),
            }
        }
        for row in &rows {
            row.problems(&self.header, &mut problems);
        }
        if self.header.max_output_derivative_order > 1 {
            problems.push(format!(
                "max_output_derivative_order is {}, but a row's rate is its first \
                 derivative only",
                self.header.max_output_derivative_order
            ));
        }
        let mut tags = std::collections::HashMap::new();
        for row in &rows {
            if let Some(tag) = row.tag {
                if let Some(first) = tags.insert(tag, row.meta.name) {
                    problems.push(format!(
                        "tag {tag} is declared on both {first:?} and {:?}",
                        row.meta.name
                    ));
                }
            }
        }
        let mut names = std::collections::HashSet::new();
        for field in &fields {
            let name = field.name();
            if !names.insert(name) {
                problems.push(format!("internal state field {name:?} is declared twice"));
            }
        }
        // The layout of the serialized state: its version and the name and type of
        // every row and field in it, in order.
        let mut hash = fnv1a(0xcbf2_9ce4_8422_2325, &state_version.to_le_bytes());
        for row in rows.iter().filter(|r| r.is_state()) {
            hash = fnv1a(hash, &[type_code(&row.meta.kind)]);
            hash = fnv1a(hash, row.meta.name.as_bytes());
            hash = fnv1a(hash, &[0]);
        }
        for field in &fields {
            hash = fnv1a(hash, &[b'f', field.type_code()]);
            hash = fnv1a(hash, field.name().as_bytes());
            hash = fnv1a(hash, &[0]);
        }
        // Into static storage first: the FMI 2.0 checks take a `ModelInfo`, whose variables
        // are `'static`. Should they fail, the panic leaves the layout unset and the next
        // use builds (and fails) again; the storage then keeps these same rows.
        let rows = self.rows.init_with(|| rows);
        let variables = self
            .variables
            .init_with(|| rows.iter().map(|r| r.meta).collect());
        self.fields.init_with(|| fields);
        let units = if self.header.units.is_empty() {
            let mut names: Vec<&'static str> = variables
                .iter()
                .filter_map(|v| match v.kind {
                    VariableKind::Real { unit, .. } => unit,
                    _ => None,
                })
                .collect();
            names.sort_unstable();
            names.dedup();
            let mut derived = Vec::with_capacity(names.len());
            for name in names {
                match UnitDefinition::parse(name) {
                    Ok(unit) => derived.push(unit),
                    Err(e) => problems.push(format!(
                        "{e}; declare the model's units in ModelInfo::units"
                    )),
                }
            }
            self.units.init_with(|| derived)
        } else {
            self.header.units
        };
        let info = ModelInfo {
            variables,
            units,
            ..self.header
        };
        problems.extend(crate::description::model_info_problems(&info));
        if !problems.is_empty() {
            panic!(
                "the variable table of model {model} is invalid:\n  {}",
                problems.join("\n  ")
            );
        }
        let time = rows.iter().position(|r| {
            r.meta.causality == Causality::Independent
                && matches!(r.meta.kind, VariableKind::Real { .. })
        });
        Layout {
            info,
            hash,
            version: state_version,
            time,
        }
    }

    /// The model's description, its variables from the rows.
    pub fn info(&'static self) -> &'static ModelInfo {
        &self.layout().info
    }

    /// The rows, sorted by value reference (the order of [`ModelInfo::variables`]).
    pub fn rows(&'static self) -> &'static [Variable<S>] {
        self.layout();
        self.rows.as_slice()
    }

    /// The internal state fields, in declaration order.
    pub fn fields(&'static self) -> &'static [Field<S>] {
        self.layout();
        self.fields.as_slice()
    }

    /// The row with value reference `vr` (binary search; the FMI layer keeps its own
    /// direct index).
    pub fn by_vr(&'static self, vr: u32) -> Option<&'static Variable<S>> {
        #[cfg(test)]
        super::vr_index::LOOKUPS.with(|n| n.set(n.get() + 1));
        let rows = self.rows();
        rows.binary_search_by_key(&vr, |r| r.meta.value_reference)
            .ok()
            .map(|k| &rows[k])
    }

    /// The independent variable's row (causality independent, a Real: the model's time),
    /// if the table has one. Its getter is the default of [`CoSimSlave::time`], its setter
    /// (if declared) what the default [`CoSimSlave::setup_experiment`] calls with the start
    /// time and the default `ModelExchange::set_time` with the time.
    pub fn time(&'static self) -> Option<&'static Variable<S>> {
        let time = self.layout().time?;
        self.rows().get(time)
    }

    /// Sets the model's time through the independent row's setter; `Err` when there is
    /// none (or it refuses).
    pub fn set_time(&'static self, slave: &mut S, time: f64) -> Result<(), SlaveError> {
        let set = self
            .time()
            .and_then(|row| row.real_setter())
            .ok_or_else(|| {
                SlaveError::new(format!(
                    "model {} declares no setter on its independent variable (its time), and \
                 does not set the time itself",
                    self.header.model_name
                ))
            })?;
        set(slave, time).map_err(SlaveError::new)
    }

    /// The row named `name`.
    pub fn by_name(&'static self, name: &str) -> Option<&'static Variable<S>> {
        self.rows().iter().find(|r| r.meta.name == name)
    }

    /// The row declared with [`Decl::tag`] `tag`.
    pub fn by_tag(&'static self, tag: u32) -> Option<&'static Variable<S>> {
        self.rows().iter().find(|r| r.tag == Some(tag))
    }

    /// The row with value reference `vr`, or [`AccessError::UnknownValueReference`].
    pub fn row(&'static self, vr: u32) -> Result<&'static Variable<S>, AccessError> {
        self.by_vr(vr).ok_or(AccessError::UnknownValueReference(vr))
    }

    /// Whether rows and fields fit their static storage (nothing is left on the heap
    /// after the library is unloaded).
    pub fn is_inline(&'static self) -> bool {
        self.layout();
        self.rows.is_inline()
            && self.variables.is_inline()
            && self.fields.is_inline()
            && self.units.is_inline()
    }

    /// Hash of the serialized state's layout (see [`save`](Self::save)).
    pub fn layout_hash(&'static self) -> u64 {
        self.layout().hash
    }

    /// The serialized state of `slave` (the payload the FMI layer wraps with its own
    /// header, GUID and checksum), all little-endian:
    ///
    /// | field | bytes |
    /// |---|---|
    /// | state version ([`Rows::state_version`]) | `u32` |
    /// | layout hash ([`layout_hash`](Self::layout_hash)) | `u64` |
    /// | every row with a getter and a setter, in table order | Real `f64`, Integer `i32`, Boolean `u8` (0/1), String `u32` length + UTF-8 |
    /// | every internal field, in declaration order | Real `f64`, Integer `i64`, Boolean `u8` |
    /// | the model's extra block ([`CoSimSlave::save_extra`]) | model-defined |
    pub fn save(&'static self, slave: &S) -> Vec<u8> {
        let layout = self.layout();
        let mut w = StateWriter::default();
        w.u32(layout.version);
        w.u64(layout.hash);
        for row in self.rows().iter().filter(|r| r.is_state()) {
            match row.access {
                Access::Real { get: Some(get), .. } => w.f64(get(slave)),
                Access::Integer { get: Some(get), .. } => w.i32(get(slave)),
                Access::Boolean { get: Some(get), .. } => w.bool(get(slave)),
                Access::String { get: Some(get), .. } => w.str(&get(slave)),
                _ => {}
            }
        }
        for field in self.fields() {
            match field {
                Field::Real(_, get, _) => w.f64(get(slave)),
                Field::Integer(_, get, _) => w.i64(get(slave)),
                Field::Boolean(_, get, _) => w.bool(get(slave)),
            }
        }
        slave.save_extra(&mut w);
        w.into_bytes()
    }

    /// Inverse of [`save`](Self::save): checks version and layout hash, then reads every
    /// value into a clone of `slave` (Reals finite and inside the declared range, Integers
    /// inside it, Booleans 0 or 1, Strings UTF-8 and no longer than the bytes left), the
    /// rows through their setters; then the extra block; no byte may be left. On any
    /// error `slave` is unchanged.
    pub fn restore(&'static self, slave: &mut S, payload: &[u8]) -> Result<(), SlaveError> {
        let layout = self.layout();
        let mut r = StateReader::new(payload);
        let version = r.u32().map_err(SlaveError::new)?;
        if version != layout.version {
            return Err(SlaveError::new(format!(
                "state payload version {version}, expected {}",
                layout.version
            )));
        }
        let hash = r.u64().map_err(SlaveError::new)?;
        if hash != layout.hash {
            return Err(SlaveError::new(format!(
                "state payload layout {hash:016x} is not this variable table's \
                 {:016x} (saved by another version of the model)",
                layout.hash
            )));
        }
        let mut fresh = slave.clone();
        for row in self.rows().iter().filter(|r| r.is_state()) {
            restore_row(row, &mut fresh, &mut r)
                .map_err(|e| SlaveError::new(format!("state payload: {}: {e}", row.meta.name)))?;
        }
        for field in self.fields() {
            let name = field.name();
            let fail = |e: String| SlaveError::new(format!("state payload: {name}: {e}"));
            match field {
                Field::Real(_, _, set) => {
                    let v = r.f64().map_err(fail)?;
                    if !v.is_finite() {
                        return Err(fail(format!("holds a non-finite value {v}")));
                    }
                    set(&mut fresh, v);
                }
                Field::Integer(_, _, set) => set(&mut fresh, r.i64().map_err(fail)?),
                Field::Boolean(_, _, set) => set(&mut fresh, r.bool().map_err(fail)?),
            }
        }
        fresh
            .restore_extra(&mut r)
            .map_err(|e| SlaveError::new(format!("state payload: {e}")))?;
        r.finish().map_err(SlaveError::new)?;
        *slave = fresh;
        Ok(())
    }
}

/// Reads one row's value and sets it, refusing what the layer would refuse from an
/// importer (non-finite, out of range).
fn restore_row<S: CoSimSlave>(
    row: &Variable<S>,
    slave: &mut S,
    r: &mut StateReader<'_>,
) -> Result<(), String> {
    match (&row.access, row.meta.kind) {
        (Access::Real { set: Some(set), .. }, VariableKind::Real { min, max, .. }) => {
            let v = r.f64()?;
            if !v.is_finite() {
                return Err(format!("holds a non-finite value {v}"));
            }
            in_range(v, min, max)?;
            set(slave, v)
        }
        (Access::Integer { set: Some(set), .. }, VariableKind::Integer { min, max, .. }) => {
            let v = r.i32()?;
            in_range(v, min, max)?;
            set(slave, v)
        }
        (Access::Boolean { set: Some(set), .. }, _) => set(slave, r.bool()?),
        (Access::String { set: Some(set), .. }, _) => set(slave, &r.string()?),
        _ => Ok(()),
    }
}

fn in_range<T: PartialOrd + std::fmt::Display + Copy>(
    v: T,
    min: Option<T>,
    max: Option<T>,
) -> Result<(), String> {
    if min.is_some_and(|m| v < m) || max.is_some_and(|m| v > m) {
        let show = |b: Option<T>, inf: &str| b.map_or(inf.to_owned(), |b| b.to_string());
        return Err(format!(
            "value {v} is outside the declared range [{}, {}]",
            show(min, "-inf"),
            show(max, "inf")
        ));
    }
    Ok(())
}

// ------------------------------------------------------------------------ dispatch

impl<S: CoSimSlave> Variable<S> {
    fn wrong_type(&self) -> AccessError {
        AccessError::WrongType {
            name: self.meta.name,
            vr: self.meta.value_reference,
        }
    }

    fn refused(&self, reason: impl Into<String>) -> AccessError {
        AccessError::Refused {
            name: self.meta.name,
            reason: reason.into(),
        }
    }

    fn read<T>(&'static self, slave: &mut S, get: Option<Getter<S, T>>) -> Result<T, AccessError> {
        // A table without the getter is refused at construction; never panic here.
        let get = get.ok_or_else(|| self.refused("reading not provided by this model"))?;
        slave
            .prepare(self, Purpose::Value)
            .map_err(|e| self.refused(e))?;
        Ok(get(slave))
    }

    fn not_settable(&self) -> AccessError {
        self.refused("is not settable")
    }

    /// `fmi2GetReal` of this row: [`CoSimSlave::prepare`], the getter; a non-finite value
    /// is refused.
    pub fn get_real(&'static self, slave: &mut S) -> Result<f64, AccessError> {
        let Access::Real { get, .. } = self.access else {
            return Err(self.wrong_type());
        };
        let v = self.read(slave, get)?;
        if !v.is_finite() {
            return Err(self.refused(format!(
                "is {v} at t = {} s with the current inputs (check the inputs' physical \
                 range); no value returned",
                slave.time()
            )));
        }
        Ok(v)
    }

    /// `fmi2GetInteger` of this row.
    pub fn get_integer(&'static self, slave: &mut S) -> Result<i32, AccessError> {
        let Access::Integer { get, .. } = self.access else {
            return Err(self.wrong_type());
        };
        self.read(slave, get)
    }

    /// `fmi2GetBoolean` of this row.
    pub fn get_boolean(&'static self, slave: &mut S) -> Result<bool, AccessError> {
        let Access::Boolean { get, .. } = self.access else {
            return Err(self.wrong_type());
        };
        self.read(slave, get)
    }

    /// `fmi2GetString` of this row.
    pub fn get_string(&'static self, slave: &mut S) -> Result<String, AccessError> {
        let Access::String { get, .. } = self.access else {
            return Err(self.wrong_type());
        };
        self.read(slave, get)
    }

    /// `fmi2SetReal` of this row (the layer has checked settability, finiteness, range).
    pub fn set_real(&'static self, slave: &mut S, value: f64) -> Result<(), AccessError> {
        let Access::Real { set, .. } = self.access else {
            return Err(self.wrong_type());
        };
        let set = set.ok_or_else(|| self.not_settable())?;
        set(slave, value).map_err(|e| self.refused(e))
    }

    /// `fmi2SetInteger` of this row.
    pub fn set_integer(&'static self, slave: &mut S, value: i32) -> Result<(), AccessError> {
        let Access::Integer { set, .. } = self.access else {
            return Err(self.wrong_type());
        };
        let set = set.ok_or_else(|| self.not_settable())?;
        set(slave, value).map_err(|e| self.refused(e))
    }

    /// `fmi2SetBoolean` of this row.
    pub fn set_boolean(&'static self, slave: &mut S, value: bool) -> Result<(), AccessError> {
        let Access::Boolean { set, .. } = self.access else {
            return Err(self.wrong_type());
        };
        let set = set.ok_or_else(|| self.not_settable())?;
        set(slave, value).map_err(|e| self.refused(e))
    }

    /// `fmi2SetString` of this row.
    pub fn set_string(&'static self, slave: &mut S, value: &str) -> Result<(), AccessError> {
        let Access::String { set, .. } = self.access else {
            return Err(self.wrong_type());
        };
        let set = set.ok_or_else(|| self.not_settable())?;
        set(slave, value).map_err(|e| self.refused(e))
    }

    /// `fmi2GetRealOutputDerivatives` of this row: order 1 only, through the row's `rate`
    /// after [`CoSimSlave::prepare`] with [`Purpose::Rate`]; a non-finite rate is refused.
    pub fn get_rate(&'static self, slave: &mut S, order: i32) -> Result<f64, AccessError> {
        let Access::Real { rate, .. } = self.access else {
            return Err(self.wrong_type());
        };
        if self.meta.causality != Causality::Output {
            return Err(self.refused("is not an output"));
        }
        let rate = rate.ok_or_else(|| self.refused("has no time derivative"))?;
        if order != 1 {
            return Err(self.refused(format!("derivative order {order} not available (only 1)")));
        }
        slave
            .prepare(self, Purpose::Rate)
            .map_err(|e| self.refused(e))?;
        let d = rate(slave);
        if !d.is_finite() {
            return Err(self.refused(format!(
                "its time derivative is not finite ({d}) at t = {} s",
                slave.time()
            )));
        }
        Ok(d)
    }

    /// `fmi2SetRealInputDerivatives` of this row: order 1 only, through the row's
    /// `input_rate`.
    pub fn set_input_rate(
        &'static self,
        slave: &mut S,
        order: i32,
        value: f64,
    ) -> Result<(), AccessError> {
        let Access::Real { input_rate, .. } = self.access else {
            return Err(self.wrong_type());
        };
        if self.meta.causality != Causality::Input {
            return Err(self.refused("is not an input"));
        }
        let set = input_rate
            .ok_or_else(|| self.refused("input derivatives not provided by this model"))?;
        if order != 1 {
            return Err(self.refused(format!("derivative order {order} not supported (only 1)")));
        }
        set(slave, value).map_err(|e| self.refused(e))
    }
}

#[cfg(test)]
mod tests;
