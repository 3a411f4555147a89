//! The box sides of contract v1 (`[boundary.<side>]`): periodic pairs, walls and heat
//! boundaries, checked against the physics.

use super::schema::{Physics, RawCase, RawSide, SideType};
use super::values::{check_vector, finite};
use super::{SIDE_NAMES, Side};
use crate::base::error::{Error, Result};

pub fn check_sides(
    raw: &RawCase,
    dim: usize,
    physics: Physics,
    with_bodies: bool,
) -> Result<Vec<Side>> {
    let b = &raw.boundary;
    let given: [&Option<RawSide>; 6] = [&b.left, &b.right, &b.bottom, &b.top, &b.front, &b.back];
    let mut sides = Vec::with_capacity(2 * dim);
    for (s, side) in given.iter().enumerate() {
        let name = SIDE_NAMES[s];
        if s >= 2 * dim {
            if side.is_some() {
                return Err(Error::input(format!(
                    "boundary.{name}: a 2D case has only the sides left, right, bottom and top"
                )));
            }
            continue;
        }
        let side = match side {
            None if with_bodies => Side::Open,
            Some(rs) if with_bodies && rs.kind != SideType::Periodic => {
                return Err(Error::input(format!(
                    "boundary.{name}.type: with [[body]] tables a side may only be \"periodic\"; walls and Dirichlet surfaces come from wall bodies"
                )));
            }
            None => match physics {
                Physics::Heat | Physics::Elastic => Side::Insulated,
                Physics::Fluid => Side::Wall {
                    velocity: vec![0.0; dim],
                },
            },
            Some(rs) => check_side(rs, name, s / 2, dim, physics)?,
        };
        sides.push(side);
    }
    for axis in 0..dim {
        let (lo, hi) = (&sides[2 * axis], &sides[2 * axis + 1]);
        if (*lo == Side::Periodic) != (*hi == Side::Periodic) {
            return Err(Error::input(format!(
                "boundary.{} and boundary.{}: \"periodic\" must be set on both opposite sides",
                SIDE_NAMES[2 * axis],
                SIDE_NAMES[2 * axis + 1]
            )));
        }
    }
    Ok(sides)
}

fn check_side(rs: &RawSide, name: &str, axis: usize, dim: usize, physics: Physics) -> Result<Side> {
    let key = format!("boundary.{name}");
    let allowed: &[SideType] = match physics {
        Physics::Heat => &[SideType::Dirichlet, SideType::Insulated, SideType::Periodic],
        Physics::Fluid => &[SideType::Wall, SideType::Periodic],
        Physics::Elastic => &[SideType::Periodic],
    };
    if !allowed.contains(&rs.kind) {
        return Err(Error::input(format!(
            "{key}.type = {:?}: physics = \"{}\" takes {}",
            format!("{:?}", rs.kind).to_lowercase(),
            physics.name(),
            match physics {
                Physics::Heat => "\"dirichlet\", \"insulated\" or \"periodic\"",
                Physics::Fluid => "\"wall\" or \"periodic\"",
                Physics::Elastic => "\"periodic\"",
            }
        )));
    }
    if rs.temperature.is_some() && rs.kind != SideType::Dirichlet {
        return Err(Error::input(format!(
            "{key}.temperature is only read for type = \"dirichlet\""
        )));
    }
    if rs.velocity.is_some() && rs.kind != SideType::Wall {
        return Err(Error::input(format!(
            "{key}.velocity is only read for type = \"wall\""
        )));
    }
    Ok(match rs.kind {
        SideType::Dirichlet => {
            let t = rs.temperature.unwrap_or(0.0);
            finite(&format!("{key}.temperature"), t)?;
            Side::Dirichlet { temperature: t }
        }
        SideType::Insulated => Side::Insulated,
        SideType::Periodic => Side::Periodic,
        SideType::Wall => {
            let v = match &rs.velocity {
                Some(v) => check_vector(v, dim, &format!("{key}.velocity"))?,
                None => vec![0.0; dim],
            };
            if v[axis] != 0.0 {
                return Err(Error::input(format!(
                    "{key}.velocity[{axis}] = {}: a wall moves only tangentially; the component normal to it must be 0",
                    v[axis]
                )));
            }
            Side::Wall { velocity: v }
        }
    })
}
