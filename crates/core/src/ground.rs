//! How one robot's ground sensors read one printer's greys: [`GroundResponse`].
//!
//! The simulator predicts the readings on a map from its grey levels, and the energy rule
//! turns readings into darkness between its `white` and `black` readings. Both depend on the
//! robot and on the print: paper, toner, light and each robot's sensors differ, and a printer
//! that prints black as dark grey leaves the sensors reading far more than 77 there. A
//! [`GroundResponse`] holds what one robot read on reference patches of known grey levels,
//! printed by the printer that prints the maps (`hpl calibrate` measures them on the patch
//! strip), and predicts the reading of every other grey from them.
//!
//! # The prediction
//!
//! Between two neighbouring patches the reading follows the playground's sensor curve
//! `m(gray)` ([`crate::energy::ground_reading`]), stretched linearly so that it passes through
//! both patches: for `g₀ ≤ gray ≤ g₁` with readings `r₀`, `r₁`,
//!
//! `reading(gray) = r₀ + (r₁ − r₀) · (m(gray) − m(g₀)) / (m(g₁) − m(g₀))`.
//!
//! It is piecewise linear in `m(gray)` rather than in `gray`, for two reasons: the default
//! patches (the model's own readings) give back the model exactly, so the default profile
//! predicts exactly the readings it always did; and between patches the prediction keeps the
//! sensor's S shape, steep around mid grey, which a straight line between five patches would
//! flatten. Exact at every patch, and monotone wherever the patches are (both `m` and each
//! stretch are increasing).

use crate::energy::ground_reading;
use serde::{Deserialize, Serialize};

/// The grey levels of the default patches (and of the printed patch strip): white paper,
/// three greys, black.
pub const DEFAULT_PATCH_GRAYS: [f64; 5] = [0.0, 0.25, 0.5, 0.75, 1.0];

/// The ground readings of one robot on one printer's greys: `(gray, reading)` pairs, grey 0 is
/// black ink and 1 white paper, readings as `prox.ground.delta` (the mean of both sensors).
///
/// The default is the playground's sensor model (without noise) at [`DEFAULT_PATCH_GRAYS`],
/// to hundredths ([`hundredths`]): short decimals read back from JSON exactly, and within
/// 0.005 of the model the prediction rounds to the model's whole readings at every one of the
/// 256 grey levels of a texture (tested).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct GroundResponse {
    /// The patches, by increasing grey level: the first is black (grey 0), the last white
    /// paper (grey 1), and readings rise from each to the next.
    pub patches: Vec<(f64, f64)>,
}

impl Default for GroundResponse {
    fn default() -> Self {
        GroundResponse {
            patches: DEFAULT_PATCH_GRAYS
                .iter()
                .map(|&g| (g, hundredths(ground_reading(g))))
                .collect(),
        }
    }
}

/// `v` rounded to hundredths, as readings are kept in a profile.
pub fn hundredths(v: f64) -> f64 {
    (v * 100.0).round() / 100.0
}

impl GroundResponse {
    /// The reading on white paper (grey 1), the last patch's.
    pub fn white(&self) -> f64 {
        self.patches.last().map_or(0.0, |p| p.1)
    }

    /// The reading on black (grey 0), the first patch's.
    pub fn black(&self) -> f64 {
        self.patches.first().map_or(0.0, |p| p.1)
    }

    /// The predicted reading on grey `gray` (clamped to 0..=1), without noise (see the module
    /// docs). A response that does not [`validate`](Self::validate) gives the model's reading.
    pub fn reading(&self, gray: f64) -> f64 {
        let gray = if gray.is_nan() {
            0.0
        } else {
            gray.clamp(0.0, 1.0)
        };
        let p = &self.patches;
        if p.len() < 2 {
            return ground_reading(gray);
        }
        // The first pair of neighbours whose span holds `gray`.
        let i = p
            .windows(2)
            .position(|w| gray <= w[1].0)
            .unwrap_or(p.len() - 2);
        let ((g0, r0), (g1, r1)) = (p[i], p[i + 1]);
        if gray == g0 {
            return r0;
        }
        if gray == g1 {
            return r1;
        }
        let (m0, m1) = (ground_reading(g0), ground_reading(g1));
        let t = (ground_reading(gray) - m0) / (m1 - m0);
        if !t.is_finite() {
            return ground_reading(gray);
        }
        r0 + (r1 - r0) * t
    }

    /// [`reading`](Self::reading) rounded to the sensor's whole units.
    pub fn reading_i16(&self, gray: f64) -> i16 {
        self.reading(gray).round().clamp(0.0, 1023.0) as i16
    }

