//! `modelDescription.xml`, table validation and the documentation page.
//!
//! The XML is parsed back with an independent reader (`fmi-schema`, the rust-fmi project's
//! FMI 2.0 schema types, plus quick-xml for the Real attributes fmi-schema does not model)
//! and compared with the table it came from: a fixture covering every variable kind and
//! causality, and WheelRail's own `model_info()`.

use std::collections::BTreeMap;
use std::str::FromStr;

use fmi2_export::description::{
    documentation_html, model_description_xml, model_info_problems, try_model_description_xml,
    validate_model_info, STANDARD_LOG_CATEGORIES,
};
use fmi2_export::guid::interface_guid;
use fmi2_export::slave::*;
use fmi_schema::fmi2 as schema;
use quick_xml::events::Event;
use wheelrail_fmu::variables::model_info;

const fn real(
    unit: Option<&'static str>,
    start: Option<f64>,
    min: Option<f64>,
    max: Option<f64>,
) -> VariableKind {
    VariableKind::Real {
        unit,
        start,
        min,
        max,
        derivative_of: None,
    }
}

const fn var(
    name: &'static str,
    value_reference: u32,
    causality: Causality,
    variability: Variability,
    initial: Option<Initial>,
    kind: VariableKind,
) -> ScalarVariable {
    ScalarVariable {
        name,
        value_reference,
        description: "",
        causality,
        variability,
        initial,
        kind,
        depends_on_inputs: &[],
        source: "",
    }
}

static FIXTURE_UNITS: &[UnitDefinition] = &[
    UnitDefinition {
        name: "N",
        kg: 1,
        m: 1,
        s: -2,
        rad: 0,
        base_unit: true,
    },
    UnitDefinition {
        name: "m",
        kg: 0,
        m: 1,
        s: 0,
        rad: 0,
        base_unit: true,
    },
    UnitDefinition {
        name: "m/s",
        kg: 0,
        m: 1,
        s: -1,
        rad: 0,
        base_unit: true,
    },
    UnitDefinition {
        name: "rad",
        kg: 0,
        m: 0,
        s: 0,
        rad: 1,
        base_unit: true,
    },
    UnitDefinition {
        name: "1",
        kg: 0,
        m: 0,
        s: 0,
        rad: 0,
        base_unit: true,
    },
];

use Causality as C;
use Initial as I;
use Variability as V;

/// Every causality and type, tiny and huge Reals, a derivative, direct feed-through.
static FIXTURE_VARIABLES: &[ScalarVariable] = &[
    var(
        "time",
        0,
        C::Independent,
        V::Continuous,
        None,
        real(Some("s_missing_on_purpose_no"), None, None, None),
    ),
    ScalarVariable {
        description: "Mass <m> & \"friends\"",
        source: "Table 1 <seed>",
        ..var(
            "body.mass",
            1,
            C::Parameter,
            V::Fixed,
            Some(I::Exact),
            real(Some("1"), Some(1.5e-5), Some(0.0), Some(2.5e20)),
        )
    },
    var(
        "body.speed",
        2,
        C::Parameter,
        V::Tunable,
        None,
        real(Some("m/s"), Some(13.88888888888889), Some(0.1), Some(100.0)),
    ),
    var(
        "solver.steps",
        3,
        C::Parameter,
        V::Fixed,
        None,
        VariableKind::Integer {
            start: Some(4),
            min: Some(1),
            max: Some(1000),
        },
    ),
    var(
        "solver.adaptive",
        4,
        C::Parameter,
        V::Fixed,
        None,
        VariableKind::Boolean { start: Some(true) },
    ),
    var(
        "track.file",
        5,
        C::Parameter,
        V::Fixed,
        None,
        VariableKind::String {
            start: Some("track & <profile>.csv"),
        },
    ),
    var(
        "body.stiffness",
        6,
        C::CalculatedParameter,
        V::Fixed,
        None,
        real(Some("N"), None, None, None),
    ),
    var(
        "input.force",
        10,
        C::Input,
        V::Continuous,
        None,
        real(Some("N"), Some(0.0), Some(-1e6), Some(1e6)),
    ),
    var(
        "input.gain",
        11,
        C::Input,
        V::Discrete,
        None,
        VariableKind::Integer {
            start: Some(1),
            min: None,
            max: None,
        },
    ),
    var(
        "state.z",
        20,
        C::Local,
        V::Continuous,
        Some(I::Exact),
        real(Some("m"), Some(0.0), None, None),
    ),
    ScalarVariable {
        kind: VariableKind::Real {
            unit: Some("m/s"),
            start: None,
            min: None,
            max: None,
            derivative_of: Some(20),
        },
        ..var(
            "der(state.z)",
            21,
            C::Local,
            V::Continuous,
            Some(I::Calculated),
            real(None, None, None, None),
        )
    },
    ScalarVariable {
        depends_on_inputs: &[11, 10],
        ..var(
            "out.force",
            30,
            C::Output,
            V::Continuous,
            Some(I::Calculated),
            real(Some("N"), None, None, None),
        )
    },
    var(
        "out.z",
        31,
        C::Output,
        V::Continuous,
        None,
        real(Some("m"), None, None, None),
    ),
    var(
        "out.angle",
        32,
        C::Output,
        V::Continuous,
        Some(I::Exact),
        real(Some("rad"), Some(-0.0), None, None),
    ),
    var(
        "out.contact",
        33,
        C::Output,
        V::Discrete,
        Some(I::Approx),
        VariableKind::Boolean { start: Some(false) },
    ),
    var(
        "const.g",
        40,
        C::Local,
        V::Constant,
        None,
        real(None, Some(9.81), None, None),
    ),
];

