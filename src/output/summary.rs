//! summary.json: what ran, how long it took, and how close it came to the exact solution.

use serde::{Deserialize, Serialize};

#[derive(Debug, Clone, Serialize)]
pub struct ParticleCounts {
    pub total: usize,
    pub material: usize,
    pub boundary: usize,
    /// Fluid particles that left the domain (contract v2).
    pub lost: usize,
    /// Fluid particles removed through an outflow (contract v2).
    pub removed: usize,
}

/// Errors against the case's exact solution at the final time (docs/case-format.md, Error norms).
#[derive(Debug, Clone, Serialize)]
pub struct ErrorReport {
    pub solution: String,
    pub l2_relative: f64,
    pub max_relative: f64,
    /// `plate`: the same norms over particles farther than `analytic.corner_radius * a` from
    /// the two bottom corners, where the boundary temperature jumps.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub l2_relative_away_from_corners: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub max_relative_away_from_corners: Option<f64>,
    /// `slabs`, `contact`: the largest error of the temperature where two materials meet,
    /// relative to the temperature range (src/run/mod.rs, `interface_error`).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub interface_relative: Option<f64>,
}

impl ErrorReport {
    /// The two norms alone (no corners, no interfaces).
    pub fn norms(solution: impl Into<String>, l2_relative: f64, max_relative: f64) -> Self {
        ErrorReport {
            solution: solution.into(),
            l2_relative,
            max_relative,
            l2_relative_away_from_corners: None,
            max_relative_away_from_corners: None,
            interface_relative: None,
        }
    }
}

/// The error at one of `analytic.times` (flows), also written to profile.csv.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct ProfileError {
    pub time: f64,
    pub l2_relative: f64,
    pub max_relative: f64,
}

/// What summary.json says of one observer.
#[derive(Debug, Clone, Serialize)]
pub struct ObserverSummary {
    pub samples: usize,
    pub last: std::collections::BTreeMap<String, f64>,
}

/// What the elastic bodies of a flow cost (`summary.json` `structure`).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct StructureCost {
    /// Sub-steps over the run, all bodies in each.
    pub substeps: u64,
    /// Sub-steps per fluid step, the run's mean, rounded.
    pub substeps_per_step: u64,
    /// The share of the run's wall time in the sub-steps.
    pub time_share: f64,
}

#[derive(Debug, Clone, Serialize)]
pub struct Summary {
    pub name: String,
    pub physics: String,
    pub dimension: usize,
    pub particles: ParticleCounts,
    pub steps: u64,
    pub time: f64,
    pub wall_seconds: f64,
    pub particle_steps_per_second: f64,
    pub steady: bool,
    /// The steady-state residual of the last step (null when undefined).
    pub residual: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub error: Option<ErrorReport>,
    pub kernel: String,
    pub scheme: String,
    pub h: f64,
    pub dt: f64,
    /// `time.adaptive`: the smallest and largest step taken (`dt` is the first).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub dt_range: Option<[f64; 2]>,
    /// Fluid: the step `time.integrator` chose, "verlet" or "kick-drift-kick".
    #[serde(skip_serializing_if = "Option::is_none")]
    pub integrator: Option<String>,
    /// `fpm`: particles (heat) or particle-steps (fluid) whose moment matrix was singular or
    /// ill-conditioned and fell back to the decoupled (dfpm) gradient.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub scheme_fallbacks: Option<u64>,
    /// Fluid: the largest |rho / rho0 - 1| over fluid particles and steps.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub max_density_deviation: Option<f64>,
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub profiles: Vec<ProfileError>,
    /// Each observer's number of samples and last values (contract v2).
    pub observers: std::collections::BTreeMap<String, ObserverSummary>,
    /// Elastic bodies in a flow: their sub-steps and the share of the run's wall time they
    /// took (fluid-structure interaction).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub structure: Option<StructureCost>,
    /// The benchmark's own figures, each under its key (src/validation/): `coefficients`
    /// (schaefer-turek), `convection` (de-vahl-davis), `oscillation` (oscillating-plate),
    /// `beam` (turek-hron-csm3), `float` (archimedes), `deflection` (clamped-plate),
    /// `taylor_green` (taylor-green).
    #[serde(flatten)]
    pub figures: std::collections::BTreeMap<String, serde_json::Value>,
}

impl Summary {
    /// The benchmark's figures under `key` (`figures`), as their type.
    pub fn figure<T: serde::de::DeserializeOwned>(&self, key: &str) -> Option<T> {
        let value = self.figures.get(key)?.clone();
        Some(serde_json::from_value(value).expect("a figure reads back as its type"))
    }
}
