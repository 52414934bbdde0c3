//! Named parameter sets derived from the variable table: the parameters whose value in a
//! configuration differs from the default instance's, read through the rows' getters (so
//! the values live only in `Parameters` / `Config`, never in a second list).
//!
//! The one shipped set is [`seed_settings`]: the seed paper's contact formulation
//! ([`Parameters::seed`]: the raw radial deviation into the Hertz spring, the roll-rate term
//! in the longitudinal creepage, unsaturated creep forces) with the seed's integrator
//! (fixed-step RK4 at 1e-5 s, equal steps straight through contact changes). The packager writes it into the FMU as an
//! SSP parameter-values file (docs/results.md).

use fmi2_export::slave::{Causality, ScalarVariable};
use fmi2_export::table::Access;
use wheelrail::model::params::Parameters;
use wheelrail::simulation::{IntegratorKind, SolverSettings};

use super::{Config, WheelRailSlave, TABLE};

/// A parameter value of a set, typed as its variable.
#[derive(Debug, Clone, PartialEq)]
pub enum SetValue {
    Real(f64),
    Integer(i32),
    Boolean(bool),
    String(String),
}

/// One parameter of a set: the variable and the value the set gives it.
#[derive(Debug, Clone, PartialEq)]
pub struct Setting {
    pub variable: &'static ScalarVariable,
    pub value: SetValue,
}

/// The rows that define the seed's integrator. They are part of the seed set even while
/// the defaults agree with them, so that the set keeps restoring the seed's solver if the
/// defaults change (their values still come from the seed configuration).
const SEED_SOLVER_ROWS: [&str; 3] = ["solver.method", "solver.rk4_step", "solver.locate_events"];

/// The seed's internal RK4 step, s: the step today's docs/results.md was computed with
/// (the seed does not state one; docs/model.md, section 6).
pub const SEED_RK4_STEP: f64 = 1e-5;

/// The seed's configuration: [`Parameters::seed`] and the seed's solver (fixed-step RK4 at
/// [`SEED_RK4_STEP`], equal steps straight through contact changes); every other setting
/// as in [`Config::default`].
pub fn seed_config() -> Config {
    let default = Config::default();
    Config {
        parameters: Parameters::seed(),
        solver: SolverSettings {
            kind: IntegratorKind::Rk4,
            rk4_step: SEED_RK4_STEP,
            locate_events: false,
            ..default.solver
        },
        ..default
    }
}

/// The value of the parameter row `row` in `slave`, if it is a parameter with a getter.
fn value_of(
    row: &fmi2_export::table::Variable<WheelRailSlave>,
    slave: &WheelRailSlave,
) -> Option<SetValue> {
    if row.meta.causality != Causality::Parameter || !row.settable() {
        return None;
    }
    match &row.access {
        Access::Real { get, .. } => get.map(|g| SetValue::Real(g(slave))),
        Access::Integer { get, .. } => get.map(|g| SetValue::Integer(g(slave))),
        Access::Boolean { get, .. } => get.map(|g| SetValue::Boolean(g(slave))),
        Access::String { get, .. } => get.map(|g| SetValue::String(g(slave))),
    }
}

/// Whether two values differ (Reals bit for bit, so that a changed NaN or -0 counts).
fn differs(a: &SetValue, b: &SetValue) -> bool {
    match (a, b) {
        (SetValue::Real(x), SetValue::Real(y)) => x.to_bits() != y.to_bits(),
        _ => a != b,
    }
}

/// The parameters whose value in `config` differs from the default instance's, plus the
/// rows named in `always`, in table (value-reference) order, with `config`'s values.
pub fn settings_of(config: Config, always: &[&str]) -> Vec<Setting> {
    let default = WheelRailSlave::with_config(Config::default(), None);
    let configured = WheelRailSlave::with_config(config, None);
    TABLE
        .rows()
        .iter()
        .filter_map(|row| {
            let value = value_of(row, &configured)?;
            let default_value = value_of(row, &default)?;
            (differs(&value, &default_value) || always.contains(&row.meta.name)).then_some(
                Setting {
                    variable: &row.meta,
                    value,
                },
            )
        })
        .collect()
}

/// The seed's parameter set: the parameters [`seed_config`] changes, and the seed's solver.
pub fn seed_settings() -> Vec<Setting> {
    settings_of(seed_config(), &SEED_SOLVER_ROWS)
}

#[cfg(test)]
mod tests {
    use super::*;
    use fmi2_export::slave::CoSimSlave;

    fn named<'a>(set: &'a [Setting], name: &str) -> Option<&'a SetValue> {
        set.iter()
            .find(|s| s.variable.name == name)
            .map(|s| &s.value)
    }

    #[test]
    fn the_seed_set_holds_the_seed_contact_formulation_and_solver() {
        let set = seed_settings();
        assert_eq!(
            named(&set, "contact.irregularity_input"),
            Some(&SetValue::Integer(0))
        );
        assert_eq!(
            named(&set, "contact.roll_rate_creepage"),
            Some(&SetValue::Boolean(true))
        );
        assert_eq!(
            named(&set, "contact.saturation"),
            Some(&SetValue::Boolean(false))
        );
        assert_eq!(named(&set, "solver.method"), Some(&SetValue::Integer(1)));
        assert_eq!(named(&set, "solver.rk4_step"), Some(&SetValue::Real(1e-5)));
        assert_eq!(
            named(&set, "solver.locate_events"),
            Some(&SetValue::Boolean(false))
        );
        // Nothing else: the seed formulation changes the contact and the solver only.
        assert_eq!(set.len(), 6, "{set:?}");
        for s in &set {
            assert_eq!(
                s.variable.causality,
                Causality::Parameter,
                "{}",
                s.variable.name
            );
        }
    }

    #[test]
    fn applying_the_seed_set_to_a_default_instance_gives_the_seed_configuration() {
        let mut slave = WheelRailSlave::instantiate(None).unwrap();
        for s in seed_settings() {
            let row = TABLE.by_name(s.variable.name).unwrap();
            let result = match (&row.access, &s.value) {
                (Access::Real { set: Some(f), .. }, SetValue::Real(x)) => f(&mut slave, *x),
                (Access::Integer { set: Some(f), .. }, SetValue::Integer(x)) => f(&mut slave, *x),
                (Access::Boolean { set: Some(f), .. }, SetValue::Boolean(x)) => f(&mut slave, *x),
                (Access::String { set: Some(f), .. }, SetValue::String(x)) => f(&mut slave, x),
                _ => panic!("{}: value of another type", s.variable.name),
            };
            result.unwrap();
        }
        assert_eq!(slave.config(), &seed_config());
        assert_ne!(slave.config(), &Config::default());
    }

    #[test]
    fn an_unchanged_configuration_gives_an_empty_set() {
        assert!(settings_of(Config::default(), &[]).is_empty());
        let mut config = Config::default();
        config.parameters.speed = 20.0;
        let set = settings_of(config, &[]);
        assert_eq!(set.len(), 1);
        assert_eq!(set[0].variable.name, "vehicle.speed");
        assert_eq!(set[0].value, SetValue::Real(20.0));
    }
}