static FIXTURE: ModelInfo = ModelInfo {
    model_name: "Fixture.Model",
    model_identifier: "Fixture",
    description: "A <test> model & more",
    author: "Tests",
    version: "1.2.3",
    generation_tool: "tests/description.rs",
    variables: FIXTURE_VARIABLES,
    units: FIXTURE_UNITS,
    log_categories: &[("logFixture", "Fixture messages"), ("logOther", "")],
    default_experiment: DefaultExperiment {
        start_time: 0.0,
        stop_time: 2.5,
        tolerance: 1e-7,
        step_size: 1e-5,
    },
    max_output_derivative_order: 2,
    can_interpolate_inputs: false,
    provides_directional_derivative: true,
};

/// The fixture with a valid unit on `time` (the one above is broken on purpose: see
/// `unit_must_be_declared`; an independent variable may have a unit).
fn fixture() -> ModelInfo {
    with_variable(
        &FIXTURE,
        0,
        |v| {
            v.kind = real(Some("s"), None, None, None);
        },
        Some(UnitDefinition {
            name: "s",
            kg: 0,
            m: 0,
            s: 1,
            rad: 0,
            base_unit: true,
        }),
    )
}

/// `info` with variable `index` changed by `edit` (and optionally one more unit), leaked to
/// get the `'static` slices a `ModelInfo` holds.
fn with_variable(
    info: &ModelInfo,
    index: usize,
    edit: impl FnOnce(&mut ScalarVariable),
    extra_unit: Option<UnitDefinition>,
) -> ModelInfo {
    let mut variables = info.variables.to_vec();
    edit(&mut variables[index]);
    let mut units = info.units.to_vec();
    units.extend(extra_unit);
    ModelInfo {
        variables: Box::leak(variables.into_boxed_slice()),
        units: Box::leak(units.into_boxed_slice()),
        ..*info
    }
}

fn index_of(info: &ModelInfo, name: &str) -> usize {
    info.variables.iter().position(|v| v.name == name).unwrap()
}

fn parse(xml: &str) -> schema::Fmi2ModelDescription {
    schema::Fmi2ModelDescription::from_str(xml).unwrap_or_else(|e| panic!("{e:?}\n{xml}"))
}

/// Attributes of every `<Real>`, `<Integer>`, ... child of a ScalarVariable, in order, read
/// with quick-xml directly (fmi-schema does not keep unit/min/max).
fn type_elements(xml: &str) -> Vec<(String, BTreeMap<String, String>)> {
    let mut reader = quick_xml::Reader::from_str(xml);
    let mut out = Vec::new();
    let mut inside_variable = false;
    loop {
        match reader.read_event().unwrap() {
            Event::Start(e) if e.name().as_ref() == "ScalarVariable" => inside_variable = true,
            Event::End(e) if e.name().as_ref() == "ScalarVariable" => inside_variable = false,
            Event::Empty(e) if inside_variable => {
                let tag = e.name().as_ref().to_owned();
                let attributes = e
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
                out.push((tag, attributes));
            }
            Event::Eof => break,
            _ => {}
        }
    }
    out
}

fn schema_causality(c: Causality) -> schema::Causality {
    match c {
        C::Parameter => schema::Causality::Parameter,
        C::CalculatedParameter => schema::Causality::CalculatedParameter,
        C::Input => schema::Causality::Input,
        C::Output => schema::Causality::Output,
        C::Local => schema::Causality::Local,
        C::Independent => schema::Causality::Independent,
    }
}

fn schema_variability(v: Variability) -> schema::Variability {
    match v {
        V::Constant => schema::Variability::Constant,
        V::Fixed => schema::Variability::Fixed,
        V::Tunable => schema::Variability::Tunable,
        V::Discrete => schema::Variability::Discrete,
        V::Continuous => schema::Variability::Continuous,
    }
}

