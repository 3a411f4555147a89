//! Observers (contract v2, docs/case-format.md): time series a run samples, as written
//! (`RawObserver`) and as validated (`Observer`).

use serde::Deserialize;

use super::bodies::{Body, BodyKind};
use crate::base::error::{Error, Result};

/// `observer.kind`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum RawObserverKind {
    Point,
    Line,
    Force,
    Energy,
    Front,
    Height,
    Nusselt,
    Displacement,
}

#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawObserver {
    pub name: String,
    pub kind: RawObserverKind,
    pub at: Option<Vec<f64>>,
    pub quantities: Option<Vec<String>>,
    #[serde(default)]
    pub interval: f64,
    pub from: Option<Vec<f64>>,
    pub to: Option<Vec<f64>>,
    pub points: Option<usize>,
    pub body: Option<String>,
    pub center: Option<Vec<f64>>,
    pub axis: Option<usize>,
    pub length: Option<f64>,
    pub delta_t: Option<f64>,
    /// front: `"martin-moyce"`, the experiment drawn beside the front on observers.png.
    pub reference: Option<String>,
    /// force: `"surface"` or `"balance"` (`ForceMeasure`).
    pub measure: Option<String>,
}

/// What an observer measures.
#[derive(Debug, Clone, PartialEq)]
pub enum ObserverKind {
    /// Values interpolated at a fixed point.
    Point { at: Vec<f64> },
    /// Values at `points` evenly spaced points from `from` to `to`.
    Line {
        from: Vec<f64>,
        to: Vec<f64>,
        points: usize,
    },
    /// Force and torque of the fluid on body `body` (its index), torque about `center`.
    Force {
        body: usize,
        center: Vec<f64>,
        measure: ForceMeasure,
    },
    /// Nu = q L / (k delta_t), q the mean heat flux from wall body `body` into the fluid.
    Nusselt {
        body: usize,
        length: f64,
        delta_t: f64,
    },
    /// Kinetic and potential energy of the fluid.
    Energy,
    /// Kinetic, potential and strain energy of the elastic bodies (an energy observer of an
    /// elastic case).
    ElasticEnergy,
    /// The largest coordinate of any fluid particle along `axis`: a surge front; with the
    /// experiment to draw beside it on observers.png.
    Front {
        axis: usize,
        reference: Option<FrontReference>,
    },
    /// The height of the free surface above `at`, along -gravity.
    Height { at: Vec<f64> },
    /// The displacement of the particle of elastic body `body` nearest to the reference
    /// position `at`; of a rigid body, that of its point first at `at`, and the angle it has
    /// turned (2D) or its rotation vector (3D).
    Displacement {
        body: usize,
        rigid: bool,
        at: Vec<f64>,
    },
    /// The Taylor-Green vortex's measures (src/validation/taylor_green.rs): added by its solution only.
    TaylorGreen(crate::case::vortex::Vortex),
}

/// How a force observer finds the fluid's force on its body (`observer.measure`;
/// src/observe/measure.rs).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ForceMeasure {
    /// The surface integral of the fluid's stress, fitted at the body's surface.
    Surface,
    /// The fluid's momentum balance in a smooth band around the body, where the fields are
    /// the interior's: for walls at rest.
    Balance,
}

/// An experiment a front observer is drawn with (`observer.reference`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum FrontReference {
    /// Martin & Moyce 1952 (src/observe/martin_moyce.rs), for a column of this width with its back wall
    /// at coordinate 0 (`observer.length`).
    MartinMoyce { width: f64 },
}

/// The quantities a point or line observer can sample.
pub const QUANTITIES: [&str; 7] = ["p", "rho", "vx", "vy", "vz", "speed", "T"];

#[derive(Debug, Clone, PartialEq)]
pub struct Observer {
    pub name: String,
    pub kind: ObserverKind,
    /// Point and line observers: the sampled quantities, names from `QUANTITIES`.
    pub quantities: Vec<String>,
    /// Seconds between samples; 0 = every step.
    pub interval: f64,
}

