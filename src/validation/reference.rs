//! Reference data: Ghia, Ghia & Shin 1982's tables of the lid-driven cavity.

/// Ghia, Ghia & Shin 1982 (Tables I and II), the lid-driven cavity of side L with the lid at
/// speed U along +x: the grid index k of each point on their 129-point grid (coordinate
/// k L / 128 from the bottom-left corner), with u / U on the vertical centreline x = L/2
/// at y = k L / 128, and v / U on the horizontal centreline y = L/2 at x = k L / 128; the
/// walls' points (k = 0 and 128) included.
#[derive(Debug, PartialEq)]
pub struct GhiaTable {
    pub reynolds: f64,
    /// (k, u / U) on x = L/2
    pub u: [(usize, f64); 17],
    /// (k, v / U) on y = L/2
    pub v: [(usize, f64); 17],
}

/// The y indices of Table I's points (u on x = L/2), top down.
const GHIA_Y: [usize; 17] = [
    128, 125, 124, 123, 122, 109, 94, 79, 64, 58, 36, 22, 13, 9, 8, 7, 0,
];
/// The x indices of Table II's points (v on y = L/2), right to left.
const GHIA_X: [usize; 17] = [
    128, 124, 123, 122, 121, 116, 110, 103, 64, 30, 29, 20, 12, 10, 9, 8, 0,
];

const fn pair(k: [usize; 17], values: [f64; 17]) -> [(usize, f64); 17] {
    let mut out = [(0, 0.0); 17];
    let mut i = 0;
    while i < 17 {
        out[i] = (k[i], values[i]);
        i += 1;
    }
    out
}

/// Ghia's tables at Re = 100 and 1000.
pub const GHIA: [GhiaTable; 2] = [
    GhiaTable {
        reynolds: 100.0,
        u: pair(
            GHIA_Y,
            [
                1.00000, 0.84123, 0.78871, 0.73722, 0.68717, 0.23151, 0.00332, -0.13641, -0.20581,
                -0.21090, -0.15662, -0.10150, -0.06434, -0.04775, -0.04192, -0.03717, 0.00000,
            ],
        ),
        v: pair(
            GHIA_X,
            [
                0.00000, -0.05906, -0.07391, -0.08864, -0.10313, -0.16914, -0.22445, -0.24533,
                0.05454, 0.17527, 0.17507, 0.16077, 0.12317, 0.10890, 0.10091, 0.09233, 0.00000,
            ],
        ),
    },
    GhiaTable {
        reynolds: 1000.0,
        u: pair(
            GHIA_Y,
            [
                1.00000, 0.65928, 0.57492, 0.51117, 0.46604, 0.33304, 0.18719, 0.05702, -0.06080,
                -0.10648, -0.27805, -0.38289, -0.29730, -0.22220, -0.20196, -0.18109, 0.00000,
            ],
        ),
        v: pair(
            GHIA_X,
            [
                0.00000, -0.21388, -0.27669, -0.33714, -0.39188, -0.51550, -0.42665, -0.31966,
                0.02526, 0.32235, 0.33075, 0.37095, 0.32627, 0.30353, 0.29012, 0.27485, 0.00000,
            ],
        ),
    },
];
