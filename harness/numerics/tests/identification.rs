//! Modal identification against structures whose poles and residues are known in closed form
//! (`common/mod.rs`: chains of masses and springs, their state-matrix eigenvalues polished to
//! rounding, residues psi psi^T / (psi^T (2 s M + C) psi)).
//!
//! Noise is stated as a share of each record's peak magnitude (complex Gaussian, seeded):
//! 1 % of the peak is an SNR of 40 dB at the resonance, 0.1 % of 60 dB. Under noise the
//! tolerances are four of the refinement's own linearised standard deviations (a 4-sigma
//! bound, which a correct estimate and a correct deviation miss once in 16 000 draws), so
//! the tests check the uncertainty the kernel reports as well as the estimate.

mod common;

use std::f64::consts::PI;

use common::*;
use covalid_numerics::identification::*;
use nalgebra::{Complex, DMatrix};

/// 2000 lines from 0.25 Hz to 500 Hz: the band of the 5-mass chain (modes 65 to 425 Hz).
fn band_lines() -> Vec<f64> {
    lines(0.25, 0.25, 2000)
}

/// The 5-mass chain with Rayleigh damping C = 2 M + 2e-5 K: damping ratios 0.66 % to 2.7 %.
fn rayleigh_chain() -> Structure {
    chain(&[1.0; 5], &[3e6, 2e6, 2e6, 1.5e6, 1e6]).rayleigh(2.0, 2e-5)
}

/// Each exact pole with the identified mode nearest in frequency; fails when the counts
/// differ, so that a missed or a spurious mode is a failure and not a silent pairing.
fn paired<'a>(
    exact: &[Complex<f64>],
    id: &'a Identification,
) -> Vec<(Complex<f64>, &'a IdentifiedMode)> {
    let found: Vec<f64> = id.modes.iter().map(|m| m.freq_hz).collect();
    assert_eq!(
        id.modes.len(),
        exact.len(),
        "modes found at {found:?} Hz, exact {:?}",
        exact.iter().map(|&s| freq_damping(s).0).collect::<Vec<_>>()
    );
    exact
        .iter()
        .map(|&s| {
            let (f, _) = freq_damping(s);
            let m = id
                .modes
                .iter()
                .min_by(|a, b| (a.freq_hz - f).abs().total_cmp(&(b.freq_hz - f).abs()))
                .unwrap();
            (s, m)
        })
        .collect()
}

/// The relative frequency and damping errors of a mode.
fn errors(exact: Complex<f64>, m: &IdentifiedMode) -> (f64, f64) {
    let (f, z) = freq_damping(exact);
    (m.freq_hz / f - 1.0, m.damping_ratio / z - 1.0)
}

/// The noise-free Rayleigh chain, one reference: poles to 1e-9 in frequency and 1e-7 in
/// damping (measured: 5e-16 and 5e-15, the refinement converges to rounding; the tolerances
/// leave room for another platform's rounding), residues to 1e-7 of their size, every FRF
/// synthesised to FRAC 1 - 1e-12, and real modes (proportional damping: MPC 1, MPD 0).
#[test]
fn rayleigh_chain_noise_free_to_rounding() {
    let s = rayleigh_chain();
    let outputs = [0, 1, 2, 3, 4];
    let frf = s.frf(&band_lines(), &outputs, &[0]);
    let id = identify(&frf, &IdentificationParams::default()).unwrap();
    let exact = s.poles();
    for (r, (e, m)) in paired(&exact, &id).into_iter().enumerate() {
        let (df, dz) = errors(e, m);
        assert!(
            df.abs() < 1e-9 && dz.abs() < 1e-7,
            "mode {r}: {df:e} {dz:e}"
        );
        assert_eq!(m.multiplicity, Multiplicity::Undetermined);
        assert!(
            m.shape.mpc > 1.0 - 1e-9 && m.shape.mpd_deg < 1e-4,
            "{:?}",
            m.shape
        );
        // The residue column against the closed form.
        let k = id.modes.iter().position(|x| std::ptr::eq(x, m)).unwrap();
        let exact_r = s.residue(e);
        let got = &id.model.residues[k];
        let size = exact_r.column(0).norm();
        for (o, &dof) in outputs.iter().enumerate() {
            let err = (got[(o, 0)] - exact_r[(dof, 0)]).norm() / size;
            assert!(err < 1e-7, "mode {r} output {o}: residue error {err:e}");
        }
        // The spread over orders is a real spread: nonzero, and far below the 1 % limit.
        assert!(
            m.std_hz > 0.0 && m.std_hz < 1e-3 * m.freq_hz,
            "{}",
            m.std_hz
        );
    }
    let frac_min = id.frac.iter().copied().fold(1.0, f64::min);
    assert!(frac_min > 1.0 - 1e-12, "FRAC {frac_min}");
}

