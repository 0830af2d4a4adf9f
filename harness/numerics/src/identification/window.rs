//! The correction of poles identified from exponentially windowed data.
//!
//! An impact test often multiplies the response (and the force) by w(t) = exp(-t / tau) so
//! that a lightly damped response dies within the record. The windowed impulse response
//! h(t) exp(-t / tau) = sum_r [R_r exp((s_r - 1 / tau) t) + c.c.] has the same residues R_r
//! and poles shifted by -1 / tau in real part: its FRF is H(i w + 1 / tau), the true FRF
//! evaluated 1 / tau to the right of the imaginary axis. So:
//!
//! - identify the poles (pLSCF) and the residues (LSFD) on the windowed data with the
//!   windowed poles: there they are the model of those data, and the residues are the true
//!   ones;
//! - then shift the poles back, s = s_w + 1 / tau, and recompute frequency and damping from
//!   the shifted pole exactly: f = |s| / (2 pi), zeta = -Re(s) / |s|. (The common shortcut
//!   zeta = zeta_w - 1 / (tau w_n) holds only to first order: it takes |s_w| for |s|.)

use std::f64::consts::PI;

use nalgebra::Complex;

use super::IdentificationError;

/// A pole with the exponential window's shift removed.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WindowCorrectedPole {
    /// The true pole s = s_w + 1 / tau, rad/s.
    pub s: Complex<f64>,
    /// Undamped natural frequency |s| / (2 pi), Hz.
    pub freq_hz: f64,
    /// Damping ratio -Re(s) / |s| (negative when the window's shift exceeds the pole's decay:
    /// a tau that is not the test's).
    pub damping_ratio: f64,
}

/// The true pole of `s_windowed` (rad/s) identified from data windowed by exp(-t / tau_s).
pub fn remove_exponential_window(
    s_windowed: Complex<f64>,
    tau_s: f64,
) -> Result<WindowCorrectedPole, IdentificationError> {
    if !(tau_s.is_finite() && tau_s > 0.0) {
        return Err(IdentificationError::InvalidParameter {
            name: "tau_s",
            value: tau_s,
            allowed: "a finite time constant above 0 s",
        });
    }
    if !(s_windowed.re.is_finite() && s_windowed.im.is_finite()) {
        return Err(IdentificationError::InvalidParameter {
            name: "s_windowed",
            value: f64::NAN,
            allowed: "a finite pole",
        });
    }
    let s = s_windowed + Complex::new(1.0 / tau_s, 0.0);
    let w = s.norm();
    Ok(WindowCorrectedPole {
        s,
        freq_hz: w / (2.0 * PI),
        damping_ratio: if w > 0.0 { -s.re / w } else { 0.0 },
    })
}
