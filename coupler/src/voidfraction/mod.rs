// SPDX-License-Identifier: GPL-3.0-or-later
//! Void fraction (fluid volume fraction) per cell and at each sphere.
//!
//! A model only decides *where* each sphere's volume goes: it fills a [`SphereCellMap`], a CSR list
//! of (cell, weight) pairs per sphere with the weights the fractions of the sphere's volume given
//! to each cell. Everything downstream (eps, the eps each sphere sees, clamping, bookkeeping)
//! is shared in [`accumulate`]. That is what lets "divided" (29 satellite points, each located,
//! weight 1/29 each) and "big particle" (volume spread over the overlapped cells) be added as
//! one file each without touching the rest.
//!
//! Buffers are owned by the caller and reused every coupling step: no allocation per sphere.

// Index loops over parallel structure-of-arrays data read better than zipped iterators here.
#![allow(clippy::needless_range_loop)]

mod big_particle;
mod centre;
mod divided;
mod sampling;
mod trilinear;

pub use big_particle::BigParticle;
pub use centre::Centre;
pub use divided::Divided;
pub use sampling::PointSampled;
pub use trilinear::Trilinear;

use crate::mesh::{CellLocator, PolyMesh};
use rayon::prelude::*;

#[derive(Debug, thiserror::Error)]
pub enum VoidFractionError {
    #[error("void fraction: array '{what}' has length {got}, expected {expected}")]
    Length {
        what: &'static str,
        expected: usize,
        got: usize,
    },
    #[error("void fraction model '{model}': parameter {param} = {value} is invalid ({why})")]
    BadParam {
        model: &'static str,
        param: &'static str,
        value: f64,
        why: &'static str,
    },
    #[error("unknown void fraction model '{name}'; known models: {known}")]
    UnknownModel { name: String, known: String },
}

/// Per-sphere data borrowed from the DEM side (structure of arrays, SI units).
#[derive(Debug, Clone, Copy)]
pub struct Spheres<'a> {
    pub x: &'a [[f64; 3]],
    pub v: &'a [[f64; 3]],
    pub r: &'a [f64],
    /// Per sphere, the factor its volume counts with: a clump's union volume over the sum of its
    /// spheres' volumes (overlaps counted once), 1 for a free sphere; `None`: all 1.
    pub volume_scale: Option<&'a [f64]>,
    /// Per sphere, its id (LIGGGHTS' tag), by which what a model remembers of a sphere follows
    /// it when the rows are reordered; `None`: row i is the same sphere at every step.
    pub id: Option<&'a [i32]>,
}

impl Spheres<'_> {
    pub fn len(&self) -> usize {
        self.r.len()
    }
    pub fn is_empty(&self) -> bool {
        self.r.is_empty()
    }
    /// The volume sphere `i` stands for (its share of its clump's union), m^3.
    #[inline]
    pub fn volume(&self, i: usize) -> f64 {
        let v = sphere_volume(self.r[i]);
        match self.volume_scale {
            Some(s) => v * s[i],
            None => v,
        }
    }
    pub fn check(&self) -> Result<(), VoidFractionError> {
        let n = self.r.len();
        let scale = self.volume_scale.map_or(n, |s| s.len());
        let ids = self.id.map_or(n, |s| s.len());
        for (what, got) in [("x", self.x.len()), ("v", self.v.len()), ("volume_scale", scale), ("id", ids)] {
            if got != n {
                return Err(VoidFractionError::Length {
                    what,
                    expected: n,
                    got,
                });
            }
        }
        Ok(())
    }
}

/// Sphere -> cells with weights (fraction of the sphere's volume in that cell). A sphere with no
/// entries was not located; weights of a sphere may sum to < 1 when part of it lies outside the
/// mesh (that volume is reported as lost, not silently dropped).
#[derive(Debug, Clone, Default)]
pub struct SphereCellMap {
    offsets: Vec<u32>,
    cells: Vec<u32>,
    weights: Vec<f64>,
}

