// SPDX-License-Identifier: GPL-3.0-or-later
//! Fluid-side momentum exchange from per-sphere drag coefficients.
//!
//! Implicit part, per cell c (w_ic = weight of sphere i in cell c from the void-fraction map):
//!   Ksl_c = sum_i w_ic K_i / V_c                       [kg/(m^3 s)]
//!   Us_c  = sum_i w_ic K_i v_i / sum_i w_ic K_i        [m/s]
//! so the fluid source -Ksl_c (U_c - Us_c) equals exactly minus the sum of the drag forces
//! K_i (U_c - v_i) per volume: momentum is conserved also with several particles of different
//! velocities in a cell.
//! CFDEM parity: CFDEM uses Ksl = |sum F_imp| / (|U - Us| V_cell) with Us the volume-averaged
//! particle velocity; for one particle per cell (F_imp = K (U - v), Us = v) that is the same
//! number. With several particles it differs unless their velocities agree.
//!
//! Explicit part: forces on spheres whose reaction goes to the fluid explicitly are summed per
//! cell with the same weights, with opposite sign: f_c = -sum_i w_ic F_i / V_c  [N/m^3].

// Index loops over parallel structure-of-arrays data read better than zipped iterators here.
#![allow(clippy::needless_range_loop)]

use crate::mesh::PolyMesh;
use crate::voidfraction::SphereCellMap;

use super::ForceError;

/// Per-cell exchange fields; buffers reused across steps.
#[derive(Debug, Clone, Default)]
pub struct Exchange {
    /// Implicit coefficient, kg/(m^3 s).
    pub ksl: Vec<f64>,
    /// K-weighted particle velocity, m/s (zero where Ksl = 0).
    pub us: Vec<[f64; 3]>,
    /// Explicit force density on the fluid, N/m^3.
    pub f_explicit: Vec<[f64; 3]>,
}

/// Forms Ksl and Us from per-sphere K (N s/m) and velocities, and the explicit fluid force from
/// per-sphere explicit forces (`f_particle`, N on the particle; pass an empty slice for none).
pub fn form_exchange(
    mesh: &PolyMesh,
    map: &SphereCellMap,
    k: &[f64],
    v: &[[f64; 3]],
    f_particle: &[[f64; 3]],
    out: &mut Exchange,
) -> Result<(), ForceError> {
    let ns = map.n_spheres();
    let len = |what, got| ForceError::Length {
        force: "exchange",
        what,
        expected: ns,
        got,
    };
    if k.len() != ns {
        return Err(len("K", k.len()));
    }
    if v.len() != ns {
        return Err(len("v", v.len()));
    }
    if !f_particle.is_empty() && f_particle.len() != ns {
        return Err(len("explicit force", f_particle.len()));
    }
    let nc = mesh.n_cells();
    out.ksl.clear();
    out.ksl.resize(nc, 0.0);
    out.us.clear();
    out.us.resize(nc, [0.0; 3]);
    out.f_explicit.clear();
    out.f_explicit.resize(nc, [0.0; 3]);
    for i in 0..ns {
        let (cells, weights) = map.sphere(i);
        for (&c, &w) in cells.iter().zip(weights) {
            let c = c as usize;
            let wk = w * k[i];
            out.ksl[c] += wk;
            for d in 0..3 {
                out.us[c][d] += wk * v[i][d];
            }
            if let Some(f) = f_particle.get(i) {
                for d in 0..3 {
                    out.f_explicit[c][d] -= w * f[d];
                }
            }
        }
    }
    let vols = mesh.cell_volumes();
    for c in 0..nc {
        let sum_k = out.ksl[c];
        if sum_k > 0.0 {
            for d in 0..3 {
                out.us[c][d] /= sum_k;
            }
        }
        out.ksl[c] = sum_k / vols[c];
    }
    // Without explicit forces f_explicit is all zeros already (the common implicit-drag step):
    // skip three divisions per cell.
    if !f_particle.is_empty() {
        for c in 0..nc {
            for d in 0..3 {
                out.f_explicit[c][d] /= vols[c];
            }
        }
    }
    Ok(())
}
