//! Consistency of each scheme on regular and jittered lattices, in the interior and at the
//! edge of a truncated support (no ghosts), 2D and 3D.

use super::*;
use crate::base::rng::SplitMix64;
use crate::kernel::KernelKind;

struct Cloud<const D: usize> {
    x: Vec<Vector<D>>,
    grid: NeighborList<D>,
    kernel: SmoothingKernel,
}

/// n^D particles on [0, n)^D with unit spacing, jittered by up to `jitter`.
fn cloud<const D: usize>(n: usize, jitter: f64, seed: u64) -> Cloud<D> {
    let mut rng = SplitMix64::new(seed);
    let total = n.pow(D as u32);
    let x: Vec<Vector<D>> = (0..total)
        .map(|flat| {
            let mut rest = flat;
            std::array::from_fn(|_| {
                let i = rest % n;
                rest /= n;
                i as f64 + 0.5 + jitter * rng.symmetric()
            })
        })
        .collect();
    let kernel = SmoothingKernel::new(KernelKind::Quintic, 1.0, D);
    let mut grid = NeighborList::new(
        kernel.support_radius(),
        0.0,
        [0.0; D],
        [n as f64; D],
        [false; D],
        total,
    );
    let id: Vec<usize> = (0..total).collect();
    grid.build(&x, &id);
    Cloud { x, grid, kernel }
}

/// The index of the particle nearest to the lattice point `at`.
fn nearest<const D: usize>(c: &Cloud<D>, at: Vector<D>) -> usize {
    (0..c.x.len())
        .min_by(|&a, &b| {
            let da = crate::base::vector::norm(&crate::base::vector::sub(&c.x[a], &at));
            let db = crate::base::vector::norm(&crate::base::vector::sub(&c.x[b], &at));
            da.total_cmp(&db)
        })
        .unwrap()
}

struct Result<const D: usize> {
    value: f64,
    gradient: Vector<D>,
    /// The Laplacian heat uses (`Correction::weights`, second order for fpm and dfpm).
    laplacian: f64,
    /// The scalar-normalised Laplacian the fluid uses (`Correction::laplacian`).
    scalar_laplacian: f64,
}

/// Applies `scheme` to the field f at particle i.
fn apply<const D: usize>(
    c: &Cloud<D>,
    scheme: Scheme,
    i: usize,
    f: &dyn Fn(&Vector<D>) -> f64,
) -> Result<D> {
    let (m, hm) = Moments::of(i, &c.x, |_| 1.0, &c.grid, &c.kernel);
    let corr = Correction::with_hessian(scheme, &m, &hm);
    let weights = corr.weights();
    let eta2 = crate::physics::eta2(c.kernel.h);
    let fi = f(&c.x[i]);
    let (mut plain, mut s0, mut s1) = (fi * c.kernel.w(0.0), 0.0, [0.0; D]);
    // L_i f = 2 sum_j V_j (f_i - f_j) F_ij, and the linear form's sum_j V_j F_ij w (f_j - f_i)
    let (mut lap, mut weighted) = (0.0, 0.0);
    c.grid.for_each_neighbor(&c.x, i, |j, rij, r2| {
        let r = r2.sqrt();
        let fj = f(&c.x[j]);
        let w = c.kernel.w(r);
        plain += fj * w;
        s0 += (fj - fi) * w;
        let dw = c.kernel.dw_dr(r);
        for a in 0..D {
            s1[a] += (fj - fi) * rij[a] * dw / r;
        }
        let f_ij = r * dw / (r2 + eta2);
        lap += 2.0 * (fi - fj) * f_ij;
        weighted += f_ij * weights.pair(&rij, r2) * (fj - fi);
    });
    let gradient = corr.gradient.apply(s0, &s1);
    Result {
        value: interpolate(scheme, &m, fi, plain, s0, &s1),
        gradient,
        laplacian: weighted + crate::base::vector::dot(&weights.p, &gradient),
        scalar_laplacian: corr.laplacian(lap, &gradient),
    }
}

const SCHEMES: [Scheme; 4] = [Scheme::Sph, Scheme::Cspm, Scheme::Dfpm, Scheme::Fpm];

fn linear<const D: usize>(x: &Vector<D>) -> f64 {
    let mut f = 0.7;
    for k in 0..D {
        f += (1.0 + k as f64) * 0.3 * x[k];
    }
    f
}

fn linear_gradient<const D: usize>() -> Vector<D> {
    std::array::from_fn(|k| (1.0 + k as f64) * 0.3)
}

fn gradient_error<const D: usize>(g: &Vector<D>) -> f64 {
    let e = linear_gradient::<D>();
    (0..D).map(|k| (g[k] - e[k]).abs()).fold(0.0, f64::max)
}