impl SphereCellMap {
    /// Empties the map, keeping capacity.
    pub fn clear(&mut self) {
        self.offsets.clear();
        self.offsets.push(0);
        self.cells.clear();
        self.weights.clear();
    }
    /// Adds `weight` of the current sphere to `cell`.
    #[inline]
    pub fn push(&mut self, cell: usize, weight: f64) {
        self.cells.push(cell as u32);
        self.weights.push(weight);
    }
    /// Closes the current sphere and starts the next one.
    #[inline]
    pub fn end_sphere(&mut self) {
        self.offsets.push(self.cells.len() as u32);
    }
    pub fn n_spheres(&self) -> usize {
        self.offsets.len().saturating_sub(1)
    }
    /// Appends `other`'s spheres after this map's.
    pub fn append(&mut self, other: &SphereCellMap) {
        let base = self.cells.len() as u32;
        self.offsets.extend(other.offsets.iter().skip(1).map(|o| o + base));
        self.cells.extend_from_slice(&other.cells);
        self.weights.extend_from_slice(&other.weights);
    }
    /// (cells, weights) of sphere `i`.
    #[inline]
    pub fn sphere(&self, i: usize) -> (&[u32], &[f64]) {
        let (a, b) = (self.offsets[i] as usize, self.offsets[i + 1] as usize);
        (&self.cells[a..b], &self.weights[a..b])
    }
}

/// Output fields, sized by [`VoidFractionFields::resize`]; reused across steps.
#[derive(Debug, Clone, Default)]
pub struct VoidFractionFields {
    /// Fluid volume fraction per cell, clamped to >= eps_min.
    pub eps: Vec<f64>,
    /// Solid volume deposited per cell (before clamping), m^3.
    pub solid_volume: Vec<f64>,
    /// The eps each sphere sees: weighted mean of eps over its cells; 1 for a lost sphere.
    pub sphere_eps: Vec<f64>,
}

impl VoidFractionFields {
    pub fn resize(&mut self, n_cells: usize, n_spheres: usize) {
        self.eps.resize(n_cells, 1.0);
        self.solid_volume.resize(n_cells, 0.0);
        self.sphere_eps.resize(n_spheres, 1.0);
    }
}

/// What happened in one evaluation; the scheduler logs it and may fail on it.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct VoidFractionReport {
    /// Cells whose eps fell below eps_min and were clamped.
    pub clamped_cells: usize,
    /// Smallest eps before clamping.
    pub min_eps_unclamped: f64,
    /// Spheres with no cell at all.
    pub lost_spheres: usize,
    /// Particle volume not deposited anywhere (lost spheres and parts outside the mesh), m^3.
    pub lost_volume: f64,
    /// Particle volume deposited in cells, m^3.
    pub deposited_volume: f64,
}

/// A void-fraction model: decides how each sphere's volume is distributed over cells.
pub trait VoidFractionModel: Send + Sync {
    fn name(&self) -> &'static str;

    /// Lower bound applied to eps (CFDEM's alphaMin).
    fn eps_min(&self) -> f64;

    /// Fills `map` (cleared first) with each sphere's cells and weights. `centre_cells` are the
    /// cells of the sphere centres from the locator (None = outside the mesh).
    fn distribute(
        &self,
        mesh: &PolyMesh,
        locator: &CellLocator,
        spheres: &Spheres<'_>,
        centre_cells: &[Option<usize>],
        map: &mut SphereCellMap,
    );

    /// Distribute, then accumulate eps and the per-sphere eps into `out`.
    fn compute(
        &self,
        mesh: &PolyMesh,
        locator: &CellLocator,
        spheres: &Spheres<'_>,
        centre_cells: &[Option<usize>],
        map: &mut SphereCellMap,
        out: &mut VoidFractionFields,
    ) -> Result<VoidFractionReport, VoidFractionError> {
        spheres.check()?;
        if centre_cells.len() != spheres.len() {
            return Err(VoidFractionError::Length {
                what: "centre_cells",
                expected: spheres.len(),
                got: centre_cells.len(),
            });
        }
        self.distribute(mesh, locator, spheres, centre_cells, map);
        accumulate(mesh, spheres, map, self.eps_min(), out)
    }
}

