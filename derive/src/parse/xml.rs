//! A small element tree over quick-xml that keeps every element's byte offset, so that URDF
//! errors can name a line and column. Namespaces are not resolved: `xacro:` leftovers parse.

use std::path::Path;

use quick_xml::events::{BytesStart, Event};
use quick_xml::Reader;

use crate::error::{Error, Location, Result};

/// One XML element: its (prefixed) name, attributes, child elements and where it starts.
#[derive(Debug, Clone)]
pub struct Element {
    pub name: String,
    pub attrs: Vec<(String, String)>,
    pub children: Vec<Element>,
    pub offset: usize,
}

impl Element {
    pub fn attr(&self, name: &str) -> Option<&str> {
        self.attrs
            .iter()
            .find(|(k, _)| k == name)
            .map(|(_, v)| v.as_str())
    }

    /// The first child element named `name`.
    pub fn child(&self, name: &str) -> Option<&Element> {
        self.children.iter().find(|c| c.name == name)
    }
}

fn element(path: &Path, source: &str, e: &BytesStart, offset: usize) -> Result<Element> {
    let name = String::from_utf8_lossy(e.name().as_ref()).into_owned();
    let mut attrs = Vec::new();
    for a in e.attributes() {
        let a = a.map_err(|err| {
            Error::syntax(
                path,
                Some(Location::from_offset(source, offset)),
                format!("malformed attribute in <{name}>: {err}"),
            )
        })?;
        let key = String::from_utf8_lossy(a.key.as_ref()).into_owned();
        let value = a.unescape_value().map_err(|err| {
            Error::syntax(
                path,
                Some(Location::from_offset(source, offset)),
                format!("attribute `{key}` of <{name}>: {err}"),
            )
        })?;
        attrs.push((key, value.into_owned()));
    }
    Ok(Element {
        name,
        attrs,
        children: Vec::new(),
        offset,
    })
}

/// Parses `source` into its root element; malformed XML is an error with its position.
pub fn parse(path: &Path, source: &str) -> Result<Element> {
    let mut reader = Reader::from_str(source);
    let mut stack: Vec<Element> = Vec::new();
    let mut root: Option<Element> = None;
    let syntax = |offset: u64, message: String| {
        Error::syntax(
            path,
            Some(Location::from_offset(source, offset as usize)),
            format!("not a well-formed URDF (XML) file: {message}"),
        )
    };
    loop {
        let offset = reader.buffer_position() as usize;
        let event = reader
            .read_event()
            .map_err(|e| syntax(reader.error_position(), e.to_string()))?;
        // The event's own start: skip the whitespace that precedes the tag.
        let start = offset + source[offset..].find('<').unwrap_or(0);
        let finished = match event {
            Event::Start(e) => {
                stack.push(element(path, source, &e, start)?);
                None
            }
            Event::Empty(e) => Some(element(path, source, &e, start)?),
            Event::End(_) => stack.pop(),
            Event::Eof => break,
            _ => None,
        };
        if let Some(done) = finished {
            match stack.last_mut() {
                Some(parent) => parent.children.push(done),
                None if root.is_none() => root = Some(done),
                None => return Err(syntax(start as u64, "more than one root element".into())),
            }
        }
    }
    if let Some(open) = stack.last() {
        return Err(syntax(
            open.offset as u64,
            format!("<{}> is never closed", open.name),
        ));
    }
    root.ok_or_else(|| Error::syntax(path, None, "no XML element in the file"))
}
