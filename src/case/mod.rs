//! A case: the validated description of one run. User input is parsed and checked here, once;
//! the solver core only ever sees a `Case`.

pub mod bodies;
pub mod elastic;
mod fluid;
pub mod observers;
pub mod overrides;
mod rules;
pub mod schema;
mod sides;
mod values;
pub mod vortex;

use std::path::{Path, PathBuf};

pub use bodies::{Body, BodyKind, Buffer, Initial, OpenFlow, Thermal, Wall};
pub use observers::{ForceMeasure, FrontReference, Observer, ObserverKind};
pub use overrides::Override;
pub use schema::{
    DensityDiffusionModel, EquationOfState, Integrator, Physics, Scheme, Solution, TimeMethod,
    ViscousLaplacian, WallVelocity,
};

use crate::base::error::{Error, Result};
use crate::kernel::{Kernel, KernelKind};
use schema::RawCase;
pub(crate) use values::positive;

/// Side names in axis order: side `2 * axis` is the low side, `2 * axis + 1` the high side.
pub const SIDE_NAMES: [&str; 6] = ["left", "right", "bottom", "top", "front", "back"];

/// The same sides by axis and sense, which read the same in 2D and 3D (`top` is y+, `back` z+).
pub const SIDE_AXES: [&str; 6] = ["x-", "x+", "y-", "y+", "z-", "z+"];

/// The index of side `name` (`SIDE_NAMES` or `SIDE_AXES`) among the 2 `dim` sides.
pub fn side_index(name: &str, dim: usize) -> Option<usize> {
    (0..2 * dim).find(|&s| SIDE_NAMES[s] == name || SIDE_AXES[s] == name)
}

/// Side s as a reader sees it both ways: `back (z+)`.
pub fn side_label(s: usize) -> String {
    format!("{} ({})", SIDE_NAMES[s], SIDE_AXES[s])
}

/// An axis-aligned box.
#[derive(Debug, Clone, PartialEq)]
pub struct Aabb {
    pub min: Vec<f64>,
    pub max: Vec<f64>,
}

impl Aabb {
    pub fn extent(&self, axis: usize) -> f64 {
        self.max[axis] - self.min[axis]
    }

    pub fn contains(&self, x: &[f64]) -> bool {
        x.iter()
            .enumerate()
            .all(|(k, &xk)| xk >= self.min[k] && xk <= self.max[k])
    }
}

/// What happens at one side of the domain.
/// `particles.shifting` / `particles.transport_velocity`: what keeps a fluid's particles
/// ordered where shear would disorder them (docs/case-format.md).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Disorder {
    None,
    /// Particle shifting (Lind et al. 2012), coefficient A (src/physics/shifting.rs).
    Shifting(f64),
    /// The transport-velocity formulation (Adami, Hu & Adams 2013), background pressure p_b
    /// (src/physics/terms/transport_velocity.rs).
    TransportVelocity(f64),
}

/// Fluid: how the density is found (`particles.density`).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Density {
    /// Integrated by the continuity equation, seed Eq. 4 (src/physics/terms/continuity.rs).
    Continuity,
    /// Summed over the neighbours, rho_i = sum_j m_j W_ij / sigma_0 (Adami, Hu & Adams 2013;
    /// src/physics/terms/density_summation.rs): it follows the particles' arrangement.
    Summation,
}

/// Fluid: what sets the pressure (`particles.pressure`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Pressure {
    /// The equation of state, from the density.
    EquationOfState,
    /// EDAC's evolution equation (Ramachandran & Puri 2019), nu_e = alpha h c0 / 8
    /// (src/physics/terms/edac.rs).
    Edac { alpha: f64 },
}

#[derive(Debug, Clone, PartialEq)]
pub enum Side {
    /// Heat: the temperature is held at `temperature` (mirrored ghosts, T_g = 2 T_w - T_i).
    Dirichlet { temperature: f64 },
    /// Heat: no flux (mirrored ghosts, T_g = T_i).
    Insulated,
    /// Fluid: a no-slip wall moving tangentially at `velocity`.
    Wall { velocity: Vec<f64> },
    /// Both opposite sides: the domain repeats along this axis.
    Periodic,
    /// Contract v2: no boundary particles at the side (walls come from wall bodies).
    Open,
}

