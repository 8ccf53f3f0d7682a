// SPDX-License-Identifier: GPL-3.0-or-later
//! Hoelzer & Sommerfeld (2008), Powder Technol. 184, per clump (`HoelzerSommerfeldDrag`):
//!
//!   Cd = 8/(Re sqrt(phi_par)) + 16/(Re sqrt(phi)) + 3/(sqrt(Re) phi^(3/4))
//!        + 0.42 10^(0.4 (-log10 phi)^0.2) / phi_perp
//!
//! phi the clump's sphericity, phi_perp its crosswise and phi_par its lengthwise sphericity for
//! the current slip direction ([`super::ClumpFlow`]); Re = d_v |ur| / nu with d_v the clump's
//! volume-equivalent diameter and ur its interstitial slip. A sphere (all three 1) gives
//! 24/Re + 3/sqrt(Re) + 0.42. Pitfalls seen in public code and avoided here: log10, not ln, in
//! the Newton term; "0.4210^(...)" in the paper's typesetting is 0.42 * 10^(...).
//!
//! K = 1/8 pi mu d_v (Cd Re) (finite at ur = 0: pi mu d_v (1/sqrt(phi_par) + 2/sqrt(phi)));
//! model B divides by the clump's eps; `voidage` as in [`super::voidage`].

use std::f64::consts::LN_10;

use super::{clump_coefficient, read_voidage, BuildContext, ClumpDrag, ClumpDragError, ClumpFlow};
use super::{PerClumpLaw, ShapeNeeds, Voidage};
use crate::drag::ModelType;

const WORD: &str = "HoelzerSommerfeldDrag";

#[derive(Debug, Clone, Copy)]
pub struct HoelzerSommerfeld {
    pub model: ModelType,
    pub voidage: Voidage,
}

pub(super) fn build(b: &mut BuildContext<'_, '_>) -> Result<ClumpDrag, ClumpDragError> {
    let voidage = read_voidage(b.params, WORD)?;
    Ok(ClumpDrag::PerClump(Box::new(HoelzerSommerfeld {
        model: b.params.model(),
        voidage,
    })))
}

impl HoelzerSommerfeld {
    /// Drag coefficient at `re` (> 0), in the published term order.
    pub fn cd(phi: f64, phi_perp: f64, phi_par: f64, re: f64) -> f64 {
        8.0 / (re * phi_par.sqrt())
            + 16.0 / (re * phi.sqrt())
            + 3.0 / (re.sqrt() * phi.powf(0.75))
            + Self::newton(phi) / phi_perp
    }

    /// 0.42 10^(0.4 (-log10 phi)^0.2); phi a hair above 1 (rounding) counts as 1.
    #[inline]
    fn newton(phi: f64) -> f64 {
        let l = (-phi.log10()).max(0.0);
        if l == 0.0 {
            0.42
        } else {
            0.42 * (LN_10 * 0.4 * l.powf(0.2)).exp()
        }
    }

    /// Cd Re, finite at Re = 0.
    #[inline]
    pub fn cd_re(phi: f64, phi_perp: f64, phi_par: f64, re: f64) -> f64 {
        let sqrt_phi = phi.sqrt();
        // phi^(3/4) = sqrt(phi) * phi^(1/4): two square roots instead of a powf.
        let phi_3_4 = sqrt_phi * sqrt_phi.sqrt();
        8.0 / phi_par.sqrt()
            + 16.0 / sqrt_phi
            + 3.0 * re.sqrt() / phi_3_4
            + Self::newton(phi) * re / phi_perp
    }
}

impl PerClumpLaw for HoelzerSommerfeld {
    fn name(&self) -> &'static str {
        WORD
    }
    fn needs(&self) -> ShapeNeeds {
        ShapeNeeds {
            directional: true,
            shading: false,
            neighbours: false,
        }
    }
    #[inline]
    fn coefficient(&self, c: &ClumpFlow) -> f64 {
        clump_coefficient(self.model, self.voidage, c, |re| {
            Self::cd_re(c.sphericity, c.phi_perp, c.phi_par, re)
        })
    }
    fn summary(&self) -> String {
        format!("{WORD} (per clump, voidage {})", self.voidage.word())
    }
}
