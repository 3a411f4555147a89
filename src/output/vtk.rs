//! VTK XML unstructured-grid snapshots (.vtu), one vertex cell per particle, and the ParaView
//! collection (.pvd) that makes them a time series. A snapshot's arrays are raw little-endian
//! binary in one appended block (`format="appended"`, `encoding="raw"`, a UInt64 byte count
//! before each array), which ParaView and VTK read as fast as memory allows; `read_vtu` reads
//! it back (the tests, animation.gif).

mod read;

use std::fmt::Write;

pub use read::{PointArray, Snapshot, read_vtu};

use crate::store::fields::Column;
use crate::store::particles::{Kind, Particles};

/// The element types of the arrays a snapshot holds.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Type {
    Float64,
    Int64,
    UInt8,
}

impl Type {
    /// Its VTK name.
    fn name(self) -> &'static str {
        match self {
            Type::Float64 => "Float64",
            Type::Int64 => "Int64",
            Type::UInt8 => "UInt8",
        }
    }

    /// Bytes per value.
    fn size(self) -> usize {
        match self {
            Type::Float64 | Type::Int64 => 8,
            Type::UInt8 => 1,
        }
    }
}

/// Where an array of a snapshot comes from, in file order.
enum Source<'a> {
    Points,
    Connectivity,
    Offsets,
    Types,
    Id,
    Boundary,
    Field(Column<'a>),
}

impl Source<'_> {
    /// The element it sits in, its name (none for the points), type and components.
    fn describe(&self) -> (&'static str, Option<&'static str>, Type, usize) {
        match self {
            Source::Points => ("Points", None, Type::Float64, 3),
            Source::Connectivity => ("Cells", Some("connectivity"), Type::Int64, 1),
            Source::Offsets => ("Cells", Some("offsets"), Type::Int64, 1),
            Source::Types => ("Cells", Some("types"), Type::UInt8, 1),
            Source::Id => ("PointData", Some("id"), Type::Int64, 1),
            Source::Boundary => ("PointData", Some("boundary"), Type::UInt8, 1),
            Source::Field(c) => {
                let components = if c.components == 1 { 1 } else { 3 };
                ("PointData", Some(c.info.name), Type::Float64, components)
            }
        }
    }
}

/// The .vtu file of a particle state, in id order: the positions as points, one vertex cell
/// per particle, and point data id, boundary (1 for a boundary particle, 0 otherwise) and every
/// `output` field of the registry but the positions (velocity, rho, p, T and the optional ones
/// the case carries); vectors with 3 components, z = 0 in 2D.
pub fn particles_vtu<const D: usize>(p: &Particles<D>) -> Vec<u8> {
    let n = p.len();
    let order = p.index_of_id();
    let mut sources = vec![
        Source::Points,
        Source::Connectivity,
        Source::Offsets,
        Source::Types,
        Source::Id,
        Source::Boundary,
    ];
    sources.extend(p.output_columns().into_iter().skip(1).map(Source::Field));

    let mut header = String::from(
        "<?xml version=\"1.0\"?>\n<VTKFile type=\"UnstructuredGrid\" version=\"1.0\" byte_order=\"LittleEndian\" header_type=\"UInt64\">\n<UnstructuredGrid>\n",
    );
    let _ = writeln!(
        header,
        "<Piece NumberOfPoints=\"{n}\" NumberOfCells=\"{n}\">"
    );
    let mut section = "";
    let mut offset = 0;
    for source in &sources {
        let (parent, name, ty, components) = source.describe();
        if parent != section {
            if !section.is_empty() {
                let _ = writeln!(header, "</{section}>");
            }
            header.push_str(match parent {
                "PointData" => "<PointData Scalars=\"T\" Vectors=\"velocity\">\n",
                "Points" => "<Points>\n",
                _ => "<Cells>\n",
            });
            section = parent;
        }
        let _ = write!(header, "<DataArray type=\"{}\"", ty.name());
        if let Some(name) = name {
            let _ = write!(header, " Name=\"{name}\"");
        }
        if components > 1 {
            let _ = write!(header, " NumberOfComponents=\"{components}\"");
        }
        let _ = writeln!(header, " format=\"appended\" offset=\"{offset}\"/>");
        offset += 8 + n * components * ty.size();
    }
    let _ = writeln!(header, "</{section}>");
    header.push_str("</Piece>\n</UnstructuredGrid>\n<AppendedData encoding=\"raw\">\n_");
    let trailer = "\n</AppendedData>\n</VTKFile>\n";

    let mut out = Vec::with_capacity(header.len() + offset + trailer.len());
    out.extend_from_slice(header.as_bytes());
    for source in &sources {
        let (_, _, ty, components) = source.describe();
        let bytes = (n * components * ty.size()) as u64;
        out.extend_from_slice(&bytes.to_le_bytes());
        match source {
            Source::Points => {
                for &i in &order {
                    put_vector::<D>(&mut out, &p.x[i]);
                }
            }
            Source::Connectivity | Source::Id => {
                (0..n as i64).for_each(|k| out.extend_from_slice(&k.to_le_bytes()));
            }
            Source::Offsets => {
                (1..=n as i64).for_each(|k| out.extend_from_slice(&k.to_le_bytes()));
            }
            // VTK_VERTEX = 1
            Source::Types => out.resize(out.len() + n, 1),
            Source::Boundary => {
                out.extend(order.iter().map(|&i| (p.kind[i] == Kind::Boundary) as u8));
            }
            Source::Field(column) if components == 1 => {
                for &i in &order {
                    out.extend_from_slice(&column.of(i)[0].to_le_bytes());
                }
            }
            Source::Field(column) => {
                for &i in &order {
                    put_vector::<D>(&mut out, column.of(i));
                }
            }
        }
    }
    out.extend_from_slice(trailer.as_bytes());
    out
}

