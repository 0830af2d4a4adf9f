//! Complex mode shapes: their real-normalised form and how far they are from a real (normal)
//! mode.
//!
//! A real mode's entries lie on one line through the origin of the complex plane (all in
//! phase or in antiphase). The rotation e^(i t) that maximises the norm of the real part,
//! |Re(e^(i t) psi)|^2 = (|psi|^2 + Re(e^(2 i t) sum_k psi_k^2)) / 2, is
//! t = -arg(sum_k psi_k^2) / 2: it puts the best line through the origin on the real axis
//! (the principal direction of the points (Re psi_k, Im psi_k), the first right singular
//! vector of [Re psi, Im psi]).
//!
//! - MPC, the modal phase collinearity (Pappa, Elliott, Schenk, "Consistent-mode indicator
//!   for the eigensystem realization algorithm", J. Guidance, Control, and Dynamics 16, 1993),
//!   in its eigenvalue form: with S = [[Sxx, Sxy], [Sxy, Syy]], Sxx = Re psi . Re psi,
//!   Syy = Im psi . Im psi, Sxy = Re psi . Im psi,
//!   MPC = ((Sxx - Syy)^2 + 4 Sxy^2) / (Sxx + Syy)^2 = ((l1 - l2) / (l1 + l2))^2,
//!   1 for a real mode (l2 = 0), 0 for a circle of equal entries in every phase. Uncentred,
//!   as Reynders, Houbrechts and De Roeck write it ("Fully automated (operational) modal
//!   analysis", MSSP 29, 2012): the line must pass through the origin.
//! - MPD, the mean phase deviation (Reynders et al. 2012, Eq. 27): the magnitude-weighted
//!   mean of each entry's angle from that line, sum_k |psi_k| delta_k / sum_k |psi_k| with
//!   delta_k in [0, 90] degrees the angle between psi_k and the line (either direction),
//!   0 for a real mode.

use nalgebra::Complex;

/// `shape` rotated to maximise the norm of its real part, and scaled so that its entry of
/// largest magnitude has magnitude 1 and a positive real part; and the real part of that,
/// scaled so that its entry of largest magnitude is +1. A zero shape stays zero.
pub fn normalise_shape(shape: &[Complex<f64>]) -> (Vec<Complex<f64>>, Vec<f64>) {
    let sum_sq: Complex<f64> = shape.iter().map(|x| x * x).sum();
    let rot = Complex::from_polar(1.0, -0.5 * sum_sq.arg());
    let rotated: Vec<Complex<f64>> = shape.iter().map(|x| x * rot).collect();
    let big = rotated
        .iter()
        .copied()
        .fold(Complex::new(0.0, 0.0), |a, b| {
            if b.norm() > a.norm() { b } else { a }
        });
    if big.norm() == 0.0 {
        return (rotated, vec![0.0; shape.len()]);
    }
    let sign = if big.re < 0.0 { -1.0 } else { 1.0 };
    let complex: Vec<Complex<f64>> = rotated.iter().map(|x| x * (sign / big.norm())).collect();
    let real_big = complex
        .iter()
        .map(|x| x.re)
        .fold(0.0_f64, |a, b| if b.abs() > a.abs() { b } else { a });
    let real = if real_big == 0.0 {
        vec![0.0; shape.len()]
    } else {
        complex.iter().map(|x| x.re / real_big).collect()
    };
    (complex, real)
}

/// The modal phase collinearity (module notes), in [0, 1]; 0 for a zero shape.
pub fn mpc(shape: &[Complex<f64>]) -> f64 {
    let sxx: f64 = shape.iter().map(|x| x.re * x.re).sum();
    let syy: f64 = shape.iter().map(|x| x.im * x.im).sum();
    let sxy: f64 = shape.iter().map(|x| x.re * x.im).sum();
    let total = sxx + syy;
    if total <= 0.0 {
        return 0.0;
    }
    (((sxx - syy).powi(2) + 4.0 * sxy * sxy) / (total * total)).clamp(0.0, 1.0)
}

/// The mean phase deviation (module notes), degrees, in [0, 90]; 0 for a zero shape.
pub fn mpd_deg(shape: &[Complex<f64>]) -> f64 {
    let sum_sq: Complex<f64> = shape.iter().map(|x| x * x).sum();
    let rot = Complex::from_polar(1.0, -0.5 * sum_sq.arg());
    let (mut num, mut den) = (0.0, 0.0);
    for x in shape {
        let y = x * rot;
        let a = y.norm();
        if a > 0.0 {
            num += a * y.im.abs().atan2(y.re.abs());
            den += a;
        }
    }
    if den > 0.0 {
        (num / den).to_degrees()
    } else {
        0.0
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A real shape in any phase: MPC 1, MPD 0, the real part recovered with its sign.
    #[test]
    fn a_rotated_real_shape_is_real() {
        let phase = Complex::from_polar(2.0, 0.7);
        let shape: Vec<Complex<f64>> = [0.5, -1.0, 0.25].iter().map(|&v| phase * v).collect();
        assert!((mpc(&shape) - 1.0).abs() < 1e-14);
        assert!(mpd_deg(&shape) < 1e-6);
        let (c, r) = normalise_shape(&shape);
        assert!((c[1] - Complex::new(1.0, 0.0)).norm() < 1e-14, "{c:?}");
        for (a, b) in r.iter().zip([-0.5, 1.0, -0.25]) {
            assert!((a - b).abs() < 1e-14, "{r:?}");
        }
    }

    /// Three entries 120 degrees apart of equal size: no line fits, MPC 0; two entries 90
    /// degrees apart of equal size: each is 45 degrees from the best line, MPD 45.
    #[test]
    fn the_least_collinear_shapes() {
        let circle: Vec<Complex<f64>> = (0..3)
            .map(|k| Complex::from_polar(1.0, 2.0 * std::f64::consts::PI * k as f64 / 3.0))
            .collect();
        assert!(mpc(&circle) < 1e-14);
        let quarter = [Complex::new(1.0, 0.0), Complex::new(0.0, 1.0)];
        assert!(
            (mpd_deg(&quarter) - 45.0).abs() < 1e-9,
            "{}",
            mpd_deg(&quarter)
        );
        assert_eq!(mpc(&[]), 0.0);
        assert_eq!(mpd_deg(&[Complex::new(0.0, 0.0)]), 0.0);
    }
}
