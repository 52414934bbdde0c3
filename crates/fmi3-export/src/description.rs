//! The FMI 3.0 `modelDescription.xml`, generated from the same [`ModelInfo`] (the variable
//! table) as the FMI 2.0 one, after the same validation
//! ([`fmi2_export::description::validate_model_info`]).
//!
//! The mapping (FMI 3.0 section 2.4 "FMU Description Schema"):
//! - `fmiVersion="3.0"`, `instantiationToken` = [`instantiation_token`] (the FMI 2.0
//!   layer's interface hash of the Co-Simulation interface; `fmi3InstantiateCoSimulation`
//!   refuses any other).
//! - One `CoSimulation` element (section 4.3.1): FMU states in memory and serialized,
//!   directional and adjoint derivatives as the table declares, variable communication
//!   steps, `maxOutputDerivativeOrder` of the table; no intermediate update, no early
//!   return, no Event Mode (`hasEventMode = false`). No `ModelExchange` element: Model
//!   Exchange is offered through FMI 2.0 only.
//! - Variables (section 2.4.7): Real -> `Float64` (`unit`, `min`, `max`, `start`,
//!   `derivative` = the value reference of the state), Integer -> `Int32`, Boolean ->
//!   `Boolean`, String -> `String` with a `Start` child; `causality`, `variability` and an
//!   explicit `initial` as in the table (the FMI 2.0 and FMI 3.0 tables of legal
//!   combinations agree for the causalities used here: parameter, calculatedParameter,
//!   input, output, local, independent). FMI 3.0 requires exactly one independent variable:
//!   a table without one gets `time` (s) at the first free value reference
//!   ([`independent_value_reference`]), served by `fmi3GetFloat64` from the slave's time.
//! - `ModelStructure` (section 2.4.8): one `Output` per output with `dependencies` = the
//!   value references of the inputs it feeds through directly, ascending; one
//!   `InitialUnknown` per output with effective initial approx or calculated and per
//!   calculatedParameter. Dependencies are value references in FMI 3.0, not indices.

use std::io;

use fmi2_export::description::{
    format_real, validate_model_info, write_default_experiment, write_unit_definitions,
    DescriptionError,
};
use fmi2_export::slave::{Causality, Initial, ModelInfo, ScalarVariable, VariableKind};
use quick_xml::events::{BytesDecl, BytesText, Event};
use quick_xml::Writer;

/// The `instantiationToken` of the FMI 3.0 model description, checked by
/// `fmi3InstantiateCoSimulation`.
pub fn instantiation_token(info: &ModelInfo) -> String {
    fmi2_export::guid::interface_guid(info)
}

/// The value reference of the synthetic independent variable `time`, when the table
/// declares no independent variable: 0 when free, else one above the largest.
pub fn independent_value_reference(info: &ModelInfo) -> Option<u32> {
    if info
        .variables
        .iter()
        .any(|v| v.causality == Causality::Independent)
    {
        return None;
    }
    let used = |vr: u32| info.variables.iter().any(|v| v.value_reference == vr);
    if !used(0) {
        return Some(0);
    }
    info.variables
        .iter()
        .map(|v| v.value_reference)
        .max()
        .and_then(|m| m.checked_add(1))
}

/// The FMI 3.0 model description of `info`, or why it cannot be written.
pub fn try_model_description_xml3(info: &ModelInfo) -> Result<String, DescriptionError> {
    validate_model_info(info).map_err(|problems| DescriptionError::InvalidModelInfo {
        model: info.model_name.to_owned(),
        problems,
    })?;
    let mut writer = Writer::new_with_indent(Vec::new(), b' ', 2);
    write_document(&mut writer, info).map_err(|e| DescriptionError::Write(e.to_string()))?;
    let mut bytes = writer.into_inner();
    bytes.push(b'\n');
    String::from_utf8(bytes).map_err(|e| DescriptionError::Write(e.to_string()))
}