#[derive(Debug, Clone, PartialEq)]
pub struct Material {
    pub density: f64,
    pub kinematic_viscosity: f64,
    /// Numerical sound speed c0 (fluid only; 0 for heat).
    pub sound_speed: f64,
    pub equation_of_state: EquationOfState,
    pub conductivity: f64,
    pub specific_heat: f64,
    pub heat_source: f64,
    pub initial_temperature: f64,
    /// A fluid whose material gives `conductivity` carries a temperature (issue 15).
    pub conducts: bool,
    /// beta of the Boussinesq buoyancy, 1/K (0: none).
    pub thermal_expansion: f64,
    /// T_ref of the buoyancy.
    pub reference_temperature: f64,
    /// An elastic body's material (`youngs_modulus` given).
    pub elastic: Option<elastic::ElasticMaterial>,
}

impl Material {
    /// Thermal diffusivity alpha = k / (rho c).
    pub fn diffusivity(&self) -> f64 {
        self.conductivity / (self.density * self.specific_heat)
    }
}

#[derive(Debug, Clone, PartialEq)]
pub struct TimeControl {
    pub end: f64,
    pub cfl: f64,
    /// `time.dt > 0`: a fixed step instead of the automatic one.
    pub fixed_dt: Option<f64>,
    /// `time.steady_tolerance > 0`: stop once the scaled residual falls below it.
    pub steady_tolerance: Option<f64>,
    /// `time.method`: march in time, or (heat) solve the steady equations directly.
    pub method: TimeMethod,
    /// Fluid: the step of Monaghan & Kos 1999, from the state at every step.
    pub adaptive: bool,
    /// `time.solver_tolerance`: the relative residual the steady solve stops at.
    pub solver_tolerance: f64,
    /// Fluid: `time.integrator` as given (resolved by `solver::integrate::fluid_step`).
    pub integrator: Integrator,
}

#[derive(Debug, Clone, PartialEq)]
pub struct OutputControl {
    pub dir: PathBuf,
    pub interval: f64,
    pub vtk: bool,
    /// `output.plots`: draw the PNG pictures at the end of a run.
    pub plots: bool,
    /// `output.checkpoint_interval > 0`: write checkpoint.bin every this much simulated time.
    pub checkpoint_interval: Option<f64>,
}

/// The largest case a run builds unless told otherwise: the default of `--max-particles`.
pub const DEFAULT_MAX_PARTICLES: usize = 20_000_000;

/// Where a case came from: its text, the name it was read under (a file path or a bundled
/// case name) and the `--set` overrides applied on top, in order. A checkpoint stores it, so
/// that a resumed run re-validates exactly the case it belongs to.
#[derive(Debug, Clone, PartialEq, Default, serde::Serialize, serde::Deserialize)]
pub struct CaseSource {
    pub origin: String,
    pub text: String,
    pub overrides: Vec<Override>,
}

