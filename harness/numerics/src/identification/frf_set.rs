//! A set of measured FRFs on common frequency lines, the band an identification works in, and
//! the checks every estimator makes before it touches the data.
//!
//! The layout is line-major: all outputs and inputs of line 0, then of line 1, and so on, so
//! that one line's FRF matrix H(w_k) (outputs x inputs) is one contiguous slice and a band is
//! one contiguous range of the data.

use nalgebra::{Complex, DMatrix};

use super::IdentificationError;

/// FRFs of `outputs` responses to `inputs` references at common frequency lines.
///
/// `data[(line * outputs + output) * inputs + input]` is H_{output, input} at `freqs_hz[line]`
/// (see [`FrfSet::index`]). Any FRF form gives the same poles (receptance, mobility and
/// accelerance differ by factors (i w)^k that have no pole); [`super::lsfd`] assumes
/// receptance (m/N, or the units of the data: nothing is converted).
#[derive(Debug, Clone, PartialEq)]
pub struct FrfSet {
    /// Frequency of each line, Hz: increasing, and uniform within any band that is identified.
    pub freqs_hz: Vec<f64>,
    /// Number of outputs (responses), the rows of each line's FRF matrix.
    pub outputs: usize,
    /// Number of inputs (references), the columns of each line's FRF matrix.
    pub inputs: usize,
    /// The FRF values, line-major: `lines x outputs x inputs` values (units of the FRF).
    pub data: Vec<Complex<f64>>,
}

impl FrfSet {
    /// A checked set: at least one line, output and input, as many values as they need, and
    /// finite frequencies of 0 Hz or more (values are checked per band, where they are used:
    /// a receptance converted from accelerance is infinite at a 0 Hz line outside the band).
    pub fn new(
        freqs_hz: Vec<f64>,
        outputs: usize,
        inputs: usize,
        data: Vec<Complex<f64>>,
    ) -> Result<Self, IdentificationError> {
        let set = Self {
            freqs_hz,
            outputs,
            inputs,
            data,
        };
        set.validate()?;
        Ok(set)
    }

    /// The set with `h(line, freq_hz)` as each line's FRF matrix, which must be
    /// `outputs x inputs`; a matrix of another shape is refused as a length mismatch.
    pub fn from_matrices(
        freqs_hz: Vec<f64>,
        outputs: usize,
        inputs: usize,
        mut h: impl FnMut(usize, f64) -> DMatrix<Complex<f64>>,
    ) -> Result<Self, IdentificationError> {
        let mut data = Vec::with_capacity(freqs_hz.len() * outputs * inputs);
        for (line, &f) in freqs_hz.iter().enumerate() {
            let m = h(line, f);
            if m.nrows() != outputs || m.ncols() != inputs {
                return Err(IdentificationError::LengthMismatch {
                    found: data.len() + m.len(),
                    expected: (line + 1) * outputs * inputs,
                    lines: freqs_hz.len(),
                    outputs,
                    inputs,
                });
            }
            for o in 0..outputs {
                for i in 0..inputs {
                    data.push(m[(o, i)]);
                }
            }
        }
        Self::new(freqs_hz, outputs, inputs, data)
    }

    /// Number of frequency lines.
    pub fn lines(&self) -> usize {
        self.freqs_hz.len()
    }

    /// Where H_{output, input} at `line` is in [`FrfSet::data`]:
    /// `(line * outputs + output) * inputs + input`.
    pub fn index(&self, line: usize, output: usize, input: usize) -> usize {
        (line * self.outputs + output) * self.inputs + input
    }

    /// H_{output, input} at `line`; None outside the set.
    pub fn get(&self, line: usize, output: usize, input: usize) -> Option<Complex<f64>> {
        if line < self.lines() && output < self.outputs && input < self.inputs {
            self.data.get(self.index(line, output, input)).copied()
        } else {
            None
        }
    }

    /// One FRF over all lines; None outside the set.
    pub fn record(&self, output: usize, input: usize) -> Option<Vec<Complex<f64>>> {
        (0..self.lines())
            .map(|k| self.get(k, output, input))
            .collect()
    }

    /// The checks of [`FrfSet::new`], for a set built from its public fields.
    pub fn validate(&self) -> Result<(), IdentificationError> {
        for (what, n) in [
            ("frequency lines", self.lines()),
            ("outputs", self.outputs),
            ("inputs", self.inputs),
        ] {
            if n == 0 {
                return Err(IdentificationError::Empty { what });
            }
        }
        let expected = self.lines() * self.outputs * self.inputs;
        if self.data.len() != expected {
            return Err(IdentificationError::LengthMismatch {
                found: self.data.len(),
                expected,
                lines: self.lines(),
                outputs: self.outputs,
                inputs: self.inputs,
            });
        }
        if let Some((line, &value_hz)) = self
            .freqs_hz
            .iter()
            .enumerate()
            .find(|(_, f)| !(f.is_finite() && **f >= 0.0))
        {
            return Err(IdentificationError::BadFrequency { line, value_hz });
        }
        Ok(())
    }
}