/// [`try_model_description_xml3`] for a table known to be valid; panics with the problems
/// otherwise.
pub fn model_description_xml3(info: &ModelInfo) -> String {
    match try_model_description_xml3(info) {
        Ok(xml) => xml,
        Err(error) => panic!("{error}"),
    }
}

fn real(x: f64) -> io::Result<String> {
    format_real(x).ok_or_else(|| io::Error::new(io::ErrorKind::InvalidData, "non-finite Real"))
}

fn boolean(b: bool) -> &'static str {
    if b {
        "true"
    } else {
        "false"
    }
}

fn write_document(w: &mut Writer<Vec<u8>>, info: &ModelInfo) -> io::Result<()> {
    w.write_event(Event::Decl(BytesDecl::new("1.0", Some("UTF-8"), None)))?;
    let token = instantiation_token(info);
    let mut root = w.create_element("fmiModelDescription").with_attributes([
        ("fmiVersion", "3.0"),
        ("modelName", info.model_name),
        ("instantiationToken", token.as_str()),
    ]);
    for (key, value) in [
        ("description", info.description),
        ("author", info.author),
        ("version", info.version),
        ("generationTool", info.generation_tool),
    ] {
        if !value.is_empty() {
            root = root.with_attribute((key, value));
        }
    }
    root.with_attribute(("variableNamingConvention", "structured"))
        .write_inner_content(|w| {
            write_co_simulation(w, info)?;
            write_unit_definitions(w, info)?;
            write_log_categories(w, info)?;
            write_default_experiment(w, info)?;
            write_model_variables(w, info)?;
            write_model_structure(w, info)
        })?;
    Ok(())
}

fn write_co_simulation(w: &mut Writer<Vec<u8>>, info: &ModelInfo) -> io::Result<()> {
    let order = info.max_output_derivative_order.to_string();
    let derivatives = boolean(info.provides_directional_derivative);
    w.create_element("CoSimulation")
        .with_attributes([
            ("modelIdentifier", info.model_identifier),
            ("needsExecutionTool", "false"),
            ("canBeInstantiatedOnlyOncePerProcess", "false"),
            ("canGetAndSetFMUState", "true"),
            ("canSerializeFMUState", "true"),
            ("providesDirectionalDerivatives", derivatives),
            // Computed from the directional derivatives, one per known.
            ("providesAdjointDerivatives", derivatives),
            ("canHandleVariableCommunicationStepSize", "true"),
            ("maxOutputDerivativeOrder", order.as_str()),
            ("providesIntermediateUpdate", "false"),
            ("mightReturnEarlyFromDoStep", "false"),
            ("canReturnEarlyAfterIntermediateUpdate", "false"),
            ("hasEventMode", "false"),
        ])
        .write_empty()?;
    Ok(())
}

/// The categories `fmi3SetDebugLogging` accepts (those of the shared logger).
fn write_log_categories(w: &mut Writer<Vec<u8>>, info: &ModelInfo) -> io::Result<()> {
    w.create_element("LogCategories").write_inner_content(|w| {
        for (name, description) in fmi2_export::all_log_categories(info) {
            let description = description.replace("fmi2", "fmi3");
            let mut category = w.create_element("Category").with_attribute(("name", name));
            if !description.is_empty() {
                category = category.with_attribute(("description", description.as_str()));
            }
            category.write_empty()?;
        }
        Ok(())
    })?;
    Ok(())
}

fn causality(c: Causality) -> &'static str {
    fmi2_export::description::causality_name(c)
}

fn write_model_variables(w: &mut Writer<Vec<u8>>, info: &ModelInfo) -> io::Result<()> {
    w.create_element("ModelVariables")
        .write_inner_content(|w| {
            if let Some(vr) = independent_value_reference(info) {
                let vr = vr.to_string();
                let mut time = w.create_element("Float64").with_attributes([
                    ("name", "time"),
                    ("valueReference", vr.as_str()),
                    ("description", "Simulation time"),
                    ("causality", "independent"),
                    ("variability", "continuous"),
                ]);
                if info.units.iter().any(|u| u.name == "s") {
                    time = time.with_attribute(("unit", "s"));
                }
                time.write_empty()?;
            }
            for variable in info.variables {
                write_variable(w, variable)?;
            }
            Ok(())
        })?;
    Ok(())
}

