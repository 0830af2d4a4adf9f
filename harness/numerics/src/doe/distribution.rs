//! The laws of a design's parameters, each given by its quantile function (the inverse CDF),
//! which maps a unit coordinate u to the value whose probability of not being exceeded is u.
//! Mapping each column of a unit design through its law (the inverse-transform method) turns
//! points spread evenly over the unit hypercube into points spread by the laws, and keeps the
//! stratification of a Sobol' or Latin hypercube design in every one-dimensional projection.
//!
//! The normal law's quantile is `statrs`' (`Normal::inverse_cdf`, a port of Boost's `erfc_inv`
//! rational approximations; within one ulp of the tabulated values at u = 0.975, 0.999 and
//! 1e-10); the others are closed forms.
//!
//! ## The ends u = 0 and u = 1
//!
//! The bounded laws reach their bounds: u = 0 gives `min` and u = 1 gives `max`, exactly, so a
//! [`grid`](crate::doe::grid()) that includes its ends holds the extreme values an engineer
//! asked for. The normal and log-normal laws have no end, and u = 0 or 1 is refused
//! ([`DistributionError::UnboundedEnd`]) rather than answered with an infinity or a value at an
//! arbitrary clamp: a grid with ends over a normal parameter is a mistake in the study, not a
//! design. The samplers never give u = 0 or 1 ([`sobol`](crate::doe::sobol()) and
//! [`lhs`](crate::doe::lhs()) stay inside (0, 1)), so they map through every law.

use nalgebra::DMatrix;
use statrs::distribution::{ContinuousCDF, Normal};

use super::error::DoeError;

/// A parameter's law. Units are the parameter's own (SI inside covalid): `min`, `max`, `mean`
/// and `std` are values of the parameter, not of its logarithm.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Distribution {
    /// Uniform on [min, max]: value = (1 - u) min + u max. Needs finite min < max.
    Uniform {
        /// Lower bound (the value at u = 0).
        min: f64,
        /// Upper bound (the value at u = 1).
        max: f64,
    },
    /// Log-uniform on [min, max] (ln of the value uniform): value = exp(ln min + u (ln max -
    /// ln min)), the median is sqrt(min max). For a parameter known to a factor (a joint
    /// stiffness "between 1e6 and 1e8 N/m"), each decade gets the same share of points. Needs
    /// finite 0 < min < max.
    LogUniform {
        /// Lower bound, > 0 (the value at u = 0).
        min: f64,
        /// Upper bound (the value at u = 1).
        max: f64,
    },
    /// Normal: value = mean + std Phi^-1(u). Needs finite mean and finite std > 0; u in (0, 1).
    Normal {
        /// Mean (and median) of the value.
        mean: f64,
        /// Standard deviation of the value, > 0.
        std: f64,
    },
    /// Log-normal, stated by the mean and standard deviation of the value itself, as a data
    /// sheet or a test series gives them (and as for [`Distribution::Normal`], so a parameter
    /// changes law without changing its numbers). With the coefficient of variation
    /// c = std / mean, ln(value) is normal with
    ///
    /// sigma_ln^2 = ln(1 + c^2),  mu_ln = ln(mean) - sigma_ln^2 / 2,
    ///
    /// so the median is exp(mu_ln) = mean / sqrt(1 + c^2), and value = exp(mu_ln + sigma_ln
    /// Phi^-1(u)) ([`log_normal_ln_params`]). An engineer who states a median m and a factor k
    /// at one sigma instead has mu_ln = ln m, sigma_ln = ln k, hence mean = m exp(sigma_ln^2 /
    /// 2) and std = mean sqrt(exp(sigma_ln^2) - 1). Needs finite mean > 0 and finite std > 0;
    /// u in (0, 1).
    LogNormal {
        /// Mean of the value, > 0.
        mean: f64,
        /// Standard deviation of the value, > 0.
        std: f64,
    },
}