/// The frequency band an identification uses: the lines with `min_hz <= f <= max_hz`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Band {
    /// Lower edge, Hz.
    pub min_hz: f64,
    /// Upper edge, Hz.
    pub max_hz: f64,
}

impl Band {
    /// The band from `min_hz` to `max_hz`.
    pub fn new(min_hz: f64, max_hz: f64) -> Self {
        Self { min_hz, max_hz }
    }

    /// Every line of the data.
    pub fn all() -> Self {
        Self {
            min_hz: 0.0,
            max_hz: f64::INFINITY,
        }
    }
}

/// A line may be this many spacings from the uniform grid through the band's end lines: a
/// missing or extra line moves the rest by a whole spacing, while frequencies computed as
/// `f0 + k df` in floating point are within about 1e-13 of one.
const GRID_TOLERANCE_SPACINGS: f64 = 1e-3;

/// ... or this much of its own frequency, relative: twice the 5e-6 by which six significant
/// digits (UFF 58's `E13.5` abscissae) round a frequency, so that lines read from a file pass.
const GRID_TOLERANCE_RELATIVE: f64 = 1e-5;

/// The lines of a band, checked: uniform, finite values, no record zero throughout.
#[derive(Debug, Clone)]
pub(crate) struct BandData<'a> {
    /// The band's first line in the set.
    pub first_line: usize,
    /// Frequencies of the band's lines, Hz.
    pub freqs_hz: &'a [f64],
    /// Outputs.
    pub outputs: usize,
    /// Inputs.
    pub inputs: usize,
    /// The band's values, line-major as in [`FrfSet`].
    pub data: &'a [Complex<f64>],
}

impl BandData<'_> {
    /// Number of lines.
    pub fn lines(&self) -> usize {
        self.freqs_hz.len()
    }

    /// H_{output, input} at the band's line `k`.
    pub fn at(&self, k: usize, output: usize, input: usize) -> Complex<f64> {
        self.data[(k * self.outputs + output) * self.inputs + input]
    }
}

/// The band's lines of `frf`, after every check the estimators need: a valid set, a band with
/// at least one line, lines increasing and uniform, finite values, and no record that is zero
/// at every line.
pub(crate) fn band_data(frf: &FrfSet, band: Band) -> Result<BandData<'_>, IdentificationError> {
    frf.validate()?;
    if !(band.min_hz.is_finite() && band.min_hz >= 0.0) {
        return Err(IdentificationError::InvalidParameter {
            name: "Band::min_hz",
            value: band.min_hz,
            allowed: "a finite frequency of 0 Hz or more",
        });
    }
    if band.max_hz.is_nan() || band.max_hz < band.min_hz {
        return Err(IdentificationError::InvalidParameter {
            name: "Band::max_hz",
            value: band.max_hz,
            allowed: "at least Band::min_hz",
        });
    }
    let f = &frf.freqs_hz;
    let inside = |x: f64| x >= band.min_hz && x <= band.max_hz;
    let Some(first) = f.iter().position(|&x| inside(x)) else {
        return Err(IdentificationError::EmptyBand {
            min_hz: band.min_hz,
            max_hz: band.max_hz,
            data_min_hz: f.iter().copied().fold(f64::INFINITY, f64::min),
            data_max_hz: f.iter().copied().fold(f64::NEG_INFINITY, f64::max),
        });
    };
    let last = f.iter().rposition(|&x| inside(x)).unwrap_or(first);
    let n = last - first + 1;
    let spacing_hz = if n > 1 {
        (f[last] - f[first]) / (n - 1) as f64
    } else {
        0.0
    };
    for k in first..=last {
        let expected_hz = f[first] + (k - first) as f64 * spacing_hz;
        let tolerance_hz =
            (GRID_TOLERANCE_SPACINGS * spacing_hz).max(GRID_TOLERANCE_RELATIVE * f[k].abs());
        // Also refuses a line outside the band between two inside (unsorted lines), and a
        // zero spacing (repeated lines): the grid then puts every line at the first.
        if !inside(f[k])
            || (f[k] - expected_hz).abs() > tolerance_hz
            || (n > 1 && spacing_hz <= 0.0)
        {
            return Err(IdentificationError::NonUniformSpacing {
                line: k,
                freq_hz: f[k],
                expected_hz,
                spacing_hz,
                tolerance_hz,
            });
        }
    }
    let (l, m) = (frf.outputs, frf.inputs);
    let data = &frf.data[first * l * m..(last + 1) * l * m];
    if let Some(pos) = data
        .iter()
        .position(|v| !(v.re.is_finite() && v.im.is_finite()))
    {
        let line = first + pos / (l * m);
        return Err(IdentificationError::NonFinite {
            line,
            freq_hz: f[line],
            output: (pos / m) % l,
            input: pos % m,
            value: data[pos],
        });
    }
    for o in 0..l {
        for i in 0..m {
            if (0..n).all(|k| data[(k * l + o) * m + i] == Complex::new(0.0, 0.0)) {
                return Err(IdentificationError::ZeroRecord {
                    output: o,
                    input: i,
                });
            }
        }
    }
    Ok(BandData {
        first_line: first,
        freqs_hz: &f[first..=last],
        outputs: l,
        inputs: m,
        data,
    })
}