/// Validates the observers against the bodies and the domain box `[lo, hi]`.
/// The wall body an observer's `body` names, for an observer that measures `what` it.
fn wall_body(label: &str, o: &RawObserver, bodies: &[Body], what: &str) -> Result<usize> {
    let Some(body_name) = &o.body else {
        return Err(Error::input(format!(
            "{label}: `body` is required (the wall it measures {what})"
        )));
    };
    let Some(body) = bodies.iter().position(|b| &b.name == body_name) else {
        let names: Vec<&str> = bodies.iter().map(|b| b.name.as_str()).collect();
        return Err(Error::input(format!(
            "{label}: body = \"{body_name}\" is not a body of this case (bodies: {})",
            names.join(", ")
        )));
    };
    let in_flow = matches!(bodies[body].kind, BodyKind::Rigid | BodyKind::Elastic)
        && bodies[body].wall.is_some();
    if !(bodies[body].kind == BodyKind::Wall || in_flow) {
        return Err(Error::input(format!(
            "{label}: body = \"{body_name}\" is a {} body; the observer measures {what} a wall, or a rigid or elastic body in a flow",
            bodies[body].kind.name()
        )));
    }
    Ok(body)
}

pub fn check_observers(
    raw: &[RawObserver],
    dim: usize,
    bodies: &[Body],
    lo: &[f64],
    hi: &[f64],
) -> Result<Vec<Observer>> {
    let mut observers: Vec<Observer> = Vec::with_capacity(raw.len());
    for (i, o) in raw.iter().enumerate() {
        let name = o.name.trim().to_string();
        let valid_name = !name.is_empty()
            && name
                .chars()
                .all(|c| c.is_ascii_alphanumeric() || "-_.".contains(c));
        if !valid_name {
            return Err(Error::input(format!(
                "observer[{i}].name = {:?}: expected a non-empty name of letters, digits, '-', '_' or '.' (it names observers/<name>.csv)",
                o.name
            )));
        }
        if observers.iter().any(|p| p.name == name) {
            return Err(Error::input(format!(
                "observer[{i}].name = \"{name}\": two observers have this name"
            )));
        }
        let label = format!("observer `{name}`");
        super::values::non_negative(&format!("{label}: interval"), o.interval)?;
        let inside = |key: &str, x: &Option<Vec<f64>>| -> Result<Vec<f64>> {
            let Some(x) = x else {
                return Err(Error::input(format!("{label}: `{key}` is required")));
            };
            let x = super::values::check_vector(x, dim, &format!("{label}: {key}"))?;
            if (0..dim).any(|k| x[k] < lo[k] || x[k] > hi[k]) {
                return Err(Error::input(format!(
                    "{label}: {key} = {x:?} is outside the domain [{lo:?}, {hi:?}]"
                )));
            }
            Ok(x)
        };
        let kind = match o.kind {
            RawObserverKind::Point => ObserverKind::Point {
                at: inside("at", &o.at)?,
            },
            RawObserverKind::Line => {
                let points = o.points.unwrap_or(0);
                if points < 2 {
                    return Err(Error::input(format!(
                        "{label}: points = {points}: a line needs at least 2 points"
                    )));
                }
                ObserverKind::Line {
                    from: inside("from", &o.from)?,
                    to: inside("to", &o.to)?,
                    points,
                }
            }
            RawObserverKind::Force => {
                let body = wall_body(&label, o, bodies, "the fluid's force on")?;
                let center = match &o.center {
                    Some(c) => super::values::check_vector(c, dim, &format!("{label}: center"))?,
                    None => bodies[body].wall.as_ref().expect("a wall").center.clone(),
                };
                let measure = force_measure(&label, o, &bodies[body])?;
                ObserverKind::Force {
                    body,
                    center,
                    measure,
                }
            }
            RawObserverKind::Energy => ObserverKind::Energy,
            RawObserverKind::Front => {
                let axis = o.axis.unwrap_or(0);
                if axis >= dim {
                    return Err(Error::input(format!(
                        "{label}: axis = {axis}: expected 0..{} (x{})",
                        dim - 1,
                        if dim == 3 { ", y or z" } else { " or y" }
                    )));
                }
                let reference = front_reference(&label, o)?;
                ObserverKind::Front { axis, reference }
            }
            RawObserverKind::Height => ObserverKind::Height {
                at: inside("at", &o.at)?,
            },
            RawObserverKind::Nusselt => {
                let body = wall_body(&label, o, bodies, "the heat flux into the fluid from")?;
                let positive = |key: &str, v: Option<f64>| -> Result<f64> {
                    match v {
                        Some(v) if v > 0.0 && v.is_finite() => Ok(v),
                        _ => Err(Error::input(format!(
                            "{label}: `{key}` > 0 is required (Nu = q length / (k delta_t))"
                        ))),
                    }
                };
                ObserverKind::Nusselt {
                    body,
                    length: positive("length", o.length)?,
                    delta_t: positive("delta_t", o.delta_t)?,
                }
            }
            RawObserverKind::Displacement => {
                let Some(body_name) = &o.body else {
                    return Err(Error::input(format!(
                        "{label}: kind = \"displacement\" needs `body`, the elastic body to follow"
                    )));
                };
                let Some(body) = bodies.iter().position(|b| &b.name == body_name) else {
                    return Err(Error::input(format!(
                        "{label}: body = \"{body_name}\" is not a body of this case"
                    )));
                };
                let rigid = match bodies[body].kind {
                    BodyKind::Elastic => false,
                    BodyKind::Rigid => true,
                    other => {
                        return Err(Error::input(format!(
                            "{label}: body = \"{body_name}\" is a {} body; a displacement observer follows an elastic or a rigid one",
                            other.name()
                        )));
                    }
                };
                ObserverKind::Displacement {
                    body,
                    rigid,
                    at: inside("at", &o.at)?,
                }
            }
        };
        let quantities = check_quantities(&label, &kind, o, dim)?;
        if o.measure.is_some() && !matches!(kind, ObserverKind::Force { .. }) {
            return Err(Error::input(format!(
                "{label}: `measure` is for force observers"
            )));
        }
        observers.push(Observer {
            name,
            kind,
            quantities,
            interval: o.interval,
        });
    }
    Ok(observers)
}

