//! The stabilisation diagram: every order's physically possible poles, each marked by how
//! well it agrees with a pole of the previous order (frequency, damping, participation
//! vector), the o / f / d / v / s markers of PolyMAX-type tools (Peeters et al. 2004, Sec. 3).
//!
//! A pole is compared with the poles of the order before it in the estimate (order - 1): it is
//! stable in frequency when some pole there is within `freq_rel` of it, relative; in damping
//! as well when that pole's damping ratio is also within `damping_rel`, relative; in vector
//! when the MAC of their participation vectors is at least `mac_min`. Of the candidates within
//! the frequency limit, the one that passes the most tests decides the status.
//!
//! With one reference the participation vector is the scalar 1 (the residue is the mode shape
//! times a number), and the MAC of two scalars is 1: the vector test is then vacuous, `v`
//! means "frequency only" and `s` means "frequency and damping".

use nalgebra::Complex;

use super::IdentificationError;
use super::plscf::PlscfEstimate;

/// The limits of the stabilisation tests and of the physically possible poles.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StabilityCriteria {
    /// Frequency agreement with the previous order, relative. Default 0.01: the usual 1 %
    /// of PolyMAX-type tools; a physical pole of noisy data moves by 1e-4 to 1e-3 from order to
    /// order (this module's tests), a mathematical one by far more.
    pub freq_rel: f64,
    /// Damping-ratio agreement, relative. Default 0.05: the usual 5 %; damping is the least
    /// certain modal parameter, about ten times less than frequency.
    pub damping_rel: f64,
    /// The least MAC of the participation vectors. Default 0.98: the usual limit; two modes
    /// that close in frequency with participation vectors this alike are not told apart by
    /// the references anyway.
    pub mac_min: f64,
    /// The largest damping ratio kept. Default 0.2: structures of machines are damped well
    /// under 10 %, while the poles that model noise or the band's edges are spread over the
    /// band with large damping; 20 % keeps every structural mode with a margin.
    pub max_damping: f64,
}

impl Default for StabilityCriteria {
    fn default() -> Self {
        Self {
            freq_rel: 0.01,
            damping_rel: 0.05,
            mac_min: 0.98,
            max_damping: 0.2,
        }
    }
}

impl StabilityCriteria {
    /// Every limit positive and finite, the MAC and the damping at most 1.
    pub fn validate(&self) -> Result<(), IdentificationError> {
        for (name, value, ok, allowed) in [
            (
                "StabilityCriteria::freq_rel",
                self.freq_rel,
                self.freq_rel > 0.0 && self.freq_rel < 1.0,
                "above 0 and below 1",
            ),
            (
                "StabilityCriteria::damping_rel",
                self.damping_rel,
                self.damping_rel > 0.0 && self.damping_rel.is_finite(),
                "above 0 and finite",
            ),
            (
                "StabilityCriteria::mac_min",
                self.mac_min,
                (0.0..=1.0).contains(&self.mac_min),
                "from 0 to 1",
            ),
            (
                "StabilityCriteria::max_damping",
                self.max_damping,
                self.max_damping > 0.0 && self.max_damping <= 1.0,
                "above 0 and at most 1",
            ),
        ] {
            if !ok {
                return Err(IdentificationError::InvalidParameter {
                    name,
                    value,
                    allowed,
                });
            }
        }
        Ok(())
    }
}

/// How a pole agrees with the previous order.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum PoleStatus {
    /// `o`: no pole of the previous order within the frequency limit (or the first order).
    New,
    /// `f`: frequency only.
    Frequency,
    /// `v`: frequency and participation vector, not damping.
    FrequencyVector,
    /// `d`: frequency and damping, not participation vector.
    FrequencyDamping,
    /// `s`: frequency, damping and participation vector: stable.
    Stable,
}

impl PoleStatus {
    /// The diagram's marker: `o`, `f`, `v`, `d` or `s`.
    pub fn marker(self) -> char {
        match self {
            Self::New => 'o',
            Self::Frequency => 'f',
            Self::FrequencyVector => 'v',
            Self::FrequencyDamping => 'd',
            Self::Stable => 's',
        }
    }
}

/// A pole of the diagram.
#[derive(Debug, Clone, PartialEq)]
pub struct DiagramPole {
    /// The model order it was found at.
    pub order: usize,
    /// The pole, rad/s (Im s > 0).
    pub s: Complex<f64>,
    /// Undamped natural frequency |s| / (2 pi), Hz.
    pub freq_hz: f64,
    /// Damping ratio -Re(s) / |s|.
    pub damping_ratio: f64,
    /// Participation vector (one entry an input, unit norm).
    pub participation: Vec<Complex<f64>>,
    /// Agreement with the previous order.
    pub status: PoleStatus,
}

