//! The `shape` key of a body as written in the case file, and its checks ([`RawShape::build`]).

use super::mesh::TriangleMesh;
use super::polygon::Polygon;
use super::shape::Shape;
use crate::error::{Error, Result};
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
        self.build_at(dim, base_dir, &|key: &str, msg: &str| {
            Error::input(format!("{label}: {key} {msg}"))
        }, "shape")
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
                    &format!("must have {dim} components (the case is {dim}D), got {}", v.len()),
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
                Err(err(&k(name), &format!("must be positive and finite, got {v}")))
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
                needs(if matches!(self, RawShape::Circle { .. }) { 2 } else { 3 })?;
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
                let path = base_dir.join(file);
                let mesh = TriangleMesh::load(&path).map_err(|e| err(&k("file"), &format!("`{file}`: {e}")))?;
                Ok(Shape::Mesh(Arc::new(mesh)))
            }
            RawShape::Union { of } | RawShape::Intersection { of } | RawShape::Difference { of } => {
                let least = if matches!(self, RawShape::Difference { .. }) { 2 } else { 1 };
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