    /// Checks that the patches can predict readings: at least two, grey levels from 0 (first)
    /// to 1 (last) and increasing, readings within 0..=1023 and rising from black to white, and
    /// white at least 16 above black (what the energy rule needs).
    ///
    /// # Errors
    /// A sentence saying what is wrong.
    pub fn validate(&self) -> Result<(), String> {
        let p = &self.patches;
        if p.len() < 2 {
            return Err(format!(
                "ground.patches needs at least two patches (black and white), not {}",
                p.len()
            ));
        }
        if p[0].0 != 0.0 || p[p.len() - 1].0 != 1.0 {
            return Err(format!(
                "ground.patches must run from grey 0 (black) to grey 1 (white), not {} to {}",
                p[0].0,
                p[p.len() - 1].0
            ));
        }
        for &(g, r) in p {
            if !(g.is_finite() && (0.0..=1.0).contains(&g)) {
                return Err(format!("ground.patches: grey {g} must lie within 0..=1"));
            }
            if !(r.is_finite() && (0.0..=1023.0).contains(&r)) {
                return Err(format!(
                    "ground.patches: the reading {r} on grey {g} must lie within 0..=1023"
                ));
            }
        }
        for w in p.windows(2) {
            let ((g0, r0), (g1, r1)) = (w[0], w[1]);
            if g1 <= g0 {
                return Err(format!(
                    "ground.patches must be in increasing grey: {g1} comes after {g0}"
                ));
            }
            if r1 <= r0 {
                return Err(format!(
                    "ground readings must rise from black to white, but grey {g1} reads {r1:.0} \
                     and the darker grey {g0} reads {r0:.0}"
                ));
            }
        }
        if self.white().round() - self.black().round() < 16.0 {
            return Err(format!(
                "ground: white ({:.0}) must read at least 16 more than black ({:.0})",
                self.white(),
                self.black()
            ));
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A weak printer's response: black printed as 25 % grey, white paper as 92 %.
    fn faded() -> GroundResponse {
        GroundResponse {
            patches: DEFAULT_PATCH_GRAYS
                .iter()
                .map(|&g| (g, ground_reading(0.25 + 0.67 * g)))
                .collect(),
        }
    }

    #[test]
    fn the_default_is_the_playground_model_at_every_grey_level() {
        let d = GroundResponse::default();
        d.validate().unwrap();
        for v in 0..=255u8 {
            let g = f64::from(v) / 255.0;
            assert_eq!(
                d.reading_i16(g),
                ground_reading(g).round() as i16,
                "grey {v}"
            );
            assert!(
                (d.reading(g) - ground_reading(g)).abs() <= 0.005,
                "grey {v}"
            );
        }
        assert_eq!(d.white().round(), 938.0);
        assert_eq!(d.black().round(), 77.0);
    }

    #[test]
    fn the_prediction_is_exact_at_the_patches_and_monotone() {
        let responses = [
            faded(),
            GroundResponse {
                patches: vec![(0.0, 120.0), (0.3, 121.0), (0.6, 700.0), (1.0, 1000.0)],
            },
            GroundResponse {
                patches: vec![(0.0, 300.0), (1.0, 400.0)],
            },
        ];
        for r in responses {
            r.validate().unwrap();
            for &(g, v) in &r.patches {
                assert_eq!(r.reading(g), v, "{r:?} at {g}");
            }
            let mut last = f64::NEG_INFINITY;
            for k in 0..=1000 {
                let v = r.reading(f64::from(k) / 1000.0);
                assert!(v >= last, "{r:?} falls at {k}");
                last = v;
            }
            // Outside 0..=1 the ends hold.
            assert_eq!(r.reading(-0.5), r.black());
            assert_eq!(r.reading(1.5), r.white());
        }
    }

    #[test]
    fn bad_patches_are_refused_with_a_reason() {
        let mut r = faded();
        r.patches[2].1 = r.patches[1].1 - 5.0;
        assert!(
            r.validate()
                .unwrap_err()
                .contains("rise from black to white")
        );
        let flat = GroundResponse {
            patches: vec![(0.0, 500.0), (1.0, 505.0)],
        };
        assert!(flat.validate().unwrap_err().contains("at least 16"));
        let short = GroundResponse {
            patches: vec![(0.0, 77.0), (0.9, 930.0)],
        };
        assert!(short.validate().unwrap_err().contains("grey 1"));
        let one = GroundResponse {
            patches: vec![(1.0, 900.0)],
        };
        assert!(one.validate().unwrap_err().contains("at least two"));
        let mut unordered = faded();
        unordered.patches.swap(1, 2);
        assert!(unordered.validate().is_err());
        let mut high = faded();
        high.patches[4].1 = 2000.0;
        assert!(high.validate().unwrap_err().contains("0..=1023"));
    }
}
