//! The bundled cases, compiled into the binary so that `sph cases` and `sph validate` work
//! from any folder. The files in cases/ are the same text.

/// A bundled case: its file name stem and its text.
pub struct Bundled {
    pub name: &'static str,
    pub text: &'static str,
}

/// `bundled!["a", "b"]`: the cases cases/a.toml, cases/b.toml, named by their stems.
macro_rules! bundled {
    ($($name:literal),* $(,)?) => {
        &[$(Bundled { name: $name, text: include_str!(concat!("../../cases/", $name, ".toml")) }),*]
    };
}

pub const CASES: &[Bundled] = bundled![
    "heat-plate",
    "heat-source",
    "poiseuille",
    "couette",
    "poiseuille-pysph",
    "poiseuille-3d",
    "heat-disc",
    "heat-annulus",
    "two-slab",
    "contact",
    "wall-between-fluids",
    "heated-cavity-1e3",
    "heated-cavity-1e4",
    "heated-cavity-1e5",
    "oscillating-plate",
    "beam-gravity",
    "floating-box",
    "water-on-plate",
    "elastic-gate",
    "turek-hron-fsi2",
    "taylor-couette",
    "pipe",
    "heat-torus",
    "still-tank",
    "dam-break",
    "dam-break-dsph",
    "dam-break-3d",
    "cavity-100",
    "cavity-1000",
    "cylinder-20",
    "cylinder-100",
    "taylor-green",
];

/// Where a bundled case's files are looked up: the name stands for `ASSETS`, compiled in, so
/// that a bundled case with an STL mesh runs from any folder.
pub const ASSET_DIR: &str = "<bundled cases>";

/// The files bundled cases read, by their name in the case text.
pub const ASSETS: &[(&str, &[u8])] = &[("torus.stl", include_bytes!("../../cases/torus.stl"))];

/// The bytes of bundled file `name`.
pub fn asset(name: &str) -> Option<&'static [u8]> {
    ASSETS.iter().find(|(n, _)| *n == name).map(|(_, b)| *b)
}

impl Bundled {
    /// The first comment line of the file: what the case shows.
    pub fn description(&self) -> &'static str {
        self.text
            .lines()
            .find_map(|l| l.strip_prefix("# "))
            .unwrap_or("")
    }

    pub fn find(name: &str) -> Option<&'static Bundled> {
        CASES.iter().find(|c| c.name == name)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_case_file_is_bundled_and_valid() {
        let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("cases");
        let mut files: Vec<String> = std::fs::read_dir(dir)
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
            .filter_map(|f| f.strip_suffix(".toml").map(str::to_string))
            .collect();
        files.sort();
        let mut names: Vec<String> = CASES.iter().map(|c| c.name.to_string()).collect();
        names.sort();
        assert_eq!(files, names);
        for c in CASES {
            crate::Case::parse(c.text, c.name, &[]).unwrap();
            assert!(!c.description().is_empty(), "{} has no header line", c.name);
        }
    }
}