/// The pLSCF poles alone (no refinement), noise-free: the selection's representative is within
/// 1e-6 in frequency and 1e-4 in damping of the truth. Measured: 5.9e-7 and 2.4e-5 at worst
/// (the 425 Hz mode, the weakest in these receptances). The estimator is exact for noise-free
/// data of a model it can hold; what is left is rounding in the normal equations (squared
/// condition) and the ridge they are solved with.
#[test]
fn plscf_alone_is_exact_on_noise_free_data() {
    let s = rayleigh_chain();
    let frf = s.frf(&band_lines(), &[0, 2, 4], &[0]);
    let mut params = IdentificationParams::default();
    params.lsfd.refine_poles = false;
    let id = identify(&frf, &params).unwrap();
    for (e, m) in paired(&s.poles(), &id) {
        let (df, dz) = errors(e, m);
        eprintln!(
            "pLSCF alone: {:.3} Hz: df {df:+.1e} dz {dz:+.1e}",
            m.freq_hz
        );
        assert!(df.abs() < 1e-6 && dz.abs() < 1e-4, "{df:e} {dz:e}");
    }
}

/// Non-proportional damping: the chain with light Rayleigh damping and one dashpot of
/// 60 N s/m from the last mass to the ground, whose modes are complex. Poles to 1e-9 / 1e-7
/// as above; the identified shape's MPC equal to the closed-form residue column's to 1e-6
/// (the shape is the residue up to a complex factor, which MPC ignores; measured equal to
/// 1e-12), and at least one mode clearly complex (MPC below 0.999: measured 0.9965 and MPD
/// 1.5 degrees at 168 Hz, where the proportional chain's are 1 - 1e-9 and 1e-4 degrees), so the
/// test would see a kernel that forced real modes. (This test found nalgebra's complex SVD
/// wrong on such a residue: see `src/identification/linalg.rs`.)
#[test]
fn dashpot_chain_complex_modes() {
    let s = chain(&[1.0; 5], &[3e6, 2e6, 2e6, 1.5e6, 1e6])
        .rayleigh(0.5, 2e-6)
        .dashpot(4, 60.0);
    let outputs = [0, 1, 2, 3, 4];
    let frf = s.frf(&band_lines(), &outputs, &[0, 4]);
    let id = identify(&frf, &IdentificationParams::default()).unwrap();
    let mut least_mpc: f64 = 1.0;
    for (e, m) in paired(&s.poles(), &id) {
        let (df, dz) = errors(e, m);
        assert!(df.abs() < 1e-9 && dz.abs() < 1e-7, "{df:e} {dz:e}");
        let column: Vec<Complex<f64>> = (0..5).map(|o| s.residue(e)[(outputs[o], 0)]).collect();
        let exact_mpc = mpc(&column);
        eprintln!(
            "dashpot: {:.3} Hz zeta {:.5}: MPC {:.6} (exact {exact_mpc:.6}), MPD {:.2} deg",
            m.freq_hz, m.damping_ratio, m.shape.mpc, m.shape.mpd_deg
        );
        assert!((m.shape.mpc - exact_mpc).abs() < 1e-6);
        assert!(
            matches!(m.multiplicity, Multiplicity::Single { singular_value_ratio } if singular_value_ratio < 1e-8)
        );
        least_mpc = least_mpc.min(m.shape.mpc);
    }
    assert!(least_mpc < 0.999, "no complex mode: least MPC {least_mpc}");
}

