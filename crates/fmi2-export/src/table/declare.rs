//! The declaration of a table's rows: [`Rows`] (what a model's `declare` function fills)
//! and [`Decl`] (one row, attribute by attribute).

use std::marker::PhantomData;

use super::{Access, Field, Getter, Setter, StrSetter, Variable};
use crate::slave::{Causality, Initial, ScalarVariable, Variability, VariableKind};

/// What a model's `declare` function fills: its rows and internal state fields.
pub struct Rows<S: 'static> {
    pub(super) rows: Vec<Variable<S>>,
    pub(super) fields: Vec<Field<S>>,
    pub(super) state_version: u32,
}

/// Type markers of [`Decl`].
pub struct Real;
pub struct Integer;
pub struct Boolean;
pub struct Text;

/// The declaration of one row, as returned by [`Rows::real`] and its siblings; every
/// method sets one attribute and returns the declaration, so a row is one expression.
pub struct Decl<'a, S: 'static, K> {
    row: &'a mut Variable<S>,
    kind: PhantomData<K>,
}

impl<S: 'static> Rows<S> {
    fn push<K>(
        &mut self,
        vr: u32,
        name: &'static str,
        description: &'static str,
        kind: VariableKind,
        access: Access<S>,
    ) -> Decl<'_, S, K> {
        let variability = match kind {
            VariableKind::Real { .. } => Variability::Continuous,
            _ => Variability::Discrete,
        };
        self.rows.push(Variable {
            meta: ScalarVariable {
                name,
                value_reference: vr,
                description,
                causality: Causality::Local,
                variability,
                initial: None,
                kind,
                depends_on_inputs: &[],
                source: "",
            },
            access,
            tag: None,
        });
        Decl {
            row: self.rows.last_mut().expect("just pushed"),
            kind: PhantomData,
        }
    }

    /// A Real variable.
    pub fn real(
        &mut self,
        vr: u32,
        name: &'static str,
        description: &'static str,
    ) -> Decl<'_, S, Real> {
        let kind = VariableKind::Real {
            unit: None,
            start: None,
            min: None,
            max: None,
            derivative_of: None,
        };
        let access = Access::Real {
            get: None,
            set: None,
            rate: None,
            input_rate: None,
        };
        self.push(vr, name, description, kind, access)
    }

    /// An Integer variable.
    pub fn integer(
        &mut self,
        vr: u32,
        name: &'static str,
        description: &'static str,
    ) -> Decl<'_, S, Integer> {
        let kind = VariableKind::Integer {
            start: None,
            min: None,
            max: None,
        };
        let access = Access::Integer {
            get: None,
            set: None,
        };
        self.push(vr, name, description, kind, access)
    }

    /// A Boolean variable.
    pub fn boolean(
        &mut self,
        vr: u32,
        name: &'static str,
        description: &'static str,
    ) -> Decl<'_, S, Boolean> {
        let kind = VariableKind::Boolean { start: None };
        let access = Access::Boolean {
            get: None,
            set: None,
        };
        self.push(vr, name, description, kind, access)
    }

    /// A String variable (its start value, where it has one, is declared with
    /// [`Decl::start`]: checked against the default instance, as it cannot be read into a
    /// `&'static str`).
    pub fn string(
        &mut self,
        vr: u32,
        name: &'static str,
        description: &'static str,
    ) -> Decl<'_, S, Text> {
        let kind = VariableKind::String { start: None };
        let access = Access::String {
            get: None,
            set: None,
        };
        self.push(vr, name, description, kind, access)
    }

    /// An internal Real state field (see [`Field`]).
    pub fn internal_real(&mut self, name: &'static str, get: Getter<S, f64>, set: fn(&mut S, f64)) {
        self.fields.push(Field::Real(name, get, set));
    }

    /// An internal Integer state field (see [`Field`]).
    pub fn internal_integer(
        &mut self,
        name: &'static str,
        get: Getter<S, i64>,
        set: fn(&mut S, i64),
    ) {
        self.fields.push(Field::Integer(name, get, set));
    }

    /// An internal Boolean state field (see [`Field`]).
    pub fn internal_boolean(
        &mut self,
        name: &'static str,
        get: Getter<S, bool>,
        set: fn(&mut S, bool),
    ) {
        self.fields.push(Field::Boolean(name, get, set));
    }

    /// Version of the model's serialized state beyond what the table's layout hash covers
    /// (the block of [`CoSimSlave::save_extra`]); default 1. Raise it when that block
    /// changes: an FMU state saved with another version is refused.
    pub fn state_version(&mut self, version: u32) {
        self.state_version = version;
    }
}