/// The stabilisation diagram.
#[derive(Debug, Clone, PartialEq)]
pub struct StabilisationDiagram {
    /// The orders, ascending.
    pub orders: Vec<usize>,
    /// The kept poles, by order and then ascending frequency.
    pub poles: Vec<DiagramPole>,
    /// The band's lowest and highest line, Hz: poles outside it are not kept.
    pub band_hz: (f64, f64),
    /// Poles dropped as not physical: damping ratio at or below 0 (a passive structure's free
    /// vibration decays; the estimator puts noise-fitting poles there, see
    /// [`super::plscf`]) or above [`StabilityCriteria::max_damping`], or outside the band.
    pub dropped: usize,
}

impl StabilisationDiagram {
    /// The poles of one order.
    pub fn at_order(&self, order: usize) -> impl Iterator<Item = &DiagramPole> {
        self.poles.iter().filter(move |p| p.order == order)
    }
}

/// The MAC of two complex vectors, |a^H b|^2 / (|a|^2 |b|^2); 0 when either is zero or their
/// lengths differ.
pub fn complex_mac(a: &[Complex<f64>], b: &[Complex<f64>]) -> f64 {
    if a.len() != b.len() {
        return 0.0;
    }
    let ab: Complex<f64> = a.iter().zip(b).map(|(x, y)| x.conj() * y).sum();
    let aa: f64 = a.iter().map(|x| x.norm_sqr()).sum();
    let bb: f64 = b.iter().map(|x| x.norm_sqr()).sum();
    if aa <= 0.0 || bb <= 0.0 {
        return 0.0;
    }
    (ab.norm_sqr() / (aa * bb)).clamp(0.0, 1.0)
}

/// The diagram of `estimate` under `criteria` (module notes).
pub fn stabilisation_diagram(
    estimate: &PlscfEstimate,
    criteria: &StabilityCriteria,
) -> Result<StabilisationDiagram, IdentificationError> {
    criteria.validate()?;
    let (f_lo, f_hi) = estimate.band_hz;
    let mut poles: Vec<DiagramPole> = Vec::new();
    let mut dropped = 0;
    let mut previous: Vec<DiagramPole> = Vec::new();
    let mut previous_order: Option<usize> = None;
    for op in &estimate.orders {
        let comparable = previous_order == Some(op.order.wrapping_sub(1));
        let mut current = Vec::with_capacity(op.poles.len());
        for p in &op.poles {
            if !(p.damping_ratio > 0.0
                && p.damping_ratio <= criteria.max_damping
                && p.freq_hz >= f_lo
                && p.freq_hz <= f_hi)
            {
                dropped += 1;
                continue;
            }
            let status = if comparable {
                status_against(
                    p.freq_hz,
                    p.damping_ratio,
                    &p.participation,
                    &previous,
                    criteria,
                )
            } else {
                PoleStatus::New
            };
            current.push(DiagramPole {
                order: op.order,
                s: p.s,
                freq_hz: p.freq_hz,
                damping_ratio: p.damping_ratio,
                participation: p.participation.clone(),
                status,
            });
        }
        poles.extend(current.iter().cloned());
        previous = current;
        previous_order = Some(op.order);
    }
    Ok(StabilisationDiagram {
        orders: estimate.orders.iter().map(|o| o.order).collect(),
        poles,
        band_hz: estimate.band_hz,
        dropped,
    })
}

/// The best status a pole reaches against the poles of the previous order.
fn status_against(
    freq_hz: f64,
    damping: f64,
    participation: &[Complex<f64>],
    previous: &[DiagramPole],
    c: &StabilityCriteria,
) -> PoleStatus {
    previous
        .iter()
        .filter(|q| (freq_hz - q.freq_hz).abs() <= c.freq_rel * q.freq_hz)
        .map(|q| {
            let d = (damping - q.damping_ratio).abs() <= c.damping_rel * q.damping_ratio;
            let v = complex_mac(participation, &q.participation) >= c.mac_min;
            match (d, v) {
                (true, true) => PoleStatus::Stable,
                (true, false) => PoleStatus::FrequencyDamping,
                (false, true) => PoleStatus::FrequencyVector,
                (false, false) => PoleStatus::Frequency,
            }
        })
        .max()
        .unwrap_or(PoleStatus::New)
}
