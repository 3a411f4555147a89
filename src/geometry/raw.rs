//! The `shape` key of a body as written in the case file, and its checks ([`RawShape::build`]).

use super::mesh::TriangleMesh;
use super::polygon::Polygon;
use super::shape::Shape;
use crate::base::error::{Error, Result};
use serde::Deserialize;
use std::path::Path;
use std::sync::Arc;

/// `shape = { type = "...", ... }`. Serde's internally tagged enum lists the valid types when
/// `type` is unknown, and rejects unknown keys inside a variant (tested below).
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(tag = "type", rename_all = "kebab-case", deny_unknown_fields)]
pub enum RawShape {
    Box {
        min: Vec<f64>,
        max: Vec<f64>,
    },
    Circle {
        center: Vec<f64>,
        radius: f64,
    },
    Sphere {
        center: Vec<f64>,
        radius: f64,
    },
    Cylinder {
        center: Vec<f64>,
        radius: f64,
        axis: Vec<f64>,
        length: f64,
    },
    Polygon {
        points: Vec<Vec<f64>>,
    },
    Mesh {
        file: String,
    },
    Union {
        of: Vec<RawShape>,
    },
    Intersection {
        of: Vec<RawShape>,
    },
    Difference {
        of: Vec<RawShape>,
    },
}