/// A validated case. Every field has passed the rules of docs/case-format.md.
#[derive(Debug, Clone)]
pub struct Case {
    pub name: String,
    pub physics: Physics,
    pub dim: usize,
    pub domain: Aabb,
    pub regions: Vec<Aabb>,
    pub dx: f64,
    pub h: f64,
    pub kernel: KernelKind,
    pub scheme: Scheme,
    pub jitter: f64,
    /// Fluid of bodies: steps of packing before t = 0 (`FluidStepper::relax`).
    pub relax_steps: usize,
    pub seed: u64,
    /// Fluid: material particles stored in cell order at every neighbour-list rebuild.
    pub reorder: bool,
    pub boundary_layers: usize,
    /// Walls of any shape: what their no-slip viscous velocity mirrors.
    pub wall_velocity: WallVelocity,
    /// Fluid: the corrected schemes' form of the viscous Laplacian.
    pub viscous_laplacian: ViscousLaplacian,
    /// Fluid: a free-surface flow, by the rule of docs/case-format.md: a fluid under gravity
    /// (`forces.gravity` not zero) that is not Boussinesq. It sets the defaults of the
    /// free-surface keys.
    pub free_surface: bool,
    /// Fluid: a fluid material gives `thermal_expansion`: it feels -beta (T - T_ref) g in
    /// place of g, and its pressure is the deviation from hydrostatic (src/physics/thermal.rs).
    pub boussinesq: bool,
    /// Fluid: delta of the density diffusion (0: none), and which one.
    pub density_diffusion: f64,
    pub density_diffusion_model: DensityDiffusionModel,
    /// Fluid: alpha of Monaghan 1992's artificial viscosity (0: none).
    pub artificial_viscosity: f64,
    /// Fluid: r0 / dx of the repulsive wall force (0: none).
    pub wall_repulsion: f64,
    /// Fluid: the fraction of the fluid particles that may leave the domain.
    pub max_lost: f64,
    /// Elastic: alpha of the hourglass control (src/structure/elastic.rs).
    pub hourglass: f64,
    /// Elastic: the fields the corrected gradient differentiates exactly.
    pub elastic_gradient: elastic::GradientOrder,
    /// Elastic: how a particle's strain energy is integrated over its cell.
    pub elastic_quadrature: elastic::Quadrature,
    /// Elastic: how a `clamp` holds its body.
    pub elastic_clamp: elastic::Clamp,
    /// Fluid: what keeps the particles ordered in shear.
    pub disorder: Disorder,
    /// Fluid without the transport velocity: the background pressure p_b that the pressure
    /// gradient adds to every particle's pressure (`particles.background_pressure`, 0 by
    /// default). The particles' pressures, the outputs and the observers stay gauge pressures.
    pub background_pressure: f64,
    /// Fluid: how the density is found.
    pub density: Density,
    /// Fluid: what sets the pressure.
    pub pressure: Pressure,
    /// One per side, in `SIDE_NAMES` order (4 in 2D, 6 in 3D).
    pub sides: Vec<Side>,
    pub material: Material,
    pub body_force: Vec<f64>,
    /// `forces.gravity` (zero when not given): acts beside `body_force`.
    pub gravity: Vec<f64>,
    /// Contract v2: the bodies, in the order given (empty for a v1 case).
    pub bodies: Vec<Body>,
    /// Where the open boundaries' buffers lie (inflow and outflow bodies, in body order).
    pub buffers: Vec<Buffer>,
    pub initial: Initial,
    pub observers: Vec<Observer>,
    pub time: TimeControl,
    pub output: OutputControl,
    /// `[analytic]` as given: the benchmark the run is compared with and its keys, checked
    /// against the case when src/validation/ attaches the benchmark, before any work.
    pub analytic: Option<schema::RawAnalytic>,
    /// The text and overrides it was parsed from (empty when built by `from_raw` directly).
    pub source: CaseSource,
}

impl Case {
    /// Reads, overrides and validates a case file, its `[analytic]` keys as given:
    /// `Case::load` (src/validation/mod.rs) also binds the benchmark they name.
    pub fn read_file(path: &Path, overrides: &[Override]) -> Result<Case> {
        let text = std::fs::read_to_string(path)
            .map_err(|e| Error::input(format!("cannot read case file {}: {e}", path.display())))?;
        Case::read(&text, &path.display().to_string(), overrides)
    }

    /// Parses case text; `origin` names it in messages (a file path or a bundled case name).
    /// `[analytic]` is kept as given: `Case::parse` (src/validation/mod.rs) also binds the
    /// benchmark it names.
    pub fn read(text: &str, origin: &str, overrides: &[Override]) -> Result<Case> {
        let raw: RawCase = if overrides.is_empty() {
            // Straight from the text, so that errors carry the file's line and column.
            toml::from_str(text)
                .map_err(|e| Error::input(format!("{origin}: {}", explain(&e.to_string()))))?
        } else {
            let mut table: toml::Table = toml::from_str(text)
                .map_err(|e| Error::input(format!("{origin}: {}", explain(&e.to_string()))))?;
            for o in overrides {
                o.apply(&mut table)?;
            }
            serde_path_to_error::deserialize(toml::Value::Table(table)).map_err(|e| {
                let path = e.path().to_string();
                Error::input(format!(
                    "{origin} (with --set): key `{path}`: {}",
                    explain(&e.inner().to_string())
                ))
            })?
        };
        // STL files of a case are found beside it; a bundled case's are compiled in.
        let base_dir = if crate::base::bundled::Bundled::find(origin).is_some() {
            Path::new(crate::base::bundled::ASSET_DIR)
        } else {
            Path::new(origin).parent().unwrap_or(Path::new(""))
        };
        let case = Case::from_raw_in(raw, base_dir).map_err(|e| match e {
            Error::Input(m) => Error::input(format!("{origin}: {m}")),
            other => other,
        })?;
        let source = CaseSource {
            origin: origin.to_string(),
            text: text.to_string(),
            overrides: overrides.to_vec(),
        };
        Ok(Case { source, ..case })
    }

