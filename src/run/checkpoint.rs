//! checkpoint.bin: everything a run needs to continue exactly where it stopped (docs/checkpoint.md).
//!
//! Layout: a fixed header, little-endian, then the payload.
//!
//! ```text
//! magic    8 bytes  "SPHCKPT\0"
//! version  u32      FORMAT_VERSION
//! length   u64      payload bytes
//! checksum u32      CRC-32 (IEEE, the zip/png one) of the payload
//! payload           postcard encoding of `Checkpoint`: the case source, the evolving state,
//!                   the run's record
//! ```
//!
//! The payload is the serde derive of `Checkpoint` and its parts (`CaseSource`, `Override`,
//! `EvolvingState`, `RunRecord`, `ProfilePoint`, `ProfileError`) encoded by `postcard` 1.x, so
//! a field added to one of them is stored without codec code: derive, bump `FORMAT_VERSION`.
//!
//! Why postcard: it is maintained, where bincode, the other compact serde format, is not (its
//! last working release is 2.0; 3.0 is a stub whose only content is a compile error); it
//! writes an f64 as its IEEE-754 bits (`to_bits`, 8 bytes little-endian), so NaN payloads,
//! -0.0 and subnormals come back bit for bit (tested below); and its wire format is specified
//! and stable across 1.x. Integers and lengths are varints; fields follow in declaration order
//! with no names or tags. It is not self-describing, so `Override` (whose `toml::Value` needs
//! a self-describing format) is stored as its `KEY=VALUE` argument (src/case/overrides.rs).
//!
//! The checksum is CRC-32 by `crc32fast` (already in the build, for the PNG encoder). Format
//! 2's FNV-1a 64 ran a byte at a time and was most of the time a checkpoint took (25 of about
//! 35 ms for the 1e5-particle fluid bench, docs/checkpoint.md); CRC-32 runs at memory speed.
//! It detects every change confined to 32 consecutive bits, so any single changed byte, and
//! lets a random corruption pass with odds of 2^-32: ample for a file that guards against a
//! bad disk or a cut copy, not against tampering.
//!
//! A string length or an element count larger than what is left of the payload ends in
//! "truncated" without a large allocation: postcard checks a string's length against the bytes
//! left, and serde reserves at most 1 MiB from an array's count before reading its elements.

use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

use super::record::RunRecord;
use crate::base::error::{Error, Result};
use crate::case::CaseSource;
use crate::output::write_atomic;
use crate::solver::state::EvolvingState;

pub const FILE_NAME: &str = "checkpoint.bin";
pub const MAGIC: &[u8; 8] = b"SPHCKPT\0";
/// Version 2 added the neighbour lists' build positions (`EvolvingState::list_positions`);
/// version 3 encodes the payload with postcard (serde) instead of fixed-width fields; version
/// 4 saves the particle fields by name, as the registry declares them (src/store/fields.rs); version
/// 6 adds the open boundaries' particle set and counters (`EvolvingState::open`); version 7
/// their non-reflecting buffers' states (`OpenState::characteristic`).
pub const FORMAT_VERSION: u32 = 7;
const HEADER_LEN: usize = 8 + 4 + 8 + 4;

