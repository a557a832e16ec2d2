//! The element and attribute names of SSP 1.0's `.ssd` and `.ssv` files (SystemStructure
//! and ParameterValues schemas), for [`crate::xml::check_names`]: a misspelled name is
//! refused where it is, with the closest right one, before serde would skip it (a
//! misspelled `<Connection>` between two good ones made serde say "duplicate field
//! Connection"; a misspelled `startElement` read as a connection to the system's own
//! connectors). Annotations, geometry, metadata, signatures and the unit and enumeration
//! definitions hold anything: their content is not checked (nor read).

use crate::xml::{Children, Rule};

const fn rule(
    element: &'static str,
    attributes: &'static [&'static str],
    children: &'static [&'static str],
) -> Rule {
    Rule {
        element,
        parent: None,
        attributes,
        children: Children::Only(children),
    }
}

const fn within(
    element: &'static str,
    parent: &'static str,
    attributes: &'static [&'static str],
) -> Rule {
    Rule {
        element,
        parent: Some(parent),
        attributes,
        children: Children::Only(&[]),
    }
}

const fn free(element: &'static str) -> Rule {
    Rule {
        element,
        parent: None,
        attributes: &[],
        children: Children::Any,
    }
}

/// A file's header attributes (SSP 1.0 §5.3.1, the same for `.ssd` and `.ssv`).
const HEADER: &[&str] = &[
    "version",
    "name",
    "id",
    "description",
    "author",
    "fileversion",
    "copyright",
    "license",
    "generationTool",
    "generationDateAndTime",
];

pub const SSD_ROOTS: &[&str] = &["SystemStructureDescription"];
pub const SSV_ROOTS: &[&str] = &["ParameterSet"];

/// The rules of both file kinds: an `.ssd` may hold an inline ParameterSet.
pub const RULES: &[Rule] = &[
    rule(
        "SystemStructureDescription",
        HEADER,
        &[
            "System",
            "Enumerations",
            "Units",
            "DefaultExperiment",
            "MetaData",
            "Signature",
            "Annotations",
        ],
    ),
    rule(
        "System",
        &["name", "id", "description"],
        &[
            "Connectors",
            "ElementGeometry",
            "ParameterBindings",
            "Elements",
            "Connections",
            "SignalDictionaries",
            "SystemGeometry",
            "GraphicalElements",
            "Annotations",
        ],
    ),
    rule(
        "Elements",
        &[],
        &["Component", "SignalDictionaryReference", "System"],
    ),
    rule(
        "Component",
        &[
            "name",
            "source",
            "type",
            "implementation",
            "id",
            "description",
        ],
        &[
            "Connectors",
            "ElementGeometry",
            "ParameterBindings",
            "Annotations",
        ],
    ),
    free("SignalDictionaryReference"),
    rule("Connectors", &[], &["Connector"]),
    rule(
        "Connector",
        &["name", "kind", "id", "description"],
        &[
            "Real",
            "Integer",
            "Boolean",
            "String",
            "Enumeration",
            "Binary",
            "ConnectorGeometry",
            "Annotations",
        ],
    ),
    within("Real", "Connector", &["unit"]),
    within("Integer", "Connector", &[]),
    within("Boolean", "Connector", &[]),
    within("String", "Connector", &[]),
    within("Enumeration", "Connector", &["name"]),
    within("Binary", "Connector", &["mime-type"]),
    rule("Connections", &[], &["Connection"]),
    rule(
        "Connection",
        &[
            "startElement",
            "startConnector",
            "endElement",
            "endConnector",
            "suppressUnitConversion",
            "id",
            "description",
        ],
        &[
            "LinearTransformation",
            "BooleanMappingTransformation",
            "IntegerMappingTransformation",
            "EnumerationMappingTransformation",
            "ConnectionGeometry",
            "Annotations",
        ],
    ),
    rule("LinearTransformation", &["factor", "offset"], &[]),
    free("BooleanMappingTransformation"),
    free("IntegerMappingTransformation"),
    free("EnumerationMappingTransformation"),
    rule("ParameterBindings", &[], &["ParameterBinding"]),
    rule(
        "ParameterBinding",
        &[
            "source",
            "type",
            "sourceBase",
            "prefix",
            "id",
            "description",
        ],
        &["ParameterValues", "ParameterMapping", "Annotations"],
    ),
    rule("ParameterValues", &[], &["ParameterSet"]),
    free("ParameterMapping"),
    rule(
        "ParameterSet",
        HEADER,
        &[
            "Enumerations",
            "Units",
            "Parameters",
            "Annotations",
            "MetaData",
            "Signature",
        ],
    ),
    rule("Parameters", &[], &["Parameter"]),
    rule(
        "Parameter",
        &["name", "id", "description"],
        &[
            "Real",
            "Integer",
            "Boolean",
            "String",
            "Enumeration",
            "Binary",
            "Annotations",
        ],
    ),
    within("Real", "Parameter", &["value", "unit"]),
    within("Integer", "Parameter", &["value"]),
    within("Boolean", "Parameter", &["value"]),
    within("String", "Parameter", &["value"]),
    within("Enumeration", "Parameter", &["value", "name"]),
    within("Binary", "Parameter", &["mime-type", "value"]),
    rule(
        "DefaultExperiment",
        &["startTime", "stopTime"],
        &["Annotations"],
    ),
    // An Annotation holds anything (ours, FixedStepMaster, is read by serde).
    rule("Annotations", &[], &["Annotation"]),
    Rule {
        element: "Annotation",
        parent: None,
        attributes: &["type"],
        children: Children::Any,
    },
    free("ElementGeometry"),
    free("ConnectorGeometry"),
    free("ConnectionGeometry"),
    free("SystemGeometry"),
    free("GraphicalElements"),
    free("MetaData"),
    free("Signature"),
    free("Units"),
    free("Enumerations"),
    free("SignalDictionaries"),
];

#[cfg(test)]
mod tests {
    use super::*;

    /// Every element a rule allows has a rule where it is allowed.
    #[test]
    fn every_allowed_child_has_a_rule() {
        for r in RULES {
            if let Children::Only(children) = r.children {
                for c in children {
                    assert!(
                        crate::xml::rule_of(RULES, c, Some(r.element)).is_some(),
                        "<{}> allows <{c}>, which has no rule there",
                        r.element
                    );
                }
            }
        }
    }
}
