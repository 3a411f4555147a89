//! checkpoint.bin: everything a run needs to continue exactly where it stopped (docs/checkpoint.md).
//!
//! Layout, little-endian throughout:
//!
//! ```text
//! magic    8 bytes  "SPHCKPT\0"
//! version  u32      FORMAT_VERSION
//! length   u64      payload bytes
//! checksum u64      FNV-1a (64 bit) of the payload
//! payload           the case source, the evolving state, the run's record
//! ```
//!
//! Inside the payload a string is a u64 byte count and UTF-8 bytes, an f64 its IEEE-754 bits
//! (exact), an array a u64 count and its elements.

use std::path::{Path, PathBuf};

use crate::case::{CaseSource, Override};
use crate::error::{Error, Result};
use crate::output::csv::ProfilePoint;
use crate::output::summary::ProfileError;
use crate::output::write_atomic;
use crate::run::RunRecord;
use crate::simulation::EvolvingState;

pub const FILE_NAME: &str = "checkpoint.bin";
pub const MAGIC: &[u8; 8] = b"SPHCKPT\0";
/// Version 2 added the neighbour lists' build positions (`EvolvingState::list_positions`).
pub const FORMAT_VERSION: u32 = 2;
const HEADER_LEN: usize = 8 + 4 + 8 + 8;

/// A run frozen between two steps.
#[derive(Debug, Clone)]
pub struct Checkpoint {
    pub source: CaseSource,
    pub state: EvolvingState,
    pub record: RunRecord,
}

impl Checkpoint {
    /// Writes `dir/checkpoint.bin` atomically; returns its path.
    pub fn write(&self, dir: &Path) -> Result<PathBuf> {
        let path = dir.join(FILE_NAME);
        write_atomic(&path, &self.encode())?;
        Ok(path)
    }

    /// Reads `dir/checkpoint.bin`. A missing, truncated, corrupt or foreign file is an input
    /// error naming the path.
    pub fn read(dir: &Path) -> Result<Checkpoint> {
        let path = dir.join(FILE_NAME);
        let bytes = std::fs::read(&path)
            .map_err(|e| Error::input(format!("cannot read checkpoint {}: {e}", path.display())))?;
        Checkpoint::decode(&bytes)
            .map_err(|why| Error::input(format!("checkpoint {}: {why}", path.display())))
    }

    pub fn encode(&self) -> Vec<u8> {
        let mut w = Writer::default();
        let src = &self.source;
        w.str(&src.origin);
        w.str(&src.text);
        w.u64(src.overrides.len() as u64);
        for o in &src.overrides {
            w.str(&o.to_arg());
        }
        let s = &self.state;
        w.u64(s.dim as u64);
        w.f64(s.time);
        w.u64(s.steps);
        w.f64(s.residual);
        w.f64(s.max_density_deviation);
        w.u64(s.scheme_fallbacks);
        for a in [
            &s.x,
            &s.v,
            &s.rho,
            &s.p,
            &s.temperature,
            &s.acceleration,
            &s.density_rate,
            &s.temperature_rate,
            &s.list_positions,
        ] {
            w.f64s(a);
        }
        let p = &self.record;
        w.u64(p.snapshots.len() as u64);
        for (t, file) in &p.snapshots {
            w.f64(*t);
            w.str(file);
        }
        w.u64(p.profile_points.len() as u64);
        for q in &p.profile_points {
            for v in [q.time, q.y, q.u_sph, q.u_exact] {
                w.f64(v);
            }
        }
        w.u64(p.profiles.len() as u64);
        for e in &p.profiles {
            w.f64(e.time);
            w.f64(e.l2_relative);
            w.f64(e.max_relative);
        }
        let payload = w.0;
        let mut out = Vec::with_capacity(HEADER_LEN + payload.len());
        out.extend_from_slice(MAGIC);
        out.extend_from_slice(&FORMAT_VERSION.to_le_bytes());
        out.extend_from_slice(&(payload.len() as u64).to_le_bytes());
        out.extend_from_slice(&fnv1a(&payload).to_le_bytes());
        out.extend_from_slice(&payload);
        out
    }