/// The Rayleigh chain under 1 % noise (40 dB at the peaks, seed 1), with one reference and
/// with two: every mode found, its frequency and damping within 4 of its own linearised
/// standard deviations of the truth. Measured worst: 1.1e-4 relative in frequency and 0.84 %
/// in damping, at most 1.1 sigma.
#[test]
fn rayleigh_chain_under_noise_within_its_uncertainty() {
    let s = rayleigh_chain();
    for inputs in [vec![0], vec![0, 4]] {
        let frf = with_noise(&s.frf(&band_lines(), &[0, 1, 2, 3, 4], &inputs), 0.01, 1);
        let id = identify(&frf, &IdentificationParams::default()).unwrap();
        for (e, m) in paired(&s.poles(), &id) {
            let (f, z) = freq_damping(e);
            let (sf, sz) = (m.fit_std_hz.unwrap(), m.fit_std_damping.unwrap());
            eprintln!(
                "{} ref, 1 % noise: {f:.3} Hz: df {:+.2} sigma, dz {:+.2} sigma",
                inputs.len(),
                (m.freq_hz - f) / sf,
                (m.damping_ratio - z) / sz
            );
            assert!(
                (m.freq_hz - f).abs() < 4.0 * sf,
                "{} vs {f} ({sf})",
                m.freq_hz
            );
            assert!(
                (m.damping_ratio - z).abs() < 4.0 * sz,
                "{} vs {z} ({sz})",
                m.damping_ratio
            );
            // And the bound is a useful one: under 0.1 % in frequency and 3 % in damping.
            assert!(sf < 1e-3 * f && sz < 0.03 * z, "{sf} {sz}");
        }
        let frac_min = id.frac.iter().copied().fold(1.0, f64::min);
        assert!(frac_min > 0.95, "FRAC {frac_min}");
    }
}

/// Two masses on equal ground springs (4e6 N/m) coupled by a spring that sets the pair's
/// frequencies `split` apart, relative, with C = 3e-6 K (damping ratio 0.3 %: half-power
/// bandwidth 0.6 %, so a 0.5 % pair overlaps).
fn pair(split: f64) -> Structure {
    let k = 4e6;
    // w2^2 / w1^2 = (k + 2 kc) / k.
    let kc = 0.5 * k * ((1.0 + split).powi(2) - 1.0);
    let mut s = chain(&[1.0, 1.0], &[k, 0.0]);
    s.k = DMatrix::from_row_slice(2, 2, &[k + kc, -kc, -kc, k + kc]);
    s.rayleigh(0.0, 3e-6)
}

