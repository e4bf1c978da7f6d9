//! Tire force models for the single-track car (note 002, "Car-like vehicles"): the
//! linear tire `F = C alpha` and Pacejka's magic formula
//! `F = D sin(C atan(B s - E (B s - atan(B s))))` (H. B. Pacejka, *Tire and Vehicle
//! Dynamics*, 3rd ed., 2012, eq. 4.49) with stiffness factor `B`, shape factor `C`, peak
//! value `D` and curvature factor `E`; its slope at zero slip is `B C D`.

use crate::error::{check_positive, Error, Result};
use crate::scalar::Arith;

/// Linear tire: force `C alpha` for slip `alpha`, `C` the cornering stiffness (N/rad).
#[inline]
pub fn linear<T: Arith>(stiffness: f64, slip: T) -> T {
    T::c(stiffness) * slip
}

/// Pacejka magic-formula coefficients.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Pacejka {
    /// Stiffness factor `B`.
    pub b: f64,
    /// Shape factor `C`.
    pub c: f64,
    /// Peak value `D` (N, or a friction coefficient for a normalized force).
    pub d: f64,
    /// Curvature factor `E` (`E <= 1`).
    pub e: f64,
}

impl Pacejka {
    /// Checked coefficients: `B, C, D > 0`, `E <= 1`, all finite.
    pub fn new(b: f64, c: f64, d: f64, e: f64) -> Result<Self> {
        check_positive("B", b)?;
        check_positive("C", c)?;
        check_positive("D", d)?;
        if !(e.is_finite() && e <= 1.0) {
            return Err(Error::invalid(
                "E",
                format!("expected a finite value <= 1, got {e}"),
            ));
        }
        Ok(Self { b, c, d, e })
    }

    /// The force at slip `s` (slip angle in rad or slip ratio).
    #[inline]
    pub fn force<T: Arith>(&self, s: T) -> T {
        let one = T::c(1.0);
        let bs = T::c(self.b) * s;
        let inner = bs - T::c(self.e) * (bs - bs.atan2(one));
        T::c(self.d) * (T::c(self.c) * inner.atan2(one)).sin()
    }

    /// Slope at zero slip, `B C D` (the cornering stiffness of the linearized tire).
    pub fn stiffness(&self) -> f64 {
        self.b * self.c * self.d
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn magic_formula_values() {
        // Pacejka's typical dry-road lateral coefficients B = 10, C = 1.9, D = 1, E = 0.97.
        let p = Pacejka::new(10.0, 1.9, 1.0, 0.97).unwrap();
        assert_eq!(p.force(0.0), 0.0);
        // Hand evaluation at s = 0.1: B s = 1, atan 1 = pi/4,
        // inner = 1 - 0.97 (1 - pi/4), F = sin(1.9 atan(inner)).
        let inner = 1.0 - 0.97 * (1.0 - std::f64::consts::FRAC_PI_4);
        let want = (1.9 * inner.atan()).sin();
        assert!((p.force(0.1) - want).abs() < 1e-15);
        assert!(
            (p.force(0.1) - 0.955_842_103_084_141).abs() < 1e-6,
            "{}",
            p.force(0.1)
        );
        // Odd in the slip; slope at 0 is B C D.
        assert!((p.force(-0.1) + p.force(0.1)).abs() < 1e-15);
        let h = 1e-7;
        assert!(((p.force(h) - p.force(-h)) / (2.0 * h) - p.stiffness()).abs() < 1e-5);
        // E = 0: the peak D is reached where C atan(B s) = pi/2.
        let q = Pacejka::new(8.0, 1.5, 4000.0, 0.0).unwrap();
        let s_peak = (std::f64::consts::PI / 3.0).tan() / 8.0;
        assert!((q.force(s_peak) - 4000.0).abs() < 1e-9);
        // Large slip: F -> D sin(C pi / 2).
        assert!((q.force(1e9) - 4000.0 * (1.5 * std::f64::consts::FRAC_PI_2).sin()).abs() < 1e-3);
        assert_eq!(linear(5e4, 0.02), 1000.0);
        assert!(Pacejka::new(0.0, 1.0, 1.0, 0.0).is_err());
        assert!(Pacejka::new(1.0, 1.0, 1.0, 1.5).is_err());
    }
}