impl RawShape {
    /// The `type` name as written in the case file.
    pub fn type_name(&self) -> &'static str {
        match self {
            RawShape::Box { .. } => "box",
            RawShape::Circle { .. } => "circle",
            RawShape::Sphere { .. } => "sphere",
            RawShape::Cylinder { .. } => "cylinder",
            RawShape::Polygon { .. } => "polygon",
            RawShape::Mesh { .. } => "mesh",
            RawShape::Union { .. } => "union",
            RawShape::Intersection { .. } => "intersection",
            RawShape::Difference { .. } => "difference",
        }
    }

    /// Checks the shape for a case of dimension `dim` and builds it; a mesh file is read
    /// relative to `base_dir`. `label` names the owner (e.g. "body `tank`"); every error names
    /// it and the key, e.g. "body `tank`: shape.of[1].radius must be positive, got -1".
    pub fn build(&self, dim: usize, base_dir: &Path, label: &str) -> Result<Shape> {
        self.build_at(
            dim,
            base_dir,
            &|key: &str, msg: &str| Error::input(format!("{label}: {key} {msg}")),
            "shape",
        )
    }

    fn build_at(
        &self,
        dim: usize,
        base_dir: &Path,
        err: &dyn Fn(&str, &str) -> Error,
        key: &str,
    ) -> Result<Shape> {
        let k = |name: &str| format!("{key}.{name}");
        let needs = |want: usize| -> Result<()> {
            if dim == want {
                Ok(())
            } else {
                Err(err(
                    &format!("{key}.type"),
                    &format!(
                        "`{}` is a {want}D shape, but the case is {dim}D",
                        self.type_name()
                    ),
                ))
            }
        };
        let vector = |name: &str, v: &[f64]| -> Result<()> {
            if v.len() != dim {
                return Err(err(
                    &k(name),
                    &format!(
                        "must have {dim} components (the case is {dim}D), got {}",
                        v.len()
                    ),
                ));
            }
            if let Some(c) = v.iter().find(|c| !c.is_finite()) {
                return Err(err(&k(name), &format!("must be finite, got {c}")));
            }
            Ok(())
        };
        let positive = |name: &str, v: f64| -> Result<()> {
            if v > 0.0 && v.is_finite() {
                Ok(())
            } else {
                Err(err(
                    &k(name),
                    &format!("must be positive and finite, got {v}"),
                ))
            }
        };
        match self {
            RawShape::Box { min, max } => {
                vector("min", min)?;
                vector("max", max)?;
                if let Some(i) = (0..dim).find(|&i| min[i] >= max[i]) {
                    return Err(err(
                        &k("min"),
                        &format!(
                            "must be below {key}.max in every component, but component {} is {} >= {}",
                            i + 1,
                            min[i],
                            max[i]
                        ),
                    ));
                }
                Ok(Shape::Box {
                    min: min.clone(),
                    max: max.clone(),
                })
            }
            RawShape::Circle { center, radius } | RawShape::Sphere { center, radius } => {
                needs(if matches!(self, RawShape::Circle { .. }) {
                    2
                } else {
                    3
                })?;
                vector("center", center)?;
                positive("radius", *radius)?;
                Ok(Shape::Ball {
                    center: center.clone(),
                    radius: *radius,
                })
            }
            RawShape::Cylinder {
                center,
                radius,
                axis,
                length,
            } => {
                needs(3)?;
                vector("center", center)?;
                vector("axis", axis)?;
                positive("radius", *radius)?;
                positive("length", *length)?;
                let len = axis.iter().map(|a| a * a).sum::<f64>().sqrt();
                if !(len > 0.0 && len.is_finite()) {
                    return Err(err(&k("axis"), "must be a non-zero vector"));
                }
                Ok(Shape::Cylinder {
                    center: [center[0], center[1], center[2]],
                    axis: [axis[0] / len, axis[1] / len, axis[2] / len],
                    radius: *radius,
                    length: *length,
                })
            }
            RawShape::Polygon { points } => {
                needs(2)?;
                let mut pts = Vec::with_capacity(points.len());
                for (i, p) in points.iter().enumerate() {
                    vector(&format!("points[{i}]"), p)?;
                    pts.push([p[0], p[1]]);
                }
                let polygon = Polygon::new(&pts).map_err(|e| err(&k("points"), &e))?;
                Ok(Shape::Polygon(polygon))
            }
            RawShape::Mesh { file } => {
                needs(3)?;
                let mesh = if base_dir == Path::new(crate::base::bundled::ASSET_DIR) {
                    match crate::base::bundled::asset(file) {
                        Some(bytes) => TriangleMesh::from_stl(bytes.to_vec(), file),
                        None => Err(format!("{file} is not a file of the bundled cases")),
                    }
                } else {
                    TriangleMesh::load(&base_dir.join(file))
                }
                .map_err(|e| err(&k("file"), &format!("`{file}`: {e}")))?;
                Ok(Shape::Mesh(Arc::new(mesh)))
            }
            RawShape::Union { of }
            | RawShape::Intersection { of }
            | RawShape::Difference { of } => {
                let least = if matches!(self, RawShape::Difference { .. }) {
                    2
                } else {
                    1
                };
                if of.len() < least {
                    return Err(err(
                        &k("of"),
                        &format!(
                            "needs at least {least} shape(s) for a {}, got {}",
                            self.type_name(),
                            of.len()
                        ),
                    ));
                }
                let parts = of
                    .iter()
                    .enumerate()
                    .map(|(i, s)| s.build_at(dim, base_dir, err, &format!("{key}.of[{i}]")))
                    .collect::<Result<Vec<_>>>()?;
                Ok(match self {
                    RawShape::Union { .. } => Shape::Union(parts),
                    RawShape::Intersection { .. } => Shape::Intersection(parts),
                    _ => Shape::Difference(parts),
                })
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::generate::{cuboid, write_binary_stl};

    #[derive(Debug, Deserialize)]
    struct Body {
        #[allow(dead_code)]
        shape: RawShape,
    }

    fn parse(text: &str) -> std::result::Result<RawShape, String> {
        toml::from_str::<Body>(text)
            .map(|b| b.shape)
            .map_err(|e| e.to_string())
    }

    fn build(text: &str, dim: usize) -> std::result::Result<Shape, String> {
        build_in(text, dim, Path::new("."))
    }

    fn build_in(text: &str, dim: usize, dir: &Path) -> std::result::Result<Shape, String> {
        parse(text)
            .unwrap()
            .build(dim, dir, "body `tank`")
            .map_err(|e| e.to_string())
    }

    #[test]
    fn shapes_parse_and_build() {
        let s = build(
            r#"shape = { type = "circle", center = [0, 1], radius = 2 }"#,
            2,
        )
        .unwrap();
        assert!((s.signed_distance(&[0.0, 1.0]) + 2.0).abs() < 1e-15);
        let s = build(
            r#"shape = { type = "cylinder", center = [0, 0, 0], radius = 1, axis = [0, 0, 5], length = 2 }"#,
            3,
        )
        .unwrap();
        assert!(matches!(
            s,
            Shape::Cylinder {
                axis: [0.0, 0.0, 1.0],
                ..
            }
        ));
        let text = r#"
            [shape]
            type = "difference"
            of = [
                { type = "box", min = [0, 0], max = [2, 1] },
                { type = "polygon", points = [[0.5, 0.25], [1.5, 0.25], [1, 0.75]] },
                { type = "union", of = [{ type = "circle", center = [0, 0], radius = 0.1 }] },
            ]
        "#;
        let s = build(text, 2).unwrap();
        assert!(s.contains(&[0.2, 0.5]) && !s.contains(&[1.0, 0.4]) && !s.contains(&[0.05, 0.05]));
        assert_eq!(s.dim(), 2);
    }

    #[test]
    fn an_unknown_type_lists_the_valid_ones() {
        let e = parse(r#"shape = { type = "cone", center = [0, 0], radius = 1 }"#).unwrap_err();
        assert!(e.contains("unknown variant `cone`"), "{e}");
        for t in [
            "box",
            "circle",
            "sphere",
            "cylinder",
            "polygon",
            "mesh",
            "union",
            "intersection",
            "difference",
        ] {
            assert!(e.contains(&format!("`{t}`")), "{e}");
        }
    }

    #[test]
    fn an_unknown_key_in_a_variant_is_rejected() {
        let e = parse(r#"shape = { type = "circle", center = [0, 0], radius = 1, radus = 2 }"#)
            .unwrap_err();
        assert!(e.contains("unknown field `radus`"), "{e}");
        let e = parse(
            r#"shape = { type = "union", of = [{ type = "box", min = [0], max = [1], of = [] }] }"#,
        )
        .unwrap_err();
        assert!(e.contains("unknown field `of`"), "{e}");
        let e = parse(r#"shape = { type = "circle", center = [0, 0] }"#).unwrap_err();
        assert!(e.contains("missing field `radius`"), "{e}");
    }

    #[test]
    fn wrong_values_name_the_body_and_the_key() {
        let cases = [
            (
                r#"shape = { type = "circle", center = [0, 0, 0], radius = 1 }"#,
                3,
                "body `tank`: shape.type `circle` is a 2D shape, but the case is 3D",
            ),
            (
                r#"shape = { type = "sphere", center = [0, 0], radius = 1 }"#,
                2,
                "shape.type `sphere` is a 3D shape",
            ),
            (
                r#"shape = { type = "polygon", points = [[0, 0], [1, 0], [0, 1]] }"#,
                3,
                "shape.type `polygon` is a 2D shape",
            ),
            (
                r#"shape = { type = "mesh", file = "a.stl" }"#,
                2,
                "shape.type `mesh` is a 3D shape",
            ),
            (
                r#"shape = { type = "cylinder", center = [0, 0], radius = 1, axis = [0, 1], length = 1 }"#,
                2,
                "`cylinder` is a 3D shape",
            ),
            (
                r#"shape = { type = "box", min = [0, 0, 0], max = [1, 1] }"#,
                2,
                "shape.min must have 2 components (the case is 2D), got 3",
            ),
            (
                r#"shape = { type = "box", min = [0, 1], max = [1, 1] }"#,
                2,
                "shape.min must be below shape.max in every component, but component 2 is 1 >= 1",
            ),
            (
                r#"shape = { type = "circle", center = [0, 0], radius = -1 }"#,
                2,
                "body `tank`: shape.radius must be positive and finite, got -1",
            ),
            (
                r#"shape = { type = "circle", center = [0, 0], radius = inf }"#,
                2,
                "shape.radius must be positive and finite, got inf",
            ),
            (
                r#"shape = { type = "circle", center = [0, nan], radius = 1 }"#,
                2,
                "shape.center must be finite, got NaN",
            ),
            (
                r#"shape = { type = "cylinder", center = [0, 0, 0], radius = 1, axis = [0, 1, 0], length = 0 }"#,
                3,
                "shape.length must be positive and finite, got 0",
            ),
            (
                r#"shape = { type = "cylinder", center = [0, 0, 0], radius = 1, axis = [0, 0, 0], length = 1 }"#,
                3,
                "shape.axis must be a non-zero vector",
            ),
            (
                r#"shape = { type = "polygon", points = [[0, 0], [1, 0]] }"#,
                2,
                "shape.points needs at least 3 points, got 2",
            ),
            (
                r#"shape = { type = "polygon", points = [[0, 0], [1, 0], [0.5, 1e-14]] }"#,
                2,
                "shape.points has zero area",
            ),
            (
                r#"shape = { type = "polygon", points = [[0, 0], [1, 1], [1, 0], [0, 1]] }"#,
                2,
                "body `tank`: shape.points is self-intersecting: edges 1 and 3 cross",
            ),
            (
                r#"shape = { type = "polygon", points = [[0, 0], [1], [0, 1]] }"#,
                2,
                "shape.points[1] must have 2 components",
            ),
            (
                r#"shape = { type = "union", of = [] }"#,
                2,
                "shape.of needs at least 1 shape(s) for a union, got 0",
            ),
            (
                r#"shape = { type = "intersection", of = [] }"#,
                2,
                "shape.of needs at least 1 shape(s) for a intersection",
            ),
            (
                r#"shape = { type = "difference", of = [{ type = "circle", center = [0, 0], radius = 1 }] }"#,
                2,
                "shape.of needs at least 2 shape(s) for a difference, got 1",
            ),
            (
                r#"shape = { type = "union", of = [{ type = "circle", center = [0, 0], radius = 1 }, { type = "circle", center = [0, 0], radius = 0 }] }"#,
                2,
                "body `tank`: shape.of[1].radius must be positive",
            ),
        ];
        for (text, dim, want) in cases {
            let e = build(text, dim).unwrap_err();
            assert!(e.contains(want), "{text}\n  got: {e}\n want: {want}");
        }
    }

    #[test]
    fn a_mesh_is_read_relative_to_the_case_directory() {
        let dir = tempfile::tempdir().unwrap();
        write_binary_stl(
            &dir.path().join("part.stl"),
            &cuboid([0.0; 3], [1.0, 2.0, 3.0]),
        )
        .unwrap();
        let s = build_in(
            r#"shape = { type = "mesh", file = "part.stl" }"#,
            3,
            dir.path(),
        )
        .unwrap();
        assert_eq!(s.volume(), Some(6.0));
        assert_eq!(s.bounds(), (vec![0.0; 3], vec![1.0, 2.0, 3.0]));
        let e = build_in(
            r#"shape = { type = "mesh", file = "gone.stl" }"#,
            3,
            dir.path(),
        )
        .unwrap_err();
        assert!(
            e.starts_with("body `tank`: shape.file `gone.stl`: cannot read ")
                && e.contains("gone.stl"),
            "{e}"
        );
        let mut open = cuboid([0.0; 3], [1.0; 3]);
        open.truncate(10);
        write_binary_stl(&dir.path().join("open.stl"), &open).unwrap();
        let e = build_in(
            r#"shape = { type = "mesh", file = "open.stl" }"#,
            3,
            dir.path(),
        )
        .unwrap_err();
        assert!(
            e.contains("shape.file `open.stl`") && e.contains("is not closed"),
            "{e}"
        );
        std::fs::write(dir.path().join("junk.stl"), [7u8; 300]).unwrap();
        let e = build_in(
            r#"shape = { type = "mesh", file = "junk.stl" }"#,
            3,
            dir.path(),
        )
        .unwrap_err();
        assert!(e.contains("is not a valid STL file"), "{e}");
    }
}