    /// Applies every value rule of docs/case-format.md and builds the typed case; STL paths are
    /// taken relative to the working directory.
    pub fn from_raw(raw: RawCase) -> Result<Case> {
        Case::from_raw_in(raw, Path::new(""))
    }

    /// `from_raw`, with STL paths relative to `base_dir` (the case file's folder): every value
    /// rule of docs/case-format.md (src/case/rules.rs).
    pub fn from_raw_in(raw: RawCase, base_dir: &Path) -> Result<Case> {
        rules::case_from_raw(raw, base_dir)
    }

    /// Refuses, before anything is allocated, a case whose lattice (boundary layers included)
    /// could hold more than `max` particles. The count is computed in f64, so no dx is too
    /// small for it.
    pub fn check_particle_limit(&self, max: usize) -> Result<()> {
        let count: f64 = (0..self.dim)
            .map(|k| {
                let layers = if self.is_periodic(k) {
                    0.0
                } else {
                    2.0 * self.boundary_layers as f64
                };
                (self.domain.extent(k) / self.dx).round() + layers
            })
            .product();
        if count <= max as f64 {
            Ok(())
        } else {
            // Whole numbers while they are exact in f64, scientific beyond.
            let count = if count < 1e15 {
                format!("{count:.0}")
            } else {
                format!("{count:.4e}")
            };
            Err(Error::input(format!(
                "particles.dx = {:e}: the case would create up to {count} particles (lattice plus boundary layers), more than the limit of {max}; coarsen particles.dx, shrink the domain or raise the limit with --max-particles {count}",
                self.dx
            )))
        }
    }

    /// Whether the material lattice has a particle centre in some `[[region]]` (always, without
    /// regions). Decided per axis in O(1), so that no lattice is built, however fine dx is.
    fn regions_hold_a_centre(&self) -> bool {
        let counts = self.lattice_counts();
        self.regions.is_empty()
            || self.regions.iter().any(|r| {
                (0..self.dim).all(|k| {
                    // The same centres as setup::lattice::material_lattice, min + (i + 1/2) dx.
                    let centre = |i: f64| self.domain.min[k] + (i + 0.5) * self.dx;
                    // The first centre at or above r.min, give or take one for rounding.
                    let first = ((r.min[k] - self.domain.min[k]) / self.dx - 0.5).ceil() - 1.0;
                    (0..3).map(|d| first.max(0.0) + d as f64).any(|i| {
                        i < counts[k] as f64 && centre(i) >= r.min[k] && centre(i) <= r.max[k]
                    })
                })
            })
    }

    /// kappa h, the kernel's support radius.
    pub fn support_radius(&self) -> f64 {
        self.kernel.support_factor() * self.h
    }

    pub fn side(&self, axis: usize, high: bool) -> &Side {
        &self.sides[2 * axis + high as usize]
    }

    pub fn is_periodic(&self, axis: usize) -> bool {
        self.sides[2 * axis] == Side::Periodic
    }

    /// Lattice cells along each axis, (max - min) / dx.
    pub fn lattice_counts(&self) -> Vec<usize> {
        (0..self.dim)
            .map(|k| (self.domain.extent(k) / self.dx).round() as usize)
            .collect()
    }

    /// A position relative to the domain's lower corner, the frame of the exact solutions.
    pub fn local<const D: usize>(&self, x: &[f64; D]) -> [f64; D] {
        std::array::from_fn(|k| x[k] - self.domain.min[k])
    }

    /// A flow whose fluid carries a temperature: its material gives `conductivity`.
    pub fn thermal_flow(&self) -> bool {
        self.physics == Physics::Fluid && self.material.conducts
    }

