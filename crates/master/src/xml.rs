//! XML read with quick-xml + serde, its errors located: the line and column of the
//! element at fault and its name, which serde's own messages lack ("missing field
//! `@name`" from somewhere in a 400-line model description). A file a user writes by
//! hand (an `.ssd`, an `.ssv`) is also checked against the names its format allows
//! ([`check_names`]), so a misspelled element or attribute is named with a "did you mean"
//! instead of being skipped silently and breaking something later.

use quick_xml::events::{BytesStart, Event};
use quick_xml::Reader;
use serde::de::DeserializeOwned;

use crate::suggest::did_you_mean;

/// Where in a file: 1-based line and column (in characters).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Position {
    pub line: usize,
    pub column: usize,
}

impl Position {
    /// The position of byte `offset` of `text`.
    pub fn of(text: &str, offset: usize) -> Position {
        let before = &text[..floor_char_boundary(text, offset)];
        let line_start = before.rfind('\n').map_or(0, |n| n + 1);
        Position {
            line: before.matches('\n').count() + 1,
            column: before[line_start..].chars().count() + 1,
        }
    }
}

impl std::fmt::Display for Position {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, ":{}:{}", self.line, self.column)
    }
}

fn floor_char_boundary(text: &str, offset: usize) -> usize {
    let mut i = offset.min(text.len());
    while !text.is_char_boundary(i) {
        i -= 1;
    }
    i
}

/// A problem of an XML text: where (when known) and what, the element at fault named
/// in `reason`.
#[derive(Clone, Debug, PartialEq)]
pub struct Problem {
    pub at: Option<Position>,
    pub reason: String,
}

impl Problem {
    /// The error of this problem in `file` (the name the user knows the file by).
    pub fn in_file(self, file: impl Into<std::path::PathBuf>) -> crate::Error {
        crate::Error::Xml {
            file: file.into(),
            at: self.at,
            reason: self.reason,
        }
    }
}

/// The start tag's name at or before byte `offset`, with the position of its `<`: the
/// element whose start, content or end the reader was in. A forward pass with a stack
/// of open elements, so an error raised at an end tag (serde reports a missing field
/// there) names the element that ends, at its start.
fn element_at(text: &str, offset: usize) -> Option<(String, Position)> {
    let mut reader = Reader::from_str(text);
    let mut open: Vec<(String, usize)> = Vec::new();
    let mut last = None;
    loop {
        let event = reader.read_event().ok()?;
        let end = reader.buffer_position() as usize;
        match event {
            Event::Start(e) => {
                open.push((local(&e), text[..end].rfind('<').unwrap_or(0)));
                last = open.last().cloned();
            }
            Event::Empty(e) => last = Some((local(&e), text[..end].rfind('<').unwrap_or(0))),
            Event::End(_) => last = open.pop(),
            Event::Eof => break,
            _ => {}
        }
        if end >= offset {
            break;
        }
    }
    last.map(|(name, start)| (name, Position::of(text, start)))
}

/// The start tag, before `offset`, holding the attribute value that `reason` quotes
/// (serde's "unknown variant `ouput`"): the element at fault, even when the reader had
/// already read on into its children.
fn tag_with_value(text: &str, offset: usize, reason: &str) -> Option<(String, Position)> {
    let value = reason.split('`').nth(1)?;
    let before = &text[..floor_char_boundary(text, offset)];
    let found = [format!("=\"{value}\""), format!("='{value}'")]
        .iter()
        .filter_map(|quoted| before.rfind(quoted.as_str()))
        .max()?;
    let start = before[..found].rfind('<')?;
    let name: String = before[start + 1..]
        .chars()
        .take_while(|c| !c.is_whitespace() && *c != '/' && *c != '>')
        .collect();
    let local = name.rsplit(':').next().unwrap_or(&name).to_owned();
    Some((local, Position::of(text, start)))
}

fn local(e: &BytesStart) -> String {
    e.local_name().into_inner().to_owned()
}

/// serde's words for a missing field, in the XML's: `@name` is an attribute.
fn reword(reason: String) -> String {
    match reason
        .strip_prefix("missing field `")
        .and_then(|r| r.strip_suffix('`'))
    {
        Some(field) => match field.strip_prefix('@') {
            Some(attribute) => format!("missing attribute {attribute:?}"),
            None => format!("missing element <{field}>"),
        },
        None => reason,
    }
}

