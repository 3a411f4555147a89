//! Martin & Moyce 1952's dam-break front: the reference a front observer's picture draws
//! (`observer.reference = "martin-moyce"`), and the tests compare with.

/// Martin & Moyce 1952, the dam break of a column of width a and height 2a (n^2 = 2,
/// a = 2.25 in): the surge front Z = x / a against T = t sqrt(2 g / a).
pub const MARTIN_MOYCE: [(f64, f64); 10] = [
    (0.832, 1.217),
    (1.219, 1.474),
    (1.997, 2.292),
    (2.547, 2.995),
    (3.345, 4.134),
    (4.034, 4.944),
    (4.418, 5.881),
    (5.091, 6.980),
    (5.685, 7.945),
    (6.306, 8.966),
];

/// Martin & Moyce's front in a case's units: (t, x) for a column of width `width` whose back
/// wall is at x = 0, under gravity `g`.
pub fn martin_moyce_front(width: f64, g: f64) -> Vec<(f64, f64)> {
    let scale = (2.0 * g / width).sqrt();
    MARTIN_MOYCE
        .iter()
        .map(|&(t, z)| (t / scale, z * width))
        .collect()
}
