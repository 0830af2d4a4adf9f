//! Section properties of the hollow rectangular limb body (spec §2).

use crate::params::SectionDims;

/// Area, second moments and torsion constant of the limb section, SI units.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SectionProperties {
    /// Area A = w1 h1 - w2 h2, m^2.
    pub area_m2: f64,
    /// Second moment for bending about x_i (deflection along y_i),
    /// I_x = (w1 h1^3 - w2 h2^3) / 12, m^4.
    pub ix_m4: f64,
    /// Second moment for bending about y_i (deflection along x_i),
    /// I_y = (h1 w1^3 - h2 w2^3) / 12, m^4.
    pub iy_m4: f64,
    /// Thin-walled box torsion constant J = 2 t t1 (w1 - t)^2 (h1 - t1)^2 /
    /// (w1 t + h1 t1 - t^2 - t1^2), walls t = (w1 - w2)/2 and t1 = (h1 - h2)/2, m^4.
    pub torsion_constant_m4: f64,
}

impl SectionProperties {
    /// Polar second moment I_x + I_y, m^4: the torsional rotary inertia per unit density.
    pub fn polar_m4(&self) -> f64 {
        self.ix_m4 + self.iy_m4
    }
}

impl SectionDims {
    /// The section's properties by the spec's formulas.
    pub fn properties(&self) -> SectionProperties {
        let Self {
            w1_m: w1,
            w2_m: w2,
            h1_m: h1,
            h2_m: h2,
        } = *self;
        let t = (w1 - w2) / 2.0;
        let t1 = (h1 - h2) / 2.0;
        SectionProperties {
            area_m2: w1 * h1 - w2 * h2,
            ix_m4: (w1 * h1.powi(3) - w2 * h2.powi(3)) / 12.0,
            iy_m4: (h1 * w1.powi(3) - h2 * w2.powi(3)) / 12.0,
            torsion_constant_m4: 2.0 * t * t1 * (w1 - t).powi(2) * (h1 - t1).powi(2)
                / (w1 * t + h1 * t1 - t * t - t1 * t1),
        }
    }

    /// Default Timoshenko shear coefficients (kappa_x, kappa_y) of the thin-walled box: the
    /// share of the area in the walls that carry the shear. Shear along x_i is carried by the
    /// two walls of width w1 and thickness t1 = (h1 - h2)/2; shear along y_i by the two walls
    /// of height h1 and thickness t = (w1 - w2)/2. An engineering approximation (Cowper's
    /// formula for boxes gives similar values); a scenario may state its own.
    pub fn default_shear_coefficients(&self) -> (f64, f64) {
        let p = self.properties();
        let t = (self.w1_m - self.w2_m) / 2.0;
        let t1 = (self.h1_m - self.h2_m) / 2.0;
        let kx = (2.0 * self.w1_m * t1 / p.area_m2).min(1.0);
        let ky = (2.0 * self.h1_m * t / p.area_m2).min(1.0);
        (kx, ky)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The prototype's section by hand: A = 0.22*0.12 - 0.2*0.1; the box formula for J.
    #[test]
    fn prototype_section_by_hand() {
        let s = SectionDims {
            w1_m: 0.22,
            w2_m: 0.2,
            h1_m: 0.12,
            h2_m: 0.1,
        }
        .properties();
        let rel = |a: f64, b: f64| ((a - b) / b).abs();
        // 1e-12: the same arithmetic in another order, a few ulps apart.
        assert!(rel(s.area_m2, 0.0064) < 1e-12);
        assert!(rel(s.ix_m4, (0.22 * 0.001728 - 0.2 * 0.001) / 12.0) < 1e-12);
        assert!(rel(s.iy_m4, (0.12 * 0.010648 - 0.1 * 0.008) / 12.0) < 1e-12);
        let j = 2.0 * 0.01 * 0.01 * 0.21f64.powi(2) * 0.11f64.powi(2) / 0.0032;
        assert!(rel(s.torsion_constant_m4, j) < 1e-12);
    }
}