/// Deserializes `text`; an error names the element the reader was in and its position.
pub fn from_str<T: DeserializeOwned>(text: &str) -> Result<T, Problem> {
    let mut de = quick_xml::de::Deserializer::from_str(text);
    T::deserialize(&mut de).map_err(|e| {
        let reader = de.get_ref().get_ref();
        let (offset, syntax) = match &e {
            quick_xml::DeError::InvalidXml(_) => (reader.error_position() as usize, true),
            _ => (reader.buffer_position() as usize, false),
        };
        let reason = reword(e.to_string());
        match tag_with_value(text, offset, &reason).or_else(|| element_at(text, offset)) {
            // A syntax error is where the reader stopped, not at an element.
            _ if syntax => Problem {
                at: Some(Position::of(text, offset)),
                reason,
            },
            Some((element, at)) => Problem {
                at: Some(at),
                reason: format!("<{element}>: {reason}"),
            },
            None => Problem { at: None, reason },
        }
    })
}

/// What an element of a format may hold.
#[derive(Clone, Copy, Debug)]
pub enum Children {
    /// These elements, each checked by its own [`Rule`].
    Only(&'static [&'static str]),
    /// Anything, unchecked (annotations, geometry, vendor data).
    Any,
}

/// The names one element of a format allows. `parent` tells apart elements of one name
/// in different places (`Real` of a Connector has a `unit`, of a Parameter a `value`).
#[derive(Clone, Copy, Debug)]
pub struct Rule {
    pub element: &'static str,
    pub parent: Option<&'static str>,
    pub attributes: &'static [&'static str],
    pub children: Children,
}

pub(crate) fn rule_of<'r>(
    rules: &'r [Rule],
    element: &str,
    parent: Option<&str>,
) -> Option<&'r Rule> {
    rules
        .iter()
        .find(|r| r.element == element && r.parent.is_some_and(|p| Some(p) == parent))
        .or_else(|| {
            rules
                .iter()
                .find(|r| r.element == element && r.parent.is_none())
        })
}

/// Checks every element and attribute name of `text` against `rules`, the root being
/// one of `roots`: the first unknown name is the problem, with its position and the
/// closest known name. Prefixed attributes (`xmlns:ssd`, `xsi:schemaLocation`) are
/// namespace business and pass.
pub fn check_names(text: &str, roots: &[&'static str], rules: &[Rule]) -> Result<(), Problem> {
    let mut reader = Reader::from_str(text);
    // The open elements' names; `None` inside free content.
    let mut open: Vec<Option<&'static str>> = Vec::new();
    loop {
        let event = reader.read_event().map_err(|e| Problem {
            at: Some(Position::of(text, reader.error_position() as usize)),
            reason: e.to_string(),
        })?;
        let end = reader.buffer_position() as usize;
        let (e, empty) = match &event {
            Event::Start(e) => (e, false),
            Event::Empty(e) => (e, true),
            Event::End(_) => {
                open.pop();
                continue;
            }
            Event::Eof => return Ok(()),
            _ => continue,
        };
        let at = Some(Position::of(text, text[..end].rfind('<').unwrap_or(0)));
        let name = local(e);
        let allowed: &[&'static str] = match open.last() {
            None => roots,
            Some(None) => &[],
            Some(Some(parent)) => match rule_of(rules, parent, parent_of(&open)) {
                Some(Rule {
                    children: Children::Only(names),
                    ..
                }) => names,
                _ => &[],
            },
        };
        let free = matches!(open.last(), Some(None))
            || open.last().is_some_and(|p| {
                p.and_then(|p| rule_of(rules, p, parent_of(&open)))
                    .is_some_and(|r| matches!(r.children, Children::Any))
            });
        let known = if free {
            None
        } else {
            let Some(&known) = allowed.iter().find(|a| **a == name) else {
                let place = match open.last() {
                    Some(Some(parent)) => format!("<{parent}> has no element <{name}>"),
                    _ => format!(
                        "the root element is <{name}>, expected <{}>",
                        roots.join("> or <")
                    ),
                };
                return Err(Problem {
                    at,
                    reason: format!("{place}{}", did_you_mean(&name, allowed.iter().copied())),
                });
            };
            check_attributes(e, rule_of(rules, known, open.last().copied().flatten()))
                .map_err(|reason| Problem { at, reason })?;
            Some(known)
        };
        if !empty {
            open.push(known);
        }
    }
}

/// The parent of the innermost open element.
fn parent_of<'a>(open: &[Option<&'a str>]) -> Option<&'a str> {
    open.len().checked_sub(2).and_then(|k| open[k])
}