/// Appends a D-component vector as 3 little-endian f64, z = 0 in 2D.
fn put_vector<const D: usize>(out: &mut Vec<u8>, c: &[f64]) {
    let z = if D == 3 { c[2] } else { 0.0 };
    for v in [c[0], c[1], z] {
        out.extend_from_slice(&v.to_le_bytes());
    }
}

/// The .pvd collection listing (time, file) pairs.
pub fn collection_pvd(entries: &[(f64, String)]) -> String {
    let mut s = String::from(
        "<?xml version=\"1.0\"?>\n<VTKFile type=\"Collection\" version=\"0.1\" byte_order=\"LittleEndian\">\n<Collection>\n",
    );
    for (t, file) in entries {
        let _ = writeln!(
            s,
            "<DataSet timestep=\"{t:?}\" group=\"\" part=\"0\" file=\"{file}\"/>"
        );
    }
    s.push_str("</Collection>\n</VTKFile>\n");
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A value with every digit in use, distinct per particle and component.
    fn value(particle: usize, component: usize) -> f64 {
        ((particle * 7 + component) as f64 * 0.618_033_988_749_895).sin() * 1e-3
    }

    /// Five particles (two boundary), stored in another order than their ids, every output
    /// field and the optional shift set.
    fn particles<const D: usize>() -> Particles<D> {
        let mut p = Particles::<D>::default();
        for k in 0..5 {
            let kind = if k < 3 { Kind::Fluid } else { Kind::Boundary };
            p.push(kind, std::array::from_fn(|c| value(k, c)), 1.0, 1000.0, 0.0);
        }
        p.shift = vec![[0.0; D]; 5];
        p.id = vec![2, 0, 1, 4, 3];
        for i in 0..5 {
            let id = p.id[i];
            p.v[i] = std::array::from_fn(|c| value(id, 10 + c));
            p.shift[i] = std::array::from_fn(|c| value(id, 20 + c));
            p.rho[i] = 1000.0 + value(id, 30);
            p.p[i] = value(id, 31);
            p.temperature[i] = value(id, 32);
        }
        p
    }

    /// Reads back what `particles_vtu` wrote of `p` and checks every value to the bit.
    fn round_trip<const D: usize>(p: &Particles<D>) {
        let snapshot = read_vtu(&particles_vtu(p)).unwrap();
        let order = p.index_of_id();
        let names: Vec<&str> = snapshot.arrays.iter().map(|a| a.name.as_str()).collect();
        assert_eq!(
            names,
            ["id", "boundary", "velocity", "rho", "p", "T", "shift"]
        );
        let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
        let padded = |v: &[f64; D]| {
            let mut out = [0.0; 3];
            out[..D].copy_from_slice(v);
            out
        };
        for (k, &i) in order.iter().enumerate() {
            assert_eq!(bits(&snapshot.points[k]), bits(&padded(&p.x[i])), "id {k}");
            let row = |name: &str| {
                let a = snapshot.array(name).unwrap();
                a.values[k * a.components..(k + 1) * a.components].to_vec()
            };
            assert_eq!(row("id"), [k as f64]);
            assert_eq!(
                row("boundary"),
                [(p.kind[i] == Kind::Boundary) as u8 as f64]
            );
            assert_eq!(bits(&row("velocity")), bits(&padded(&p.v[i])));
            assert_eq!(bits(&row("shift")), bits(&padded(&p.shift[i])));
            assert_eq!(bits(&row("rho")), bits(&[p.rho[i]]));
            assert_eq!(bits(&row("p")), bits(&[p.p[i]]));
            assert_eq!(bits(&row("T")), bits(&[p.temperature[i]]));
        }
    }

    #[test]
    fn a_snapshot_reads_back_to_the_bit_in_id_order() {
        round_trip(&particles::<2>());
        round_trip(&particles::<3>());
    }

    #[test]
    fn a_damaged_or_foreign_file_is_refused_without_a_panic() {
        let bytes = particles_vtu(&particles::<2>());
        let trailer = b"\n</AppendedData>\n</VTKFile>\n".len();
        for cut in 0..bytes.len() - trailer {
            assert!(read_vtu(&bytes[..cut]).is_err(), "cut at {cut}");
        }
        // The XML header, up to the `_` that starts the data.
        let head = bytes.windows(2).position(|w| w == b"\n_").unwrap() + 2;
        let header = std::str::from_utf8(&bytes[..head]).unwrap();
        for (from, to, reason) in [
            ("encoding=\"raw\"", "encoding=\"base64\"", "not raw"),
            (
                "header_type=\"UInt64\"",
                "header_type=\"UInt16\"",
                "header_type",
            ),
            (
                "\"UnstructuredGrid\" version",
                "\"PolyData\" version",
                "PolyData",
            ),
            (
                "type=\"Int64\" Name=\"id\"",
                "type=\"Int32\" Name=\"id\"",
                "Int32",
            ),
            ("NumberOfCells=\"5\"", "NumberOfCells=\"4\"", "4 cells"),
            ("offset=\"0\"", "offset=\"9\"", "bytes"),
        ] {
            assert!(header.contains(from), "{from}");
            let mut damaged = header.replacen(from, to, 1).into_bytes();
            damaged.extend_from_slice(&bytes[head..]);
            let error = read_vtu(&damaged).unwrap_err().to_string();
            assert!(error.contains(reason), "{from}: {error}");
        }
        assert!(read_vtu(b"").is_err());
        assert!(read_vtu(&[0xff; 64]).is_err());
    }

    #[test]
    fn the_ascii_snapshots_of_earlier_versions_are_read() {
        let text = "<?xml version=\"1.0\"?>
<VTKFile type=\"UnstructuredGrid\" version=\"0.1\" byte_order=\"LittleEndian\">
<UnstructuredGrid>
<Piece NumberOfPoints=\"2\" NumberOfCells=\"2\">
<Points>
<DataArray type=\"Float64\" NumberOfComponents=\"3\" format=\"ascii\">
0.1 0.2 0.0
0.30000000000000004 0.4 0.0
</DataArray>
</Points>
<Cells>
<DataArray type=\"Int64\" Name=\"connectivity\" format=\"ascii\">
0 1
</DataArray>
<DataArray type=\"Int64\" Name=\"offsets\" format=\"ascii\">
1 2
</DataArray>
<DataArray type=\"UInt8\" Name=\"types\" format=\"ascii\">
1 1
</DataArray>
</Cells>
<PointData Scalars=\"T\" Vectors=\"velocity\">
<DataArray type=\"UInt8\" Name=\"boundary\" format=\"ascii\">
0 1
</DataArray>
<DataArray type=\"Float64\" Name=\"velocity\" NumberOfComponents=\"3\" format=\"ascii\">
1e-5 0.0 0.0
0.0 0.0 0.0
</DataArray>
</PointData>
</Piece>
</UnstructuredGrid>
</VTKFile>
";
        let snapshot = read_vtu(text.as_bytes()).unwrap();
        assert_eq!(snapshot.points[1], [0.1 + 0.2, 0.4, 0.0]);
        assert_eq!(snapshot.array("boundary").unwrap().values, [0.0, 1.0]);
        assert_eq!(snapshot.array("velocity").unwrap().values[0], 1e-5);
        let short = text.replace("1e-5 0.0 0.0\n", "");
        assert!(
            read_vtu(short.as_bytes())
                .unwrap_err()
                .to_string()
                .contains("holds 3 values")
        );
    }
}