    /// Warnings about a case that runs but is likely not what was meant.
    pub fn warnings(&self) -> Vec<String> {
        let mut warnings = Vec::new();
        if self.boussinesq && self.gravity.iter().all(|&g| g == 0.0) {
            warnings.push(
                "warning: the fluid's material gives thermal_expansion but forces.gravity is zero: no buoyancy".to_string(),
            );
        }
        if self.initial.pressure.is_some()
            && self.density == Density::Summation
            && self.pressure == Pressure::EquationOfState
        {
            warnings.push(
                "warning: initial.pressure has no effect: the density is summed from the particles' arrangement (particles.density = \"summation\", the transport velocity's default) and the equation of state's pressure follows it from the first step".to_string(),
            );
        }
        warnings.extend(self.open_face_warnings());
        warnings
    }

    /// Under gravity, a container box left open on faces of which none faces up (against
    /// gravity along its strongest axis): its water pours out of a side. In 3D `top` is the
    /// y+ face, so a tank under gravity along -z is open upwards with `back` (`z+`).
    fn open_face_warnings(&self) -> Vec<String> {
        let Some((axis, g)) = self
            .gravity
            .iter()
            .copied()
            .enumerate()
            .max_by(|a, b| a.1.abs().total_cmp(&b.1.abs()))
            .filter(|(_, g)| *g != 0.0)
        else {
            return Vec::new();
        };
        let up = 2 * axis + usize::from(g < 0.0);
        self.bodies
            .iter()
            .filter_map(|b| {
                let wall = b.wall.as_ref().filter(|w| w.container)?;
                let open: Vec<String> = (0..2 * self.dim)
                    .filter(|&s| wall.open[s])
                    .map(side_label)
                    .collect();
                (!open.is_empty() && !wall.open[up]).then(|| {
                    format!(
                        "warning: body `{}`: open = [{}] under forces.gravity, but the face up against gravity is {}: the fluid can pour out of the open face (in 3D `top` is y+ and `back` z+)",
                        b.name,
                        open.join(", "),
                        side_label(up)
                    )
                })
            })
            .collect()
    }

    /// The smallest and the largest thermal diffusivity k / (rho c) of the material bodies
    /// (v1: `[material]`'s): the time scales of a heat case.
    pub fn diffusivity_range(&self) -> (f64, f64) {
        let materials = self
            .bodies
            .iter()
            .filter(|b| b.kind.is_material())
            .map(|b| b.material.diffusivity());
        let one = self.material.diffusivity();
        materials.fold((one, one), |(lo, hi), a| (lo.min(a), hi.max(a)))
    }

    /// The smallest extent of the domain: the length scale L of the steady residual.
    pub fn smallest_extent(&self) -> f64 {
        (0..self.dim)
            .map(|k| self.domain.extent(k))
            .fold(f64::INFINITY, f64::min)
    }
}

/// Rewrites serde's "unknown field" message to suggest the nearest valid key.
fn explain(msg: &str) -> String {
    let Some(start) = msg.find("unknown field `") else {
        return msg.to_string();
    };
    let rest = &msg[start + "unknown field `".len()..];
    let Some(end) = rest.find('`') else {
        return msg.to_string();
    };
    let unknown = &rest[..end];
    let expected: Vec<&str> = rest
        .split('`')
        .skip(2)
        .step_by(2)
        .filter(|s| !s.is_empty())
        .collect();
    match expected
        .iter()
        .map(|k| (edit_distance(unknown, k), *k))
        .min()
    {
        Some((d, best)) if d <= 2.max(unknown.len() / 3) => {
            format!("{msg}\n  did you mean `{best}`?")
        }
        _ => msg.to_string(),
    }
}

