//! `--set KEY=VALUE` overrides: a dotted key and a TOML value, applied on top of the case file.

use crate::base::error::{Error, Result};

/// One parsed `--set` argument.
#[derive(Debug, Clone, PartialEq)]
pub struct Override {
    pub path: Vec<String>,
    pub value: toml::Value,
}

impl Override {
    /// Parses `KEY=VALUE`. VALUE is read as TOML (`0.01`, `[1.0, 0.0]`, `"cspm"`, `true`); a
    /// bare word that is not valid TOML is taken as a string, so `scheme=cspm` works.
    pub fn parse(arg: &str) -> Result<Self> {
        let (key, raw) = arg.split_once('=').ok_or_else(|| {
            Error::input(format!(
                "--set {arg:?}: expected KEY=VALUE, for example --set particles.dx=0.0125"
            ))
        })?;
        let key = key.trim();
        let path: Vec<String> = key.split('.').map(|s| s.trim().to_string()).collect();
        if path.iter().any(|p| p.is_empty()) {
            return Err(Error::input(format!(
                "--set {arg:?}: the key {key:?} has an empty part; write a dotted key such as time.end"
            )));
        }
        let raw = raw.trim();
        let value = match toml::from_str::<toml::Table>(&format!("v = {raw}")) {
            Ok(mut t) => t.remove("v").expect("the key v was just written"),
            Err(_) => toml::Value::String(raw.to_string()),
        };
        Ok(Override { path, value })
    }

    /// The `KEY=VALUE` argument that parses back to this override (the value as TOML).
    pub fn to_arg(&self) -> String {
        format!("{}={}", self.path.join("."), self.value)
    }

    /// Sets the value in `table`, creating intermediate tables as needed.
    pub fn apply(&self, table: &mut toml::Table) -> Result<()> {
        let key = self.path.join(".");
        let (last, parents) = self.path.split_last().expect("paths are never empty");
        let mut current = table;
        for (depth, part) in parents.iter().enumerate() {
            let entry = current
                .entry(part.clone())
                .or_insert_with(|| toml::Value::Table(toml::Table::new()));
            current = match entry {
                toml::Value::Table(t) => t,
                other => {
                    return Err(Error::input(format!(
                        "--set {key}: `{}` is a {}, not a table, so it has no key `{}`",
                        parents[..=depth].join("."),
                        other.type_str(),
                        self.path[depth + 1]
                    )));
                }
            };
        }
        current.insert(last.clone(), self.value.clone());
        Ok(())
    }
}

/// Serialised as its `KEY=VALUE` argument (`to_arg`) and read back through `parse`, the
/// round trip `sph run --set` makes: a `toml::Value` needs a self-describing format to
/// deserialise, and the compact binary one of checkpoints is not.
impl serde::Serialize for Override {
    fn serialize<S: serde::Serializer>(
        &self,
        serializer: S,
    ) -> std::result::Result<S::Ok, S::Error> {
        serializer.serialize_str(&self.to_arg())
    }
}

impl<'de> serde::Deserialize<'de> for Override {
    fn deserialize<D: serde::Deserializer<'de>>(
        deserializer: D,
    ) -> std::result::Result<Self, D::Error> {
        let arg = String::deserialize(deserializer)?;
        Override::parse(&arg).map_err(serde::de::Error::custom)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn values_are_toml_and_bare_words_are_strings() {
        let o = Override::parse("particles.dx=0.0125").unwrap();
        assert_eq!(o.path, ["particles", "dx"]);
        assert_eq!(o.value, toml::Value::Float(0.0125));
        let o = Override::parse("boundary.top.velocity=[5e-5, 0.0]").unwrap();
        assert_eq!(o.value.as_array().unwrap().len(), 2);
        let o = Override::parse("particles.scheme=\"cspm\"").unwrap();
        assert_eq!(o.value, toml::Value::String("cspm".into()));
        let o = Override::parse("particles.scheme=cspm").unwrap();
        assert_eq!(o.value, toml::Value::String("cspm".into()));
    }

    #[test]
    fn malformed_overrides_are_refused() {
        assert!(Override::parse("particles.dx").is_err());
        assert!(Override::parse("particles..dx=1").is_err());
        let mut t: toml::Table = toml::from_str("name = \"a\"").unwrap();
        let o = Override::parse("name.x=1").unwrap();
        let e = o.apply(&mut t).unwrap_err().to_string();
        assert!(e.contains("`name` is a string"), "{e}");
    }

    #[test]
    fn arguments_round_trip() {
        for arg in [
            "particles.dx=0.0125",
            "boundary.top.velocity=[5e-5, 0.1]",
            "particles.scheme=cspm",
            "output.vtk=false",
            "analytic.terms=12",
            "time.end=nan",
        ] {
            let o = Override::parse(arg).unwrap();
            let back = Override::parse(&o.to_arg()).unwrap();
            assert_eq!(back.path, o.path, "{arg}");
            assert_eq!(back.value.to_string(), o.value.to_string(), "{arg}");
        }
    }

    #[test]
    fn apply_creates_tables() {
        let mut t = toml::Table::new();
        Override::parse("time.end=2.0")
            .unwrap()
            .apply(&mut t)
            .unwrap();
        assert_eq!(t["time"]["end"].as_float(), Some(2.0));
    }
}