impl<S: 'static, K> Decl<'_, S, K> {
    /// Causality parameter, variability fixed.
    pub fn parameter(self) -> Self {
        self.causality(Causality::Parameter)
            .variability(Variability::Fixed)
    }
    /// Causality parameter, variability tunable (settable between steps).
    pub fn tunable(self) -> Self {
        self.causality(Causality::Parameter)
            .variability(Variability::Tunable)
    }
    /// Causality calculatedParameter, variability fixed.
    pub fn calculated(self) -> Self {
        self.causality(Causality::CalculatedParameter)
            .variability(Variability::Fixed)
    }
    /// Causality input (continuous for a Real, discrete otherwise).
    pub fn input(self) -> Self {
        self.causality(Causality::Input)
    }
    /// Causality output (continuous for a Real, discrete otherwise).
    pub fn output(self) -> Self {
        self.causality(Causality::Output)
    }
    /// Causality independent (the model's time), variability continuous.
    pub fn independent(self) -> Self {
        self.causality(Causality::Independent)
            .variability(Variability::Continuous)
    }
    /// Variability constant.
    pub fn constant(self) -> Self {
        self.variability(Variability::Constant)
    }
    pub fn causality(self, causality: Causality) -> Self {
        self.row.meta.causality = causality;
        self
    }
    pub fn variability(self, variability: Variability) -> Self {
        self.row.meta.variability = variability;
        self
    }
    /// An explicit `initial` (default: the FMI 2.0 default for the causality and
    /// variability).
    pub fn initial(self, initial: Initial) -> Self {
        self.row.meta.initial = Some(initial);
        self
    }
    /// Where the default value comes from (documentation page).
    pub fn source(self, source: &'static str) -> Self {
        self.row.meta.source = source;
        self
    }
    /// The model's own key for this row, opaque to the layer ([`Variable::tag`]; found
    /// again with [`Table::by_tag`](super::Table::by_tag)): e.g. the id of the model
    /// parameter the row sets, so that the model's errors, which name that id, can be
    /// reported with the variable's name. Two rows of a table may not share a tag.
    pub fn tag(self, tag: u32) -> Self {
        self.row.tag = Some(tag);
        self
    }
    /// For an output: the value references of the inputs it depends on directly.
    pub fn depends_on(self, inputs: &'static [u32]) -> Self {
        self.row.meta.depends_on_inputs = inputs;
        self
    }
}

/// The typed accessor methods of a declaration (`get`, `set`, `access`).
macro_rules! accessors {
    ($marker:ident, $variant:ident, $t:ty, $setter:ty) => {
        impl<S: 'static> Decl<'_, S, $marker> {
            /// The getter.
            pub fn get(self, get: Getter<S, $t>) -> Self {
                if let Access::$variant { get: slot, .. } = &mut self.row.access {
                    *slot = Some(get);
                }
                self
            }
            /// The setter (parameters, inputs and settable locals).
            pub fn set(self, set: $setter) -> Self {
                if let Access::$variant { set: slot, .. } = &mut self.row.access {
                    *slot = Some(set);
                }
                self
            }
            /// Getter and setter at once (e.g. from a model's accessor macro).
            pub fn access(self, (get, set): (Getter<S, $t>, $setter)) -> Self {
                self.get(get).set(set)
            }
        }
    };
}

