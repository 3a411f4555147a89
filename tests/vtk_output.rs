//! The VTK files a run writes, read back: every .vtu is a consistent unstructured grid in
//! appended raw binary (each array's byte count as its point or cell count says, the arrays
//! back to back at their offsets), the last one holds the state final.csv holds to the bit, and
//! the .pvd lists exactly the snapshots on disk.

use crate::common;

use std::collections::BTreeSet;
use std::path::Path;

use common::{fluid_case, run_in_dir};
use sph::output::vtk::read_vtu;

/// The value of attribute `key` in a tag's text.
fn attribute(tag: &str, key: &str) -> Option<String> {
    let pattern = format!(" {key}=\"");
    let start = tag.find(&pattern)? + pattern.len();
    let end = start + tag[start..].find('"')?;
    Some(tag[start..end].to_string())
}

/// The elements of an XML text, opened and closed in nesting order (checked), as
/// (name, tag text, content up to the next tag, parent element).
fn elements(text: &str) -> Vec<(String, String, String, String)> {
    assert!(
        text.starts_with("<?xml version=\"1.0\"?>"),
        "XML declaration"
    );
    let mut open: Vec<String> = Vec::new();
    let mut found = Vec::new();
    let mut pos = 0;
    while let Some(lt) = text[pos..].find('<') {
        let start = pos + lt;
        let end = start + text[start..].find('>').expect("a tag is closed");
        let tag = &text[start + 1..end];
        pos = end + 1;
        if tag.starts_with('?') {
            continue;
        }
        if let Some(name) = tag.strip_prefix('/') {
            assert_eq!(
                open.pop().as_deref(),
                Some(name),
                "closing tag out of order"
            );
            continue;
        }
        let name = tag.split_whitespace().next().unwrap().trim_end_matches('/');
        let content_end = text[pos..].find('<').map_or(text.len(), |k| pos + k);
        let parent = open.last().cloned().unwrap_or_default();
        found.push((
            name.to_string(),
            tag.to_string(),
            text[pos..content_end].to_string(),
            parent,
        ));
        if !tag.ends_with('/') {
            open.push(name.to_string());
        }
    }
    assert!(open.is_empty(), "unclosed elements {open:?}");
    found
}

/// (timestep, file) of every DataSet of a .pvd.
fn parse_pvd(text: &str) -> Vec<(f64, String)> {
    elements(text)
        .into_iter()
        .filter(|e| e.0 == "DataSet")
        .map(|(_, tag, _, parent)| {
            assert_eq!(parent, "Collection");
            let time = attribute(&tag, "timestep").unwrap().parse().unwrap();
            (time, attribute(&tag, "file").unwrap())
        })
        .collect()
}

/// What follows the last array of a .vtu.
const TRAILER: &[u8] = b"\n</AppendedData>\n</VTKFile>\n";

/// Checks the layout of a .vtu's bytes without the library's reader: an XML header whose
/// `<DataArray>`s (the points, the cells of one vertex per point, the point data in the
/// registry's order) all point into the appended block, back to back from offset 0, each
/// after a UInt64 byte count of its rows x components x type size, then the closing tags.
/// Returns the number of points.
fn assert_layout(bytes: &[u8], file: &str) -> usize {
    const OPEN: &[u8] = b"<AppendedData encoding=\"raw\">\n_";
    let at = bytes
        .windows(OPEN.len())
        .position(|w| w == OPEN)
        .unwrap_or_else(|| panic!("{file}: appended raw data"));
    let header = std::str::from_utf8(&bytes[..at]).expect("the header is text");
    let data = &bytes[at + OPEN.len()..];
    // The header and the closing tags, without the data, nest as XML.
    let closing = std::str::from_utf8(TRAILER).unwrap();
    let tags = elements(&format!("{header}<AppendedData encoding=\"raw\">{closing}"));
    let file_tag = &tags[0];
    assert_eq!(file_tag.0, "VTKFile", "{file}");
    for (key, value) in [
        ("type", "UnstructuredGrid"),
        ("byte_order", "LittleEndian"),
        ("header_type", "UInt64"),
    ] {
        assert_eq!(
            attribute(&file_tag.1, key).as_deref(),
            Some(value),
            "{file}: {key}"
        );
    }
    let pieces: Vec<_> = tags.iter().filter(|e| e.0 == "Piece").collect();
    assert_eq!(pieces.len(), 1, "{file}: one Piece");
    let count = |key| -> usize { attribute(&pieces[0].1, key).unwrap().parse().unwrap() };
    let n = count("NumberOfPoints");
    assert_eq!(
        count("NumberOfCells"),
        n,
        "{file}: one vertex cell per point"
    );

    let arrays: Vec<_> = tags.iter().filter(|e| e.0 == "DataArray").collect();
    let names: Vec<String> = arrays
        .iter()
        .map(|a| attribute(&a.1, "Name").unwrap_or_default())
        .collect();
    assert_eq!(
        names,
        [
            "",
            "connectivity",
            "offsets",
            "types",
            "id",
            "boundary",
            "velocity",
            "rho",
            "p",
            "T"
        ],
        "{file}: arrays"
    );
    let mut offset = 0;
    let mut blocks = Vec::new();
    for (a, name) in arrays.iter().zip(&names) {
        let (_, tag, content, parent) = a;
        assert!(content.trim().is_empty(), "{file}: {name:?} holds no text");
        assert_eq!(
            attribute(tag, "format").as_deref(),
            Some("appended"),
            "{file}: {name:?}"
        );
        assert_eq!(
            attribute(tag, "offset"),
            Some(offset.to_string()),
            "{file}: {name:?} offset"
        );
        let components: usize =
            attribute(tag, "NumberOfComponents").map_or(1, |c| c.parse().unwrap());
        assert_eq!(
            components,
            if ["", "velocity"].contains(&name.as_str()) {
                3
            } else {
                1
            },
            "{file}: {name:?}"
        );
        let size = match attribute(tag, "type").unwrap().as_str() {
            "Float64" | "Int64" => 8,
            "UInt8" => 1,
            other => panic!("{file}: {name:?} of type {other}"),
        };
        let expected_parent = match name.as_str() {
            "" => "Points",
            "connectivity" | "offsets" | "types" => "Cells",
            _ => "PointData",
        };
        assert_eq!(parent, expected_parent, "{file}: {name:?}");
        let bytes = u64::from_le_bytes(data[offset..offset + 8].try_into().unwrap()) as usize;
        assert_eq!(bytes, n * components * size, "{file}: {name:?} byte count");
        blocks.push(&data[offset + 8..offset + 8 + bytes]);
        offset += 8 + bytes;
    }
    assert_eq!(
        &data[offset..],
        TRAILER,
        "{file}: the data ends where the last array does"
    );
    let int64 = |block: &[u8]| -> Vec<i64> {
        block
            .chunks_exact(8)
            .map(|b| i64::from_le_bytes(b.try_into().unwrap()))
            .collect()
    };
    let n64 = n as i64;
    assert!(
        int64(blocks[1]).into_iter().eq(0..n64),
        "{file}: connectivity"
    );
    assert!(int64(blocks[2]).into_iter().eq(1..=n64), "{file}: offsets");
    assert!(blocks[3].iter().all(|&t| t == 1), "{file}: VTK_VERTEX");
    assert!(int64(blocks[4]).into_iter().eq(0..n64), "{file}: id order");
    n
}