fn schema_initial(i: Initial) -> schema::Initial {
    match i {
        I::Exact => schema::Initial::Exact,
        I::Approx => schema::Initial::Approx,
        I::Calculated => schema::Initial::Calculated,
    }
}

/// Everything fmi-schema exposes, and the Real/Integer attributes via quick-xml, against the
/// table.
fn assert_matches_table(info: &ModelInfo, xml: &str) {
    let md = parse(xml);
    assert_eq!(md.fmi_version, "2.0");
    assert_eq!(md.model_name, info.model_name);
    assert_eq!(md.guid, interface_guid(info));
    assert_eq!(md.variable_naming_convention.as_deref(), Some("structured"));
    assert_eq!(md.generation_date_and_time, None, "must be deterministic");
    assert!(md.model_exchange.is_none());
    let cs = md.co_simulation.as_ref().expect("CoSimulation element");
    assert_eq!(cs.model_identifier, info.model_identifier);
    assert_eq!(cs.can_interpolate_inputs, Some(info.can_interpolate_inputs));
    assert_eq!(
        cs.max_output_derivative_order,
        Some(info.max_output_derivative_order)
    );
    assert_eq!(cs.can_get_and_set_fmu_state, Some(true));
    assert_eq!(cs.can_serialize_fmu_state, Some(true));
    assert_eq!(cs.can_not_use_memory_management_functions, Some(true));
    assert_eq!(cs.can_handle_variable_communication_step_size, Some(true));
    assert_eq!(cs.needs_execution_tool, Some(false));
    assert_eq!(
        cs.provides_directional_derivative,
        Some(info.provides_directional_derivative)
    );

    let de = md.default_experiment.as_ref().unwrap();
    assert_eq!(de.start_time, Some(info.default_experiment.start_time));
    assert_eq!(de.stop_time, Some(info.default_experiment.stop_time));
    assert_eq!(de.tolerance, Some(info.default_experiment.tolerance));
    assert_eq!(de.step_size, Some(info.default_experiment.step_size));

    let categories: Vec<&str> = md
        .log_categories
        .as_ref()
        .unwrap()
        .categories
        .iter()
        .map(|c| c.name.as_str())
        .collect();
    let expected: Vec<&str> = STANDARD_LOG_CATEGORIES
        .iter()
        .chain(info.log_categories)
        .map(|(n, _)| *n)
        .collect();
    assert_eq!(categories, expected);

    let units = md
        .unit_definitions
        .as_ref()
        .map_or(&[][..], |u| &u.units[..]);
    assert_eq!(units.len(), info.units.len());
    for (parsed, unit) in units.iter().zip(info.units) {
        assert_eq!(parsed.name, unit.name);
        if !unit.base_unit {
            assert!(parsed.base_unit.is_none(), "{} has a BaseUnit", unit.name);
            continue;
        }
        let base = parsed.base_unit.as_ref().unwrap();
        let nonzero = |e: i32| (e != 0).then_some(e);
        assert_eq!(base.kg, nonzero(unit.kg), "{}", unit.name);
        assert_eq!(base.m, nonzero(unit.m), "{}", unit.name);
        assert_eq!(base.s, nonzero(unit.s), "{}", unit.name);
        assert_eq!(base.rad, nonzero(unit.rad), "{}", unit.name);
        assert_eq!(
            (base.a, base.k, base.mol, base.cd),
            (None, None, None, None)
        );
    }

    let variables = &md.model_variables.variables;
    assert_eq!(variables.len(), info.variables.len());
    let elements = type_elements(xml);
    assert_eq!(elements.len(), info.variables.len());
    for ((parsed, v), (tag, attrs)) in variables.iter().zip(info.variables).zip(&elements) {
        assert_eq!(parsed.name, v.name);
        assert_eq!(parsed.value_reference, v.value_reference, "{}", v.name);
        assert_eq!(
            parsed.causality,
            schema_causality(v.causality),
            "{}",
            v.name
        );
        assert_eq!(
            parsed.variability,
            Some(schema_variability(v.variability)),
            "{}",
            v.name
        );
        assert_eq!(parsed.initial, v.initial.map(schema_initial), "{}", v.name);
        let description = (!v.description.is_empty()).then(|| v.description.to_owned());
        assert_eq!(parsed.description, description, "{}", v.name);
        let get = |key: &str| attrs.get(key).map(String::as_str);
        match (&parsed.elem, v.kind) {
            (
                schema::ScalarVariableElement::Real(r),
                VariableKind::Real {
                    unit,
                    start,
                    min,
                    max,
                    derivative_of,
                },
            ) => {
                assert_eq!(tag, "Real");
                // Bit-exact round trip of every Real.
                assert_eq!(
                    r.start.map(f64::to_bits),
                    start.map(f64::to_bits),
                    "{}",
                    v.name
                );
                let parse_attr = |key: &str| get(key).map(|s| s.parse::<f64>().unwrap().to_bits());
                assert_eq!(parse_attr("min"), min.map(f64::to_bits), "{}", v.name);
                assert_eq!(parse_attr("max"), max.map(f64::to_bits), "{}", v.name);
                assert_eq!(get("unit"), unit, "{}", v.name);
                let derivative = derivative_of.map(|vr| {
                    1 + info
                        .variables
                        .iter()
                        .position(|s| s.value_reference == vr)
                        .unwrap() as u32
                });
                assert_eq!(r.derivative, derivative, "{}", v.name);
            }
            (
                schema::ScalarVariableElement::Integer(i),
                VariableKind::Integer { start, min, max },
            ) => {
                assert_eq!(i.start, start, "{}", v.name);
                assert_eq!(get("min").map(|s| s.parse().unwrap()), min);
                assert_eq!(get("max").map(|s| s.parse().unwrap()), max);
            }
            (schema::ScalarVariableElement::Boolean(b), VariableKind::Boolean { start }) => {
                assert_eq!(b.start, start, "{}", v.name);
            }
            (schema::ScalarVariableElement::String, VariableKind::String { start }) => {
                assert_eq!(tag, "String");
                assert_eq!(get("start"), start, "{}", v.name);
            }
            (parsed, kind) => panic!("{}: parsed {parsed:?}, table {kind:?}", v.name),
        }
    }

    // ModelStructure: Outputs are exactly the outputs, in order, with input dependencies.
    let position = |vr: u32| {
        1 + info
            .variables
            .iter()
            .position(|v| v.value_reference == vr)
            .unwrap() as u32
    };
    let outputs: Vec<(u32, Vec<u32>)> = md
        .model_structure
        .outputs
        .unknowns
        .iter()
        .map(|u| (u.index, u.dependencies.clone()))
        .collect();
    let expected: Vec<(u32, Vec<u32>)> = info
        .variables
        .iter()
        .enumerate()
        .filter(|(_, v)| v.causality == C::Output)
        .map(|(i, v)| {
            let mut deps: Vec<u32> = v.depends_on_inputs.iter().map(|&vr| position(vr)).collect();
            deps.sort();
            (i as u32 + 1, deps)
        })
        .collect();
    assert_eq!(outputs, expected);
    assert!(md.model_structure.derivatives.unknowns.is_empty());
}

