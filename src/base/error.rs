//! Library errors. Two families matter to a user: bad input (exit status 2) and a run that
//! failed (exit status 1).

use std::path::PathBuf;

#[derive(Debug, thiserror::Error)]
pub enum Error {
    /// The case file or a `--set` override is wrong: the message names the key.
    #[error("{0}")]
    Input(String),

    /// The run went unstable; the last good state was written to `saved` (a run; a benchmark
    /// writes nothing).
    #[error("{message}{}", saved.as_ref().map(|s| format!("\nlast good state written to {}", s.display())).unwrap_or_default())]
    Unstable {
        message: String,
        saved: Option<PathBuf>,
    },

    /// The steady solve's linear solver did not reach its tolerance.
    #[error("{0}")]
    Solver(String),

    /// Stopped on request (SIGINT) after a step; the run can continue from `checkpoint`.
    #[error("interrupted at step {step} (t = {time:.6e}); checkpoint written to {}\ncontinue with: sph resume {}", checkpoint.display(), checkpoint.parent().unwrap_or(std::path::Path::new(".")).display())]
    Interrupted {
        step: u64,
        time: f64,
        checkpoint: PathBuf,
    },

    /// Reading or writing a file failed.
    #[error("{}: {source}", path.display())]
    Io {
        path: PathBuf,
        #[source]
        source: std::io::Error,
    },
}

impl Error {
    pub fn input(msg: impl Into<String>) -> Self {
        Error::Input(msg.into())
    }

    pub fn io(path: impl Into<PathBuf>, source: std::io::Error) -> Self {
        Error::Io {
            path: path.into(),
            source,
        }
    }

    /// The process exit status this error maps to (docs/case-format.md, Exit status: 1 run
    /// failed, 2 bad input; 130 interrupted, the shell's code for SIGINT).
    pub fn exit_code(&self) -> i32 {
        match self {
            Error::Input(_) => 2,
            Error::Unstable { .. } | Error::Solver(_) | Error::Io { .. } => 1,
            Error::Interrupted { .. } => 130,
        }
    }
}

pub type Result<T> = std::result::Result<T, Error>;

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn an_instability_names_its_saved_state_only_when_there_is_one() {
        let run = Error::Unstable {
            message: "run went unstable".into(),
            saved: Some(PathBuf::from("out/failed.csv")),
        };
        assert_eq!(
            run.to_string(),
            "run went unstable\nlast good state written to out/failed.csv"
        );
        let bench = Error::Unstable {
            message: "benchmark went unstable".into(),
            saved: None,
        };
        assert_eq!(bench.to_string(), "benchmark went unstable");
        assert_eq!((run.exit_code(), bench.exit_code()), (1, 1));
    }
}