/// An invalid law, or a unit coordinate that a law cannot map.
#[derive(Debug, Clone, Copy, PartialEq, thiserror::Error)]
pub enum DistributionError {
    /// A parameter of the law that is NaN or infinite.
    #[error("{name} = {value} is not finite; a finite number is needed")]
    NotFinite {
        /// Which parameter (`min`, `max`, `mean`, `std`, or a log-normal law's `(std / mean)^2`).
        name: &'static str,
        /// Its value.
        value: f64,
    },
    /// min >= max.
    #[error("min = {min} is not below max = {max}; min < max is needed")]
    EmptyRange {
        /// The lower bound given.
        min: f64,
        /// The upper bound given.
        max: f64,
    },
    /// A log-uniform law's lower bound <= 0.
    #[error("log-uniform min = {min} is not positive; 0 < min < max is needed")]
    LogBoundNotPositive {
        /// The lower bound given.
        min: f64,
    },
    /// std <= 0.
    #[error("std = {std} is not positive; std > 0 is needed")]
    StdNotPositive {
        /// The standard deviation given.
        std: f64,
    },
    /// A log-normal law's mean <= 0 (its values are positive, so is its mean).
    #[error("log-normal mean = {mean} is not positive; mean > 0 is needed")]
    MeanNotPositive {
        /// The mean given.
        mean: f64,
    },
    /// A unit coordinate that is NaN or outside [0, 1].
    #[error("unit coordinate u = {u} lies outside [0, 1]")]
    UnitOutOfRange {
        /// The coordinate given.
        u: f64,
    },
    /// u = 0 or 1 for a law without ends.
    #[error(
        "u = {u} is an end of the unit interval, which a {law} law does not reach; 0 < u < 1 is needed"
    )]
    UnboundedEnd {
        /// The coordinate given (0 or 1).
        u: f64,
        /// The law (`normal` or `log-normal`).
        law: &'static str,
    },
}

fn finite(name: &'static str, value: f64) -> Result<(), DistributionError> {
    if value.is_finite() {
        Ok(())
    } else {
        Err(DistributionError::NotFinite { name, value })
    }
}

/// The parameters (mu_ln, sigma_ln) of ln(value) for a log-normal law whose value has the given
/// mean and standard deviation: sigma_ln^2 = ln(1 + (std/mean)^2), mu_ln = ln(mean) -
/// sigma_ln^2 / 2 (the moments of exp(N(mu, sigma^2)) solved for mu and sigma).
pub fn log_normal_ln_params(mean: f64, std: f64) -> Result<(f64, f64), DistributionError> {
    finite("mean", mean)?;
    finite("std", std)?;
    if mean <= 0.0 {
        return Err(DistributionError::MeanNotPositive { mean });
    }
    if std <= 0.0 {
        return Err(DistributionError::StdNotPositive { std });
    }
    let c = std / mean;
    finite("(std / mean)^2", c * c)?;
    // ln_1p keeps sigma_ln accurate for the small spreads usual in tolerances (c = 1e-3).
    let s2 = (c * c).ln_1p();
    Ok((mean.ln() - 0.5 * s2, s2.sqrt()))
}

impl Distribution {
    /// Check the law's parameters (see each variant for what it needs).
    pub fn validate(&self) -> Result<(), DistributionError> {
        match *self {
            Distribution::Uniform { min, max } => {
                finite("min", min)?;
                finite("max", max)?;
                if min >= max {
                    return Err(DistributionError::EmptyRange { min, max });
                }
            }
            Distribution::LogUniform { min, max } => {
                finite("min", min)?;
                finite("max", max)?;
                if min <= 0.0 {
                    return Err(DistributionError::LogBoundNotPositive { min });
                }
                if min >= max {
                    return Err(DistributionError::EmptyRange { min, max });
                }
            }
            Distribution::Normal { mean, std } => {
                finite("mean", mean)?;
                finite("std", std)?;
                if std <= 0.0 {
                    return Err(DistributionError::StdNotPositive { std });
                }
            }
            Distribution::LogNormal { mean, std } => {
                log_normal_ln_params(mean, std)?;
            }
        }
        Ok(())
    }

    /// The value of the law at unit coordinate `u` (its quantile): u in [0, 1] for the bounded
    /// laws, (0, 1) for the normal and log-normal laws (see the module's note on the ends).
    /// Validates the law first.
    pub fn quantile(&self, u: f64) -> Result<f64, DistributionError> {
        self.validate()?;
        if !(0.0..=1.0).contains(&u) {
            return Err(DistributionError::UnitOutOfRange { u });
        }
        let end = u == 0.0 || u == 1.0;
        Ok(match *self {
            // The two-term form gives min at u = 0 and max at u = 1 exactly (min + u (max -
            // min) need not), and cannot overflow for bounds near f64::MAX.
            Distribution::Uniform { min, max } => (1.0 - u) * min + u * max,
            Distribution::LogUniform { min, max } => {
                if u == 0.0 {
                    min
                } else if u == 1.0 {
                    max
                } else {
                    let (a, b) = (min.ln(), max.ln());
                    (a + u * (b - a)).exp()
                }
            }
            Distribution::Normal { mean, std } => {
                if end {
                    return Err(DistributionError::UnboundedEnd { u, law: "normal" });
                }
                mean + std * standard_normal_quantile(u)
            }
            Distribution::LogNormal { mean, std } => {
                if end {
                    return Err(DistributionError::UnboundedEnd {
                        u,
                        law: "log-normal",
                    });
                }
                let (mu, sigma) = log_normal_ln_params(mean, std)?;
                (mu + sigma * standard_normal_quantile(u)).exp()
            }
        })
    }
}

