// SPDX-License-Identifier: GPL-3.0-or-later
//! A dataset row as the drag laws see it: the clump (d_v, sphericities for the row's flow
//! direction) and each sphere (its diameter, own Re, a_sh, a_bs, a_f, s from the exact shading
//! geometry, [`crate::clumps::shading`], n_perp, n_par from [`crate::clumps::neighbours`]), with the reference Cd from CFD.
//!
//! Units: the flow is U = 1, rho = 1, nu = d_v / Re (the CFD case's); lengths are the
//! template's (laws are scale-free: only Re and the shape enter).

use std::f64::consts::PI;
use std::path::Path;

use nalgebra::{Unit, Vector3};

use crate::clumps::drag::{ClumpDrag, ClumpFlow, SphereFlow};
use crate::clumps::shading::directional_shading;
use crate::clumps::{ClumpProperties, NeighbourTensors};
use crate::dragcfd::{Row, ShapeSpec};

#[derive(Debug, Clone)]
pub struct Sample {
    pub shape: String,
    pub orientation: String,
    pub re: f64,
    /// Cd of the clump from CFD (on d_v).
    pub cd_ref: f64,
    /// Per sphere: drag over 1/2 rho U^2 pi/4 d_s^2, from CFD.
    pub sphere_cd_ref: Vec<f64>,
    pub clump: ClumpFlow,
    pub spheres: Vec<SphereFlow>,
}

#[derive(Debug, thiserror::Error)]
pub enum SampleError {
    #[error("dataset row {row} ({shape}, {orientation}, Re {re}): {msg}")]
    Row { row: usize, shape: String, orientation: String, re: f64, msg: String },
}

impl Sample {
    /// The sample of flow along `dir` (template frame) past `shape` at `re` (on d_v).
    pub fn new(shape: &ShapeSpec, orientation: &str, dir: &Unit<Vector3<f64>>, re: f64, cd_ref: f64, sphere_cd_ref: Vec<f64>) -> Sample {
        let t = &shape.template;
        let p = ClumpProperties::of(t);
        let sh = directional_shading(t, &p, dir);
        let neighbours = NeighbourTensors::of(t);
        let u = [dir.x, dir.y, dir.z];
        let nu = p.d_v / re;
        let clump = ClumpFlow { d_v: p.d_v, sphericity: p.sphericity, phi_perp: sh.phi_perp, phi_par: sh.phi_par, eps: 1.0, ur: u, rho_f: 1.0, nu };
        let spheres = t
            .spheres
            .iter()
            .enumerate()
            .map(|(i, s)| {
                let (n_perp, n_par) = neighbours.sums(i, dir.as_ref());
                SphereFlow { d: 2.0 * s.r, a_sh: sh.a_sh[i], a_bs: sh.a_bs[i], a_f: p.free_surface_fraction[i], s: sh.s[i], n_perp, n_par, eps: 1.0, ur: u }
            })
            .collect();
        Sample { shape: shape.tag.clone(), orientation: orientation.into(), re, cd_ref, sphere_cd_ref, clump, spheres }
    }

    /// Samples of the rows (shapes rebuilt from their words; `base` resolves `file:` paths).
    pub fn from_rows(rows: &[Row], base: &Path) -> Result<Vec<Sample>, SampleError> {
        rows.iter()
            .enumerate()
            .map(|(i, r)| {
                let bad = |msg: String| SampleError::Row { row: i + 1, shape: r.shape.clone(), orientation: r.orientation.clone(), re: r.re, msg };
                let shape = ShapeSpec::parse(&r.shape, base).map_err(|e| bad(e.to_string()))?;
                if shape.template.len() != r.spheres {
                    return Err(bad(format!("the shape has {} spheres, the row {}", shape.template.len(), r.spheres)));
                }
                let v = Vector3::from(r.dir());
                #[allow(clippy::neg_cmp_op_on_partial_ord)] // NaN is refused too
                if !(v.norm() > 0.0) || !(r.re > 0.0) || !r.cd.is_finite() {
                    return Err(bad("direction, Re or Cd out of range".into()));
                }
                let cds = r.sphere_cds().map_err(bad)?;
                Ok(Sample::new(&shape, &r.orientation, &Unit::new_normalize(v), r.re, r.cd, cds))
            })
            .collect()
    }

    /// Sphere Reynolds number of sphere `i`.
    pub fn re_sphere(&self, i: usize) -> f64 {
        self.spheres[i].d / self.clump.nu
    }

    /// Cd (on d_v) that `law` gives this sample: the sum of its spheres' drags for a per-sphere
    /// law, the clump's for a per-clump law, through the law's own coefficient K (F = K U).
    pub fn cd_of(&self, law: &ClumpDrag, buf: &mut Vec<f64>) -> f64 {
        let q_area = 0.5 * 0.25 * PI * self.clump.d_v * self.clump.d_v;
        let k = match law {
            ClumpDrag::PerClump(l) => l.coefficient(&self.clump),
            ClumpDrag::PerSphere(l) => {
                buf.clear();
                buf.resize(self.spheres.len(), 0.0);
                l.coefficients(&self.clump, &self.spheres, buf);
                buf.iter().sum()
            }
        };
        k / q_area
    }
}