/// `observer.measure` of a force observer on `body`.
fn force_measure(label: &str, o: &RawObserver, body: &Body) -> Result<ForceMeasure> {
    Ok(match o.measure.as_deref() {
        None | Some("surface") => ForceMeasure::Surface,
        Some("balance") => {
            let wall = body.wall.as_ref().expect("a wall");
            let name = &body.name;
            if body.kind != BodyKind::Wall || wall.moves {
                return Err(Error::input(format!(
                    "{label}: measure = \"balance\" is for walls at rest; body \"{name}\" moves (take measure = \"surface\")"
                )));
            }
            if wall.container {
                return Err(Error::input(format!(
                    "{label}: measure = \"balance\" is for obstacles; body \"{name}\" is a container (take measure = \"surface\")"
                )));
            }
            ForceMeasure::Balance
        }
        Some(other) => {
            return Err(Error::input(format!(
                "{label}: measure = \"{other}\": expected \"surface\" or \"balance\""
            )));
        }
    })
}

/// `observer.reference` of a front observer.
fn front_reference(label: &str, o: &RawObserver) -> Result<Option<FrontReference>> {
    Ok(match o.reference.as_deref() {
        None => None,
        Some("martin-moyce") => {
            let width = o.length.unwrap_or(0.0);
            if !(width > 0.0 && width.is_finite()) {
                return Err(Error::input(format!(
                    "{label}: reference = \"martin-moyce\" needs `length` > 0, the width of the column (its back wall at coordinate 0)"
                )));
            }
            Some(FrontReference::MartinMoyce { width })
        }
        Some(other) => {
            return Err(Error::input(format!(
                "{label}: reference = \"{other}\": expected \"martin-moyce\""
            )));
        }
    })
}

/// `observer.quantities`: point and line observers only, names from `QUANTITIES`.
fn check_quantities(
    label: &str,
    kind: &ObserverKind,
    o: &RawObserver,
    dim: usize,
) -> Result<Vec<String>> {
    Ok(match (kind, &o.quantities) {
        (ObserverKind::Point { .. } | ObserverKind::Line { .. }, Some(q)) => {
            for name in q {
                if !QUANTITIES[..].contains(&name.as_str()) || (dim == 2 && name == "vz") {
                    return Err(Error::input(format!(
                        "{label}: quantities = [.. \"{name}\" ..]: expected any of p, rho, vx, vy{}, speed, T",
                        if dim == 3 { ", vz" } else { "" }
                    )));
                }
            }
            q.clone()
        }
        (ObserverKind::Point { .. } | ObserverKind::Line { .. }, None) => Vec::new(),
        (_, Some(_)) => {
            return Err(Error::input(format!(
                "{label}: `quantities` is for point and line observers"
            )));
        }
        (_, None) => Vec::new(),
    })
}