/// Two modes 0.5 % apart (318.3 and 319.9 Hz, overlapping half-power bands): with two
/// references they are separated, each a single mode; with one reference they are separated
/// too (the outputs' shapes differ: in phase and in antiphase) — the brief's other outcome,
/// one mode flagged, is not needed. Noise-free to 1e-9 / 1e-7; at 1 % noise within 4 sigma
/// (measured worst 2.2e-5 in frequency and 0.64 % in damping, 1.4 sigma).
#[test]
fn close_pair_half_percent_apart_is_separated() {
    let s = pair(0.005);
    let exact = s.poles();
    for inputs in [vec![0, 1], vec![0]] {
        for noise in [0.0, 0.01] {
            let clean = s.frf(&band_lines(), &[0, 1], &inputs);
            let frf = if noise > 0.0 {
                with_noise(&clean, noise, 7)
            } else {
                clean
            };
            let id = identify(&frf, &IdentificationParams::default()).unwrap();
            for (e, m) in paired(&exact, &id) {
                let (df, dz) = errors(e, m);
                let (f, z) = freq_damping(e);
                eprintln!(
                    "pair 0.5 %, {} ref, noise {noise}: {f:.3} Hz df {df:+.1e} dz {dz:+.1e}",
                    inputs.len()
                );
                if noise == 0.0 {
                    assert!(df.abs() < 1e-9 && dz.abs() < 1e-7, "{df:e} {dz:e}");
                } else {
                    assert!((m.freq_hz - f).abs() < 4.0 * m.fit_std_hz.unwrap());
                    assert!((m.damping_ratio - z).abs() < 4.0 * m.fit_std_damping.unwrap());
                }
                match (inputs.len(), m.multiplicity) {
                    (1, Multiplicity::Undetermined) | (2, Multiplicity::Single { .. }) => {}
                    other => panic!("multiplicity {other:?}"),
                }
            }
        }
    }
}

/// Two modes 0.005 % apart (16 mHz at 318 Hz, a fortieth of their half-power bandwidth) under
/// 1 % noise: the estimator cannot separate them, and with two references every mode it
/// reports near the pair is flagged as probably coincident (measured: sigma_2 / sigma_1 0.91,
/// sigma_2 twenty times the residue's noise), never reported silently as one single mode.
/// With one reference the residue is a column and the flag cannot be raised: the mode is
/// reported as undetermined. Noise-free, both are separated exactly (the estimator's
/// resolution is the noise's, not the lines').
#[test]
fn coincident_pair_is_flagged_not_merged() {
    let s = pair(0.00005);
    let exact = s.poles();
    let (f0, _) = freq_damping(exact[0]);
    let near = |m: &&IdentifiedMode| (m.freq_hz / f0 - 1.0).abs() < 0.01;
    // Two references, 1 % noise.
    let frf = with_noise(&s.frf(&band_lines(), &[0, 1], &[0, 1]), 0.01, 7);
    let id = identify(&frf, &IdentificationParams::default()).unwrap();
    let modes: Vec<&IdentifiedMode> = id.modes.iter().filter(near).collect();
    for m in &modes {
        eprintln!(
            "coincident, 2 ref: {:.4} Hz {:?}, sigma_2 {:.1} times the noise",
            m.freq_hz,
            m.multiplicity,
            m.shape.singular_values.1 / m.shape.residue_noise
        );
    }
    // The mode that carries the pair (the largest residue) is flagged; a weaker companion
    // pole the estimator may add beside it has a residue within its noise and is not.
    let dominant = modes
        .iter()
        .max_by(|a, b| {
            a.shape
                .singular_values
                .0
                .total_cmp(&b.shape.singular_values.0)
        })
        .expect("a mode near the pair");
    assert!(
        matches!(
            dominant.multiplicity,
            Multiplicity::ProbablyCoincident { .. }
        ),
        "{:.4} Hz reported as {:?}",
        dominant.freq_hz,
        dominant.multiplicity
    );
    // One reference, 1 % noise: one mode, undetermined.
    let frf = with_noise(&s.frf(&band_lines(), &[0, 1], &[0]), 0.01, 7);
    let id = identify(&frf, &IdentificationParams::default()).unwrap();
    let modes: Vec<&IdentifiedMode> = id.modes.iter().filter(near).collect();
    assert!(!modes.is_empty());
    assert!(
        modes
            .iter()
            .all(|m| m.multiplicity == Multiplicity::Undetermined)
    );
    // Noise-free, two references: separated to 1e-9 / 1e-6 (measured 1e-15 / 1e-14), each
    // single.
    let id = identify(
        &s.frf(&band_lines(), &[0, 1], &[0, 1]),
        &IdentificationParams::default(),
    )
    .unwrap();
    for (e, m) in paired(&exact, &id) {
        let (df, dz) = errors(e, m);
        assert!(df.abs() < 1e-9 && dz.abs() < 1e-6, "{df:e} {dz:e}");
        assert!(matches!(m.multiplicity, Multiplicity::Single { .. }));
    }
}

