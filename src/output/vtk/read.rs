//! A snapshot read back: the .vtu files `particles_vtu` writes (appended raw binary) and the
//! ASCII ones of earlier versions, for the tests and animation.gif. Anything else (another
//! grid type, compressed or base64 data, other cells than one vertex per point) is refused
//! with the reason.

use super::Type;
use crate::base::error::{Error, Result};

/// One point-data array, in id order: particle k's values are
/// `values[k * components..(k + 1) * components]`. Integer arrays (id, boundary) are converted
/// to f64, exactly (their values are far below 2^53).
#[derive(Debug, Clone, PartialEq)]
pub struct PointArray {
    pub name: String,
    pub components: usize,
    pub values: Vec<f64>,
}

/// A snapshot read back: the points (x, y, z; z = 0 in 2D) and the point-data arrays in file
/// order.
#[derive(Debug, Clone, PartialEq)]
pub struct Snapshot {
    pub points: Vec<[f64; 3]>,
    pub arrays: Vec<PointArray>,
}

impl Snapshot {
    /// The point-data array named `name`.
    pub fn array(&self, name: &str) -> Option<&PointArray> {
        self.arrays.iter().find(|a| a.name == name)
    }
}

/// The error for a file this reader does not take, with the reason.
fn refused(reason: impl std::fmt::Display) -> Error {
    Error::input(format!(
        "not a particle snapshot (.vtu) as sph writes it: {reason}"
    ))
}

/// An element's start tag in the XML header: its name, attributes, the element it sits in
/// and the text that follows it up to the next tag.
struct Tag<'a> {
    name: &'a str,
    attributes: Vec<(&'a str, &'a str)>,
    parent: &'a str,
    text: &'a str,
}

impl<'a> Tag<'a> {
    /// The value of attribute `key`, if present.
    fn get(&self, key: &str) -> Option<&'a str> {
        self.attributes
            .iter()
            .find(|(k, _)| *k == key)
            .map(|(_, v)| *v)
    }

    /// The value of attribute `key`, parsed as a count.
    fn count(&self, key: &str) -> Result<usize> {
        let value = self
            .get(key)
            .ok_or_else(|| refused(format!("<{}> has no {key}", self.name)))?;
        value
            .parse()
            .map_err(|_| refused(format!("<{}> {key}=\"{value}\"", self.name)))
    }
}

/// The `key="value"` pairs of a start tag's text after its name.
fn attributes(mut s: &str) -> Result<Vec<(&str, &str)>> {
    let mut found = Vec::new();
    loop {
        s = s.trim_start();
        if s.is_empty() {
            return Ok(found);
        }
        let malformed = || refused(format!("malformed attributes `{s}`"));
        let (key, rest) = s.split_once('=').ok_or_else(malformed)?;
        let rest = rest.trim_start().strip_prefix('"').ok_or_else(malformed)?;
        let (value, rest) = rest.split_once('"').ok_or_else(malformed)?;
        found.push((key.trim_end(), value));
        s = rest;
    }
}

/// The start tags of an XML text in order; each end tag must close the innermost open element.
fn tags(text: &str) -> Result<Vec<Tag<'_>>> {
    let mut open: Vec<&str> = Vec::new();
    let mut found = Vec::new();
    let mut rest = text;
    while let Some(lt) = rest.find('<') {
        let after = &rest[lt + 1..];
        let gt = after
            .find('>')
            .ok_or_else(|| refused("a tag is not closed"))?;
        let tag = &after[..gt];
        rest = &after[gt + 1..];
        if tag.starts_with('?') || tag.starts_with('!') {
            continue;
        }
        if let Some(name) = tag.strip_prefix('/') {
            if open.pop() != Some(name.trim()) {
                return Err(refused(format!("</{name}> closes no open element")));
            }
            continue;
        }
        let empty = tag.ends_with('/');
        let tag = tag.trim_end_matches('/');
        let name_end = tag.find(char::is_whitespace).unwrap_or(tag.len());
        let name = &tag[..name_end];
        found.push(Tag {
            name,
            attributes: attributes(&tag[name_end..])?,
            parent: open.last().copied().unwrap_or(""),
            text: &rest[..rest.find('<').unwrap_or(rest.len())],
        });
        if !empty {
            open.push(name);
        }
    }
    Ok(found)
}

