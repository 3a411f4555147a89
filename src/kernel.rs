//! Smoothing kernels W(r, h) and their radial derivatives dW/dr, in 2D and 3D.
//!
//! Every kernel is written as W(r, h) = sigma_D / h^D * w(q) with q = r / h, where w is the
//! dimensionless shape and sigma_D normalises the integral of W over space to 1. The support
//! radius is `support_factor() * h`.

use serde::Deserialize;

use crate::base::lanes::Real;

/// A radially symmetric smoothing kernel, as a dimensionless shape w(q), q = r / h.
pub trait Kernel {
    /// kappa: W vanishes for r >= kappa h.
    fn support_factor(&self) -> f64;
    /// w(q), the shape before normalisation, for a scalar q or lanes of them. Written
    /// branch-free, so that it vanishes (exactly) beyond the support in every lane.
    fn shape<R: Real>(&self, q: R) -> R;
    /// dw/dq.
    fn shape_derivative<R: Real>(&self, q: R) -> R;
    /// sigma_D such that the integral of sigma_D / h^D * w(r/h) over R^D is 1 (D = 2 or 3).
    fn normalisation(&self, dim: usize) -> f64;
}

/// Cubic B-spline (Monaghan & Lattanzio 1985), support 2h.
#[derive(Debug, Clone, Copy)]
pub struct CubicSpline;

impl Kernel for CubicSpline {
    fn support_factor(&self) -> f64 {
        2.0
    }
    // Written branch-free: w = (2 - q)_+^3 / 4 - (1 - q)_+^3, which is 1 - 1.5 q^2 + 0.75 q^3 on
    // [0, 1) and (2 - q)^3 / 4 on [1, 2).
    #[inline(always)]
    fn shape<R: Real>(&self, q: R) -> R {
        let c = R::splat;
        let (t2, t1) = ((c(2.0) - q).max(c(0.0)), (c(1.0) - q).max(c(0.0)));
        c(0.25) * t2 * t2 * t2 - t1 * t1 * t1
    }
    #[inline(always)]
    fn shape_derivative<R: Real>(&self, q: R) -> R {
        let c = R::splat;
        let (t2, t1) = ((c(2.0) - q).max(c(0.0)), (c(1.0) - q).max(c(0.0)));
        c(-0.75) * t2 * t2 + c(3.0) * t1 * t1
    }
    fn normalisation(&self, dim: usize) -> f64 {
        match dim {
            2 => 10.0 / (7.0 * std::f64::consts::PI),
            _ => 1.0 / std::f64::consts::PI,
        }
    }
}

/// Quintic spline (Morris, Fox & Zhu 1997), support 3h.
#[derive(Debug, Clone, Copy)]
pub struct QuinticSpline;

impl Kernel for QuinticSpline {
    fn support_factor(&self) -> f64 {
        3.0
    }
    // Written branch-free: w = (3 - q)_+^5 - 6 (2 - q)_+^5 + 15 (1 - q)_+^5.
    #[inline(always)]
    fn shape<R: Real>(&self, q: R) -> R {
        let c = R::splat;
        let p5 = |t: R| {
            let t = t.max(c(0.0));
            let t2 = t * t;
            t2 * t2 * t
        };
        p5(c(3.0) - q) - c(6.0) * p5(c(2.0) - q) + c(15.0) * p5(c(1.0) - q)
    }
    #[inline(always)]
    fn shape_derivative<R: Real>(&self, q: R) -> R {
        let c = R::splat;
        let p4 = |t: R| {
            let t = t.max(c(0.0));
            let t2 = t * t;
            t2 * t2
        };
        c(-5.0) * p4(c(3.0) - q) + c(30.0) * p4(c(2.0) - q) - c(75.0) * p4(c(1.0) - q)
    }
    fn normalisation(&self, dim: usize) -> f64 {
        match dim {
            2 => 7.0 / (478.0 * std::f64::consts::PI),
            _ => 1.0 / (120.0 * std::f64::consts::PI),
        }
    }
}

/// Wendland C2 (Wendland 1995; Dehnen & Aly 2012 scaling), support 2h.
#[derive(Debug, Clone, Copy)]
pub struct WendlandC2;