/// The coincidence flag is significance-aware: under 1 % noise with two references the chain's
/// weakest mode has a residue whose sigma_2 / sigma_1 exceeds the 0.1 limit (measured 0.22 at
/// 425 Hz, seed 1), but its sigma_2 is within three times the residue's noise, so it is a
/// single mode, as it is.
#[test]
fn a_noisy_single_mode_is_not_flagged_coincident() {
    let s = rayleigh_chain();
    let frf = with_noise(&s.frf(&band_lines(), &[0, 1, 2, 3, 4], &[0, 4]), 0.01, 1);
    let params = IdentificationParams::default();
    let id = identify(&frf, &params).unwrap();
    let mut largest_ratio: f64 = 0.0;
    for m in &id.modes {
        match m.multiplicity {
            Multiplicity::Single {
                singular_value_ratio,
            } => largest_ratio = largest_ratio.max(singular_value_ratio),
            other => panic!("{:.3} Hz reported {other:?}", m.freq_hz),
        }
        assert!(m.shape.singular_values.1 <= COINCIDENCE_NOISE_FACTOR * m.shape.residue_noise);
    }
    assert!(
        largest_ratio > params.selection.coincidence_ratio,
        "the ratio alone would not have flagged any mode here ({largest_ratio}); the test \
         no longer shows the noise test at work"
    );
}

/// Data windowed by exp(-t / tau): the windowed FRF is exactly H(i w + 1 / tau) (the Laplace
/// transform of h(t) exp(-t / tau)), its poles s - 1 / tau. With tau = 0.5 s (1 / tau = 2 /s,
/// as much as the first mode's own decay rate of 2.7 /s, so the window doubles its damping)
/// the corrected poles match the truth to 1e-9 / 1e-7 (measured at rounding: the correction is
/// exact on the pole), while the first-order shortcut zeta_w - 1 / (tau w_n) with the
/// windowed pole's w_n errs by far more (1e-5 relative on the first mode).
#[test]
fn exponential_window_shift_is_removed_exactly() {
    let s = rayleigh_chain();
    let tau_s = 0.5;
    let outputs = [0, 1, 2, 3, 4];
    let frf = FrfSet::from_matrices(band_lines(), 5, 1, |_, f| {
        s.receptance_at(Complex::new(1.0 / tau_s, 2.0 * PI * f), &outputs, &[0])
    })
    .unwrap();
    let params = IdentificationParams {
        exponential_window_tau_s: Some(tau_s),
        ..IdentificationParams::default()
    };
    let id = identify(&frf, &params).unwrap();
    let mut shortcut_worst: f64 = 0.0;
    for (e, m) in paired(&s.poles(), &id) {
        let (df, dz) = errors(e, m);
        assert!(df.abs() < 1e-9 && dz.abs() < 1e-7, "{df:e} {dz:e}");
        // The model is the windowed data's: its pole is s - 1 / tau.
        let k = id.modes.iter().position(|x| std::ptr::eq(x, m)).unwrap();
        let windowed = id.model.poles[k];
        assert!((windowed - (e - 1.0 / tau_s)).norm() < 1e-9 * e.norm());
        let (fw, zw) = freq_damping(windowed);
        let shortcut = zw - 1.0 / (tau_s * 2.0 * PI * fw);
        shortcut_worst = shortcut_worst.max((shortcut / freq_damping(e).1 - 1.0).abs());
    }
    assert!(shortcut_worst > 1e-6, "{shortcut_worst}");
    // On a pole alone, and a bad tau named.
    let p = remove_exponential_window(Complex::new(-3.0, 400.0), 0.25).unwrap();
    assert_eq!(p.s, Complex::new(1.0, 400.0));
    assert!(p.damping_ratio < 0.0);
    assert!(matches!(
        identify(
            &frf,
            &IdentificationParams {
                exponential_window_tau_s: Some(-1.0),
                ..IdentificationParams::default()
            }
        ),
        Err(IdentificationError::InvalidParameter { name: "tau_s", .. })
    ));
}

