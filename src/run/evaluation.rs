//! What a benchmark adds to a run: the loop calls an `Evaluation` at the times it asks for
//! and after the last step, and knows no benchmark itself (src/validation/ implements it for
//! every exact solution and reference; `sph::run` attaches the case's).

use std::collections::BTreeMap;
use std::path::Path;

use crate::base::error::Result;
use crate::case::Case;
use crate::output::summary::ErrorReport;
use crate::run::record::RunRecord;
use crate::store::particles::Particles;

/// The state a run ends in, as an evaluation reads it.
pub struct Finish<'a, const D: usize> {
    pub case: &'a Case,
    pub particles: &'a Particles<D>,
    pub time: f64,
    /// The output folder, for the files an evaluation writes (profile.csv, pictures).
    pub dir: &'a Path,
}

/// What an evaluation reports: summary.json's `error` and its own keys (`coefficients`,
/// `convection`, ...).
#[derive(Debug, Clone, Default)]
pub struct Report {
    pub error: Option<ErrorReport>,
    pub figures: BTreeMap<String, serde_json::Value>,
}

/// A benchmark's part in a run of D dimensions.
pub trait Evaluation<const D: usize> {
    /// The times the run lands on exactly to call `sample` (`analytic.times`).
    fn times(&self) -> Vec<f64> {
        Vec::new()
    }

    /// At one of `times`: what the state shows then, kept in the run's record (and so in
    /// checkpoints).
    fn sample(&self, _case: &Case, _particles: &Particles<D>, _t: f64, _record: &mut RunRecord) {}

    /// After the last step: the report, and the files the evaluation writes. `record` holds
    /// every observer's samples (a benchmark's own among them) and may take a last profile.
    fn finish(&self, end: &Finish<'_, D>, record: &mut RunRecord) -> Result<Report>;
}

/// An evaluation of either dimension: what a case carries into `run_with`.
pub trait Evaluations: Evaluation<2> + Evaluation<3> + Send + Sync {}

impl<T: Evaluation<2> + Evaluation<3> + Send + Sync> Evaluations for T {}