impl Kernel for WendlandC2 {
    fn support_factor(&self) -> f64 {
        2.0
    }
    // Written branch-free: t = (1 - q/2)_+, w = t^4 (2q + 1), dw/dq = -5 q t^3.
    #[inline(always)]
    fn shape<R: Real>(&self, q: R) -> R {
        let c = R::splat;
        let t = (c(1.0) - c(0.5) * q).max(c(0.0));
        let t2 = t * t;
        t2 * t2 * (c(2.0) * q + c(1.0))
    }
    #[inline(always)]
    fn shape_derivative<R: Real>(&self, q: R) -> R {
        let c = R::splat;
        let t = (c(1.0) - c(0.5) * q).max(c(0.0));
        c(-5.0) * q * t * t * t
    }
    fn normalisation(&self, dim: usize) -> f64 {
        match dim {
            2 => 7.0 / (4.0 * std::f64::consts::PI),
            _ => 21.0 / (16.0 * std::f64::consts::PI),
        }
    }
}

/// The kernel a case selects (`particles.kernel`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize, serde::Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum KernelKind {
    Cubic,
    Quintic,
    WendlandC2,
}

impl KernelKind {
    pub const ALL: [KernelKind; 3] = [
        KernelKind::Cubic,
        KernelKind::Quintic,
        KernelKind::WendlandC2,
    ];

    pub fn name(self) -> &'static str {
        match self {
            KernelKind::Cubic => "cubic",
            KernelKind::Quintic => "quintic",
            KernelKind::WendlandC2 => "wendland-c2",
        }
    }
}

impl Kernel for KernelKind {
    fn support_factor(&self) -> f64 {
        match self {
            KernelKind::Cubic => CubicSpline.support_factor(),
            KernelKind::Quintic => QuinticSpline.support_factor(),
            KernelKind::WendlandC2 => WendlandC2.support_factor(),
        }
    }
    #[inline(always)]
    fn shape<R: Real>(&self, q: R) -> R {
        match self {
            KernelKind::Cubic => CubicSpline.shape(q),
            KernelKind::Quintic => QuinticSpline.shape(q),
            KernelKind::WendlandC2 => WendlandC2.shape(q),
        }
    }
    #[inline(always)]
    fn shape_derivative<R: Real>(&self, q: R) -> R {
        match self {
            KernelKind::Cubic => CubicSpline.shape_derivative(q),
            KernelKind::Quintic => QuinticSpline.shape_derivative(q),
            KernelKind::WendlandC2 => WendlandC2.shape_derivative(q),
        }
    }
    fn normalisation(&self, dim: usize) -> f64 {
        match self {
            KernelKind::Cubic => CubicSpline.normalisation(dim),
            KernelKind::Quintic => QuinticSpline.normalisation(dim),
            KernelKind::WendlandC2 => WendlandC2.normalisation(dim),
        }
    }
}

/// A kernel at a fixed smoothing length h in a fixed dimension, with its constants folded in.
#[derive(Debug, Clone, Copy)]
pub struct SmoothingKernel {
    pub kind: KernelKind,
    pub h: f64,
    pub dim: usize,
    /// sigma_D / h^D
    w_factor: f64,
    /// sigma_D / h^(D+1)
    dw_factor: f64,
    inv_h: f64,
    support_radius: f64,
}

impl SmoothingKernel {
    pub fn new(kind: KernelKind, h: f64, dim: usize) -> Self {
        let sigma = kind.normalisation(dim);
        let hd = h.powi(dim as i32);
        SmoothingKernel {
            kind,
            h,
            dim,
            w_factor: sigma / hd,
            dw_factor: sigma / (hd * h),
            inv_h: 1.0 / h,
            support_radius: kind.support_factor() * h,
        }
    }

    /// kappa h: the radius beyond which W and dW/dr vanish.
    #[inline(always)]
    pub fn support_radius(&self) -> f64 {
        self.support_radius
    }

    /// dx^D sum_j W(|x_j|) over the lattice of spacing `dx` around a lattice point, itself
    /// included: the partition of unity, 1 to within the kernel's consistency (quintic,
    /// h = dx: 1 + 6.3e-5 in 2D; Wendland C2, h = 1.5 dx: 1 + 5.1e-3).
    pub fn lattice_sum(&self, dx: f64) -> f64 {
        let n = (self.support_radius / dx).ceil() as i64 + 1;
        let depth = if self.dim == 3 { n } else { 0 };
        let mut sum = 0.0;
        for i in -n..=n {
            for j in -n..=n {
                for l in -depth..=depth {
                    sum += self.w(dx * ((i * i + j * j + l * l) as f64).sqrt());
                }
            }
        }
        sum * dx.powi(self.dim as i32)
    }

    /// W(r, h), of one r or of lanes of them.
    #[inline(always)]
    pub fn w<R: Real>(&self, r: R) -> R {
        self.w_of(&self.kind, r)
    }

