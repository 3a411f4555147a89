//! The VTK files a run writes, read back: every .vtu is a consistent unstructured grid (each
//! array as long as its point or cell count says), the last one holds the state final.csv
//! holds, and the .pvd lists exactly the snapshots on disk.

mod common;

use std::collections::BTreeSet;
use std::path::Path;

use common::{fluid_case, run_in_dir};

/// One `<DataArray>`: the element it sits in, its name (empty for the points), components
/// and the whitespace-separated values.
struct DataArray {
    parent: String,
    name: String,
    components: usize,
    values: Vec<String>,
}

/// A parsed .vtu: `Piece`'s NumberOfPoints and NumberOfCells, and its arrays in file order.
struct Vtu {
    points: usize,
    cells: usize,
    arrays: Vec<DataArray>,
}

impl Vtu {
    fn array(&self, name: &str) -> &DataArray {
        let found: Vec<_> = self.arrays.iter().filter(|a| a.name == name).collect();
        assert_eq!(found.len(), 1, "one DataArray named {name:?}");
        found[0]
    }
}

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

fn parse_vtu(text: &str) -> Vtu {
    let elements = elements(text);
    let pieces: Vec<_> = elements.iter().filter(|e| e.0 == "Piece").collect();
    assert_eq!(pieces.len(), 1, "one Piece");
    let count = |key| {
        attribute(&pieces[0].1, key)
            .unwrap_or_else(|| panic!("Piece has {key}"))
            .parse()
            .unwrap()
    };
    let arrays = elements
        .iter()
        .filter(|e| e.0 == "DataArray")
        .map(|(_, tag, content, parent)| DataArray {
            parent: parent.clone(),
            name: attribute(tag, "Name").unwrap_or_default(),
            components: attribute(tag, "NumberOfComponents").map_or(1, |c| c.parse().unwrap()),
            values: content.split_whitespace().map(str::to_string).collect(),
        })
        .collect();
    Vtu {
        points: count("NumberOfPoints"),
        cells: count("NumberOfCells"),
        arrays,
    }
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

/// Every array of `vtu` as long as the counts say, with the cell arrays of one vertex cell
/// per point; returns the number of points.
fn assert_consistent(vtu: &Vtu, file: &str) -> usize {
    let n = vtu.points;
    assert_eq!(vtu.cells, n, "{file}: one vertex cell per point");
    let names: Vec<&str> = vtu.arrays.iter().map(|a| a.name.as_str()).collect();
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
    for a in &vtu.arrays {
        let rows = match a.parent.as_str() {
            "Points" | "PointData" => vtu.points,
            "Cells" => vtu.cells,
            other => panic!("{file}: DataArray {:?} inside {other}", a.name),
        };
        assert_eq!(
            a.values.len(),
            a.components * rows,
            "{file}: DataArray {:?} ({} components, in {}) for {rows} rows",
            a.name,
            a.components,
            a.parent
        );
        for v in &a.values {
            assert!(v.parse::<f64>().is_ok(), "{file}: {:?} holds {v:?}", a.name);
        }
    }
    assert_eq!(vtu.arrays[0].components, 3, "{file}: points have x y z");
    let integers = |name| -> Vec<usize> {
        vtu.array(name)
            .values
            .iter()
            .map(|v| v.parse().unwrap())
            .collect()
    };
    assert!(integers("connectivity").into_iter().eq(0..n), "{file}");
    assert!(integers("offsets").into_iter().eq(1..=n), "{file}");
    assert!(
        integers("types").iter().all(|&t| t == 1),
        "{file}: VTK_VERTEX"
    );
    assert!(integers("id").into_iter().eq(0..n), "{file}: id order");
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
    for (_, file) in &listed {
        let text = std::fs::read_to_string(Path::new(dir.path()).join(file)).unwrap();
        let n = assert_consistent(&parse_vtu(&text), file);
        assert_eq!(n, rows.len(), "{file}: every particle of final.csv");
    }
    // The last snapshot is the final state, value for value (both print f64 round-trip).
    let (_, last) = listed.last().unwrap();
    let vtu = parse_vtu(&std::fs::read_to_string(dir.path().join(last)).unwrap());
    let number = |s: &str| s.parse::<f64>().unwrap();
    let (points, velocity) = (&vtu.array("").values, &vtu.array("velocity").values);
    let mut moved = false;
    for (k, row) in rows.iter().enumerate() {
        assert_eq!(row[0].parse::<usize>().unwrap(), k, "final.csv in id order");
        let point = [0, 1, 2].map(|c| number(&points[3 * k + c]));
        assert_eq!(
            point,
            [number(row[2]), number(row[3]), 0.0],
            "id {k} position"
        );
        let v = [0, 1, 2].map(|c| number(&velocity[3 * k + c]));
        assert_eq!(v, [number(row[4]), number(row[5]), 0.0], "id {k} velocity");
        moved |= v[0] != 0.0;
        let boundary = vtu.array("boundary").values[k] == "1";
        assert_eq!(boundary, row[1] == "boundary", "id {k} kind");
        for (name, column) in [("rho", 6), ("p", 7), ("T", 8)] {
            assert_eq!(
                number(&vtu.array(name).values[k]),
                number(row[column]),
                "id {k} {name}"
            );
        }
    }
    assert!(
        moved,
        "the flow has started: the comparison is not of zeros"
    );
}