#[test]
fn fixture_is_valid() {
    assert_eq!(validate_model_info(&fixture()), Ok(()));
}

#[test]
fn fixture_xml_parses_back_to_the_table() {
    let info = fixture();
    let xml = model_description_xml(&info);
    assert_matches_table(&info, &xml);
    // Every Output unknown carries a dependencies attribute, even an empty one.
    assert!(
        xml.contains(r#"<Unknown index="13" dependencies=""/>"#),
        "{xml}"
    );
    // out.force (index 12) depends on input.force (8) and input.gain (9), ascending.
    assert!(
        xml.contains(r#"<Unknown index="12" dependencies="8 9"/>"#),
        "{xml}"
    );
}

#[test]
fn fixture_initial_unknowns_follow_the_standard() {
    let info = fixture();
    let md = parse(&model_description_xml(&info));
    let names: Vec<&str> = md
        .model_structure
        .initial_unknowns
        .unknowns
        .iter()
        .map(|u| info.variables[u.index as usize - 1].name)
        .collect();
    // calculatedParameter; outputs with initial calculated (explicit or default) or approx;
    // not out.angle (initial exact), not locals, in index order, no dependencies attribute.
    assert_eq!(
        names,
        ["body.stiffness", "out.force", "out.z", "out.contact"]
    );
    assert!(md
        .model_structure
        .initial_unknowns
        .unknowns
        .iter()
        .all(|u| u.dependencies.is_empty()));
}

#[test]
fn xml_layout_and_number_format() {
    let xml = model_description_xml(&fixture());
    assert!(xml.starts_with("<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n<fmiModelDescription"));
    assert!(!xml.contains("xmlns"), "no namespace declarations");
    assert!(!xml.contains("generationDateAndTime"));
    assert!(!xml.contains("inf") && !xml.contains("NaN"));
    // Indentation is 2 spaces per level.
    assert!(xml.contains("\n  <CoSimulation "));
    assert!(xml.contains("\n    <ScalarVariable name=\"body.mass\""));
    assert!(xml.contains("\n      <Real unit=\"1\" min=\"0\" max=\"2.5e20\" start=\"1.5e-5\"/>"));
    // Element order per fmi2ModelDescription.xsd.
    let at = |tag: &str| xml.find(tag).unwrap_or_else(|| panic!("{tag} missing"));
    let order = [
        "<CoSimulation",
        "<UnitDefinitions>",
        "<LogCategories>",
        "<DefaultExperiment",
        "<ModelVariables>",
        "<ModelStructure>",
        "<Outputs>",
        "<InitialUnknowns>",
    ];
    for pair in order.windows(2) {
        assert!(at(pair[0]) < at(pair[1]), "{} before {}", pair[0], pair[1]);
    }
    // Escaping of attribute text.
    assert!(xml.contains(r#"description="Mass &lt;m&gt; &amp; &quot;friends&quot;""#));
    assert!(xml.contains(r#"start="track &amp; &lt;profile&gt;.csv""#));
    // Dimensionless unit: empty BaseUnit.
    assert!(xml.contains("<Unit name=\"1\">\n      <BaseUnit/>"));
    assert!(xml.contains("<BaseUnit kg=\"1\" m=\"1\" s=\"-2\"/>"));
    // Deterministic.
    assert_eq!(xml, model_description_xml(&fixture()));
}

#[test]
fn wheelrail_table_is_valid() {
    if let Err(problems) = validate_model_info(model_info()) {
        panic!("wheelrail_fmu::variables::model_info() breaks FMI 2.0 rules:\n{problems}");
    }
}

#[test]
fn wheelrail_xml_parses_back_to_the_table() {
    let info = model_info();
    let xml = model_description_xml(info);
    assert_matches_table(info, &xml);
}

#[test]
fn committed_model_description_is_current() {
    let path = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/modelDescription/modelDescription.xml"
    );
    let committed = std::fs::read_to_string(path).unwrap_or_default();
    let current = wheelrail_fmu::model_description_xml();
    assert!(
        committed == current,
        "{path} is stale (or missing): it differs from wheelrail_fmu::model_description_xml(). \
         Run `cargo fmu --write-description` and commit the result."
    );
}

#[test]
fn documentation_lists_every_variable() {
    for info in [fixture(), *model_info()] {
        let html = documentation_html(&info);
        assert!(html.starts_with("<!DOCTYPE html>"));
        assert!(html.trim_end().ends_with("</html>"));
        assert!(html.contains(&interface_guid(&info)));
        for v in info.variables {
            let cell = format!("<tr><td><code>{}</code> ", html_escape(v.name));
            assert!(html.contains(&cell), "{} missing", v.name);
        }
        for (category, _) in STANDARD_LOG_CATEGORIES.iter().chain(info.log_categories) {
            assert!(html.contains(&format!("<code>{category}</code>")));
        }
        let rows = html.matches("<tr><td><code>").count();
        assert_eq!(
            rows,
            info.variables.len() + STANDARD_LOG_CATEGORIES.len() + info.log_categories.len()
        );
    }
}

fn html_escape(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
        .replace('\'', "&#39;")
}

#[test]
fn documentation_escapes_everything() {
    let html = documentation_html(&fixture());
    assert!(html.contains("Mass &lt;m&gt; &amp; &quot;friends&quot;"));
    assert!(html.contains("Table 1 &lt;seed&gt;"));
    assert!(html.contains("A &lt;test&gt; model &amp; more"));
    assert!(html.contains("&quot;track &amp; &lt;profile&gt;.csv&quot;"));
    assert!(!html.contains("<test>") && !html.contains("<seed>") && !html.contains("<m>"));
}

// ---- the validator rejects broken tables, naming the culprit ----

fn problems_after(edit: impl FnOnce(&mut ScalarVariable), name: &str) -> Vec<String> {
    let info = fixture();
    let broken = with_variable(&info, index_of(&info, name), edit, None);
    let problems = model_info_problems(&broken);
    assert!(!problems.is_empty(), "edit of {name} not rejected");
    assert!(try_model_description_xml(&broken).is_err());
    assert!(validate_model_info(&broken).is_err());
    problems
}

fn assert_reported(problems: &[String], needle: &str) {
    assert!(
        problems.iter().any(|p| p.contains(needle)),
        "no problem mentions {needle:?}: {problems:#?}"
    );
}

#[test]
fn rejects_duplicate_value_reference() {
    let p = problems_after(|v| v.value_reference = 2, "solver.steps");
    assert_reported(&p, "\"solver.steps\": value reference 2 is not unique");
}

#[test]
fn rejects_unsorted_value_reference() {
    let p = problems_after(|v| v.value_reference = 1000, "body.speed");
    assert_reported(&p, "\"solver.steps\": value reference 3 is not sorted");
}

#[test]
fn rejects_duplicate_name() {
    let p = problems_after(|v| v.name = "body.mass", "body.speed");
    assert_reported(&p, "variable name \"body.mass\" is not unique");
}

#[test]
fn rejects_illegal_name() {
    let p = problems_after(|v| v.name = "body speed", "body.speed");
    assert_reported(&p, "\"body speed\": not a legal structured name");
}

#[test]
fn rejects_start_outside_range() {
    let p = problems_after(
        |v| v.kind = real(Some("m/s"), Some(100.5), Some(0.1), Some(100.0)),
        "body.speed",
    );
    assert_reported(&p, "\"body.speed\": start 100.5 is outside [0.1, 100]");
    let p = problems_after(
        |v| {
            v.kind = VariableKind::Integer {
                start: Some(0),
                min: Some(1),
                max: None,
            }
        },
        "solver.steps",
    );
    assert_reported(&p, "\"solver.steps\": start 0 is outside [1, +inf]");
}

#[test]
fn rejects_min_above_max_and_non_finite() {
    let p = problems_after(
        |v| v.kind = real(Some("m/s"), Some(5.0), Some(10.0), Some(1.0)),
        "body.speed",
    );
    assert_reported(&p, "min 10 is above max 1");
    let p = problems_after(
        |v| v.kind = real(Some("m/s"), Some(f64::NAN), None, None),
        "body.speed",
    );
    assert_reported(&p, "\"body.speed\": start is not finite");
    let p = problems_after(
        |v| v.kind = real(Some("m/s"), Some(1.0), None, Some(f64::INFINITY)),
        "body.speed",
    );
    assert_reported(&p, "\"body.speed\": max is not finite");
}

#[test]
fn rejects_output_depending_on_non_input() {
    let p = problems_after(|v| v.depends_on_inputs = &[10, 2], "out.force");
    assert_reported(&p, "output \"out.force\": depends on \"body.speed\" (value reference 2), which is not an input");
    let p = problems_after(|v| v.depends_on_inputs = &[999], "out.force");
    assert_reported(&p, "depends on unknown value reference 999");
    let p = problems_after(|v| v.depends_on_inputs = &[10, 10], "out.force");
    assert_reported(&p, "depends on value reference 10 twice");
}

#[test]
fn unit_must_be_declared() {
    // FIXTURE itself gives `time` an undeclared unit.
    let problems = model_info_problems(&FIXTURE);
    assert_eq!(
        problems,
        ["variable \"time\": unit \"s_missing_on_purpose_no\" is not declared in the unit definitions"]
    );
}

#[test]
fn rejects_illegal_causality_variability_initial() {
    let p = problems_after(|v| v.variability = V::Continuous, "body.speed");
    assert_reported(
        &p,
        "causality=\"parameter\" with variability=\"continuous\" is not allowed",
    );
    let p = problems_after(|v| v.initial = Some(I::Calculated), "body.speed");
    assert_reported(
        &p,
        "initial=\"calculated\" is not allowed with causality=\"parameter\"",
    );
    let p = problems_after(|v| v.initial = Some(I::Exact), "input.force");
    assert_reported(&p, "\"input.force\": initial=\"exact\" is not allowed");
    let p = problems_after(|v| v.variability = V::Continuous, "input.gain");
    assert_reported(&p, "only Reals can have variability=\"continuous\"");
    let p = problems_after(|v| v.variability = V::Tunable, "out.z");
    assert_reported(
        &p,
        "causality=\"output\" with variability=\"tunable\" is not allowed",
    );
}

#[test]
fn start_required_or_forbidden_per_initial() {
    let p = problems_after(
        |v| v.kind = real(Some("N"), None, None, None),
        "input.force",
    );
    assert_reported(&p, "\"input.force\": needs a start value");
    let p = problems_after(
        |v| v.kind = real(Some("m/s"), None, None, None),
        "body.speed",
    );
    assert_reported(&p, "\"body.speed\": needs a start value");
    let p = problems_after(
        |v| v.kind = real(Some("N"), Some(1.0), None, None),
        "out.force",
    );
    assert_reported(&p, "\"out.force\": must not have a start value");
    let p = problems_after(|v| v.kind = real(Some("s"), Some(0.0), None, None), "time");
    assert_reported(&p, "\"time\": must not have a start value");
}

#[test]
fn rejects_bad_derivative_reference() {
    let set = |of: u32| {
        move |v: &mut ScalarVariable| {
            v.kind = VariableKind::Real {
                unit: Some("m/s"),
                start: None,
                min: None,
                max: None,
                derivative_of: Some(of),
            }
        }
    };
    let p = problems_after(set(77), "der(state.z)");
    assert_reported(&p, "derivative of unknown value reference 77");
    let p = problems_after(set(21), "der(state.z)");
    assert_reported(&p, "is declared its own derivative");
    let p = problems_after(set(4), "der(state.z)");
    assert_reported(&p, "derivative of \"solver.adaptive\", which is not a Real");
}

#[test]
fn rejects_bad_header() {
    let info = fixture();
    let bad = ModelInfo {
        model_identifier: "Fixture-1",
        log_categories: &[("logEvents", "again"), ("log x", "")],
        default_experiment: DefaultExperiment {
            start_time: 1.0,
            stop_time: 1.0,
            tolerance: 0.0,
            step_size: -1.0,
        },
        description: "two\nlines",
        ..info
    };
    let p = model_info_problems(&bad);
    assert_reported(&p, "model identifier \"Fixture-1\" is not a C identifier");
    assert_reported(&p, "log category \"logEvents\" is defined twice");
    assert_reported(&p, "log category \"log x\" is empty or contains whitespace");
    assert_reported(&p, "start time 1 is not before stop time 1");
    assert_reported(&p, "tolerance 0 is not positive");
    assert_reported(&p, "step size -1 is not positive");
    assert_reported(&p, "description: contains a control character");
    assert_eq!(p.len(), 7, "{p:#?}");
}

#[test]
#[should_panic(expected = "invalid model description table for Fixture.Model")]
fn writing_an_invalid_table_panics_with_the_problems() {
    model_description_xml(&FIXTURE);
}

/// Where a shipped text (model description, documentation page) cites something a user of
/// the FMU does not have: the project's private notes, an unverified source, an issue or
/// finding number. `None` when clean.
fn private_reference(text: &str) -> Option<String> {
    let lower = text.to_ascii_lowercase();
    let context = |at: usize| {
        let b = text.as_bytes();
        String::from_utf8_lossy(&b[at.saturating_sub(60)..(at + 60).min(b.len())]).into_owned()
    };
    for (needle, found) in [
        ("MODEL_NOTES", text.find("MODEL_NOTES")),
        ("PARAMETERS.md", text.find("PARAMETERS.md")),
        ("to verify", lower.find("to verify")),
        ("to be verified", lower.find("to be verified")),
        ("shared/", lower.find("shared/")),
    ] {
        if let Some(at) = found {
            return Some(format!("{needle}: {}", context(at)));
        }
    }
    let bytes = text.as_bytes();
    for (at, w) in bytes.windows(2).enumerate() {
        let digit_after = |k: usize| bytes.get(k).is_some_and(u8::is_ascii_digit);
        // "#12", "issue 6", "(F4)" / " F2," (a finding number: F and digits as a word).
        let issue = lower.as_bytes()[at..].starts_with(b"issue ") && digit_after(at + 6);
        let hash = w[0] == b'#' && w[1].is_ascii_digit() && (at == 0 || bytes[at - 1] != b'&');
        let finding = w[0] == b'F'
            && w[1].is_ascii_digit()
            && (at == 0 || !bytes[at - 1].is_ascii_alphanumeric())
            && !bytes
                .get(at + 2)
                .is_some_and(|c| c.is_ascii_alphanumeric() || *c == b'.');
        if issue || hash || finding {
            return Some(context(at));
        }
    }
    None
}

#[test]
fn private_reference_finds_what_it_should() {
    assert!(private_reference("see MODEL_NOTES item 9").is_some());
    assert!(private_reference("values of PARAMETERS.md").is_some());
    assert!(private_reference("see docs/parameters.md, section 4").is_none());
    assert!(private_reference("UIC 60 (to verify)").is_some());
    assert!(private_reference("issue 6 (F4)").is_some());
    assert!(private_reference("as in #12").is_some());
    assert!(private_reference("limit (F2).").is_some());
    assert!(private_reference("N/m1.5, Fx, F_ext, 0.9 F1x, seed Table 1, eq. 5-7").is_none());
}

/// Neither model's shipped texts cite private notes, unverified sources or issue numbers.
#[test]
fn shipped_texts_cite_only_public_sources() {
    for info in [model_info(), vehicle_fmu::model_info()] {
        for (what, text) in [
            ("modelDescription.xml", model_description_xml(info)),
            ("documentation/index.html", documentation_html(info)),
        ] {
            if let Some(context) = private_reference(&text) {
                panic!(
                    "{}'s {what} cites a private or unverified source: ...{context}...",
                    info.model_name
                );
            }
        }
    }
    let committed = std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/modelDescription/modelDescription.xml"
    ))
    .unwrap();
    assert_eq!(private_reference(&committed), None);
}

/// SI base-unit exponents (kg, m, s, rad) of every unit with an integer-exponent form,
/// written out by hand; N/m1.5 and m/N(1/3) have none.
const SI_FORMS: [(&str, Option<[i32; 4]>); 20] = [
    ("m", Some([0, 1, 0, 0])),
    ("m/s", Some([0, 1, -1, 0])),
    ("m/s2", Some([0, 1, -2, 0])),
    ("s", Some([0, 0, 1, 0])),
    ("kg", Some([1, 0, 0, 0])),
    ("kg.m2", Some([1, 2, 0, 0])),
    ("N", Some([1, 1, -2, 0])),
    ("N/m", Some([1, 0, -2, 0])),
    ("N.s/m", Some([1, 0, -1, 0])),
    ("Pa", Some([1, -1, -2, 0])),
    ("rad", Some([0, 0, 0, 1])),
    ("rad/s", Some([0, 0, -1, 1])),
    ("rad/s2", Some([0, 0, -2, 1])),
    ("1/m", Some([0, -1, 0, 0])),
    ("N/m1.5", None),
    ("m/N(1/3)", None),
    ("m2", Some([0, 2, 0, 0])),
    ("m4", Some([0, 4, 0, 0])),
    ("kg/m3", Some([1, -3, 0, 0])),
    ("Hz", Some([0, 0, -1, 0])),
];

/// Each model declares exactly the units its variables use, each with its true SI form, and
/// no BaseUnit where the SI form has non-integer exponents.
#[test]
fn units_are_declared_where_used_with_their_true_base_units() {
    for info in [model_info(), vehicle_fmu::model_info()] {
        let used: std::collections::BTreeSet<&str> = info
            .variables
            .iter()
            .filter_map(|v| match v.kind {
                VariableKind::Real { unit, .. } => unit,
                _ => None,
            })
            .collect();
        let declared: std::collections::BTreeSet<&str> =
            info.units.iter().map(|u| u.name).collect();
        assert_eq!(
            declared, used,
            "{}: declared units vs the units used",
            info.model_name
        );
        for u in info.units {
            let form = SI_FORMS
                .iter()
                .find(|(n, _)| *n == u.name)
                .unwrap_or_else(|| panic!("no SI form written for {}", u.name))
                .1;
            match form {
                Some(e) => {
                    assert!(u.base_unit, "{} lacks its BaseUnit", u.name);
                    assert_eq!([u.kg, u.m, u.s, u.rad], e, "{}", u.name);
                }
                None => assert!(!u.base_unit, "{} has no integer-exponent SI form", u.name),
            }
        }
        let xml = model_description_xml(info);
        for (name, form) in SI_FORMS {
            if form.is_none() {
                assert!(
                    !xml.contains(&format!("<Unit name=\"{name}\">")),
                    "{name} is declared with a BaseUnit in {}'s XML",
                    info.model_name
                );
            }
        }
    }
}

/// Every parameter and input of Vehicle.fmu declares a range; the start lies inside it.
#[test]
fn vehicle_parameters_and_inputs_declare_ranges() {
    for v in vehicle_fmu::model_info().variables {
        if matches!(v.causality, Causality::Parameter | Causality::Input) {
            let VariableKind::Real {
                start, min, max, ..
            } = v.kind
            else {
                panic!("{} is not Real", v.name)
            };
            let (Some(start), Some(min), Some(max)) = (start, min, max) else {
                panic!("{} declares no min/max", v.name)
            };
            assert!(min <= start && start <= max, "{}", v.name);
        }
    }
}

/// The documentation page fits a 1280 px window: no fixed width wider than that, the page's
/// width capped in em, the variable table with `table-layout: fixed`, column shares that
/// add up to 100 %, and wrapping of long words.
#[test]
fn documentation_page_layout_fits_a_laptop_window() {
    for info in [model_info(), vehicle_fmu::model_info()] {
        let html = documentation_html(info);
        let mut rest = html.as_str();
        while let Some(at) = rest.find("px") {
            let digits: String = rest[..at]
                .chars()
                .rev()
                .take_while(|c| c.is_ascii_digit() || *c == '.')
                .collect::<Vec<_>>()
                .into_iter()
                .rev()
                .collect();
            if let Ok(px) = digits.parse::<f64>() {
                assert!(px <= 1280.0, "a fixed width of {px} px");
            }
            rest = &rest[at + 2..];
        }
        let style = &html[html.find("<style>").unwrap()..html.find("</style>").unwrap()];
        assert!(style.contains("table-layout: fixed"), "{style}");
        assert!(style.contains("overflow-wrap: anywhere"), "{style}");
        assert!(style.contains("max-width: 75em"), "{style}");
        assert!(!style.contains("nowrap"), "{style}");
        assert!(html.contains("<table class=\"variables\">"));
        let colgroup = &html[html.find("<colgroup>").unwrap()..html.find("</colgroup>").unwrap()];
        let shares: f64 = colgroup
            .split("width: ")
            .skip(1)
            .map(|s| s[..s.find('%').unwrap()].parse::<f64>().unwrap())
            .sum();
        assert_eq!(shares, 100.0, "{colgroup}");
        // Five columns: the header row has five cells, as has every variable row.
        let header = &html[html.find("<tr><th>Name").unwrap()..];
        let header = &header[..header.find("</tr>").unwrap()];
        assert_eq!(header.matches("<th>").count(), 5, "{header}");
    }
}