/// The XML header and, when the file has an `<AppendedData encoding="raw">` block, its data
/// (the bytes after the `_` that starts it).
fn split(bytes: &[u8]) -> Result<(&str, Option<&[u8]>)> {
    const APPENDED: &[u8] = b"<AppendedData";
    let at = bytes.windows(APPENDED.len()).position(|w| w == APPENDED);
    let head = &bytes[..at.unwrap_or(bytes.len())];
    let header = std::str::from_utf8(head).map_err(|_| refused("the XML header is not UTF-8"))?;
    let Some(at) = at else {
        return Ok((header, None));
    };
    let rest = &bytes[at + APPENDED.len()..];
    let gt = rest
        .iter()
        .position(|&b| b == b'>')
        .ok_or_else(|| refused("<AppendedData> is not closed"))?;
    let tag =
        std::str::from_utf8(&rest[..gt]).map_err(|_| refused("<AppendedData> is not text"))?;
    let encoding = attributes(tag)?
        .into_iter()
        .find(|(k, _)| *k == "encoding")
        .map(|(_, v)| v);
    if encoding != Some("raw") {
        return Err(refused(format!(
            "appended data encoded as {encoding:?}, not raw"
        )));
    }
    let start = rest[gt + 1..]
        .iter()
        .position(|b| !b.is_ascii_whitespace())
        .map(|k| gt + 1 + k)
        .filter(|&k| rest[k] == b'_')
        .ok_or_else(|| refused("the appended data does not start with `_`"))?;
    Ok((header, Some(&rest[start + 1..])))
}

/// How the appended arrays are laid out: their data and the bytes of each array's count.
struct Appended<'a> {
    data: &'a [u8],
    header_bytes: usize,
}

impl Appended<'_> {
    /// The `len` bytes of the array at `offset`, after checking its byte count says `len`.
    fn block(&self, name: &str, offset: usize, len: usize) -> Result<&[u8]> {
        let count_end = offset.saturating_add(self.header_bytes);
        let count = self
            .data
            .get(offset..count_end)
            .ok_or_else(|| refused(format!("array {name:?} at offset {offset}, past the end")))?;
        let count = match *count {
            [a, b, c, d] => u32::from_le_bytes([a, b, c, d]) as u64,
            _ => u64::from_le_bytes(count.try_into().expect("8 bytes")),
        };
        if count != len as u64 {
            return Err(refused(format!(
                "array {name:?} holds {count} bytes, its counts say {len}"
            )));
        }
        self.data
            .get(count_end..count_end.saturating_add(len))
            .ok_or_else(|| refused(format!("array {name:?} is cut short")))
    }
}

/// The values of one `<DataArray>` of `rows` rows, as f64.
fn values(tag: &Tag, appended: Option<&Appended>, rows: usize) -> Result<(usize, Vec<f64>)> {
    let name = tag.get("Name").unwrap_or("points");
    let ty = match tag.get("type") {
        Some("Float64") => Type::Float64,
        Some("Int64") => Type::Int64,
        Some("UInt8") => Type::UInt8,
        other => return Err(refused(format!("array {name:?} of type {other:?}"))),
    };
    let components = match tag.get("NumberOfComponents") {
        Some(_) => tag.count("NumberOfComponents")?,
        None => 1,
    };
    let count = rows
        .checked_mul(components)
        .ok_or_else(|| refused(format!("array {name:?}: too many values")))?;
    let values = match (tag.get("format"), appended) {
        (Some("appended"), Some(appended)) => {
            let len = count
                .checked_mul(ty.size())
                .ok_or_else(|| refused(format!("array {name:?}: too many values")))?;
            let bytes = appended.block(name, tag.count("offset")?, len)?;
            match ty {
                Type::Float64 => bytes
                    .chunks_exact(8)
                    .map(|b| f64::from_le_bytes(b.try_into().expect("8 bytes")))
                    .collect(),
                Type::Int64 => bytes
                    .chunks_exact(8)
                    .map(|b| i64::from_le_bytes(b.try_into().expect("8 bytes")) as f64)
                    .collect(),
                Type::UInt8 => bytes.iter().map(|&b| b as f64).collect(),
            }
        }
        (Some("ascii"), _) => {
            let values = tag
                .text
                .split_ascii_whitespace()
                .map(|v| v.parse::<f64>())
                .collect::<std::result::Result<Vec<f64>, _>>()
                .map_err(|_| refused(format!("array {name:?} holds a value that is no number")))?;
            if values.len() != count {
                return Err(refused(format!(
                    "array {name:?} holds {} values, its counts say {count}",
                    values.len()
                )));
            }
            values
        }
        (Some("appended"), None) => {
            return Err(refused(format!(
                "array {name:?} is appended, but the file has no appended data"
            )));
        }
        (format, _) => {
            return Err(refused(format!(
                "array {name:?} in format {format:?} (appended raw or ascii are read)"
            )));
        }
    };
    Ok((components, values))
}

