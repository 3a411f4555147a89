//! What a run has produced besides the particle state, which a checkpoint stores with it.

use crate::observe;
use crate::output::csv::ProfilePoint;
use crate::output::summary::ProfileError;

/// What a run has produced so far besides the particle state: the VTK series and the
/// analytic profiles. A checkpoint stores it.
#[derive(Debug, Clone, Default, serde::Serialize, serde::Deserialize)]
pub struct RunRecord {
    /// (time, file name) of every .vtu written, in order.
    pub snapshots: Vec<(f64, String)>,
    /// The rows of profile.csv so far.
    pub profile_points: Vec<ProfilePoint>,
    pub profiles: Vec<ProfileError>,
    /// The samples of each observer so far, in the case's order.
    pub observers: Vec<observe::Series>,
}
