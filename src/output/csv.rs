//! final.csv: one row per particle, boundary particles included, in id order, full precision;
//! profile.csv: the flow profiles u(y) against the exact solution.

use std::fmt::Write;

use crate::store::fields::{Column, Role};
use crate::store::particles::Particles;

/// The CSV text of a particle state, `body` naming each particle's body from `bodies`: `id`,
/// `kind`, the `output` fields every particle carries (src/store/particles.rs: x, v, rho, p, T),
/// `body`, then the optional ones the case has. f64 values print in Rust's shortest
/// round-trip form.
pub fn particles_csv<const D: usize>(p: &Particles<D>, bodies: &[String]) -> String {
    let (always, optional): (Vec<_>, Vec<_>) = p
        .output_columns()
        .into_iter()
        .partition(|c| !c.info.has(Role::Optional));
    let mut s = String::with_capacity(p.len() * (40 + 50 * D));
    s.push_str("id,kind");
    let header = |s: &mut String, columns: &[Column]| {
        for name in columns.iter().flat_map(|c| c.names()) {
            let _ = write!(s, ",{name}");
        }
    };
    header(&mut s, &always);
    s.push_str(",body");
    header(&mut s, &optional);
    s.push('\n');
    let values = |s: &mut String, columns: &[Column], i: usize| {
        for value in columns.iter().flat_map(|c| c.of(i)) {
            let _ = write!(s, ",{value:?}");
        }
    };
    for i in p.index_of_id() {
        let _ = write!(s, "{},{}", p.id[i], p.kind[i].name());
        values(&mut s, &always, i);
        let _ = write!(s, ",{}", bodies[p.body[i] as usize]);
        values(&mut s, &optional, i);
        s.push('\n');
    }
    s
}

/// One material particle's x-velocity at one comparison time, with the exact value.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct ProfilePoint {
    pub time: f64,
    pub y: f64,
    pub u_sph: f64,
    pub u_exact: f64,
}

/// The text of profile.csv: `time,y,u_sph,u_exact`, full precision.
pub fn profile_csv(points: &[ProfilePoint]) -> String {
    let mut s = String::from("time,y,u_sph,u_exact\n");
    for p in points {
        let _ = writeln!(s, "{:?},{:?},{:?},{:?}", p.time, p.y, p.u_sph, p.u_exact);
    }
    s
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::store::particles::Kind;

    #[test]
    fn header_and_round_trip_precision() {
        let mut p = Particles::<2>::default();
        p.push(Kind::Solid, [0.1, 1.0 / 3.0], 1.0, 1.0, 0.7);
        p.push(Kind::Boundary, [-0.1, 0.2], 1.0, 1.0, 2.0);
        let names = ["material".to_string(), "boundary".to_string()];
        let s = particles_csv(&p, &names);
        let mut lines = s.lines();
        assert_eq!(lines.next(), Some("id,kind,x,y,vx,vy,rho,p,T,body"));
        let row: Vec<&str> = lines.next().unwrap().split(',').collect();
        assert_eq!(row[1], "solid");
        assert_eq!(row[3].parse::<f64>().unwrap(), 1.0 / 3.0);
        assert_eq!(row[9], "material");
        let last = lines.next().unwrap();
        assert!(
            last.starts_with("1,boundary") && last.ends_with(",boundary"),
            "{last}"
        );
        // An optional field the case carries follows `body`.
        p.shift = vec![[0.5, -0.25], [0.0, 0.0]];
        let s = particles_csv(&p, &names);
        let mut lines = s.lines();
        assert_eq!(
            lines.next(),
            Some("id,kind,x,y,vx,vy,rho,p,T,body,shift_x,shift_y")
        );
        assert!(lines.next().unwrap().ends_with(",material,0.5,-0.25"));
    }
}