/// A run frozen between two steps.
#[derive(Debug, Clone, Serialize, Deserialize)]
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

    /// Reads `dir/checkpoint.bin`. A missing, truncated, corrupt, foreign or other-version file
    /// is an input error naming the path.
    pub fn read(dir: &Path) -> Result<Checkpoint> {
        let path = dir.join(FILE_NAME);
        let bytes = std::fs::read(&path)
            .map_err(|e| Error::input(format!("cannot read checkpoint {}: {e}", path.display())))?;
        Checkpoint::decode(&bytes)
            .map_err(|why| Error::input(format!("checkpoint {}: {why}", path.display())))
    }

    /// The header and the payload, ready to write.
    pub fn encode(&self) -> Vec<u8> {
        // The payload goes straight after a placeholder header, which is filled in after.
        let mut out = postcard::to_extend(self, vec![0; HEADER_LEN])
            // Serialising into a growable Vec fails only for a sequence of unknown length or a
            // type whose Serialize errs, and none of the payload's types has either.
            .expect("a checkpoint always serialises into a Vec");
        let (header, payload) = out.split_at_mut(HEADER_LEN);
        let checksum = crc32fast::hash(payload);
        let length = payload.len() as u64;
        header[..8].copy_from_slice(MAGIC);
        header[8..12].copy_from_slice(&FORMAT_VERSION.to_le_bytes());
        header[12..20].copy_from_slice(&length.to_le_bytes());
        header[20..24].copy_from_slice(&checksum.to_le_bytes());
        out
    }

    /// Parses checkpoint bytes; the error says what is wrong with them.
    pub fn decode(bytes: &[u8]) -> std::result::Result<Checkpoint, String> {
        let Some((header, payload)) = bytes.split_at_checked(HEADER_LEN) else {
            return Err("not an sph checkpoint (no SPHCKPT header)".into());
        };
        if &header[..8] != MAGIC {
            return Err("not an sph checkpoint (no SPHCKPT header)".into());
        }
        let le_u32 = |at: usize| {
            u32::from_le_bytes([header[at], header[at + 1], header[at + 2], header[at + 3]])
        };
        let mut length = [0; 8];
        length.copy_from_slice(&header[12..20]);
        let (version, length, checksum) = (le_u32(8), u64::from_le_bytes(length), le_u32(20));
        if version < FORMAT_VERSION {
            return Err(format!(
                "written by an older sph (format {version}); this build reads format {FORMAT_VERSION}: rerun the case"
            ));
        }
        if version > FORMAT_VERSION {
            return Err(format!(
                "written by a newer sph (format {version}); this build reads format {FORMAT_VERSION}"
            ));
        }
        if payload.len() as u64 != length {
            return Err(format!(
                "truncated or extended: the header announces {length} payload bytes, the file holds {}",
                payload.len()
            ));
        }
        if crc32fast::hash(payload) != checksum {
            return Err("corrupt: the payload checksum does not match".into());
        }
        let (checkpoint, rest) =
            postcard::take_from_bytes::<Checkpoint>(payload).map_err(|e| match e {
                postcard::Error::DeserializeUnexpectedEnd => {
                    "truncated: the payload ends inside a value".to_string()
                }
                other => format!("corrupt: the payload does not decode ({other})"),
            })?;
        if !rest.is_empty() {
            return Err(format!("{} unexpected bytes at the end", rest.len()));
        }
        Ok(checkpoint)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::case::Override;
    use crate::output::csv::ProfilePoint;
    use crate::output::summary::ProfileError;

    fn sample() -> Checkpoint {
        Checkpoint {
            source: CaseSource {
                origin: "case.toml".into(),
                text: "name = \"t\"\n".into(),
                overrides: vec![Override::parse("time.end=2.0").unwrap()],
            },
            state: EvolvingState {
                dim: 2,
                fields: [
                    ("x", vec![0.1, 1.0 / 3.0, -0.0, f64::MIN_POSITIVE]),
                    ("velocity", vec![1e-300, -2.5, 0.0, 7.0]),
                    ("rho", vec![1000.0, 999.999]),
                    ("p", vec![0.0, -1e-9]),
                    ("T", vec![1.0, 0.5]),
                    ("acceleration", vec![0.0; 4]),
                    ("density_rate", vec![1e-20, 0.0]),
                    ("temperature_rate", vec![0.0, 3.0]),
                ]
                .into_iter()
                .map(|(name, values)| crate::store::fields::SavedField {
                    name: name.into(),
                    values,
                })
                .collect(),
                list_positions: vec![0.1, 0.3, 0.0, 2e-300],
                wall_motion: vec![0.25, 1.0, -0.0, 0.5],
                time: 0.1 + 0.2,
                steps: 17,
                residual: f64::INFINITY,
                max_density_deviation: 1e-3,
                scheme_fallbacks: 2,
                pair_speed: 0.125,
                lost: vec![3, 9],
                open: Some(crate::boundary::open::OpenState {
                    next_id: 12,
                    created: 2,
                    removed: 1,
                    id: vec![0, 11],
                    fluid: vec![true, false],
                    body: vec![0, 2],
                    mass: vec![1e-4, 1e-4],
                    characteristic: vec![
                        None,
                        Some(crate::boundary::open::Characteristic {
                            pressure: -0.0,
                            face_velocity: 0.25,
                            time: 0.3,
                        }),
                    ],
                }),
            },
            record: RunRecord {
                observers: vec![crate::observe::Series {
                    rows: vec![vec![0.5, -0.0, f64::NAN]],
                }],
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

    /// A header with the right version, length and checksum over any payload.
    fn with_header(payload: &[u8]) -> Vec<u8> {
        let mut bytes = MAGIC.to_vec();
        bytes.extend_from_slice(&FORMAT_VERSION.to_le_bytes());
        bytes.extend_from_slice(&(payload.len() as u64).to_le_bytes());
        bytes.extend_from_slice(&crc32fast::hash(payload).to_le_bytes());
        bytes.extend_from_slice(payload);
        bytes
    }

    /// Values that a codec going through anything but the bits would change: NaNs with a sign
    /// and a payload (quiet and signalling), both zeros, subnormals, the extremes.
    const AWKWARD: [u64; 16] = [
        0x7ff8_0000_0000_0000, // NaN
        0xfff8_0000_0000_0000, // -NaN
        0x7ff8_0000_dead_beef, // quiet NaN with a payload
        0x7ff0_0000_0000_0001, // signalling NaN
        0xfff4_3210_0000_0001, // negative signalling NaN with a payload
        0x8000_0000_0000_0000, // -0.0
        0x0000_0000_0000_0000, // 0.0
        0x0000_0000_0000_0001, // smallest subnormal
        0x800f_ffff_ffff_ffff, // largest negative subnormal
        0x0010_0000_0000_0000, // MIN_POSITIVE
        0x7fef_ffff_ffff_ffff, // MAX
        0xffef_ffff_ffff_ffff, // MIN
        0x7ff0_0000_0000_0000, // inf
        0xfff0_0000_0000_0000, // -inf
        0x3fd5_5555_5555_5555, // 1/3
        0x3ff0_0000_0000_0001, // 1 + epsilon
    ];

    /// The bits of every f64 a checkpoint holds, field by field.
    fn every_f64(c: &Checkpoint) -> Vec<(String, Vec<u64>)> {
        let bits = |a: &[f64]| a.iter().map(|v| v.to_bits()).collect::<Vec<_>>();
        let s = &c.state;
        let r = &c.record;
        let fields = s.fields.iter().map(|f| (f.name.clone(), bits(&f.values)));
        fields
            .chain(
                [
                    ("list_positions", bits(&s.list_positions)),
                    ("wall_motion", bits(&s.wall_motion)),
                    (
                        "scalars",
                        bits(&[s.time, s.residual, s.max_density_deviation]),
                    ),
                    (
                        "snapshots",
                        bits(&r.snapshots.iter().map(|s| s.0).collect::<Vec<_>>()),
                    ),
                    (
                        "profile_points",
                        bits(
                            &r.profile_points
                                .iter()
                                .flat_map(|q| [q.time, q.y, q.u_sph, q.u_exact])
                                .collect::<Vec<_>>(),
                        ),
                    ),
                    (
                        "profiles",
                        bits(
                            &r.profiles
                                .iter()
                                .flat_map(|e| [e.time, e.l2_relative, e.max_relative])
                                .collect::<Vec<_>>(),
                        ),
                    ),
                ]
                .map(|(name, values)| (name.to_string(), values)),
            )
            .collect()
    }

    /// `sample` with every awkward value in every f64 array, a rotation per array so that each
    /// value sits at several offsets, and awkward scalars.
    fn awkward() -> Checkpoint {
        let values = |shift: usize| -> Vec<f64> {
            (0..AWKWARD.len())
                .map(|i| f64::from_bits(AWKWARD[(i + shift) % AWKWARD.len()]))
                .collect()
        };
        let mut c = sample();
        let s = &mut c.state;
        let arrays = s.fields.iter_mut().map(|f| &mut f.values);
        let arrays = arrays.chain([&mut s.list_positions, &mut s.wall_motion]);
        for (k, a) in arrays.enumerate() {
            *a = values(k);
        }
        let [t, res, dev, ..] = values(3)[..] else {
            unreachable!()
        };
        (s.time, s.residual, s.max_density_deviation) = (t, res, dev);
        s.steps = u64::MAX;
        s.scheme_fallbacks = u64::MAX - 1;
        s.dim = 3;
        let r = &mut c.record;
        r.snapshots = values(5)
            .into_iter()
            .map(|t| (t, "é_000001.vtu".into()))
            .collect();
        r.profile_points = values(7)
            .chunks(4)
            .map(|q| ProfilePoint {
                time: q[0],
                y: q[1],
                u_sph: q[2],
                u_exact: q[3],
            })
            .collect();
        r.profiles = values(11)
            .chunks(4)
            .map(|q| ProfileError {
                time: q[0],
                l2_relative: q[1],
                max_relative: q[2],
            })
            .collect();
        c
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
    fn nan_payloads_signed_zeros_subnormals_and_extremes_round_trip_bit_for_bit() {
        let c = awkward();
        let bytes = c.encode();
        let d = Checkpoint::decode(&bytes).unwrap();
        let (before, after) = (every_f64(&c), every_f64(&d));
        for ((name, a), (_, b)) in before.iter().zip(&after) {
            assert!(!a.is_empty(), "{name} holds no value");
            assert_eq!(a, b, "{name}");
        }
        // Every awkward value is in every array.
        for (name, a) in &before[..10] {
            for v in AWKWARD {
                assert!(a.contains(&v), "{name} lacks {v:#x}");
            }
        }
        assert_eq!(
            (d.state.steps, d.state.scheme_fallbacks, d.state.dim),
            (u64::MAX, u64::MAX - 1, 3)
        );
        assert_eq!(d.source, c.source);
        assert_eq!(d.record.snapshots[0].1, "é_000001.vtu");
        assert_eq!(d.encode(), bytes);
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
        let e = Checkpoint::decode(&newer).unwrap_err();
        assert!(e.contains("newer sph (format 9)"), "{e}");
        for old in [1u8, 2, 3, 4, 5, 6] {
            let mut older = bytes.clone();
            older[8] = old;
            let e = Checkpoint::decode(&older).unwrap_err();
            assert_eq!(
                e,
                format!(
                    "written by an older sph (format {old}); this build reads format 7: rerun the case"
                )
            );
        }
        assert!(
            Checkpoint::decode(b"name = \"t\"")
                .unwrap_err()
                .contains("header")
        );
    }

    #[test]
    fn any_single_byte_change_of_the_payload_is_detected() {
        let mut bytes = awkward().encode();
        assert!(bytes.len() > HEADER_LEN + 9 * 16 * 8);
        for at in HEADER_LEN..bytes.len() {
            for mask in 1..=255u8 {
                bytes[at] ^= mask;
                let e = Checkpoint::decode(&bytes).unwrap_err();
                assert!(e.contains("checksum"), "byte {at} ^ {mask:#x}: {e}");
                bytes[at] ^= mask;
            }
        }
        // And in the header, every byte changed is refused for what it names.
        for at in 0..HEADER_LEN {
            bytes[at] ^= 0x40;
            assert!(Checkpoint::decode(&bytes).is_err(), "header byte {at}");
            bytes[at] ^= 0x40;
        }
        assert!(Checkpoint::decode(&bytes).is_ok());
    }

    #[test]
    fn a_rechecksummed_payload_with_fields_missing_or_extra_is_refused() {
        let bytes = awkward().encode();
        let payload = &bytes[HEADER_LEN..];
        // Every shorter payload, under a header that vouches for it: the decoder runs out of
        // bytes before the last field and says so, whatever value it stops in.
        for cut in 0..payload.len() {
            let e = Checkpoint::decode(&with_header(&payload[..cut])).unwrap_err();
            assert!(e.contains("truncated"), "{cut}: {e}");
        }
        // A payload of the parts before the state only (what a build with fewer fields wrote).
        let c = sample();
        let fewer = postcard::to_allocvec(&(&c.source, &c.record)).unwrap();
        assert!(Checkpoint::decode(&with_header(&fewer)).is_err());
        let mut longer = payload.to_vec();
        longer.extend_from_slice(&[0, 0, 0]);
        let e = Checkpoint::decode(&with_header(&longer)).unwrap_err();
        assert!(e.contains("3 unexpected bytes at the end"), "{e}");
        assert!(Checkpoint::decode(&with_header(payload)).is_ok());
    }

    #[test]
    fn a_bad_override_or_string_in_a_vouched_payload_is_an_error() {
        let c = sample();
        let bad_override = postcard::to_allocvec(&(
            &c.source.origin,
            &c.source.text,
            vec!["no equals sign"],
            &c.state,
            &c.record,
        ))
        .unwrap();
        let e = Checkpoint::decode(&with_header(&bad_override)).unwrap_err();
        assert!(e.contains("corrupt"), "{e}");
        // A string that is not UTF-8: origin of one byte 0xff.
        let mut bad_utf8 = vec![1, 0xff];
        bad_utf8
            .extend_from_slice(&postcard::to_allocvec(&c).unwrap()[c.source.origin.len() + 1..]);
        let e = Checkpoint::decode(&with_header(&bad_utf8)).unwrap_err();
        assert!(e.contains("corrupt"), "{e}");
    }

    #[test]
    fn a_bad_count_never_allocates() {
        // Well-formed headers over payloads whose first string, or whose first array (the
        // positions), claims 2^60 elements: refused as truncated, not a 2^60-byte allocation.
        let huge = 1u64 << 60;
        let string = postcard::to_allocvec(&huge).unwrap();
        let array = postcard::to_allocvec(&("case.toml", "text", Vec::<String>::new(), 2u64, huge))
            .unwrap();
        for payload in [string, array] {
            let e = Checkpoint::decode(&with_header(&payload)).unwrap_err();
            assert!(e.contains("truncated"), "{e}");
        }
    }
}