    /// Parses checkpoint bytes; the error says what is wrong with them.
    pub fn decode(bytes: &[u8]) -> std::result::Result<Checkpoint, String> {
        if bytes.len() < HEADER_LEN || &bytes[..8] != MAGIC {
            return Err("not an sph checkpoint (no SPHCKPT header)".into());
        }
        let mut header = Reader {
            bytes: &bytes[8..HEADER_LEN],
        };
        let version = u32::from_le_bytes(header.take(4)?.try_into().expect("4 bytes"));
        if version != FORMAT_VERSION {
            return Err(format!(
                "format version {version}; this sph reads version {FORMAT_VERSION}"
            ));
        }
        let length = header.u64()?;
        let checksum = header.u64()?;
        let payload = &bytes[HEADER_LEN..];
        if payload.len() as u64 != length {
            return Err(format!(
                "truncated or extended: the header announces {length} payload bytes, the file holds {}",
                payload.len()
            ));
        }
        if fnv1a(payload) != checksum {
            return Err("corrupt: the payload checksum does not match".into());
        }
        let mut r = Reader { bytes: payload };
        let origin = r.str()?;
        let text = r.str()?;
        let overrides = (0..r.count(8)?)
            .map(|_| Override::parse(&r.str()?).map_err(|e| format!("bad override: {e}")))
            .collect::<std::result::Result<_, _>>()?;
        let dim = r.u64()? as usize;
        let (time, steps, residual, max_density_deviation, scheme_fallbacks) =
            (r.f64()?, r.u64()?, r.f64()?, r.f64()?, r.u64()?);
        let state = EvolvingState {
            dim,
            time,
            steps,
            residual,
            max_density_deviation,
            scheme_fallbacks,
            x: r.f64s()?,
            v: r.f64s()?,
            rho: r.f64s()?,
            p: r.f64s()?,
            temperature: r.f64s()?,
            acceleration: r.f64s()?,
            density_rate: r.f64s()?,
            temperature_rate: r.f64s()?,
            list_positions: r.f64s()?,
        };
        let snapshots = (0..r.count(16)?)
            .map(|_| Ok((r.f64()?, r.str()?)))
            .collect::<std::result::Result<_, String>>()?;
        let profile_points = (0..r.count(32)?)
            .map(|_| {
                Ok(ProfilePoint {
                    time: r.f64()?,
                    y: r.f64()?,
                    u_sph: r.f64()?,
                    u_exact: r.f64()?,
                })
            })
            .collect::<std::result::Result<_, String>>()?;
        let profiles = (0..r.count(24)?)
            .map(|_| {
                Ok(ProfileError {
                    time: r.f64()?,
                    l2_relative: r.f64()?,
                    max_relative: r.f64()?,
                })
            })
            .collect::<std::result::Result<_, String>>()?;
        if !r.bytes.is_empty() {
            return Err(format!("{} unexpected bytes at the end", r.bytes.len()));
        }
        Ok(Checkpoint {
            source: CaseSource {
                origin,
                text,
                overrides,
            },
            state,
            record: RunRecord {
                observers: Vec::new(),
                snapshots,
                profile_points,
                profiles,
            },
        })
    }
}

/// FNV-1a, 64 bit: a small, fast checksum that catches flipped or lost bytes.
fn fnv1a(bytes: &[u8]) -> u64 {
    bytes.iter().fold(0xcbf2_9ce4_8422_2325, |h, &b| {
        (h ^ b as u64).wrapping_mul(0x0000_0100_0000_01b3)
    })
}

#[derive(Default)]
struct Writer(Vec<u8>);

impl Writer {
    fn u64(&mut self, v: u64) {
        self.0.extend_from_slice(&v.to_le_bytes());
    }
    fn f64(&mut self, v: f64) {
        self.u64(v.to_bits());
    }
    fn str(&mut self, s: &str) {
        self.u64(s.len() as u64);
        self.0.extend_from_slice(s.as_bytes());
    }
    fn f64s(&mut self, a: &[f64]) {
        self.0.reserve(8 * (a.len() + 1));
        self.u64(a.len() as u64);
        for &v in a {
            self.f64(v);
        }
    }
}

struct Reader<'a> {
    bytes: &'a [u8],
}