/// Levenshtein distance, for key suggestions.
fn edit_distance(a: &str, b: &str) -> usize {
    let b: Vec<char> = b.chars().collect();
    let mut prev: Vec<usize> = (0..=b.len()).collect();
    for (i, ca) in a.chars().enumerate() {
        let mut cur = vec![i + 1; b.len() + 1];
        for (j, &cb) in b.iter().enumerate() {
            cur[j + 1] = (prev[j] + (ca != cb) as usize)
                .min(prev[j + 1] + 1)
                .min(cur[j] + 1);
        }
        prev = cur;
    }
    prev[b.len()]
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_scheme_is_found_again_by_its_index() {
        for scheme in [Scheme::Sph, Scheme::Cspm, Scheme::Fpm, Scheme::Dfpm] {
            assert_eq!(Scheme::from_index(scheme as u8), scheme);
        }
    }

    const MINIMAL: &str = r#"
name = "t"
physics = "heat"
[domain]
min = [0.0, 0.0]
max = [1.0, 0.5]
[particles]
dx = 0.1
[time]
end = 1.0
"#;

    #[test]
    fn defaults_fill_a_minimal_case() {
        let c = Case::parse(MINIMAL, "t.toml", &[]).unwrap();
        assert_eq!(c.dim, 2);
        assert_eq!(c.kernel, KernelKind::Cubic);
        assert!((c.h - 0.12).abs() < 1e-15);
        assert_eq!(c.boundary_layers, 3);
        assert!(c.sides.iter().all(|s| *s == Side::Insulated));
        assert_eq!(c.lattice_counts(), vec![10, 5]);
        assert_eq!(c.output.dir, PathBuf::from("out/t"));
        assert_eq!(crate::setup::lattice::estimated_particles(&c), 16 * 11);
    }

    #[test]
    fn overrides_apply_on_top_of_the_file() {
        let o = [Override::parse("particles.dx=0.05").unwrap()];
        let c = Case::parse(MINIMAL, "t.toml", &o).unwrap();
        assert_eq!(c.dx, 0.05);
    }

    #[test]
    fn unknown_keys_suggest_the_nearest() {
        let text = MINIMAL.replace("dx = 0.1", "dxx = 0.1\ndx = 0.1");
        let e = Case::parse(&text, "t.toml", &[]).unwrap_err().to_string();
        assert!(e.contains("unknown field `dxx`"), "{e}");
        assert!(e.contains("did you mean `dx`?"), "{e}");
        assert!(e.contains("line 8"), "{e}");
    }

    #[test]
    fn value_rules_name_the_key() {
        for (set, key) in [
            ("particles.dx=-1.0", "particles.dx"),
            ("particles.dx=0.3", "whole multiple of dx"),
            ("domain.max=[1.0]", "domain.max"),
            ("time.end=0.0", "time.end"),
            ("boundary.left.type=periodic", "both opposite sides"),
            ("boundary.left.type=wall", "boundary.left.type"),
            ("boundary.front.type=insulated", "boundary.front"),
            ("particles.jitter=0.7", "particles.jitter"),
            ("particles.kernel=gauss", "particles.kernel"),
            ("name=\"a/b\"", "name"),
        ] {
            let o = [Override::parse(set).unwrap()];
            let e = Case::parse(MINIMAL, "t.toml", &o).unwrap_err();
            assert!(matches!(e, Error::Input(_)));
            assert!(e.to_string().contains(key), "--set {set}: {e}");
        }
    }

    /// The disorder remedy by rule (docs/case-format.md): an enclosed flow of bodies takes the
    /// transport velocity unless it asks for shifting; a v1 case and a free surface take none;
    /// without it a background pressure goes to the pressure gradient; two remedies, a
    /// background pressure or the transport velocity under a free surface and a background
    /// pressure with EDAC are errors naming the key.
    #[test]
    fn the_disorder_remedy_follows_the_rule_and_refuses_what_cannot_be() {
        let bundled = |name: &str| crate::base::bundled::Bundled::find(name).unwrap().text;
        let parse = |name: &str, set: &[&str]| {
            let o: Vec<Override> = set.iter().map(|s| Override::parse(s).unwrap()).collect();
            Case::parse(bundled(name), name, &o)
        };
        let disorder = |name: &str, set: &[&str]| parse(name, set).unwrap().disorder;
        assert_eq!(
            disorder("cavity-100", &[]),
            Disorder::TransportVelocity(100.0)
        );
        assert_eq!(
            disorder("cavity-100", &["particles.background_pressure=25.0"]),
            Disorder::TransportVelocity(25.0)
        );
        assert_eq!(
            disorder("cavity-100", &["particles.shifting=2.0"]),
            Disorder::Shifting(2.0)
        );
        assert_eq!(
            disorder("cavity-100", &["particles.transport_velocity=false"]),
            Disorder::None
        );
        // without the transport velocity p_b goes to the pressure gradient
        let shifted = parse(
            "cavity-100",
            &[
                "particles.shifting=2.0",
                "particles.background_pressure=5.0",
            ],
        )
        .unwrap();
        assert_eq!(
            (shifted.disorder, shifted.background_pressure),
            (Disorder::Shifting(2.0), 5.0)
        );
        assert_eq!(parse("cavity-100", &[]).unwrap().background_pressure, 0.0);
        // the density: summed with the transport velocity, by continuity otherwise unless asked
        let density = |name: &str, set: &[&str]| parse(name, set).unwrap().density;
        assert_eq!(density("cavity-100", &[]), Density::Summation);
        assert_eq!(
            density("cavity-100", &["particles.shifting=2.0"]),
            Density::Continuity
        );
        assert_eq!(
            density(
                "cavity-100",
                &["particles.shifting=2.0", "particles.density=\"summation\""]
            ),
            Density::Summation
        );
        assert_eq!(density("still-tank", &[]), Density::Continuity);
        assert_eq!(disorder("taylor-couette", &[]), Disorder::Shifting(2.0));
        assert_eq!(disorder("poiseuille", &[]), Disorder::None);
        assert_eq!(disorder("still-tank", &[]), Disorder::None);
        for (name, set, key) in [
            (
                "cavity-100",
                &[
                    "particles.shifting=2.0",
                    "particles.transport_velocity=true",
                ][..],
                "give one",
            ),
            (
                "still-tank",
                &["particles.background_pressure=5.0"],
                "particles.background_pressure",
            ),
            (
                "cavity-100",
                &[
                    "particles.transport_velocity=false",
                    "particles.pressure=\"edac\"",
                    "particles.background_pressure=5.0",
                ],
                "particles.background_pressure",
            ),
            (
                "cavity-100",
                &["particles.background_pressure=-1.0"],
                "particles.background_pressure",
            ),
            (
                "still-tank",
                &["particles.transport_velocity=true"],
                "particles.transport_velocity",
            ),
            (
                "still-tank",
                &["particles.density=\"summation\""],
                "particles.density",
            ),
            (
                "cavity-100",
                &["particles.density=\"continuity\""],
                "particles.density",
            ),
            (
                "cavity-100",
                &[
                    "particles.shifting=2.0",
                    "particles.density=\"summation\"",
                    "particles.density_diffusion=0.1",
                ],
                "particles.density_diffusion",
            ),
        ] {
            let e = parse(name, set).unwrap_err();
            assert!(matches!(e, Error::Input(_)));
            assert!(e.to_string().contains(key), "{name} {set:?}: {e}");
        }
    }

    #[test]
    fn region_emptiness_matches_the_lattice_without_building_it() {
        // Edges on a centre (0.05, 0.15...), between centres, outside the lattice's reach.
        let edges = [0.0, 0.05, 0.1, 0.149, 0.15, 0.151, 0.45, 0.5];
        for &lo in &edges {
            for &hi in edges.iter().filter(|&&hi| hi > lo) {
                let o = [Override::parse(&format!(
                    "region=[{{min = [{lo}, 0.0], max = [{hi}, 0.5]}}]"
                ))
                .unwrap()];
                let c = Case::parse(MINIMAL, "t.toml", &o);
                let built = match &c {
                    Ok(c) => crate::setup::lattice::material_lattice::<2>(c).len(),
                    Err(_) => 0,
                };
                assert_eq!(c.is_ok(), built > 0, "region x in [{lo}, {hi}]");
            }
        }
    }

    #[test]
    fn the_particle_limit_counts_boundary_layers() {
        let c = Case::parse(MINIMAL, "t.toml", &[]).unwrap();
        let padded = crate::setup::lattice::estimated_particles(&c);
        c.check_particle_limit(padded).unwrap();
        let e = c.check_particle_limit(padded - 1).unwrap_err().to_string();
        assert!(
            e.contains("up to 176 particles") && e.contains("limit of 175"),
            "{e}"
        );
    }

    #[test]
    fn edit_distance_counts_edits() {
        assert_eq!(edit_distance("dxx", "dx"), 1);
        assert_eq!(edit_distance("kernal", "kernel"), 1);
        assert_eq!(edit_distance("", "abc"), 3);
    }
}