/// The RMS of `values`, computed on values divided by their largest magnitude so that squares
/// neither overflow nor underflow; 0 for zeros.
fn rms(values: impl Iterator<Item = Complex<f64>> + Clone) -> f64 {
    let big = values.clone().map(|v| v.norm()).fold(0.0, f64::max);
    if big == 0.0 {
        return 0.0;
    }
    let (sum, n) = values.fold((0.0, 0usize), |(s, n), v| (s + (v / big).norm_sqr(), n + 1));
    big * (sum / n as f64).sqrt()
}

/// The scales that weigh every input and every output alike: d_j, the RMS of input j's column
/// over the band's lines and outputs; then c_o, the RMS of output o's row, over lines and
/// inputs, of the data divided by the d_j. A value is weighed as H_oj / (c_o d_j). All are
/// positive for data [`band_data`] accepts (no record zero throughout).
pub(crate) fn record_scales(bd: &BandData<'_>) -> (Vec<f64>, Vec<f64>) {
    let (n, l, m) = (bd.lines(), bd.outputs, bd.inputs);
    let input: Vec<f64> = (0..m)
        .map(|j| rms((0..n * l).map(move |kl| bd.data[kl * m + j])))
        .collect();
    let output: Vec<f64> = (0..l)
        .map(|o| {
            let input = &input;
            rms((0..n * m).map(move |km| bd.at(km / m, o, km % m) / input[km % m]))
        })
        .collect();
    (input, output)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn set(freqs: Vec<f64>) -> FrfSet {
        let n = freqs.len();
        FrfSet::new(freqs, 2, 1, vec![Complex::new(1.0, 0.5); 2 * n]).unwrap()
    }

    /// The layout: line-major, then output, then input.
    #[test]
    fn index_is_line_major() {
        let f = FrfSet::from_matrices(vec![1.0, 2.0], 2, 3, |k, _| {
            DMatrix::from_fn(2, 3, |o, i| {
                Complex::new((100 * k + 10 * o + i) as f64, 0.0)
            })
        })
        .unwrap();
        assert_eq!(f.index(1, 1, 2), 11);
        assert_eq!(f.get(1, 0, 2), Some(Complex::new(102.0, 0.0)));
        assert_eq!(f.get(2, 0, 0), None);
        assert_eq!(
            f.record(1, 1).unwrap(),
            vec![Complex::new(11.0, 0.0), Complex::new(111.0, 0.0)]
        );
    }

    /// A band's lines: uniform lines pass, six-digit rounding passes, a missing line fails.
    #[test]
    fn band_lines_and_spacing() {
        let f: Vec<f64> = (0..2001).map(|k| 1000.0 + 0.5 * k as f64).collect();
        let whole = set(f.clone());
        let b = band_data(&whole, Band::new(1100.0, 1200.0)).unwrap();
        assert_eq!(b.lines(), 201);
        assert_eq!(b.first_line, 200);
        assert_eq!(b.freqs_hz[200], 1200.0);
        // Six significant digits.
        let rounded: Vec<f64> = f
            .iter()
            .map(|x| format!("{x:.5e}").parse::<f64>().unwrap())
            .collect();
        assert!(band_data(&set(rounded), Band::all()).is_ok());
        let mut missing = f.clone();
        missing.remove(700);
        assert!(matches!(
            band_data(&set(missing), Band::all()),
            Err(IdentificationError::NonUniformSpacing { .. })
        ));
    }
}