fn check_attributes(e: &BytesStart, rule: Option<&Rule>) -> Result<(), String> {
    let allowed = rule.map_or(&[][..], |r| r.attributes);
    for attribute in e.attributes() {
        let attribute = attribute.map_err(|err| err.to_string())?;
        if attribute.key.prefix().is_some() || attribute.key.as_namespace_binding().is_some() {
            continue;
        }
        let key = attribute.key.local_name().into_inner().to_owned();
        if !allowed.contains(&key.as_str()) {
            return Err(format!(
                "<{}> has no attribute {key:?}{}",
                local(e),
                did_you_mean(&key, allowed.iter().copied())
            ));
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[derive(Debug, serde::Deserialize)]
    struct Root {
        #[serde(rename = "Item", default)]
        _items: Vec<Item>,
    }
    #[derive(Debug, serde::Deserialize)]
    struct Item {
        #[serde(rename = "@name")]
        _name: String,
        #[serde(rename = "@size")]
        _size: Option<f64>,
    }

    const RULES: &[Rule] = &[
        Rule {
            element: "Root",
            parent: None,
            attributes: &[],
            children: Children::Only(&["Item", "Notes"]),
        },
        Rule {
            element: "Item",
            parent: None,
            attributes: &["name", "size"],
            children: Children::Only(&[]),
        },
        Rule {
            element: "Notes",
            parent: None,
            attributes: &[],
            children: Children::Any,
        },
    ];

    #[test]
    fn positions_count_lines_and_characters() {
        let text = "ab\ncdé\nf";
        assert_eq!(Position::of(text, 0), Position { line: 1, column: 1 });
        assert_eq!(Position::of(text, 3), Position { line: 2, column: 1 });
        assert_eq!(Position::of(text, 7), Position { line: 2, column: 4 });
        assert_eq!(Position::of(text, 6), Position { line: 2, column: 3 });
        assert_eq!(Position::of(text, 100), Position { line: 3, column: 2 });
    }

    #[test]
    fn a_serde_error_names_the_element_and_where_it_starts() {
        let text = "<Root>\n  <Item name=\"a\"/>\n  <Item size=\"2\"/>\n</Root>";
        let e = from_str::<Root>(text).unwrap_err();
        assert_eq!(e.at, Some(Position { line: 3, column: 3 }), "{e:?}");
        assert_eq!(e.reason, "<Item>: missing attribute \"name\"");
        let text = "<Root>\n  <Item name=\"a\" size=\"big\"/>\n</Root>";
        let e = from_str::<Root>(text).unwrap_err();
        assert_eq!(e.at, Some(Position { line: 2, column: 3 }), "{e:?}");
        assert!(e.reason.starts_with("<Item>: "), "{e:?}");
        let e = from_str::<Root>("<Root>\n<Item name=\"a\">\n</Root>").unwrap_err();
        assert_eq!(e.at.map(|p| p.line), Some(3), "{e:?}");
    }

    #[test]
    fn unknown_names_are_refused_with_the_closest_known_one() {
        let ok = "<Root xmlns:x=\"u\" x:schema=\"s\"><Item name=\"a\"/><Notes><Free any=\"1\"/></Notes></Root>";
        assert_eq!(check_names(ok, &["Root"], RULES), Ok(()));
        let e = check_names("<Root>\n <Iten name=\"a\"/></Root>", &["Root"], RULES).unwrap_err();
        assert_eq!(e.at, Some(Position { line: 2, column: 2 }));
        assert_eq!(
            e.reason,
            "<Root> has no element <Iten> (did you mean \"Item\"?)"
        );
        let e = check_names("<Root><Item nmae=\"a\"/></Root>", &["Root"], RULES).unwrap_err();
        assert_eq!(e.at, Some(Position { line: 1, column: 7 }));
        assert_eq!(
            e.reason,
            "<Item> has no attribute \"nmae\" (did you mean \"name\"?)"
        );
        let e = check_names("<Rot/>", &["Root"], RULES).unwrap_err();
        assert_eq!(
            e.reason,
            "the root element is <Rot>, expected <Root> (did you mean \"Root\"?)"
        );
        let e = check_names("<Root><Item name=\"a\"></Root>", &["Root"], RULES).unwrap_err();
        assert!(e.at.is_some(), "{e:?}");
    }
}
