//! The declared ranges are true: every parameter row of the variable table, set at its
//! declared min, its max and interior points (the others at their defaults), initializes
//! through the exported FMI 2.0 C API; and random parameter sets drawn inside all declared
//! ranges either initialize or are refused with a message naming one of the documented
//! cross-parameter constraints (docs/parameters.md, "Cross-parameter constraints"), which
//! the variables' descriptions state too. Variables are looked up by name in the table.

mod hardening_support;

use fmi2_export::slave::{Causality, ScalarVariable, VariableKind};
use fmi2_export::types::*;
use hardening_support::*;
use wheelrail_fmu::c_api::*;
use wheelrail_fmu::variables::model_info;

/// A value to set, by kind.
#[derive(Debug, Clone, Copy)]
enum Value {
    Real(f64),
    Integer(i32),
    Boolean(bool),
}

fn variable(name: &str) -> &'static ScalarVariable {
    model_info()
        .variables
        .iter()
        .find(|v| v.name == name)
        .unwrap_or_else(|| panic!("no variable {name}"))
}

/// Every parameter (causality parameter) with a declared min and max, or a Boolean one.
fn ranged_parameters() -> Vec<&'static ScalarVariable> {
    model_info()
        .variables
        .iter()
        .filter(|v| v.causality == Causality::Parameter)
        .filter(|v| match v.kind {
            VariableKind::Real { min, max, .. } => min.is_some() && max.is_some(),
            VariableKind::Integer { min, max, .. } => min.is_some() && max.is_some(),
            VariableKind::Boolean { .. } => true,
            _ => false,
        })
        .collect()
}

fn set(fmu: &Fmu, v: &ScalarVariable, value: Value) -> fmi2Status {
    let vr = v.value_reference;
    unsafe {
        match value {
            Value::Real(x) => fmi2SetReal(fmu.c, &vr, 1, &x),
            Value::Integer(x) => fmi2SetInteger(fmu.c, &vr, 1, &x),
            Value::Boolean(x) => {
                let b: fmi2Boolean = x as fmi2Boolean;
                fmi2SetBoolean(fmu.c, &vr, 1, &b)
            }
        }
    }
}

/// Instantiates, sets `values` and initializes; `Ok` or the log of the refusal.
fn initialize(values: &[(&ScalarVariable, Value)]) -> Result<(), String> {
    let fmu = Fmu::new("ranges");
    for &(v, value) in values {
        let s = set(&fmu, v, value);
        assert_eq!(
            s,
            fmi2OK,
            "setting {} = {value:?} (inside its declared range) was refused: {}",
            v.name,
            fmu.log_text()
        );
    }
    match fmu.init_at(0.0) {
        fmi2OK | fmi2Warning => {
            // The initial outputs are finite.
            let n = fmu.get_reals(&[vr("contact.left.N"), vr("contact.right.N")]);
            match n {
                // At rest both wheels are in contact: the equilibrium has both loads > 0.
                Ok(n) if n.iter().all(|x| x.is_finite() && *x > 0.0) => Ok(()),
                other => Err(format!("initial contact forces {other:?}")),
            }
        }
        _ => Err(fmu.log_text()),
    }
}

/// The declared min, max and interior points of a parameter (log-spaced when the range
/// spans more than two decades of positive values).
fn probe_values(v: &ScalarVariable) -> Vec<Value> {
    match v.kind {
        VariableKind::Real { min, max, .. } => {
            let (a, b) = (min.unwrap(), max.unwrap());
            let fractions = [0.0, 0.1, 0.25, 0.5, 0.75, 0.9, 1.0];
            fractions
                .iter()
                .map(|&f| {
                    let x = if f == 0.0 {
                        a
                    } else if f == 1.0 {
                        b
                    } else if a > 0.0 && b / a > 100.0 {
                        a * (b / a).powf(f)
                    } else if a == 0.0 {
                        // [0, b]: interior points spread over the six decades below b.
                        b * 10f64.powf(-6.0 * (1.0 - f))
                    } else {
                        a + f * (b - a)
                    };
                    Value::Real(x)
                })
                .collect()
        }
        VariableKind::Integer { min, max, .. } => {
            let (a, b) = (min.unwrap(), max.unwrap());
            if (b as i64 - a as i64) <= 10 {
                (a..=b).map(Value::Integer).collect()
            } else {
                let span = b as i64 - a as i64;
                [0.0, 0.01, 0.25, 0.5, 1.0]
                    .iter()
                    .map(|f| Value::Integer((a as i64 + (f * span as f64) as i64) as i32))
                    .collect()
            }
        }
        VariableKind::Boolean { .. } => vec![Value::Boolean(false), Value::Boolean(true)],
        _ => vec![],
    }
}