#[test]
fn vtk_snapshots_are_consistent_grids_listed_by_the_pvd_and_end_at_final_csv() {
    let dir = tempfile::tempdir().unwrap();
    // Snapshots at t = 0, 0.01, 0.02 and 0.03 (the end).
    let case = fluid_case(&[]);
    run_in_dir(&case, dir.path()).unwrap();
    let pvd = std::fs::read_to_string(dir.path().join("poiseuille.pvd")).unwrap();
    let listed = parse_pvd(&pvd);
    assert_eq!(listed.len(), 4, "{pvd}");
    assert!(listed.windows(2).all(|w| w[0].0 < w[1].0), "times increase");
    assert_eq!(listed.last().unwrap().0, case.time.end);
    let on_disk: BTreeSet<String> = std::fs::read_dir(dir.path())
        .unwrap()
        .map(|e| e.unwrap().file_name().into_string().unwrap())
        .filter(|f| f.ends_with(".vtu"))
        .collect();
    let files: BTreeSet<String> = listed.iter().map(|(_, f)| f.clone()).collect();
    assert_eq!(
        files, on_disk,
        "the .pvd lists the .vtu files written, once each"
    );

    let csv = std::fs::read_to_string(dir.path().join("final.csv")).unwrap();
    // id,kind,x,y,vx,vy,rho,p,T,body
    let rows: Vec<Vec<&str>> = csv
        .lines()
        .skip(1)
        .map(|l| l.split(',').collect())
        .collect();
    let mut last = None;
    for (_, file) in &listed {
        let bytes = std::fs::read(Path::new(dir.path()).join(file)).unwrap();
        let n = assert_layout(&bytes, file);
        assert_eq!(n, rows.len(), "{file}: every particle of final.csv");
        let snapshot = read_vtu(&bytes).unwrap_or_else(|e| panic!("{file}: {e}"));
        assert_eq!(snapshot.points.len(), n, "{file}");
        last = Some(snapshot);
    }
    // The last snapshot is the final state to the bit (final.csv prints f64 in round-trip
    // form).
    let vtu = last.unwrap();
    let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
    let number = |s: &str| s.parse::<f64>().unwrap();
    let velocity = &vtu.array("velocity").unwrap().values;
    let mut moved = false;
    for (k, row) in rows.iter().enumerate() {
        assert_eq!(row[0].parse::<usize>().unwrap(), k, "final.csv in id order");
        assert_eq!(
            bits(&vtu.points[k]),
            bits(&[number(row[2]), number(row[3]), 0.0]),
            "id {k} position"
        );
        let v = &velocity[3 * k..3 * k + 3];
        assert_eq!(
            bits(v),
            bits(&[number(row[4]), number(row[5]), 0.0]),
            "id {k} velocity"
        );
        moved |= v[0] != 0.0;
        let boundary = vtu.array("boundary").unwrap().values[k] == 1.0;
        assert_eq!(boundary, row[1] == "boundary", "id {k} kind");
        for (name, column) in [("rho", 6), ("p", 7), ("T", 8)] {
            assert_eq!(
                vtu.array(name).unwrap().values[k].to_bits(),
                number(row[column]).to_bits(),
                "id {k} {name}"
            );
        }
    }
    assert!(
        moved,
        "the flow has started: the comparison is not of zeros"
    );
}