/// Phi^-1(u) for u in (0, 1) (statrs; its argument check is met by the callers).
fn standard_normal_quantile(u: f64) -> f64 {
    Normal::standard().inverse_cdf(u)
}

/// Parameter values of a unit design: column j of `unit` (shape (n, d), one row a design
/// point, coordinates in [0, 1]) mapped through `laws[j]`. Returns the (n, d) matrix of values
/// in the laws' units, rows in the same order.
///
/// Refuses a count of laws other than d, an invalid law, and a coordinate that its column's
/// law cannot map (outside [0, 1], or an end of an unbounded law), naming the column.
pub fn to_parameters(unit: &DMatrix<f64>, laws: &[Distribution]) -> Result<DMatrix<f64>, DoeError> {
    if laws.len() != unit.ncols() {
        return Err(DoeError::DistributionCount {
            got: laws.len(),
            expected: unit.ncols(),
        });
    }
    for (column, law) in laws.iter().enumerate() {
        law.validate()
            .map_err(|error| DoeError::Distribution { column, error })?;
    }
    let mut out = DMatrix::zeros(unit.nrows(), unit.ncols());
    for (column, law) in laws.iter().enumerate() {
        for r in 0..unit.nrows() {
            out[(r, column)] = law
                .quantile(unit[(r, column)])
                .map_err(|error| DoeError::Distribution { column, error })?;
        }
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The normal law's 0.975 quantile, the two-sided 95 % point, is 1.959963984540054
    /// (1.95996398454005423552 to 21 digits); statrs is 1 ulp (2.2e-16) off;
    /// 1e-9 is the bound asked for, a margin of millions of ulp for another implementation. Shift and scale apply.
    #[test]
    fn normal_quantiles_match_the_table() {
        let n = Distribution::Normal {
            mean: 0.0,
            std: 1.0,
        };
        let z = n.quantile(0.975).unwrap();
        assert!((z - 1.959963984540054).abs() < 1e-9, "{z}");
        // Symmetry and the median; 0.8413447460685429 = Phi(1).
        assert!((n.quantile(0.025).unwrap() + z).abs() < 1e-9);
        assert_eq!(n.quantile(0.5).unwrap(), 0.0);
        assert!((n.quantile(0.8413447460685429).unwrap() - 1.0).abs() < 1e-9);
        let n = Distribution::Normal {
            mean: 2.0e7,
            std: 1.0e6,
        };
        let v = n.quantile(0.975).unwrap();
        assert!((v - (2.0e7 + 1.0e6 * 1.959963984540054)).abs() < 1e-9 * 1.0e6);
    }

    /// Uniform: the ends exactly (the grid's promise) and the midpoint; log-uniform: the ends
    /// exactly and the median sqrt(min max), to 1e-15 relative (exp of a sum of two logarithms
    /// of size 20 loses a few ulp of the argument).
    #[test]
    fn bounded_laws_reach_their_ends_and_median() {
        let u = Distribution::Uniform { min: 0.1, max: 0.3 };
        assert_eq!(u.quantile(0.0).unwrap(), 0.1);
        assert_eq!(u.quantile(1.0).unwrap(), 0.3);
        assert!((u.quantile(0.5).unwrap() - 0.2).abs() < 1e-16);
        let l = Distribution::LogUniform {
            min: 1.0e6,
            max: 1.0e8,
        };
        assert_eq!(l.quantile(0.0).unwrap(), 1.0e6);
        assert_eq!(l.quantile(1.0).unwrap(), 1.0e8);
        let median = l.quantile(0.5).unwrap();
        assert!((median / 1.0e7 - 1.0).abs() < 1e-15, "{median}");
        // A quarter of the way in u is a quarter of the way in decades.
        assert!((l.quantile(0.25).unwrap() / 10f64.powf(6.5) - 1.0).abs() < 1e-15);
    }

    /// Log-normal by the value's mean and std: the median is mean / sqrt(1 + c^2) and the
    /// quantiles at Phi(+-1) are median exp(+-sigma_ln); mean and std come back from mu_ln and
    /// sigma_ln by the moment formulas. 1e-12 relative: a few roundings of exp and ln.
    #[test]
    fn log_normal_by_mean_and_std() {
        let (mean, std) = (5.0e7, 1.0e7);
        let l = Distribution::LogNormal { mean, std };
        let c2: f64 = (std / mean) * (std / mean);
        let median = mean / (1.0 + c2).sqrt();
        assert!((l.quantile(0.5).unwrap() / median - 1.0).abs() < 1e-12);
        let (mu, sigma) = log_normal_ln_params(mean, std).unwrap();
        assert!((sigma - (1.0 + c2).ln().sqrt()).abs() < 1e-14);
        let up = l.quantile(0.8413447460685429).unwrap();
        assert!((up / (median * sigma.exp()) - 1.0).abs() < 1e-9, "{up}");
        let m = (mu + 0.5 * sigma * sigma).exp();
        let s = m * (sigma * sigma).exp_m1().sqrt();
        assert!((m / mean - 1.0).abs() < 1e-12 && (s / std - 1.0).abs() < 1e-12);
    }

    /// Each refusal names the value and what is allowed.
    #[test]
    fn invalid_laws_and_coordinates_are_refused() {
        use DistributionError as E;
        let q = |d: Distribution, u: f64| d.quantile(u).unwrap_err();
        let uni = |min, max| Distribution::Uniform { min, max };
        assert_eq!(q(uni(1.0, 1.0), 0.5), E::EmptyRange { min: 1.0, max: 1.0 });
        assert_eq!(q(uni(2.0, 1.0), 0.5), E::EmptyRange { min: 2.0, max: 1.0 });
        assert!(matches!(
            q(uni(f64::NAN, 1.0), 0.5),
            E::NotFinite { name: "min", .. }
        ));
        let lu = Distribution::LogUniform { min: 0.0, max: 1.0 };
        assert_eq!(q(lu, 0.5), E::LogBoundNotPositive { min: 0.0 });
        let lu = Distribution::LogUniform {
            min: -1.0,
            max: 1.0,
        };
        assert_eq!(q(lu, 0.5), E::LogBoundNotPositive { min: -1.0 });
        let n = |mean, std| Distribution::Normal { mean, std };
        assert_eq!(q(n(0.0, 0.0), 0.5), E::StdNotPositive { std: 0.0 });
        assert_eq!(q(n(0.0, -1.0), 0.5), E::StdNotPositive { std: -1.0 });
        assert_eq!(
            q(n(f64::INFINITY, 1.0), 0.5),
            E::NotFinite {
                name: "mean",
                value: f64::INFINITY
            }
        );
        let ln = |mean, std| Distribution::LogNormal { mean, std };
        assert_eq!(q(ln(-1.0, 1.0), 0.5), E::MeanNotPositive { mean: -1.0 });
        assert_eq!(q(ln(1.0, 0.0), 0.5), E::StdNotPositive { std: 0.0 });
        assert_eq!(q(uni(0.0, 1.0), 1.5), E::UnitOutOfRange { u: 1.5 });
        assert!(matches!(
            q(uni(0.0, 1.0), f64::NAN),
            E::UnitOutOfRange { .. }
        ));
        assert_eq!(
            q(n(0.0, 1.0), 0.0),
            E::UnboundedEnd {
                u: 0.0,
                law: "normal"
            }
        );
        assert_eq!(
            q(ln(1.0, 0.1), 1.0),
            E::UnboundedEnd {
                u: 1.0,
                law: "log-normal"
            }
        );
        let msg = q(uni(2.0, 1.0), 0.5).to_string();
        assert!(
            msg.contains("min = 2") && msg.contains("min < max"),
            "{msg}"
        );
    }

    /// to_parameters maps each column through its law and names the column it refuses.
    #[test]
    fn to_parameters_maps_columns_and_names_the_bad_one() {
        let unit = DMatrix::from_row_slice(2, 2, &[0.0, 0.5, 1.0, 0.975]);
        let laws = [
            Distribution::Uniform {
                min: -1.0,
                max: 1.0,
            },
            Distribution::Normal {
                mean: 10.0,
                std: 2.0,
            },
        ];
        let p = to_parameters(&unit, &laws).unwrap();
        assert_eq!((p[(0, 0)], p[(1, 0)], p[(0, 1)]), (-1.0, 1.0, 10.0));
        assert!((p[(1, 1)] - (10.0 + 2.0 * 1.959963984540054)).abs() < 1e-9);
        let bad = DMatrix::from_row_slice(1, 2, &[0.5, 0.0]);
        assert_eq!(
            to_parameters(&bad, &laws).unwrap_err(),
            DoeError::Distribution {
                column: 1,
                error: DistributionError::UnboundedEnd {
                    u: 0.0,
                    law: "normal"
                }
            }
        );
        assert_eq!(
            to_parameters(&unit, &laws[..1]).unwrap_err(),
            DoeError::DistributionCount {
                got: 1,
                expected: 2
            }
        );
    }
}