fn write_variable(w: &mut Writer<Vec<u8>>, v: &ScalarVariable) -> io::Result<()> {
    let vr = v.value_reference.to_string();
    let mut attributes: Vec<(&str, String)> =
        vec![("name", v.name.to_owned()), ("valueReference", vr)];
    if !v.description.is_empty() {
        attributes.push(("description", v.description.to_owned()));
    }
    attributes.push(("causality", causality(v.causality).to_owned()));
    attributes.push((
        "variability",
        fmi2_export::description::variability_name(v.variability).to_owned(),
    ));
    if let Some(initial) = v.initial {
        attributes.push((
            "initial",
            fmi2_export::description::initial_name(initial).to_owned(),
        ));
    }
    let mut string_start = None;
    let tag = match v.kind {
        VariableKind::Real {
            unit,
            start,
            min,
            max,
            derivative_of,
        } => {
            if let Some(unit) = unit {
                attributes.push(("unit", unit.to_owned()));
            }
            for (key, value) in [("min", min), ("max", max), ("start", start)] {
                if let Some(x) = value {
                    attributes.push((key, real(x)?));
                }
            }
            if let Some(of) = derivative_of {
                attributes.push(("derivative", of.to_string()));
            }
            "Float64"
        }
        VariableKind::Integer { start, min, max } => {
            for (key, value) in [("min", min), ("max", max), ("start", start)] {
                if let Some(x) = value {
                    attributes.push((key, x.to_string()));
                }
            }
            "Int32"
        }
        VariableKind::Boolean { start } => {
            if let Some(b) = start {
                attributes.push(("start", boolean(b).to_owned()));
            }
            "Boolean"
        }
        VariableKind::String { start } => {
            string_start = start;
            "String"
        }
    };
    let element = w
        .create_element(tag)
        .with_attributes(attributes.iter().map(|(k, v)| (*k, v.as_str())));
    match string_start {
        None => {
            element.write_empty()?;
        }
        Some(text) => {
            element.write_inner_content(|w| {
                w.create_element("Start")
                    .with_attribute(("value", text))
                    .write_empty()?;
                Ok(())
            })?;
        }
    }
    Ok(())
}

/// Member of `InitialUnknown`s: outputs with effective initial approx or calculated, and
/// calculated parameters (FMI 3.0 section 2.4.8).
fn is_initial_unknown(v: &ScalarVariable) -> bool {
    match v.causality {
        Causality::Output => matches!(
            v.effective_initial(),
            Some(Initial::Approx | Initial::Calculated)
        ),
        Causality::CalculatedParameter => true,
        _ => false,
    }
}

fn write_model_structure(w: &mut Writer<Vec<u8>>, info: &ModelInfo) -> io::Result<()> {
    w.write_event(Event::Comment(BytesText::new(
        " dependencies: value references of the inputs an output feeds through directly ",
    )))?;
    w.create_element("ModelStructure")
        .write_inner_content(|w| {
            for v in info
                .variables
                .iter()
                .filter(|v| v.causality == Causality::Output)
            {
                let vr = v.value_reference.to_string();
                let mut deps = v.depends_on_inputs.to_vec();
                deps.sort_unstable();
                deps.dedup();
                let deps = deps
                    .iter()
                    .map(u32::to_string)
                    .collect::<Vec<_>>()
                    .join(" ");
                w.create_element("Output")
                    .with_attributes([
                        ("valueReference", vr.as_str()),
                        ("dependencies", deps.as_str()),
                    ])
                    .write_empty()?;
            }
            for v in info.variables.iter().filter(|v| is_initial_unknown(v)) {
                let vr = v.value_reference.to_string();
                w.create_element("InitialUnknown")
                    .with_attribute(("valueReference", vr.as_str()))
                    .write_empty()?;
            }
            Ok(())
        })?;
    Ok(())
}