/// Reads a .vtu snapshot: its points and point-data arrays, after checking it is an
/// unstructured grid of one vertex cell per point whose every array has as many values as its
/// counts say.
pub fn read_vtu(bytes: &[u8]) -> Result<Snapshot> {
    let (header, data) = split(bytes)?;
    let tags = tags(header)?;
    let file = tags
        .iter()
        .find(|t| t.name == "VTKFile")
        .ok_or_else(|| refused("no <VTKFile>"))?;
    if file.get("type") != Some("UnstructuredGrid") {
        return Err(refused(format!(
            "a VTK file of type {:?}",
            file.get("type")
        )));
    }
    if file.get("byte_order") != Some("LittleEndian") {
        return Err(refused("byte order not LittleEndian"));
    }
    if let Some(compressor) = file.get("compressor") {
        return Err(refused(format!("compressed ({compressor})")));
    }
    let header_bytes = match file.get("header_type") {
        None | Some("UInt32") => 4,
        Some("UInt64") => 8,
        Some(other) => return Err(refused(format!("header_type {other}"))),
    };
    let appended = data.map(|data| Appended { data, header_bytes });
    let pieces: Vec<&Tag> = tags.iter().filter(|t| t.name == "Piece").collect();
    let [piece] = pieces[..] else {
        return Err(refused(format!("{} pieces, not one", pieces.len())));
    };
    let n = piece.count("NumberOfPoints")?;
    let cells = piece.count("NumberOfCells")?;
    if cells != n {
        return Err(refused(format!("{cells} cells for {n} points")));
    }
    let mut points = None;
    let mut arrays = Vec::new();
    let (mut connectivity, mut offsets, mut types) = (None, None, None);
    for tag in tags.iter().filter(|t| t.name == "DataArray") {
        let (components, values) = values(tag, appended.as_ref(), n)?;
        let name = tag.get("Name").unwrap_or_default();
        match (tag.parent, name) {
            ("Points", _) if components != 3 => {
                return Err(refused(format!("points of {components} components")));
            }
            ("Points", _) if points.is_none() => points = Some(values),
            ("Cells", "connectivity") => connectivity = Some(values),
            ("Cells", "offsets") => offsets = Some(values),
            ("Cells", "types") => types = Some(values),
            ("PointData", _) => arrays.push(PointArray {
                name: name.to_string(),
                components,
                values,
            }),
            (parent, _) => {
                return Err(refused(format!("array {name:?} in <{parent}>")));
            }
        }
    }
    let is = |array: Option<Vec<f64>>, expected: &dyn Fn(usize) -> f64| {
        array.is_some_and(|a| a.iter().enumerate().all(|(k, &v)| v == expected(k)))
    };
    if !(is(connectivity, &|k| k as f64) && is(offsets, &|k| (k + 1) as f64) && is(types, &|_| 1.0))
    {
        return Err(refused("the cells are not one vertex per point"));
    }
    let points = points.ok_or_else(|| refused("no points of 3 components"))?;
    Ok(Snapshot {
        points: points.chunks_exact(3).map(|p| [p[0], p[1], p[2]]).collect(),
        arrays,
    })
}