fn check_linear<const D: usize>(jitter: f64) {
    let n = 12;
    let c = cloud::<D>(n, jitter, 7);
    let interior = nearest(&c, [n as f64 / 2.0 + 0.5; D]);
    let mut edge_at = [n as f64 / 2.0 + 0.5; D];
    edge_at[D - 1] = 0.5;
    let edge = nearest(&c, edge_at);
    let regular = jitter == 0.0;
    for (place, i) in [("interior", interior), ("edge", edge)] {
        for scheme in SCHEMES {
            let label = format!("{scheme:?} {D}D {place} jitter {jitter}");
            // Constants: every difference-form gradient and Laplacian vanish to round-off.
            let k = apply(&c, scheme, i, &|_| 2.5);
            assert!(
                k.gradient.iter().all(|g| g.abs() < 1e-13),
                "{label}: grad of a constant"
            );
            assert!(k.laplacian.abs() < 1e-13, "{label}: lap of a constant");
            if scheme != Scheme::Sph {
                assert!(
                    (k.value - 2.5).abs() < 1e-13,
                    "{label}: constant value {}",
                    k.value
                );
            }
            let r = apply(&c, scheme, i, &linear::<D>);
            let ge = gradient_error(&r.gradient);
            let exact_value = linear(&c.x[i]);
            match scheme {
                // FPM is exact for linear fields everywhere: value, gradient, zero Laplacian.
                Scheme::Fpm => {
                    assert!(ge < 1e-12, "{label}: gradient error {ge}");
                    assert!((r.value - exact_value).abs() < 1e-12, "{label}: value");
                    assert!(r.laplacian.abs() < 1e-11, "{label}: lap {}", r.laplacian);
                }
                // The decoupled forms are exact where the off-diagonal moments vanish: regular
                // lattices, interior and edge alike.
                Scheme::Cspm | Scheme::Dfpm if regular => {
                    assert!(ge < 1e-12, "{label}: gradient error {ge}");
                    assert!(r.laplacian.abs() < 1e-11, "{label}: lap {}", r.laplacian);
                }
                Scheme::Cspm | Scheme::Dfpm => {
                    assert!(ge < 0.1, "{label}: gradient error {ge}");
                }
                // Plain SPH misses the truncated half of the support at the edge.
                Scheme::Sph => {
                    if place == "edge" {
                        assert!(
                            ge > 0.05,
                            "{label}: SPH should not be consistent at the edge"
                        );
                    }
                }
            }
        }
    }
}

#[test]
fn linear_consistency_2d() {
    check_linear::<2>(0.0);
    check_linear::<2>(0.3);
}

#[test]
fn linear_consistency_3d() {
    check_linear::<3>(0.0);
    check_linear::<3>(0.3);
}

#[test]
fn corrected_laplacians_are_exact_for_quadratics_on_a_lattice() {
    let c = cloud::<2>(12, 0.0, 1);
    let i = nearest(&c, [6.5, 6.5]);
    let f = |x: &Vector<2>| 0.5 * x[0] * x[0] + 2.0 * x[1] * x[1] - x[0] * x[1] + x[0];
    for scheme in [Scheme::Cspm, Scheme::Dfpm, Scheme::Fpm] {
        let r = apply(&c, scheme, i, &f);
        assert!(
            (r.laplacian - 5.0).abs() < 1e-10,
            "{scheme:?}: {}",
            r.laplacian
        );
    }
    // Plain SPH carries the lattice bias of the eta^2 guard: quintic, h = dx, 0.994.
    let r = apply(&c, Scheme::Sph, i, &f);
    assert!(
        (r.laplacian / 5.0 - 0.99396).abs() < 1e-4,
        "{}",
        r.laplacian / 5.0
    );
}

#[test]
fn on_jittered_particles_the_gradient_corrected_laplacian_is_consistent() {
    // lap of a quadratic with a large gradient at 30 jittered interior particles. Measured
    // worst errors: sph 214 %, cspm 17 % (scalar form), dfpm 0.20 %, fpm 2e-14 (second-order
    // forms; with the scalar form they were 1.6 % and 1.0 %).
    let c = cloud::<2>(16, 0.2, 3);
    let f = |x: &Vector<2>| x[0] * x[0] + x[1] * x[1] + 3.0 * x[0];
    let mut worst = [0.0f64; 4];
    let mut rng = SplitMix64::new(11);
    for _ in 0..30 {
        let at = [
            5.0 + 6.0 * (rng.symmetric() + 1.0) / 2.0,
            5.0 + 6.0 * (rng.symmetric() + 1.0) / 2.0,
        ];
        let i = nearest(&c, at);
        for (s, scheme) in SCHEMES.iter().enumerate() {
            let r = apply(&c, *scheme, i, &f);
            worst[s] = worst[s].max((r.laplacian / 4.0 - 1.0).abs());
        }
    }
    assert!(worst[2] < 0.05 && worst[3] < 0.05, "dfpm, fpm: {worst:?}");
    assert!(
        worst[0] > 2.0 * worst[2] && worst[1] > 2.0 * worst[2],
        "{worst:?}"
    );
}

