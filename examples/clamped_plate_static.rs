//! The plate of `cases/water-on-plate.toml` alone, clamped at both ends under the same load
//! as a body force, relaxed by damped dynamics to its static deflection, against thin-plate
//! theory: the solid's own discretisation error (docs/validation.md §10).
//!
//!   cargo run --release --features examples --example clamped_plate_static -- [through] [kernel] [h/dx]
//!       [quadratic|linear] [nu] [clamp columns] [hourglass alpha] [span]
//!
//! defaults 4 quintic 1.0 quadratic 0.3 4 0 1.0; NODAL=1 in the environment takes the nodal
//! quadrature instead of the cell one, HELD=1 a held clamp instead of a reflected one.
use sph::case::elastic::{Constitutive, ElasticMaterial};
use sph::case::elastic::{GradientOrder, Quadrature};
use sph::kernel::{KernelKind, SmoothingKernel};
use sph::structure::elastic::{ElasticBody, ElasticModel, ReferenceParticles, clamp_mirrors};

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let through: usize = args.get(1).map(|s| s.parse().unwrap()).unwrap_or(4);
    let kind = match args.get(2).map(|s| s.as_str()).unwrap_or("quintic") {
        "cubic" => KernelKind::Cubic,
        "wendland" => KernelKind::WendlandC2,
        _ => KernelKind::Quintic,
    };
    let hr: f64 = args.get(3).map(|s| s.parse().unwrap()).unwrap_or(1.0);
    let order = if args.get(4).map(|s| s.as_str()) == Some("linear") {
        GradientOrder::Linear
    } else {
        GradientOrder::Quadratic
    };
    let nu: f64 = args.get(5).map(|s| s.parse().unwrap()).unwrap_or(0.3);
    let clamp_cols: usize = args.get(6).map(|s| s.parse().unwrap()).unwrap_or(4);
    let hg: f64 = args.get(7).map(|s| s.parse().unwrap()).unwrap_or(0.0);
    let l: f64 = args.get(8).map(|s| s.parse().unwrap()).unwrap_or(1.0);
    let h = 0.05;
    let dx = h / through as f64;
    let n_span = (l / dx).round() as usize;
    let material = ElasticMaterial {
        density: 2700.0,
        youngs_modulus: 67.5e9,
        poisson_ratio: nu,
        constitutive: Constitutive::SaintVenantKirchhoff,
    };
    let q = 9.81 * (1000.0 * 2.0 + 2700.0 * h); // load per area
    let g = q / (2700.0 * h);
    let mut pos = vec![];
    let mut clamped = vec![];
    for c in 0..(n_span + 2 * clamp_cols) {
        let x = (c as f64 - clamp_cols as f64 + 0.5) * dx;
        for r in 0..through {
            let y = -h + (r as f64 + 0.5) * dx;
            pos.push([x, y]);
            clamped.push(x < 0.0 || x > l);
        }
    }
    let n = pos.len();
    let kernel = SmoothingKernel::new(kind, hr * dx, 2);
    let mut body = ElasticBody::new(
        0,
        ElasticModel {
            material,
            hourglass: hg,
            gradient: order,
            quadrature: if std::env::var("NODAL").is_ok() {
                Quadrature::Nodal
            } else {
                Quadrature::Cell
            },
        },
        ReferenceParticles {
            index: (0..n).collect(),
            position: pos.clone(),
            volume: vec![dx * dx; n],
            mirror: if std::env::var("HELD").is_ok() {
                Vec::new()
            } else {
                clamp_mirrors(&pos, &clamped, kernel.support_radius(), |x| {
                    x[0].min(l - x[0])
                })
                .expect("the clamp mirrors the lattice")
            },
            clamped,
        },
        &kernel,
    );
    let d = 67.5e9 * h.powi(3) / (12.0 * (1.0 - nu * nu));
    let w_theory = q * l.powi(4) / (384.0 * d);
    let ei = d;
    let m = 2700.0 * h;
    let omega = 22.37 * (ei / (m * l.powi(4))).sqrt();
    let dt = 0.3 * hr * dx / material.p_wave_speed();
    let zeta = omega;
    let mut x = pos.clone();
    let mut v = vec![[0.0; 2]; n];
    let mut a = vec![[0.0; 2]; n];
    let steps = (30.0 * 2.0 * std::f64::consts::PI / omega / dt) as usize;
    let mid: Vec<usize> = (0..n)
        .filter(|&i| (pos[i][0] - 0.5 * l).abs() < 0.6 * dx)
        .collect();
    for s in 0..steps {
        body.update_stress(&x).unwrap();
        body.accelerations(&[0.0, -g], &mut a);
        for i in 0..n {
            for k in 0..2 {
                v[i][k] += dt * (a[i][k] - zeta * v[i][k]);
                x[i][k] += dt * v[i][k];
            }
        }
        if s % (steps / 6) == 0 || s == steps - 1 {
            let w: f64 = mid.iter().map(|&i| pos[i][1] - x[i][1]).sum::<f64>() / mid.len() as f64;
            println!(
                "step {s}/{steps} w {w:.5e} theory {w_theory:.5e} ratio {:.4}",
                w / w_theory
            );
        }
    }
}
