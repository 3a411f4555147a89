//! final.csv: one row per particle, boundary particles included, in id order, full precision;
//! profile.csv: the flow profiles u(y) against the exact solution.

use std::fmt::Write;

use crate::particles::Particles;

/// The CSV text of a particle state, `body` naming each particle's body from `bodies`. f64
/// values print in Rust's shortest round-trip form.
pub fn particles_csv<const D: usize>(p: &Particles<D>, bodies: &[String]) -> String {
    let axes = ["x", "y", "z"];
    let vel = ["vx", "vy", "vz"];
    let mut s = String::with_capacity(p.len() * (40 + 50 * D));
    s.push_str("id,kind");
    for k in 0..D {
        let _ = write!(s, ",{}", axes[k]);
    }
    for k in 0..D {
        let _ = write!(s, ",{}", vel[k]);
    }
    s.push_str(",rho,p,T,body\n");
    for i in p.index_of_id() {
        let _ = write!(s, "{},{}", p.id[i], p.kind[i].name());
        for k in 0..D {
            let _ = write!(s, ",{:?}", p.x[i][k]);
        }
        for k in 0..D {
            let _ = write!(s, ",{:?}", p.v[i][k]);
        }
        let _ = writeln!(
            s,
            ",{:?},{:?},{:?},{}",
            p.rho[i], p.p[i], p.temperature[i], bodies[p.body[i] as usize]
        );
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
    use crate::particles::Kind;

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
    }
}