/// Each parameter alone at its declared min, max and interior points initializes.
#[test]
fn every_value_inside_a_declared_range_initializes() {
    let params = ranged_parameters();
    assert!(params.len() > 60, "only {} ranged parameters", params.len());
    let mut failures = Vec::new();
    let mut tried = 0;
    for v in &params {
        for value in probe_values(v) {
            tried += 1;
            if let Err(log) = initialize(&[(v, value)]) {
                // The one documented exception: straight track (track.curve_direction = 0)
                // needs track.cant = 0, not the default cant; the refusal names it.
                let straight = v.name == "track.curve_direction"
                    && matches!(value, Value::Integer(0))
                    && named_constraints(&log) == ["straight track"];
                if !straight {
                    failures.push(format!("{} = {value:?}: {log}", v.name));
                }
            }
        }
    }
    assert!(
        failures.is_empty(),
        "{} of {tried} single-parameter values inside the declared ranges fail to \
         initialize:\n{}",
        failures.len(),
        failures.join("\n")
    );
}

/// SplitMix64: a small seeded generator, so that the random sets are the same every run.
struct SplitMix(u64);

impl SplitMix {
    fn next(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9e37_79b9_7f4a_7c15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        z ^ (z >> 31)
    }
    fn unit(&mut self) -> f64 {
        (self.next() >> 11) as f64 / (1u64 << 53) as f64
    }
}

/// A value drawn inside the declared range: log-uniform over wide positive ranges,
/// uniform otherwise, the bounds themselves one time in ten.
fn draw(v: &ScalarVariable, rng: &mut SplitMix) -> Value {
    let u = rng.unit();
    match v.kind {
        VariableKind::Real { min, max, .. } => {
            let (a, b) = (min.unwrap(), max.unwrap());
            let x = if u < 0.05 {
                a
            } else if u < 0.1 {
                b
            } else if a > 0.0 && b / a > 100.0 {
                a * (b / a).powf(rng.unit())
            } else if a == 0.0 && b > 0.0 {
                // [0, b]: zero (often "computed" or "none") a third of the time, else
                // log-uniform over the six decades below b.
                if rng.unit() < 0.3 {
                    0.0
                } else {
                    b * 10f64.powf(-6.0 * rng.unit())
                }
            } else {
                a + rng.unit() * (b - a)
            };
            Value::Real(x)
        }
        VariableKind::Integer { min, max, .. } => {
            let (a, b) = (min.unwrap() as i64, max.unwrap() as i64);
            Value::Integer((a + (u * (b - a + 1) as f64) as i64).min(b) as i32)
        }
        VariableKind::Boolean { .. } => Value::Boolean(u < 0.5),
        _ => unreachable!(),
    }
}

/// The documented cross-parameter constraints: its name, the phrases a refusal for it
/// contains (any one), the phrase and the variable whose description states it.
struct Constraint {
    name: &'static str,
    refusal: &'static [&'static str],
    stated: &'static str,
    variable: &'static str,
}