/// Builds a model by its case-file name.
pub fn by_name(name: &str, eps_min: f64) -> Result<Box<dyn VoidFractionModel>, VoidFractionError> {
    match name {
        "centre" => Ok(Box::new(Centre::new(eps_min)?)),
        "divided" => Ok(Box::new(Divided::new(eps_min)?)),
        "bigParticle" => Ok(Box::new(BigParticle::new(
            eps_min,
            BigParticle::DEFAULT_POINTS,
        )?)),
        "trilinear" => Ok(Box::new(Trilinear::new(eps_min)?)),
        _ => Err(VoidFractionError::UnknownModel {
            name: name.to_string(),
            known: NAMES.join(", "),
        }),
    }
}

/// Names accepted by [`by_name`].
pub const NAMES: &[&str] = &["centre", "divided", "bigParticle", "trilinear"];

/// Sphere volume from its radius.
#[inline]
pub fn sphere_volume(r: f64) -> f64 {
    4.0 / 3.0 * std::f64::consts::PI * r * r * r
}

/// Spheres per rayon task below which splitting a per-sphere loop costs more than it saves (a
/// drag law call or a sphere's eps is ~20-50 ns); the coupling's per-sphere stages use it too.
pub const PAR_MIN_SPHERES: usize = 2048;

/// Turns a filled map into eps and per-sphere eps (the fluid's particle velocity Us is the
/// drag-weighted one of the exchange stage).
pub fn accumulate(
    mesh: &PolyMesh,
    spheres: &Spheres<'_>,
    map: &SphereCellMap,
    eps_min: f64,
    out: &mut VoidFractionFields,
) -> Result<VoidFractionReport, VoidFractionError> {
    spheres.check()?;
    let (nc, ns) = (mesh.n_cells(), spheres.len());
    if map.n_spheres() != ns {
        return Err(VoidFractionError::Length {
            what: "sphere-cell map",
            expected: ns,
            got: map.n_spheres(),
        });
    }
    out.resize(nc, ns);
    out.solid_volume.iter_mut().for_each(|v| *v = 0.0);
    let mut rep = VoidFractionReport {
        min_eps_unclamped: 1.0,
        ..Default::default()
    };
    for i in 0..ns {
        let vp = spheres.volume(i);
        let (cells, weights) = map.sphere(i);
        if cells.is_empty() {
            rep.lost_spheres += 1;
        }
        let mut placed = 0.0;
        for (&c, &w) in cells.iter().zip(weights) {
            out.solid_volume[c as usize] += w * vp;
            placed += w;
        }
        rep.deposited_volume += placed * vp;
        rep.lost_volume += (1.0 - placed).max(0.0) * vp;
    }
    let vols = mesh.cell_volumes();
    for c in 0..nc {
        let vs = out.solid_volume[c];
        let e = 1.0 - vs / vols[c];
        rep.min_eps_unclamped = rep.min_eps_unclamped.min(e);
        out.eps[c] = if e < eps_min {
            rep.clamped_cells += 1;
            eps_min
        } else {
            e
        };
    }
    // Each sphere's mean is its own: split between threads, the same bits as serial.
    let eps = &out.eps;
    out.sphere_eps.par_iter_mut().enumerate().with_min_len(PAR_MIN_SPHERES).for_each(|(i, out)| {
        let (cells, weights) = map.sphere(i);
        let (mut sw, mut se) = (0.0, 0.0);
        for (&c, &w) in cells.iter().zip(weights) {
            sw += w;
            se += w * eps[c as usize];
        }
        *out = if sw > 0.0 { se / sw } else { 1.0 };
    });
    Ok(rep)
}

#[cfg(test)]
mod tests;