/// The Hessian of `quadratic`: anisotropic, its leading D x D block used.
const HESSIAN: [[f64; 3]; 3] = [[2.6, -0.4, 0.5], [-0.4, 0.4, 0.9], [0.5, 0.9, -1.2]];

/// linear(x) + 1/2 x^T H x: a quadratic with an anisotropic Hessian and a large gradient.
fn quadratic<const D: usize>(x: &Vector<D>) -> f64 {
    let mut f = linear(x);
    for a in 0..D {
        for b in 0..D {
            f += 0.5 * HESSIAN[a][b] * x[a] * x[b];
        }
    }
    f
}

/// The worst relative error of `scheme`'s Laplacian of `quadratic` (lap = tr H), and of its
/// scalar-normalised form, at 8 particles drawn around the centre of a 12^D cloud ("interior")
/// or next to its side x_D = 0, where the support is truncated ("edge").
fn quadratic_errors<const D: usize>(scheme: Scheme, jitter: f64, place: &str) -> (f64, f64) {
    let n = 12;
    let c = cloud::<D>(n, jitter, 5);
    let exact: f64 = (0..D).map(|a| HESSIAN[a][a]).sum();
    let mut rng = SplitMix64::new(17);
    let mut worst = (0.0f64, 0.0f64);
    for _ in 0..8 {
        let mut at: Vector<D> = std::array::from_fn(|_| n as f64 / 2.0 + 2.0 * rng.symmetric());
        if place == "edge" {
            at[D - 1] = 0.5;
        }
        let r = apply(&c, scheme, nearest(&c, at), &quadratic::<D>);
        worst.0 = worst.0.max((r.laplacian / exact - 1.0).abs());
        worst.1 = worst.1.max((r.scalar_laplacian / exact - 1.0).abs());
    }
    worst
}

fn check_quadratic<const D: usize>() {
    for place in ["interior", "edge"] {
        for jitter in [0.0, 0.2, 0.3] {
            let label = format!("{D}D {place} jitter {jitter}");
            // fpm solves the second-derivative system with its gradient's own second-order
            // error: exact to round-off everywhere (measured 7e-14 in 2D, 5e-13 in 3D).
            let (fpm, _) = quadratic_errors::<D>(Scheme::Fpm, jitter, place);
            assert!(fpm < 1e-11, "fpm {label}: {fpm}");
            // cspm (and sph) keep the scalar form, the same through either entry point.
            for scheme in [Scheme::Sph, Scheme::Cspm] {
                let (linear_form, scalar) = quadratic_errors::<D>(scheme, jitter, place);
                assert!((linear_form - scalar).abs() < 1e-12, "{scheme:?} {label}");
            }
            let (dfpm, dfpm_scalar) = quadratic_errors::<D>(Scheme::Dfpm, jitter, place);
            if place == "edge" {
                // At a truncated edge the sweeps would diverge: dfpm keeps the scalar form.
                assert!((dfpm - dfpm_scalar).abs() < 1e-12, "dfpm {label}");
            } else if jitter > 0.0 {
                // Inside, the sweeps' error and the decoupled gradient's: measured 0.55 %
                // (2D) and 0.37 % (3D) at jitter 0.2, 1.8 % and 1.5 % at 0.3; the scalar form
                // 4.5 % and 16 % at 0.2, 6.7 % and 25 % at 0.3.
                let bound = if jitter > 0.2 { 0.03 } else { 0.01 };
                assert!(dfpm < bound, "dfpm {label}: {dfpm}");
                assert!(
                    dfpm < dfpm_scalar / 3.0,
                    "dfpm {label}: {dfpm} vs {dfpm_scalar}"
                );
            } else {
                assert!(dfpm < 1e-12, "dfpm {label}: {dfpm}");
            }
        }
    }
}

#[test]
fn laplacians_of_quadratics_2d() {
    check_quadratic::<2>();
}

#[test]
fn laplacians_of_quadratics_3d() {
    check_quadratic::<3>();
}

#[test]
fn a_singular_fpm_matrix_falls_back() {
    // A particle whose neighbours lie on one line: the y-row of the matrix vanishes.
    let x: Vec<Vector<2>> = (0..7).map(|k| [k as f64 * 0.5, 1.0]).collect();
    let kernel = SmoothingKernel::new(KernelKind::Quintic, 1.0, 2);
    let mut grid = NeighborList::new(
        kernel.support_radius(),
        0.0,
        [0.0; 2],
        [4.0, 2.0],
        [false; 2],
        7,
    );
    grid.build(&x, &[0, 1, 2, 3, 4, 5, 6]);
    let (m, _) = Moments::of(3, &x, |_| 1.0, &grid, &kernel);
    let corr = Correction::new(Scheme::Fpm, &m);
    assert!(corr.fell_back);
    let g = corr.gradient.apply(0.0, &[1.0, 1.0]);
    assert!(g.iter().all(|v| v.is_finite()));
}
