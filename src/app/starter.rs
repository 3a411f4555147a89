//! `sph new`: a commented starter case file with every key, for heat (the plate problem) or
//! fluid (Poiseuille flow), that `sph check` accepts and `sph run` solves in a few seconds.

use std::io::Write as _;
use std::path::Path;

use crate::base::error::{Error, Result};
use crate::case::{Case, Physics};

/// A key's line in the starter: set, or written commented out at its default (or an example
/// value) because this physics does not read it or the default is what most cases want.
#[derive(Clone, Copy)]
enum Line {
    Set(&'static str),
    Off(&'static str),
}
use Line::{Off, Set};

struct Key {
    name: &'static str,
    heat: Line,
    fluid: Line,
    comment: &'static str,
}

struct Table {
    /// `[header]`; `None` for the top-level keys.
    header: Option<&'static str>,
    /// Optional tables are written commented out, header included.
    optional: bool,
    keys: &'static [Key],
}

const fn key(name: &'static str, heat: Line, fluid: Line, comment: &'static str) -> Key {
    Key {
        name,
        heat,
        fluid,
        comment,
    }
}

/// `{name}` in a value is replaced by the case name.
const TABLES: &[Table] = &[
    Table {
        header: None,
        optional: false,
        keys: &[
            key(
                "name",
                Set("\"{name}\""),
                Set("\"{name}\""),
                "names the default output folder out/<name>",
            ),
            key(
                "physics",
                Set("\"heat\""),
                Set("\"fluid\""),
                "\"heat\" (conduction) | \"fluid\" (weakly compressible flow)",
            ),
            key(
                "materials",
                Off("{}"),
                Off("{}"),
                "named materials for bodies: [materials.<name>] tables, every key of [material]",
            ),
        ],
    },
    Table {
        header: Some("domain"),
        optional: false,
        keys: &[
            key(
                "min",
                Set("[0.0, 0.0]"),
                Set("[0.0, 0.0]"),
                "lower corner of the box the material fills, m (3 components in 3D)",
            ),
            key(
                "max",
                Set("[1.0, 1.0]"),
                Set("[0.5e-3, 1.0e-3]"),
                "upper corner, m",
            ),
        ],
    },
    Table {
        header: Some("particles"),
        optional: false,
        keys: &[
            key(
                "dx",
                Set("0.05"),
                Set("5e-5"),
                "lattice spacing, m; each side of the box a whole multiple of it",
            ),
            key(
                "kernel",
                Set("\"cubic\""),
                Set("\"cubic\""),
                "\"cubic\" | \"quintic\" | \"wendland-c2\"; default \"cubic\" (\"quintic\" under a free surface)",
            ),
            key(
                "h_ratio",
                Off("1.2"),
                Off("1.2"),
                "h = h_ratio dx; default 1.2 cubic, 1.0 quintic, 1.5 wendland-c2",
            ),
            key(
                "scheme",
                Set("\"sph\""),
                Set("\"sph\""),
                "\"sph\" | \"cspm\" | \"fpm\" | \"dfpm\"; default \"sph\"",
            ),
            key(
                "jitter",
                Set("0.0"),
                Set("0.0"),
                "random shift of interior particles, fraction of dx (< 0.5); default 0",
            ),
            key(
                "relax_steps",
                Off("0"),
                Off("200"),
                "fluid of bodies, no gravity: steps packing the particles before t = 0 (with jitter); default 0",
            ),
            key(
                "seed",
                Set("1"),
                Set("1"),
                "random seed for jitter; default 1",
            ),
            key(
                "reorder",
                Off("true"),
                Off("true"),
                "fluid: store particles in cell order at each list rebuild (speed only); default true",
            ),
            key(
                "boundary_layers",
                Off("3"),
                Off("3"),
                "layers outside each non-periodic side; default: what the kernel support needs",
            ),
            key(
                "shifting",
                Off("0.0"),
                Off("0.0"),
                "fluid: particle shifting coefficient A (Skillen et al. 2013: 2); default 0",
            ),
            key(
                "transport_velocity",
                Off("false"),
                Off("false"),
                "fluid: transport-velocity formulation (Adami et al. 2013); default true for an enclosed flow of bodies",
            ),
            key(
                "background_pressure",
                Off("100.0"),
                Off("100.0"),
                "fluid: background pressure p_b, Pa: the transport velocity's (default rho0 c0^2), else added in the pressure gradient (default 0; a few rho0 U^2)",
            ),
            key(
                "density",
                Off("\"continuity\""),
                Off("\"continuity\""),
                "fluid: \"continuity\" (Eq. 4) | \"summation\" (no free surface); default \"summation\" with transport_velocity",
            ),
            key(
                "density_diffusion",
                Off("0.0"),
                Off("0.0"),
                "fluid: density diffusion delta; default 0.1 under a free surface (gravity), 0 otherwise",
            ),
            key(
                "density_diffusion_model",
                Off("\"molteni\""),
                Off("\"molteni\""),
                "fluid: \"molteni\" | \"fourtakas\" (gravity: the default) | \"antuono\" (delta-SPH)",
            ),
            key(
                "pressure",
                Off("\"eos\""),
                Off("\"eos\""),
                "fluid: \"eos\" (equation of state) | \"edac\" (Ramachandran & Puri 2019; enclosed flows); default \"eos\"",
            ),
            key(
                "edac_alpha",
                Off("0.5"),
                Off("0.5"),
                "fluid with pressure = \"edac\": damping alpha, nu_e = alpha h c0 / 8; default 0.5",
            ),
            key(
                "artificial_viscosity",
                Off("0.0"),
                Off("0.0"),
                "fluid: Monaghan's alpha; default 0.02 under a free surface, 0 otherwise",
            ),
            key(
                "wall_repulsion",
                Off("0.0"),
                Off("0.0"),
                "fluid: r0 / dx of the repulsive wall force; default 0.55 (2D) or 0.9 (3D) under a free surface, 0 otherwise",
            ),
            key(
                "max_lost",
                Off("0.0"),
                Off("0.0"),
                "fluid: fraction of the fluid that may leave the domain; default 0.01 under a free surface, 0 otherwise",
            ),
            key(
                "wall_velocity",
                Off("\"mirror\""),
                Off("\"mirror\""),
                "walls of any shape, no-slip viscous velocity: \"mirror\" (mirror point) | \"adami\" | \"morris\"",
            ),
            key(
                "viscous_laplacian",
                Off("\"scalar\""),
                Off("\"scalar\""),
                "fluid, fpm and dfpm: the viscous Laplacian's form, \"scalar\" (pair loop) | \"second-order\" (the scheme's own, a pass of its own)",
            ),
            key(
                "hourglass",
                Off("0.0"),
                Off("0.0"),
                "elastic: alpha of Ganzenmueller's hourglass control; default 0",
            ),
            key(
                "elastic_gradient",
                Off("\"quadratic\""),
                Off("\"quadratic\""),
                "elastic: the corrected gradient, exact for \"quadratic\" (default) | \"linear\" fields",
            ),
            key(
                "elastic_quadrature",
                Off("\"cell\""),
                Off("\"cell\""),
                "elastic: a particle's strain energy over its cell, \"cell\" (default, with its strain gradient) | \"nodal\"",
            ),
            key(
                "elastic_clamp",
                Off("\"reflected\""),
                Off("\"reflected\""),
                "elastic: a clamp \"reflected\" (default, rigid, the free field continued across its face) | \"held\" (its particles at u = 0)",
            ),
        ],
    },
    Table {
        header: Some("boundary.bottom"),
        optional: false,
        keys: &[
            key(
                "type",
                Set("\"dirichlet\""),
                Set("\"wall\""),
                "heat: \"dirichlet\" | \"insulated\"; fluid: \"wall\"; both: \"periodic\"",
            ),
            key(
                "temperature",
                Set("1.0"),
                Off("0.0"),
                "dirichlet: the side's temperature, K; default 0",
            ),
            key(
                "velocity",
                Off("[0.0, 0.0]"),
                Off("[0.0, 0.0]"),
                "wall: its tangential speed, m/s; default at rest",
            ),
        ],
    },
    Table {
        header: Some("boundary.top"),
        optional: false,
        keys: &[
            key(
                "type",
                Set("\"dirichlet\""),
                Set("\"wall\""),
                "an omitted side is \"insulated\" (heat) or a resting \"wall\" (fluid)",
            ),
            key("temperature", Set("0.0"), Off("0.0"), "K"),
        ],
    },
    Table {
        header: Some("boundary.left"),
        optional: false,
        keys: &[
            key(
                "type",
                Set("\"dirichlet\""),
                Set("\"periodic\""),
                "\"periodic\" goes on both opposite sides",
            ),
            key("temperature", Set("0.0"), Off("0.0"), "K"),
        ],
    },
    Table {
        header: Some("boundary.right"),
        optional: false,
        keys: &[
            key(
                "type",
                Set("\"dirichlet\""),
                Set("\"periodic\""),
                "3D adds the sides front and back",
            ),
            key("temperature", Set("0.0"), Off("0.0"), "K"),
        ],
    },
    Table {
        header: Some("material"),
        optional: false,
        keys: &[
            key(
                "density",
                Set("1.0"),
                Set("1000.0"),
                "reference density rho0, kg/m^3; default 1000",
            ),
            key(
                "kinematic_viscosity",
                Off("1e-6"),
                Set("1e-6"),
                "fluid: nu, m^2/s; default 1e-6",
            ),
            key(
                "sound_speed",
                Off("1.25e-4"),
                Set("1.25e-4"),
                "fluid, required: numerical sound speed c0, m/s, ~10x the top speed",
            ),
            key(
                "equation_of_state",
                Off("\"linear\""),
                Set("\"linear\""),
                "fluid: \"linear\" | \"tait\"; default \"linear\"",
            ),
            key(
                "conductivity",
                Set("1.0"),
                Off("1.0"),
                "heat: k, W/(m K), default 1; on a fluid: it carries a temperature",
            ),
            key(
                "specific_heat",
                Set("1.0"),
                Off("1.0"),
                "heat: c, J/(kg K); default 1",
            ),
            key(
                "heat_source",
                Set("0.0"),
                Off("0.0"),
                "heat: Q, W/m^3; default 0",
            ),
            key(
                "initial_temperature",
                Set("0.0"),
                Off("0.0"),
                "heat: K; default 0",
            ),
            key(
                "thermal_expansion",
                Off("2.1e-4"),
                Off("2.1e-4"),
                "fluid with conductivity: Boussinesq beta, 1/K, in place of gravity; default none",
            ),
            key(
                "reference_temperature",
                Off("293.15"),
                Off("293.15"),
                "fluid with conductivity: T_ref of the buoyancy, K; default initial_temperature",
            ),
            key(
                "youngs_modulus",
                Off("2e6"),
                Off("2e6"),
                "elastic (required): E, Pa",
            ),
            key(
                "poisson_ratio",
                Off("0.3975"),
                Off("0.3975"),
                "elastic (required): nu, -1 < nu < 0.5",
            ),
            key(
                "constitutive",
                Off("\"neo-hookean\""),
                Off("\"neo-hookean\""),
                "elastic: \"neo-hookean\" (default) | \"saint-venant-kirchhoff\"",
            ),
        ],
    },
    Table {
        header: Some("forces"),
        optional: false,
        keys: &[
            key(
                "body",
                Off("[0.0, 0.0]"),
                Set("[1e-4, 0.0]"),
                "body force per unit mass, m/s^2; default none",
            ),
            key(
                "gravity",
                Off("[0.0, -9.81]"),
                Off("[0.0, -9.81]"),
                "gravity, m/s^2, beside the body force; default none",
            ),
        ],
    },
    Table {
        header: Some("time"),
        optional: false,
        keys: &[
            key(
                "end",
                Set("5.0"),
                Set("0.5"),
                "end time, s (a pseudo-time limit for steady heat cases)",
            ),
            key(
                "cfl",
                Set("0.25"),
                Set("0.25"),
                "safety factor on every stability limit; default 0.25",
            ),
            key(
                "adaptive",
                Off("false"),
                Off("false"),
                "fluid: Monaghan & Kos's step from the state; default true under a free surface",
            ),
            key(
                "dt",
                Set("0.0"),
                Set("0.0"),
                "> 0: a fixed step, s, instead of the automatic one; default 0",
            ),
            key(
                "steady_tolerance",
                Set("1e-6"),
                Set("0.0"),
                "> 0: stop once the scaled residual is below it; default 0",
            ),
            key(
                "method",
                Off("\"explicit\""),
                Off("\"explicit\""),
                "\"explicit\" (march in time) | \"steady\" (heat only: solve the steady state directly); default \"explicit\"",
            ),
            key(
                "integrator",
                Off("\"auto\""),
                Off("\"auto\""),
                "fluid: \"auto\" | \"verlet\" | \"kick-drift-kick\" (one pair pass a step, where viscosity damps sound); default \"auto\"",
            ),
            key(
                "solver_tolerance",
                Off("1e-12"),
                Off("1e-12"),
                "time.method = \"steady\": relative residual of the linear solve; default 1e-12",
            ),
        ],
    },
    Table {
        header: Some("output"),
        optional: false,
        keys: &[
            key(
                "dir",
                Off("\"out/{name}\""),
                Off("\"out/{name}\""),
                "output folder (--out overrides); default out/<name>",
            ),
            key(
                "interval",
                Set("0.0"),
                Set("0.1"),
                "a VTK snapshot every this much time, s; 0: final state only",
            ),
            key(
                "vtk",
                Set("true"),
                Set("true"),
                "write <name>_NNNNNN.vtu and <name>.pvd; default true",
            ),
            key(
                "plots",
                Set("true"),
                Set("true"),
                "draw profile.png, field.png, error.png; default true",
            ),
            key(
                "checkpoint_interval",
                Set("0.0"),
                Set("0.0"),
                "write checkpoint.bin every this much time, s (sph resume DIR); 0: never",
            ),
        ],
    },
    Table {
        header: Some("[region]"),
        optional: true,
        keys: &[
            key(
                "min",
                Set("[0.0, 0.0]"),
                Set("[0.0, 0.0]"),
                "repeatable: fill only these boxes with material, m",
            ),
            key(
                "max",
                Set("[0.5, 1.0]"),
                Set("[0.5e-3, 0.5e-3]"),
                "(no [analytic] solution then)",
            ),
        ],
    },
    Table {
        header: Some("[body]"),
        optional: true,
        keys: &[
            key(
                "name",
                Set("\"tank\""),
                Set("\"tank\""),
                "contract v2, repeatable: a body; unique name",
            ),
            key(
                "kind",
                Set("\"wall\""),
                Set("\"wall\""),
                "\"fluid\" | \"solid\" | \"wall\"",
            ),
            key(
                "material",
                Set("\"water\""),
                Set("\"water\""),
                "a [materials.<name>]; default [material]",
            ),
            key(
                "shape",
                Set("{ type = \"box\", min = [0.0, 0.0], max = [1.0, 1.0] }"),
                Set("{ type = \"box\", min = [0.0, 0.0], max = [1.0, 1.0] }"),
                "box circle sphere cylinder polygon mesh union intersection difference",
            ),
            key(
                "container",
                Set("true"),
                Set("true"),
                "wall: the shell outside the shape; default false",
            ),
            key(
                "open",
                Set("[\"top\"]"),
                Set("[\"top\"]"),
                "container box: faces left open",
            ),
            key(
                "slip",
                Set("false"),
                Set("false"),
                "wall: free-slip; default false (no-slip)",
            ),
            key(
                "velocity",
                Set("[0.0, 0.0]"),
                Set("[0.0, 0.0]"),
                "wall: surface velocity, numbers or expressions in t; inflow: expressions in x, y, z, t",
            ),
            key(
                "angular_velocity",
                Set("0.0"),
                Set("0.0"),
                "wall: rad/s about center (3D: a vector)",
            ),
            key(
                "center",
                Set("[0.5, 0.5]"),
                Set("[0.5, 0.5]"),
                "wall: centre of rotation; default the shape's",
            ),
            key(
                "moves",
                Set("false"),
                Set("false"),
                "true: the wall's particles move with velocity and angular_velocity (a piston, a paddle)",
            ),
            key(
                "temperature",
                Set("1.0"),
                Set("1.0"),
                "wall: Dirichlet surface temperature",
            ),
            key(
                "heat_flux",
                Set("0.0"),
                Set("0.0"),
                "wall: W/m^2 into the material (instead of temperature)",
            ),
            key(
                "pressure",
                Set("0.0"),
                Set("0.0"),
                "outflow: the prescribed pressure, Pa; default 0",
            ),
            key(
                "non_reflecting",
                Off("true"),
                Off("true"),
                "outflow: let sound waves out (Thompson 1987); default false, held at pressure",
            ),
            key(
                "clamp",
                Off("{ type = \"box\", min = [0.0, 0.0], max = [0.1, 0.1] }"),
                Off("{ type = \"box\", min = [0.0, 0.0], max = [0.1, 0.1] }"),
                "elastic: a shape whose particles are held in place",
            ),
        ],
    },
    Table {
        header: Some("initial"),
        optional: true,
        keys: &[
            key(
                "velocity",
                Set("[\"0\", \"0\"]"),
                Set("[\"0\", \"0\"]"),
                "with bodies: expressions in x, y, z",
            ),
            key(
                "pressure",
                Set("\"0\""),
                Set("\"0\""),
                "fluid: initial pressure expression, Pa",
            ),
            key(
                "temperature",
                Set("\"0\""),
                Set("\"0\""),
                "heat: initial temperature expression",
            ),
            key(
                "hydrostatic",
                Set("false"),
                Set("false"),
                "fluid under gravity: p = rho0 |g| (s - z); default true under a free surface",
            ),
        ],
    },
    Table {
        header: Some("[observer]"),
        optional: true,
        keys: &[
            key(
                "name",
                Set("\"probe\""),
                Set("\"probe\""),
                "repeatable: writes observers/<name>.csv",
            ),
            key(
                "kind",
                Set("\"point\""),
                Set("\"point\""),
                "\"point\" | \"line\" | \"force\" | \"energy\"",
            ),
            key(
                "at",
                Set("[0.5, 0.5]"),
                Set("[0.5, 0.5]"),
                "point: where, inside the domain",
            ),
            key(
                "quantities",
                Set("[\"T\"]"),
                Set("[\"vx\", \"p\"]"),
                "point, line: p rho vx vy vz speed T",
            ),
            key(
                "interval",
                Set("0.0"),
                Set("0.0"),
                "s between samples; 0: every step",
            ),
            key(
                "from",
                Set("[0.0, 0.5]"),
                Set("[0.0, 0.5]"),
                "line: one end",
            ),
            key(
                "to",
                Set("[1.0, 0.5]"),
                Set("[1.0, 0.5]"),
                "line: the other end",
            ),
            key("points", Set("11"), Set("11"), "line: evenly spaced points"),
            key(
                "body",
                Set("\"tank\""),
                Set("\"tank\""),
                "force: the wall body",
            ),
            key(
                "center",
                Set("[0.5, 0.5]"),
                Set("[0.5, 0.5]"),
                "force: torque centre; default the wall's",
            ),
            key(
                "measure",
                Off("\"balance\""),
                Off("\"balance\""),
                "force: \"surface\" (default) or \"balance\", the momentum balance around a wall at rest",
            ),
            key(
                "axis",
                Set("0"),
                Set("0"),
                "front: the axis of the front, 0 (x) 1 (y) 2 (z)",
            ),
            key(
                "reference",
                Off("\"martin-moyce\""),
                Off("\"martin-moyce\""),
                "front: the experiment drawn beside it (needs length = the column width)",
            ),
            key(
                "length",
                Set("1.0"),
                Set("1.0"),
                "front with reference: the column width; nusselt: reserved",
            ),
            key(
                "delta_t",
                Set("1.0"),
                Set("1.0"),
                "nusselt: reserved, not built yet",
            ),
        ],
    },
    Table {
        header: Some("analytic"),
        optional: false,
        keys: &[
            key(
                "solution",
                Set("\"plate\""),
                Set("\"poiseuille\""),
                "\"plate\" | \"heat-source\" | \"poiseuille\" | \"couette\" | \"none\"",
            ),
            key(
                "terms",
                Set("200"),
                Set("200"),
                "series terms of the exact solution; default 200",
            ),
            key(
                "times",
                Off("[]"),
                Set("[0.1, 0.2]"),
                "flows: extra times u(y) is compared at (profile.csv), s; default none",
            ),
            key(
                "l2_tolerance",
                Off("0.01"),
                Off("0.01"),
                "sph validate fails the case above this L2 error; default none",
            ),
            key(
                "max_tolerance",
                Off("0.02"),
                Off("0.02"),
                "the same for the max error; default none",
            ),
            key(
                "interface_tolerance",
                Off("0.005"),
                Off("0.005"),
                "slabs, contact: the same for the interface temperature's error; default none",
            ),
            key(
                "corner_radius",
                Set("0.1"),
                Off("0.1"),
                "plate: corner zone left out of *_away_from_corners, fraction of width",
            ),
            key(
                "average_from",
                Off("5.0"),
                Off("5.0"),
                "ghia: profiles averaged from this time to the end, s; default time.end / 2",
            ),
            key(
                "interval",
                Off("0.01"),
                Off("0.01"),
                "ghia: seconds between the centreline samples; default L / (100 U)",
            ),
        ],
    },
];

/// The text of a starter case file.
pub fn starter_case(name: &str, physics: Physics) -> String {
    let mut s = format!(
        "# {name}: a starter {} case written by `sph new`: every key, with its default and its meaning.\n\
         # Lines starting with `# key =` are keys left at their default or not read by this physics.\n\
         # Every key, type and unit: docs/case-format.md. Try: sph check {name}.toml; sph run {name}.toml\n",
        physics.name()
    );
    for table in TABLES {
        let off = if table.optional { "# " } else { "" };
        if let Some(h) = table.header {
            s += &format!("\n{off}[{h}]\n");
        }
        for k in table.keys {
            let (commented, value) = match (physics, k.heat, k.fluid) {
                // `sph new` writes heat and fluid starters only.
                (Physics::Heat | Physics::Elastic, Set(v), _) | (Physics::Fluid, _, Set(v)) => {
                    (off, v)
                }
                (Physics::Heat | Physics::Elastic, Off(v), _) | (Physics::Fluid, _, Off(v)) => {
                    ("# ", v)
                }
            };
            let line = format!("{commented}{} = {}", k.name, value.replace("{name}", name));
            s += &format!("{line:<40}# {}\n", k.comment);
        }
    }
    s
}

/// Writes `path` with the starter case `name`; never overwrites an existing file.
pub fn write_starter(path: &Path, name: &str, physics: Physics) -> Result<()> {
    let text = starter_case(name, physics);
    Case::parse(&text, &path.display().to_string(), &[])?;
    let mut file = std::fs::OpenOptions::new()
        .write(true)
        .create_new(true)
        .open(path)
        .map_err(|e| match e.kind() {
            std::io::ErrorKind::AlreadyExists => Error::input(format!(
                "{} already exists; `sph new` does not overwrite a file: choose another name or remove it",
                path.display()
            )),
            _ => Error::io(path, e),
        })?;
    file.write_all(text.as_bytes())
        .map_err(|e| Error::io(path, e))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn both_starters_are_valid_cases() {
        for physics in [Physics::Heat, Physics::Fluid] {
            let text = starter_case("demo", physics);
            let case =
                Case::parse(&text, "demo.toml", &[]).unwrap_or_else(|e| panic!("{e}\n{text}"));
            assert_eq!(case.physics, physics);
            assert_eq!(case.name, "demo");
            assert!(case.analytic.is_some());
        }
    }
}