accessors!(Real, Real, f64, Setter<S, f64>);
accessors!(Integer, Integer, i32, Setter<S, i32>);
accessors!(Boolean, Boolean, bool, Setter<S, bool>);
accessors!(Text, String, String, StrSetter<S>);

impl<S: 'static> Decl<'_, S, Real> {
    fn kind(
        &mut self,
    ) -> (
        &mut Option<&'static str>,
        &mut Option<f64>,
        &mut Option<f64>,
    ) {
        match &mut self.row.meta.kind {
            VariableKind::Real { unit, min, max, .. } => (unit, min, max),
            _ => unreachable!("a Real declaration holds a Real kind"),
        }
    }
    /// Unit: a name in the model's units (default: dimensionless, none).
    pub fn unit(mut self, unit: &'static str) -> Self {
        *self.kind().0 = Some(unit);
        self
    }
    /// Declared range `[min, max]`.
    pub fn range(mut self, min: f64, max: f64) -> Self {
        let (_, lo, hi) = self.kind();
        *lo = Some(min);
        *hi = Some(max);
        self
    }
    /// Declared lower bound only (`min`, no `max`).
    pub fn min(mut self, min: f64) -> Self {
        *self.kind().1 = Some(min);
        self
    }
    /// Declared upper bound only (`max`, no `min`).
    pub fn max(mut self, max: f64) -> Self {
        *self.kind().2 = Some(max);
        self
    }
    /// This variable is the time derivative of the Real with value reference `vr`.
    pub fn derivative_of(self, vr: u32) -> Self {
        if let VariableKind::Real { derivative_of, .. } = &mut self.row.meta.kind {
            *derivative_of = Some(vr);
        }
        self
    }
    /// First time derivative of an output.
    pub fn rate(self, rate: Getter<S, f64>) -> Self {
        if let Access::Real { rate: slot, .. } = &mut self.row.access {
            *slot = Some(rate);
        }
        self
    }
    /// Getter and rate at once (e.g. from a model's accessor macro).
    pub fn get_rate(self, (get, rate): (Getter<S, f64>, Getter<S, f64>)) -> Self {
        self.get(get).rate(rate)
    }
    /// Takes the first time derivative of an input.
    pub fn input_rate(self, input_rate: Setter<S, f64>) -> Self {
        if let Access::Real {
            input_rate: slot, ..
        } = &mut self.row.access
        {
            *slot = Some(input_rate);
        }
        self
    }
}

impl<S: 'static> Decl<'_, S, Integer> {
    /// Declared range `[min, max]`.
    pub fn range(self, min: i32, max: i32) -> Self {
        if let VariableKind::Integer {
            min: lo, max: hi, ..
        } = &mut self.row.meta.kind
        {
            *lo = Some(min);
            *hi = Some(max);
        }
        self
    }
}

impl<S: 'static> Decl<'_, S, Text> {
    /// The start value (where FMI 2.0 requires one), equal to the default instance's.
    pub fn start(self, start: &'static str) -> Self {
        if let VariableKind::String { start: slot } = &mut self.row.meta.kind {
            *slot = Some(start);
        }
        self
    }
}

/// The getter and setter of a field of the model, for [`Decl::access`]:
/// `field!(h)` is `(|s| s.h, |s, v| { s.h = v; Ok(()) })` (a path works too,
/// `field!(config.gain)`). The setter accepts every value the layer lets through (checked
/// against the declared range and finite); a model that must refuse or react to a value
/// writes its own setter.
#[macro_export]
macro_rules! field {
    ($($path:tt)+) => {
        (
            |s: &_| s.$($path)+,
            |s: &mut _, v| {
                s.$($path)+ = v;
                Ok(())
            },
        )
    };
}