const CROSS_CONSTRAINTS: [Constraint; 12] = [
    Constraint {
        name: "Poisson's ratio",
        refusal: &["Poisson's ratio"],
        stated: "Poisson's ratio",
        variable: "material.shear_modulus",
    },
    Constraint {
        name: "cant vs gauge",
        refusal: &["cant vs gauge"],
        stated: "cant vs gauge",
        variable: "track.cant",
    },
    Constraint {
        name: "straight track",
        refusal: &["straight track"],
        stated: "straight track",
        variable: "track.cant",
    },
    Constraint {
        name: "flat length",
        refusal: &["half the circumference"],
        stated: "half the circumference",
        variable: "wheel.left.flat.length",
    },
    Constraint {
        name: "RK4 stability",
        refusal: &["RK4's stability limit"],
        stated: "RK4's stability limit",
        variable: "solver.rk4_step",
    },
    Constraint {
        name: "chord flat",
        refusal: &["cross-constraint chord flat", "a chord flat's"],
        stated: "Chord flat constraint",
        variable: "wheel.left.flat.length",
    },
    Constraint {
        name: "contact patch",
        refusal: &["cross-constraint contact patch"],
        stated: "Contact patch constraint",
        variable: "contact.irregularity_input",
    },
    Constraint {
        name: "track solver",
        refusal: &["cross-constraint track solver"],
        stated: "Track solver constraint",
        variable: "track.model",
    },
    Constraint {
        name: "wheel start",
        refusal: &["cross-constraint wheel start"],
        stated: "Wheel start constraint",
        variable: "track.wheel_start",
    },
    Constraint {
        name: "observation position",
        refusal: &["cross-constraint observation position"],
        stated: "Observation position constraint",
        variable: "track.observation_position",
    },
    Constraint {
        name: "track size",
        refusal: &["cross-constraint track size"],
        stated: "Track size constraint",
        variable: "track.sleepers",
    },
    Constraint {
        name: "lift-off",
        refusal: &["lifts off", "not pressed onto the rails"],
        stated: "lift-off",
        variable: "vehicle.static_load.left",
    },
];

/// The constraints a refusal's log names.
fn named_constraints(log: &str) -> Vec<&'static str> {
    CROSS_CONSTRAINTS
        .iter()
        .filter(|c| c.refusal.iter().any(|p| log.contains(p)))
        .map(|c| c.name)
        .collect()
}

/// Each documented constraint is stated in the description of the variable it concerns.
#[test]
fn cross_constraints_are_stated_in_the_descriptions() {
    for c in CROSS_CONSTRAINTS {
        let d = variable(c.variable).description;
        assert!(
            d.to_lowercase().contains(&c.stated.to_lowercase()),
            "the {} constraint is not in the description of {}: {d}",
            c.name,
            c.variable
        );
    }
}

/// An input outside its declared bounds is refused after initialization too, naming the
/// input, and leaves the input as it was.
#[test]
fn inputs_outside_their_bounds_are_refused_after_initialization() {
    let fmu = Fmu::new("inputs");
    assert_eq!(fmu.init_at(0.0), fmi2OK, "{}", fmu.log_text());
    for name in ["bogie.left.z", "bogie.right.v", "suspension.left.F_ext"] {
        let v = variable(name);
        let VariableKind::Real { min, max, .. } = v.kind else {
            panic!()
        };
        let (min, max) = (min.expect("declared min"), max.expect("declared max"));
        assert!(
            min < 0.0 && max > 0.0 && max < 1e100,
            "{name}: [{min}, {max}]"
        );
        let before = fmu.get_real(v.value_reference);
        for bad in [1e100, -1e100, max * 1.5] {
            assert_eq!(set(&fmu, v, Value::Real(bad)), fmi2Error, "{name} = {bad}");
            assert!(fmu.log_text().contains(name), "{}", fmu.log_text());
            assert_eq!(fmu.get_real(v.value_reference).to_bits(), before.to_bits());
        }
        assert_eq!(set(&fmu, v, Value::Real(0.5 * max)), fmi2OK, "{name}");
        assert_eq!(fmu.get_real(v.value_reference), 0.5 * max);
        assert_eq!(set(&fmu, v, Value::Real(0.0)), fmi2OK);
    }
    assert_eq!(fmu.step(0.0, 1e-4), fmi2OK, "{}", fmu.log_text());
}

