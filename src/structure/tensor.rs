//! Small D x D matrices on `[[f64; D]; D]` (row-major, `m[row][col]`): the deformation
//! gradient and the stresses of an elastic body.

use crate::base::vector::Vector;

pub type Matrix<const D: usize> = [[f64; D]; D];

pub fn identity<const D: usize>() -> Matrix<D> {
    std::array::from_fn(|r| std::array::from_fn(|c| if r == c { 1.0 } else { 0.0 }))
}

pub fn zero<const D: usize>() -> Matrix<D> {
    [[0.0; D]; D]
}

pub fn mul<const D: usize>(a: &Matrix<D>, b: &Matrix<D>) -> Matrix<D> {
    std::array::from_fn(|r| std::array::from_fn(|c| (0..D).map(|k| a[r][k] * b[k][c]).sum()))
}

/// A^T B.
pub fn transpose_mul<const D: usize>(a: &Matrix<D>, b: &Matrix<D>) -> Matrix<D> {
    std::array::from_fn(|r| std::array::from_fn(|c| (0..D).map(|k| a[k][r] * b[k][c]).sum()))
}

pub fn transpose<const D: usize>(a: &Matrix<D>) -> Matrix<D> {
    std::array::from_fn(|r| std::array::from_fn(|c| a[c][r]))
}

/// A v.
#[inline(always)]
pub fn apply<const D: usize>(a: &Matrix<D>, v: &Vector<D>) -> Vector<D> {
    std::array::from_fn(|r| {
        let mut s = 0.0;
        for k in 0..D {
            s += a[r][k] * v[k];
        }
        s
    })
}

/// A^T v.
#[inline(always)]
pub fn apply_transpose<const D: usize>(a: &Matrix<D>, v: &Vector<D>) -> Vector<D> {
    std::array::from_fn(|c| {
        let mut s = 0.0;
        for k in 0..D {
            s += a[k][c] * v[k];
        }
        s
    })
}

pub fn trace<const D: usize>(a: &Matrix<D>) -> f64 {
    (0..D).map(|k| a[k][k]).sum()
}

/// A : B.
pub fn contract<const D: usize>(a: &Matrix<D>, b: &Matrix<D>) -> f64 {
    (0..D)
        .flat_map(|r| (0..D).map(move |c| (r, c)))
        .map(|(r, c)| a[r][c] * b[r][c])
        .sum()
}

pub fn determinant<const D: usize>(a: &Matrix<D>) -> f64 {
    match D {
        1 => a[0][0],
        2 => a[0][0] * a[1][1] - a[0][1] * a[1][0],
        _ => {
            a[0][0] * (a[1][1] * a[2][2] - a[1][2] * a[2][1])
                - a[0][1] * (a[1][0] * a[2][2] - a[1][2] * a[2][0])
                + a[0][2] * (a[1][0] * a[2][1] - a[1][1] * a[2][0])
        }
    }
}

/// A^-1 by the adjugate (D <= 3), None if singular.
pub fn inverse<const D: usize>(a: &Matrix<D>) -> Option<Matrix<D>> {
    let det = determinant(a);
    if det == 0.0 || !det.is_finite() {
        return None;
    }
    let mut inv = zero::<D>();
    match D {
        1 => inv[0][0] = 1.0 / a[0][0],
        2 => {
            inv[0][0] = a[1][1] / det;
            inv[0][1] = -a[0][1] / det;
            inv[1][0] = -a[1][0] / det;
            inv[1][1] = a[0][0] / det;
        }
        _ => {
            for r in 0..3 {
                for c in 0..3 {
                    // The cofactor of a[c][r], cyclically.
                    let (r1, r2) = ((c + 1) % 3, (c + 2) % 3);
                    let (c1, c2) = ((r + 1) % 3, (r + 2) % 3);
                    inv[r][c] = (a[r1][c1] * a[r2][c2] - a[r1][c2] * a[r2][c1]) / det;
                }
            }
        }
    }
    Some(inv)
}

/// a (x) b, (a (x) b)_rc = a_r b_c.
#[inline(always)]
pub fn outer<const D: usize>(a: &Vector<D>, b: &Vector<D>) -> Matrix<D> {
    std::array::from_fn(|r| std::array::from_fn(|c| a[r] * b[c]))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_inverse_inverts() {
        let a: Matrix<3> = [[2.0, 1.0, 0.5], [0.3, 3.0, -1.0], [0.2, 0.1, 1.5]];
        let p = mul(&a, &inverse(&a).unwrap());
        for r in 0..3 {
            for c in 0..3 {
                assert!((p[r][c] - if r == c { 1.0 } else { 0.0 }).abs() < 1e-14);
            }
        }
        let b: Matrix<2> = [[2.0, 1.0], [0.3, 3.0]];
        let q = mul(&inverse(&b).unwrap(), &b);
        assert!((q[0][0] - 1.0).abs() < 1e-15 && q[1][0].abs() < 1e-15);
        assert!(inverse(&[[1.0, 2.0], [2.0, 4.0]]).is_none());
    }
}