/// The diagram under 1 % noise: negative-damping poles are dropped (the estimator puts its
/// noise poles there), every kept pole has damping in (0, 20 %], and every true mode has a
/// fully stable pole within 1 % at the highest order.
#[test]
fn stabilisation_diagram_keeps_physical_poles() {
    let s = rayleigh_chain();
    let frf = with_noise(&s.frf(&band_lines(), &[0, 1, 2, 3, 4], &[0]), 0.01, 1);
    let estimate = plscf(&frf, Band::all(), &PlscfParams::default()).unwrap();
    let negative: usize = estimate
        .orders
        .iter()
        .map(|o| o.poles.iter().filter(|p| p.damping_ratio <= 0.0).count())
        .sum();
    let criteria = StabilityCriteria::default();
    let diagram = stabilisation_diagram(&estimate, &criteria).unwrap();
    assert!(negative > 0 && diagram.dropped >= negative);
    assert!(
        diagram
            .poles
            .iter()
            .all(|p| p.damping_ratio > 0.0 && p.damping_ratio <= 0.2)
    );
    let top = *diagram.orders.last().unwrap();
    for e in s.poles() {
        let (f, _) = freq_damping(e);
        assert!(
            diagram
                .at_order(top)
                .any(|p| p.status == PoleStatus::Stable && (p.freq_hz / f - 1.0).abs() < 0.01),
            "{f} Hz not stable at order {top}"
        );
    }
    assert_eq!(PoleStatus::Stable.marker(), 's');
}

/// One Sanathanan-Koerner iteration lowers the pLSCF damping bias under noise (refinement off
/// to see the estimator alone): measured mean relative damping error 16 % with none, 9 % with
/// one. The refinement's iteration count is what was asked for: at most the limit, exactly
/// one when the limit is one, and a limit of 0 with refinement on is refused.
#[test]
fn reweighting_and_refinement_iterations() {
    let s = rayleigh_chain();
    let frf = with_noise(&s.frf(&band_lines(), &[0, 1, 2, 3, 4], &[0]), 0.01, 1);
    let exact = s.poles();
    let mean_dz = |sk: usize| {
        let mut params = IdentificationParams::default();
        params.lsfd.refine_poles = false;
        params.plscf.reweighting_iterations = sk;
        let id = identify(&frf, &params).unwrap();
        paired(&exact, &id)
            .iter()
            .map(|&(e, m)| errors(e, m).1.abs())
            .sum::<f64>()
            / exact.len() as f64
    };
    let (plain, reweighted) = (mean_dz(0), mean_dz(1));
    eprintln!("mean |dz|: plain {plain:.3}, one SK iteration {reweighted:.3}");
    assert!(reweighted < 0.75 * plain, "{plain} {reweighted}");

    for limit in [1, 2, 30] {
        let mut params = IdentificationParams::default();
        params.lsfd.max_refine_iterations = limit;
        let id = identify(&frf, &params).unwrap();
        let r = id.model.refinement.unwrap();
        assert!(
            r.iterations >= 1 && r.iterations <= limit,
            "{limit}: {}",
            r.iterations
        );
        assert!(r.cost.1 <= r.cost.0);
    }
    let mut params = IdentificationParams::default();
    params.lsfd.max_refine_iterations = 0;
    assert!(matches!(
        identify(&frf, &params),
        Err(IdentificationError::InvalidParameter {
            name: "LsfdParams::max_refine_iterations",
            ..
        })
    ));
}

