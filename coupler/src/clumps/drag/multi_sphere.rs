// SPDX-License-Identifier: GPL-3.0-or-later
//! The seed's multi-sphere drag, per sphere of a clump (`MultiSphereDrag`):
//!
//!   F_s = W Cd_s(Re_s) rho/2 |ur_s| ur_s pi/4 d_s^2,   Re_s = d_s |ur_s| / nu
//!
//! with W the shading factor ([`ShadingFactor`]) of the sphere's a_sh, a_bs, a_f, s (times the
//! neighbour factor of its n_perp, n_par when the coefficient file has one: form `neighbour`,
//! [`super::neighbour_factor`]) and its OWN Reynolds number Re_s (sphere diameter, sphere slip; not the clump's), and Cd_s the
//! sphere curve (`sphere_curve`: Morrison as in the seed, Clift, or DallaValle). The clump's
//! drag is the sum of its spheres' (the coupling step sums forces and torques).
//!
//! Parameters:
//! - `coefficients` (required): a coefficient file (TOML, see [`ShadingCoefficients`]; a
//!   relative path is taken from the case file's directory), or `unity` (W = 1: every sphere as
//!   if alone, the seed's "single particle drag" baseline; needs no shading geometry) or
//!   `placeholder` (interim set, NOT calibrated: W = 1 - 0.6 a_sh - 0.1 a_bs).
//! - `sphere_curve`: `Morrison` (default), `Clift`, `DallaValle`.
//! - `voidage`: `none` (default) or `DiFelice` ([`super::voidage`]; per sphere, with the
//!   sphere's eps and superficial slip, which then also enters the Re of W).
//!
//! A negative W (a fitted set outside its range) is clamped to 0, never a force towards the
//! slip; the clamps are counted ([`PerSphereLaw::clamped_weights`]) so a run can report them.
//! K = W 1/8 pi mu d_s (Cd Re)(Re_s): finite at ur = 0 (W at Re = 0 is finite because Re
//! exponents are >= 0). Model B divides each sphere's K by the sphere's eps.

use std::path::Path;
use std::sync::atomic::{AtomicU64, Ordering};

use super::Voidage;
use super::{choice, norm, read_voidage, BuildContext, ClumpDrag, ClumpDragError, ClumpFlow};
use super::{
    PerSphereLaw, ShadingCoefficients, ShadingFactor, ShapeNeeds, SphereCurve, SphereFlow,
};
use crate::drag::{k_of_cd_re, DragError, ModelType};

const WORD: &str = "MultiSphereDrag";

#[derive(Debug)]
pub struct MultiSphere {
    pub model: ModelType,
    pub voidage: Voidage,
    pub curve: SphereCurve,
    pub w: ShadingFactor,
    clamped: AtomicU64,
}

/// The `coefficients` parameter: a built-in name or a file (relative to `base_dir`).
pub fn coefficients_from(
    word: &str,
    base_dir: &Path,
) -> Result<ShadingCoefficients, ClumpDragError> {
    match word {
        "unity" => Ok(ShadingCoefficients::unity()),
        "placeholder" => Ok(ShadingCoefficients::placeholder()),
        file => ShadingCoefficients::from_file(&base_dir.join(file)),
    }
}

pub(super) fn build(b: &mut BuildContext<'_, '_>) -> Result<ClumpDrag, ClumpDragError> {
    let word = b
        .params
        .text("coefficients")?
        .ok_or_else(|| DragError::BadParam {
            law: WORD,
            key: "coefficients".into(),
            msg: "is required: a coefficient file (TOML with the letters A..Y and a provenance), \
              or 'unity' (W = 1) or 'placeholder' (interim, not calibrated)"
                .into(),
        })?;
    let coefficients = coefficients_from(word, b.base_dir)?;
    let curve = choice(
        b.params,
        WORD,
        "sphere_curve",
        SphereCurve::Morrison,
        SphereCurve::CHOICES,
    )?;
    let voidage = read_voidage(b.params, WORD)?;
    Ok(ClumpDrag::PerSphere(Box::new(MultiSphere::new(
        b.params.model(),
        voidage,
        curve,
        coefficients,
    ))))
}

impl MultiSphere {
    pub fn new(
        model: ModelType,
        voidage: Voidage,
        curve: SphereCurve,
        coefficients: ShadingCoefficients,
    ) -> MultiSphere {
        MultiSphere {
            model,
            voidage,
            curve,
            w: ShadingFactor::new(coefficients),
            clamped: AtomicU64::new(0),
        }
    }
}

impl PerSphereLaw for MultiSphere {
    fn name(&self) -> &'static str {
        WORD
    }
    fn needs(&self) -> ShapeNeeds {
        ShapeNeeds {
            directional: false,
            shading: self.w.reads_shading(),
            neighbours: self.w.reads_neighbours(),
        }
    }
    fn coefficients(&self, c: &ClumpFlow, spheres: &[SphereFlow], out: &mut [f64]) {
        debug_assert_eq!(spheres.len(), out.len());
        let mut clamped = 0u64;
        for (sp, k) in spheres.iter().zip(out.iter_mut()) {
            let re = sp.d * norm(sp.ur) * self.voidage.slip_scale(sp.eps) / c.nu;
            let mut w = self.w.eval(re, sp.a_sh, sp.a_bs, sp.a_f, sp.s) * self.w.neighbour_factor(re, sp.n_perp, sp.n_par);
            if w < 0.0 {
                w = 0.0;
                clamped += 1;
            }
            let k0 = k_of_cd_re(c.rho_f, c.nu, sp.d, self.curve.cd_re(re));
            *k = self
                .model
                .from_model_a(w * k0 * self.voidage.factor(sp.eps, re), sp.eps);
        }
        if clamped > 0 {
            self.clamped.fetch_add(clamped, Ordering::Relaxed);
        }
    }
    fn summary(&self) -> String {
        let set = self.w.coefficients();
        format!(
            "{WORD} (per sphere, coefficients {} [{}], sphere curve {}, voidage {})",
            set.source,
            set.provenance,
            self.curve.word(),
            self.voidage.word()
        )
    }
    fn clamped_weights(&self) -> u64 {
        self.clamped.load(Ordering::Relaxed)
    }
    fn fitted_range(&self) -> Option<((f64, f64), String)> {
        let set = self.w.coefficients();
        set.re_range.map(|r| (r, format!("the fit of {} (its re_range)", set.source)))
    }
}