impl<'a> Reader<'a> {
    fn take(&mut self, n: usize) -> std::result::Result<&'a [u8], String> {
        if n > self.bytes.len() {
            return Err("truncated: the payload ends inside a value".into());
        }
        let (head, rest) = self.bytes.split_at(n);
        self.bytes = rest;
        Ok(head)
    }
    fn u64(&mut self) -> std::result::Result<u64, String> {
        Ok(u64::from_le_bytes(
            self.take(8)?.try_into().expect("8 bytes"),
        ))
    }
    fn f64(&mut self) -> std::result::Result<f64, String> {
        Ok(f64::from_bits(self.u64()?))
    }
    /// An element count, refused when the rest of the payload cannot hold that many elements
    /// of at least `min_size` bytes (so that a bad count never allocates).
    fn count(&mut self, min_size: usize) -> std::result::Result<usize, String> {
        let n = self.u64()?;
        if n > (self.bytes.len() / min_size) as u64 {
            return Err(format!(
                "corrupt: a count of {n} exceeds what the payload holds"
            ));
        }
        Ok(n as usize)
    }
    fn str(&mut self) -> std::result::Result<String, String> {
        let n = self.count(1)?;
        String::from_utf8(self.take(n)?.to_vec())
            .map_err(|_| "corrupt: a string is not UTF-8".into())
    }
    fn f64s(&mut self) -> std::result::Result<Vec<f64>, String> {
        (0..self.count(8)?).map(|_| self.f64()).collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sample() -> Checkpoint {
        Checkpoint {
            source: CaseSource {
                origin: "case.toml".into(),
                text: "name = \"t\"\n".into(),
                overrides: vec![Override::parse("time.end=2.0").unwrap()],
            },
            state: EvolvingState {
                dim: 2,
                x: vec![0.1, 1.0 / 3.0, -0.0, f64::MIN_POSITIVE],
                v: vec![1e-300, -2.5, 0.0, 7.0],
                rho: vec![1000.0, 999.999],
                p: vec![0.0, -1e-9],
                temperature: vec![1.0, 0.5],
                acceleration: vec![0.0; 4],
                density_rate: vec![1e-20, 0.0],
                temperature_rate: vec![0.0, 3.0],
                list_positions: vec![0.1, 0.3, 0.0, 2e-300],
                time: 0.1 + 0.2,
                steps: 17,
                residual: f64::INFINITY,
                max_density_deviation: 1e-3,
                scheme_fallbacks: 2,
            },
            record: RunRecord {
                snapshots: vec![(0.0, "t_000000.vtu".into())],
                profile_points: vec![ProfilePoint {
                    time: 0.5,
                    y: 1e-4,
                    u_sph: 1.0 / 3.0,
                    u_exact: 0.3,
                }],
                profiles: vec![ProfileError {
                    time: 0.5,
                    l2_relative: 0.01,
                    max_relative: 0.02,
                }],
            },
        }
    }

    #[test]
    fn round_trips_bit_for_bit() {
        let c = sample();
        let d = Checkpoint::decode(&c.encode()).unwrap();
        assert_eq!(d.state, c.state);
        assert_eq!(d.source, c.source);
        assert_eq!(d.record.snapshots, c.record.snapshots);
        assert_eq!(d.record.profile_points, c.record.profile_points);
        assert_eq!(d.record.profiles[0].max_relative, 0.02);
        assert_eq!(d.encode(), c.encode());
    }

    #[test]
    fn truncated_corrupt_and_foreign_files_are_refused() {
        let bytes = sample().encode();
        for cut in [0, 5, HEADER_LEN, bytes.len() / 2, bytes.len() - 1] {
            let e = Checkpoint::decode(&bytes[..cut]).unwrap_err();
            assert!(
                e.contains("header") || e.contains("truncated"),
                "{cut}: {e}"
            );
        }
        for at in [HEADER_LEN, HEADER_LEN + 40, bytes.len() - 1] {
            let mut bad = bytes.clone();
            bad[at] ^= 0x10;
            let e = Checkpoint::decode(&bad).unwrap_err();
            assert!(e.contains("checksum"), "{at}: {e}");
        }
        let mut newer = bytes.clone();
        newer[8] = 9;
        assert!(
            Checkpoint::decode(&newer)
                .unwrap_err()
                .contains("version 9")
        );
        assert!(
            Checkpoint::decode(b"name = \"t\"")
                .unwrap_err()
                .contains("header")
        );
    }

    #[test]
    fn a_bad_count_never_allocates() {
        // A well-formed header over a payload whose first string claims 2^60 bytes.
        let payload = (1u64 << 60).to_le_bytes();
        let mut bytes = MAGIC.to_vec();
        bytes.extend_from_slice(&FORMAT_VERSION.to_le_bytes());
        bytes.extend_from_slice(&(payload.len() as u64).to_le_bytes());
        bytes.extend_from_slice(&fnv1a(&payload).to_le_bytes());
        bytes.extend_from_slice(&payload);
        assert!(Checkpoint::decode(&bytes).unwrap_err().contains("count"));
    }
}