/// Bad input is refused with the values that explain it, never a panic.
#[test]
fn bad_input_names_the_value() {
    use IdentificationError as E;
    let one = Complex::new(1.0, 0.0);
    assert!(matches!(
        FrfSet::new(vec![], 1, 1, vec![]),
        Err(E::Empty {
            what: "frequency lines"
        })
    ));
    let err = FrfSet::new(vec![1.0, 2.0], 2, 1, vec![one; 3]).unwrap_err();
    assert_eq!(
        err,
        E::LengthMismatch {
            found: 3,
            expected: 4,
            lines: 2,
            outputs: 2,
            inputs: 1
        }
    );
    assert!(err.to_string().contains("need 4"), "{err}");
    assert!(matches!(
        FrfSet::new(vec![1.0, f64::NAN], 1, 1, vec![one; 2]),
        Err(E::BadFrequency { line: 1, .. })
    ));

    let s = rayleigh_chain();
    let good = s.frf(&band_lines(), &[0, 1], &[0]);
    let params = IdentificationParams::default();

    let mut nan = good.clone();
    let idx = nan.index(10, 1, 0);
    nan.data[idx] = Complex::new(f64::NAN, 0.0);
    let err = identify(&nan, &params).unwrap_err();
    assert!(
        matches!(
            err,
            E::NonFinite {
                line: 10,
                output: 1,
                input: 0,
                ..
            }
        ),
        "{err}"
    );

    let mut gap = good.clone();
    gap.freqs_hz[500] += 0.1;
    assert!(matches!(
        identify(&gap, &params),
        Err(E::NonUniformSpacing { line: 500, .. })
    ));

    let mut zero = good.clone();
    for k in 0..zero.lines() {
        let idx = zero.index(k, 0, 0);
        zero.data[idx] = Complex::new(0.0, 0.0);
    }
    assert_eq!(
        identify(&zero, &params).unwrap_err(),
        E::ZeroRecord {
            output: 0,
            input: 0
        }
    );

    let short = s.frf(&lines(100.0, 1.0, 20), &[0], &[0]);
    let err = identify(&short, &params).unwrap_err();
    assert!(
        matches!(
            err,
            E::TooFewLines {
                lines: 20,
                required: 41,
                what: "pLSCF",
                ..
            }
        ),
        "{err}"
    );

    let twice = FrfSet::from_matrices(band_lines(), 2, 2, |_, f| {
        let h = s.receptance_at(Complex::new(0.0, 2.0 * PI * f), &[0, 1], &[0]);
        DMatrix::from_fn(2, 2, |o, _| h[(o, 0)])
    })
    .unwrap();
    assert!(matches!(
        identify(&twice, &params),
        Err(E::DependentInputs { .. })
    ));

    let empty_band = IdentificationParams {
        band: Band::new(600.0, 700.0),
        ..params
    };
    assert!(matches!(
        identify(&good, &empty_band),
        Err(E::EmptyBand { min_hz: 600.0, .. })
    ));

    let mut bad = params;
    bad.criteria.mac_min = 1.5;
    let err = identify(&good, &bad).unwrap_err();
    assert!(
        err.to_string().contains("StabilityCriteria::mac_min = 1.5"),
        "{err}"
    );

    let mut bad = params;
    bad.plscf.min_order = 0;
    assert!(matches!(
        identify(&good, &bad),
        Err(E::InvalidParameter {
            name: "PlscfParams::min_order",
            ..
        })
    ));

    let with_zero = s.frf(&lines(0.0, 0.25, 2000), &[0], &[0]);
    assert!(matches!(
        lsfd(&with_zero, Band::all(), &s.poles(), &LsfdParams::default()),
        Err(E::ZeroFrequencyLine { line: 0 })
    ));
    assert!(matches!(
        lsfd(
            &good,
            Band::all(),
            &[Complex::new(-1.0, -5.0)],
            &LsfdParams::default()
        ),
        Err(E::InvalidParameter { .. })
    ));
}