/// Random sets drawn inside every declared range: each initializes, or is refused with a
/// message naming a documented cross-parameter constraint. The Poisson, cant and flat
/// constraints are computed here from the drawn values: a set that violates one must be
/// refused, naming it; a set refused for RK4 stability must initialize with DOPRI5.
#[test]
fn random_sets_inside_the_declared_ranges_initialize_or_name_a_constraint() {
    const SETS: usize = 200;
    let params = ranged_parameters();
    let mut rng = SplitMix(0x5eed_2009_0a7e_0001);
    let mut initialized = 0;
    let mut refused_by: std::collections::BTreeMap<&str, usize> = Default::default();
    let mut failures = Vec::new();
    for k in 0..SETS {
        let set: Vec<(&ScalarVariable, Value)> =
            params.iter().map(|v| (*v, draw(v, &mut rng))).collect();
        let real = |name: &str| {
            set.iter()
                .find_map(|(v, x)| match x {
                    Value::Real(x) if v.name == name => Some(*x),
                    _ => None,
                })
                .unwrap()
        };
        let integer = |name: &str| {
            set.iter()
                .find_map(|(v, x)| match x {
                    Value::Integer(x) if v.name == name => Some(*x),
                    _ => None,
                })
                .unwrap()
        };
        let nu = real("material.young_modulus") / (2.0 * real("material.shear_modulus")) - 1.0;
        let mut violated: Vec<&str> = Vec::new();
        if !(0.0..0.5).contains(&nu) {
            violated.push("Poisson's ratio");
        }
        if real("track.cant").abs() >= real("geometry.a0") {
            violated.push("cant vs gauge");
        }
        if integer("track.curve_direction") == 0 && real("track.cant") != 0.0 {
            violated.push("straight track");
        }
        for side in ["left", "right"] {
            let r = real(&format!("wheel.{side}.radius"));
            let d = real(&format!("wheel.{side}.flat.depth"));
            let l = real(&format!("wheel.{side}.flat.length"));
            if integer(&format!("wheel.{side}.flat.shape")) == 1 {
                // A new (chord) flat: the length limit of every flat on the length given,
                // and its own constraints ("chord flat", docs/parameters.md): the chord
                // shorter than the diameter, a length given alone at most 0.01 m deep,
                // depth and length given together on the chord relation to 1e-6.
                if l >= std::f64::consts::PI * r {
                    violated.push("flat length");
                }
                let chord = (0.5 * l).powi(2);
                let sagitta = 2.0 * r * d - d * d;
                let off_relation =
                    d > 0.0 && l > 0.0 && (chord - sagitta).abs() > 1e-6 * chord.max(sagitta);
                let too_deep =
                    d == 0.0 && l > 0.0 && l < 2.0 * r && { r - (r * r - chord).sqrt() > 0.01 };
                if l >= 2.0 * r || off_relation || too_deep {
                    violated.push("chord flat");
                }
                continue;
            }
            let l = if l == 0.0 { (16.0 * r * d).sqrt() } else { l };
            if l >= std::f64::consts::PI * r {
                violated.push("flat length");
            }
        }
        match initialize(&set) {
            Ok(()) => {
                initialized += 1;
                if !violated.is_empty() {
                    failures.push(format!(
                        "set {k} initialized despite violating {violated:?}"
                    ));
                }
            }
            Err(log) => {
                let named = named_constraints(&log);
                if named.is_empty() {
                    failures.push(format!(
                        "set {k} refused without naming a constraint: {log}"
                    ));
                    continue;
                }
                *refused_by.entry(named[0]).or_default() += 1;
                if named == ["RK4 stability"] {
                    // Really the step: the same set with DOPRI5 initializes, or is refused
                    // for a constraint other than the RK4 step.
                    let mut dopri = set.clone();
                    let method = variable("solver.method");
                    dopri.retain(|(v, _)| v.name != method.name);
                    dopri.push((method, Value::Integer(2)));
                    if let Err(log) = initialize(&dopri) {
                        let named = named_constraints(&log);
                        if named.is_empty() || named.contains(&"RK4 stability") {
                            failures.push(format!("set {k} with DOPRI5 refused: {log}"));
                        }
                    }
                } else if !violated.is_empty() && !violated.iter().any(|c| named.contains(c)) {
                    failures.push(format!(
                        "set {k} violates {violated:?} but the refusal names {named:?}"
                    ));
                }
            }
        }
    }
    eprintln!("{initialized} of {SETS} random sets initialize; refused by {refused_by:?}");
    assert!(
        failures.is_empty(),
        "{} of {SETS} random sets ({initialized} initialize):\n{}",
        failures.len(),
        failures.join("\n")
    );
}
