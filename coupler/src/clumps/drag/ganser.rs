// SPDX-License-Identifier: GPL-3.0-or-later
//! Ganser (1993) per clump (`GanserClumpDrag`), with the Cd of [`crate::drag::Ganser`]:
//! psi = the clump's sphericity, ds = d_v, and the Stokes shape factor's
//! dn = the diameter of the circle of the clump's projected area normal to the slip:
//!
//!   dn / d_v = 1 / sqrt(phi_perp)        (phi_perp = (pi/4) d_v^2 / projected area)
//!
//! for `dn = "projected"` (default, orientation-dependent), or dn = d_v for
//! `dn = "isometric"` (Ganser's form for isometric particles; no directional geometry needed).
//! Re = d_v |ur| / nu with the clump's interstitial slip; model B divides by the clump's eps;
//! `voidage` as in [`super::voidage`]. K is finite at ur = 0 (3 pi mu d_v / K1).

use super::{choice, clump_coefficient, read_voidage, BuildContext, ClumpDrag, ClumpDragError};
use super::{ClumpFlow, PerClumpLaw, ShapeNeeds, Voidage};
use crate::drag::{Ganser, ModelType};

const WORD: &str = "GanserClumpDrag";

/// Which diameter enters Ganser's Stokes shape factor.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum NormalDiameter {
    /// Projected-area-equivalent diameter for the current slip direction, d_v / sqrt(phi_perp).
    Projected,
    /// d_v (isometric particles).
    Isometric,
}

#[derive(Debug, Clone, Copy)]
pub struct GanserClump {
    pub model: ModelType,
    pub voidage: Voidage,
    pub dn: NormalDiameter,
}

pub(super) fn build(b: &mut BuildContext<'_, '_>) -> Result<ClumpDrag, ClumpDragError> {
    let dn = choice(
        b.params,
        WORD,
        "dn",
        NormalDiameter::Projected,
        &[
            ("projected", NormalDiameter::Projected),
            ("isometric", NormalDiameter::Isometric),
        ],
    )?;
    let voidage = read_voidage(b.params, WORD)?;
    Ok(ClumpDrag::PerClump(Box::new(GanserClump {
        model: b.params.model(),
        voidage,
        dn,
    })))
}

impl PerClumpLaw for GanserClump {
    fn name(&self) -> &'static str {
        WORD
    }
    fn needs(&self) -> ShapeNeeds {
        ShapeNeeds {
            directional: self.dn == NormalDiameter::Projected,
            shading: false,
            neighbours: false,
        }
    }
    #[inline]
    fn coefficient(&self, c: &ClumpFlow) -> f64 {
        let dn_over_ds = match self.dn {
            NormalDiameter::Projected => 1.0 / c.phi_perp.sqrt(),
            NormalDiameter::Isometric => 1.0,
        };
        // Model A here: the model and the voidage correction are applied once, around Cd Re.
        let g = Ganser::new(ModelType::A, c.sphericity, dn_over_ds);
        clump_coefficient(self.model, self.voidage, c, |re| g.cd_re(re))
    }
    fn summary(&self) -> String {
        let dn = match self.dn {
            NormalDiameter::Projected => "projected",
            NormalDiameter::Isometric => "isometric",
        };
        format!(
            "{WORD} (per clump, dn {dn}, voidage {})",
            self.voidage.word()
        )
    }
}