    /// dW/dr (<= 0).
    #[inline(always)]
    pub fn dw_dr<R: Real>(&self, r: R) -> R {
        self.dw_dr_of(&self.kind, r)
    }

    /// W(r, h) with the shape given as a type (`shape` must be of this kernel's kind): pair
    /// loops compiled once per shape do not branch on the kind.
    #[inline(always)]
    pub fn w_of<K: Kernel, R: Real>(&self, shape: &K, r: R) -> R {
        R::splat(self.w_factor) * shape.shape(r * R::splat(self.inv_h))
    }

    /// dW/dr with the shape given as a type, as `w_of`.
    #[inline(always)]
    pub fn dw_dr_of<K: Kernel, R: Real>(&self, shape: &K, r: R) -> R {
        R::splat(self.dw_factor) * shape.shape_derivative(r * R::splat(self.inv_h))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Radial quadrature of W over R^D: 2 pi int r W dr (2D), 4 pi int r^2 W dr (3D).
    fn integral(kernel: &SmoothingKernel) -> f64 {
        let n = 200_000;
        let rmax = kernel.support_radius();
        let dr = rmax / n as f64;
        let mut s = 0.0;
        for i in 0..n {
            let r = (i as f64 + 0.5) * dr;
            let shell = if kernel.dim == 2 {
                2.0 * std::f64::consts::PI * r
            } else {
                4.0 * std::f64::consts::PI * r * r
            };
            s += shell * kernel.w(r) * dr;
        }
        s
    }

    #[test]
    fn every_kernel_integrates_to_one_in_2d_and_3d() {
        for kind in KernelKind::ALL {
            for dim in [2, 3] {
                let k = SmoothingKernel::new(kind, 0.37, dim);
                let s = integral(&k);
                assert!((s - 1.0).abs() < 1e-8, "{kind:?} {dim}D integrates to {s}");
            }
        }
    }

    #[test]
    fn derivative_matches_finite_difference() {
        for kind in KernelKind::ALL {
            let k = SmoothingKernel::new(kind, 0.5, 2);
            let eps = 1e-6;
            let mut r = 0.013;
            while r < k.support_radius() - 2.0 * eps {
                let fd = (k.w(r + eps) - k.w(r - eps)) / (2.0 * eps);
                let scale = k.w(0.0) / k.h;
                assert!(
                    (fd - k.dw_dr(r)).abs() < 1e-6 * scale,
                    "{kind:?} at r = {r}: dW/dr {} vs finite difference {fd}",
                    k.dw_dr(r)
                );
                assert!(k.dw_dr(r) <= 0.0);
                r += 0.0173;
            }
        }
    }

    #[test]
    fn kernels_vanish_at_the_support_radius() {
        for kind in KernelKind::ALL {
            let k = SmoothingKernel::new(kind, 1.0, 3);
            assert_eq!(k.w(k.support_radius()), 0.0);
            assert_eq!(k.dw_dr(k.support_radius()), 0.0);
            assert!(k.w(0.999 * k.support_radius()) > 0.0);
        }
    }

    /// Sum of V W over a regular lattice (dx = 1) around a lattice point: the partition of unity.
    fn lattice_sum(kind: KernelKind, h_ratio: f64, dim: usize) -> f64 {
        SmoothingKernel::new(kind, h_ratio, dim).lattice_sum(1.0)
    }

    #[test]
    fn lattice_sum_is_one() {
        // Measured deviations |sum - 1| (2D, 3D): cubic h = 1.2 dx 2.4e-4, 8.1e-4; cubic
        // h = 1.5 dx 3.4e-3, 1.8e-3; quintic h = dx 6.3e-5, 2.0e-5; Wendland C2 h = 1.5 dx
        // 5.1e-3, 3.1e-3; h = 2 dx 1.2e-3, 5.5e-4. Each bound sits just above its measurement.
        for (kind, h_ratio, tolerance) in [
            (KernelKind::Cubic, 1.2, 1e-3),
            (KernelKind::Cubic, 1.5, 4e-3),
            (KernelKind::Quintic, 1.0, 1e-4),
            (KernelKind::WendlandC2, 1.5, 6e-3),
            (KernelKind::WendlandC2, 2.0, 1.5e-3),
        ] {
            for dim in [2, 3] {
                let s = lattice_sum(kind, h_ratio, dim);
                assert!(
                    (s - 1.0).abs() < tolerance,
                    "{kind:?} h = {h_ratio} dx, {dim}D: sum {s}"
                );
            }
        }
    }
}
