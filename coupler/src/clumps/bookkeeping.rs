// SPDX-License-Identifier: GPL-3.0-or-later
//! Which spheres form which clump, each step, from what LIGGGHTS publishes: per sphere its atom
//! id and clump tag (`molecule`), per clump its tag, template type, centre of mass and
//! orientation (`compute multisphere`).
//!
//! LIGGGHTS integrates a clump in its own body frame, the principal frame of the inertia it
//! estimated by Monte Carlo, with the origin at its estimated centre of mass. The shading and
//! the drag laws work in the template's frame. The rotation and offset between the two frames
//! are the same for every clump of a type (LIGGGHTS computes them once per template), so they are
//! fitted once (Kabsch, from the first clump of the type, whose spheres LIGGGHTS inserts in
//! template order) and then every new clump's spheres are matched to template spheres by position
//! in the template frame. A sphere that matches no template sphere means the case's template is
//! not the one the LIGGGHTS script uses: that is an error, not a guess.

use super::{ClumpProperties, ClumpTemplate};
use nalgebra::{Matrix3, Quaternion, UnitQuaternion, Vector3};
use std::collections::HashMap;

/// No clump: a free sphere.
pub const FREE: u32 = u32::MAX;

/// Not yet seen (in `Book::member_of_id`).
const UNSEEN: u16 = u16::MAX;

/// Atom ids below this are looked up in a vector (2 bytes each), larger ones in a map.
const DENSE_IDS: usize = 1 << 26;

/// Position mismatch, relative to the template's smallest radius, above which a sphere does not
/// belong to the template. Exact templates match to rounding (1e-12); a different template is off
/// by a sizeable fraction of a radius. The margin covers LIGGGHTS writing positions in double
/// precision after many rotations (quaternion renormalisation drift).
const MATCH_TOL: f64 = 1e-4;

#[derive(Debug, thiserror::Error, PartialEq)]
pub enum BookError {
    #[error("LIGGGHTS clump {tag} has multisphere type {kind}, but the case defines templates only for types {known}")]
    UnknownType { tag: i32, kind: i32, known: String },
    #[error("sphere {id} belongs to clump {tag} (its 'molecule'), which LIGGGHTS did not publish")]
    MissingClump { id: i32, tag: i32 },
    #[error("LIGGGHTS clump {tag} (type {kind}) has {got} spheres here; its template has {expected} (a clump split across processes, or another template)")]
    SphereCount { tag: i32, kind: i32, got: usize, expected: usize },
    #[error("LIGGGHTS clump {tag} (type {kind}): sphere {id} is {off:.3e} m from every sphere of the case's template for type {kind} (radius {r:.3e} m): the template does not match the LIGGGHTS script's")]
    Mismatch { tag: i32, kind: i32, id: i32, off: f64, r: f64 },
    #[error("clump rows: array '{what}' has {got} rows, expected {expected}")]
    Length { what: &'static str, got: usize, expected: usize },
}

/// A template as the coupling uses it: its geometry and the frame LIGGGHTS integrates it in.
#[derive(Debug, Clone)]
pub struct ClumpKind {
    pub template: ClumpTemplate,
    pub props: ClumpProperties,
    /// Union volume over the sum of the sphere volumes: each sphere's volume is scaled by it so
    /// that void fraction, buoyancy and added mass see the union, not the overlaps twice.
    pub volume_scale: f64,
    /// Template sphere centres relative to the union centroid.
    rel: Vec<Vector3<f64>>,
    /// LIGGGHTS body frame -> template frame, and LIGGGHTS' centre of mass in the template frame
    /// relative to the union centroid; fitted at the first clump of this type.
    frame: Option<(Matrix3<f64>, Vector3<f64>)>,
}

impl ClumpKind {
    pub fn new(template: ClumpTemplate, props: ClumpProperties) -> ClumpKind {
        let c = Vector3::from(props.centroid);
        let rel = template.spheres.iter().map(|s| Vector3::from(s.x) - c).collect();
        let volume_scale = if props.sphere_volume_sum > 0.0 { props.volume / props.sphere_volume_sum } else { 1.0 };
        ClumpKind { template, props, volume_scale, rel, frame: None }
    }

    fn min_radius(&self) -> f64 {
        self.template.spheres.iter().map(|s| s.r).fold(f64::INFINITY, f64::min)
    }
}

/// Per-clump rows as LIGGGHTS published them (its local clumps).
#[derive(Debug, Clone, Copy)]
pub struct ClumpRows<'a> {
    pub tag: &'a [i32],
    /// Multisphere template type (the `type` keyword of particletemplate/multisphere), from 1.
    pub kind: &'a [i32],
    pub xcm: &'a [[f64; 3]],
    pub vcm: &'a [[f64; 3]],
    pub omega: &'a [[f64; 3]],
    /// Orientation, body -> space, (w, x, y, z).
    pub quat: &'a [[f64; 4]],
}

impl ClumpRows<'_> {
    pub fn len(&self) -> usize {
        self.tag.len()
    }
    pub fn is_empty(&self) -> bool {
        self.tag.is_empty()
    }
    fn check(&self) -> Result<(), BookError> {
        let n = self.tag.len();
        for (what, got) in [("type", self.kind.len()), ("xcm", self.xcm.len()), ("vcm", self.vcm.len()), ("omega", self.omega.len()), ("quat", self.quat.len())] {
            if got != n {
                return Err(BookError::Length { what, got, expected: n });
            }
        }
        Ok(())
    }
}

/// Per-sphere rows the bookkeeping reads.
#[derive(Debug, Clone, Copy)]
pub struct SphereRows<'a> {
    pub id: &'a [i32],
    /// Clump tag of each sphere, -1 for a free sphere.
    pub molecule: &'a [i32],
    pub x: &'a [[f64; 3]],
}

/// The sphere <-> clump maps of the current step, rebuilt by [`Book::update`].
#[derive(Debug, Default)]
pub struct Book {
    kinds: Vec<ClumpKind>,
    /// Per sphere row: its clump row, or [`FREE`].
    pub clump: Vec<u32>,
    /// Per sphere row: the index of the sphere in its template (0 for a free sphere).
    pub member: Vec<u16>,
    /// Per sphere row: the volume factor of its clump (1 for a free sphere).
    pub volume_scale: Vec<f64>,
    /// Per clump row: index into the kinds.
    pub kind: Vec<u16>,
    /// Per clump row: space frame -> template frame.
    pub to_template: Vec<Matrix3<f64>>,
    /// Per clump row: LIGGGHTS' centre of mass (the point it integrates the body about), its
    /// velocity and angular velocity, as published.
    pub xcm: Vec<[f64; 3]>,
    pub vcm: Vec<[f64; 3]>,
    pub omega: Vec<[f64; 3]>,
    /// Per clump row: the union centroid in space (LIGGGHTS' centre of mass corrected by the
    /// fitted offset; the point the per-clump force acts at).
    pub centroid: Vec<[f64; 3]>,
    offsets: Vec<u32>,
    rows: Vec<u32>,
    by_tag: Vec<u32>,
    /// Atom id -> template index, kept across steps (a sphere keeps its id for life, and keeps its
    /// place in its rigid clump): indexed by id (LIGGGHTS' ids are positive and dense), ids
    /// beyond DENSE_IDS in a map.
    member_of_id: Vec<u16>,
    member_of_far_id: HashMap<i32, u16>,
    scratch: Vec<(i32, u32)>,
}

fn rotation(q: [f64; 4]) -> Matrix3<f64> {
    *UnitQuaternion::from_quaternion(Quaternion::new(q[0], q[1], q[2], q[3])).to_rotation_matrix().matrix()
}

impl Book {
    /// `kinds[t - 1]` is the template of multisphere type t.
    pub fn new(kinds: Vec<ClumpKind>) -> Book {
        Book { kinds, ..Default::default() }
    }

    pub fn kinds(&self) -> &[ClumpKind] {
        &self.kinds
    }

    pub fn n_clumps(&self) -> usize {
        self.kind.len()
    }

    /// Sphere rows of clump row `c`.
    pub fn members(&self, c: usize) -> &[u32] {
        &self.rows[self.offsets[c] as usize..self.offsets[c + 1] as usize]
    }

    /// Rebuilds the maps for this step's rows.
    pub fn update(&mut self, s: SphereRows<'_>, c: ClumpRows<'_>) -> Result<(), BookError> {
        c.check()?;
        let (ns, nc) = (s.id.len(), c.len());
        for (what, got) in [("molecule", s.molecule.len()), ("x", s.x.len())] {
            if got != ns {
                return Err(BookError::Length { what, got, expected: ns });
            }
        }
        self.by_tag.iter_mut().for_each(|r| *r = FREE);
        self.kind.clear();
        self.to_template.clear();
        self.centroid.clear();
        self.xcm.clear();
        self.xcm.extend_from_slice(c.xcm);
        self.vcm.clear();
        self.vcm.extend_from_slice(c.vcm);
        self.omega.clear();
        self.omega.extend_from_slice(c.omega);
        for (row, (&tag, &kind)) in c.tag.iter().zip(c.kind).enumerate() {
            let k = usize::try_from(kind - 1).ok().filter(|k| *k < self.kinds.len()).ok_or_else(|| BookError::UnknownType {
                tag,
                kind,
                known: format!("1..={}", self.kinds.len()),
            })?;
            let t = tag.max(0) as usize;
            if t >= self.by_tag.len() {
                self.by_tag.resize(t + 1, FREE);
            }
            self.by_tag[t] = row as u32;
            self.kind.push(k as u16);
        }
        // sphere -> clump, then the CSR clump -> spheres
        self.clump.clear();
        self.offsets.clear();
        self.offsets.resize(nc + 1, 0);
        for i in 0..ns {
            let m = s.molecule[i];
            let row = if m < 0 {
                FREE
            } else {
                match self.by_tag.get(m as usize) {
                    Some(&r) if r != FREE => r,
                    _ => return Err(BookError::MissingClump { id: s.id[i], tag: m }),
                }
            };
            if row != FREE {
                self.offsets[row as usize + 1] += 1;
            }
            self.clump.push(row);
        }
        for r in 0..nc {
            self.offsets[r + 1] += self.offsets[r];
        }
        self.rows.clear();
        self.rows.resize(self.offsets[nc] as usize, 0);
        let mut fill: Vec<u32> = self.offsets[..nc].to_vec();
        for (i, &row) in self.clump.iter().enumerate() {
            if row != FREE {
                let slot = &mut fill[row as usize];
                self.rows[*slot as usize] = i as u32;
                *slot += 1;
            }
        }
        self.member.clear();
        self.member.resize(ns, 0);
        self.volume_scale.clear();
        self.volume_scale.resize(ns, 1.0);
        for row in 0..nc {
            self.place_clump(row, &s, &c)?;
        }
        Ok(())
    }

    /// Orientation, centroid and member indices of clump row `row`.
    fn place_clump(&mut self, row: usize, s: &SphereRows<'_>, c: &ClumpRows<'_>) -> Result<(), BookError> {
        let k = self.kind[row] as usize;
        let (tag, kind) = (c.tag[row], c.kind[row]);
        let (a, b) = (self.offsets[row] as usize, self.offsets[row + 1] as usize);
        let expected = self.kinds[k].template.spheres.len();
        if b - a != expected {
            return Err(BookError::SphereCount { tag, kind, got: b - a, expected });
        }
        let r = rotation(c.quat[row]);
        let xcm = Vector3::from(c.xcm[row]);
        let body = |i: usize| r.transpose() * (Vector3::from(s.x[i]) - xcm);
        if self.kinds[k].frame.is_none() {
            // The first clump of this type: LIGGGHTS inserted its spheres in template order, so
            // ascending atom ids pair them with the template's spheres.
            self.scratch.clear();
            self.scratch.extend(self.rows[a..b].iter().map(|&i| (s.id[i as usize], i)));
            self.scratch.sort_unstable();
            let pairs: Vec<(Vector3<f64>, Vector3<f64>)> =
                self.scratch.iter().enumerate().map(|(j, &(_, i))| (body(i as usize), self.kinds[k].rel[j])).collect();
            self.kinds[k].frame = Some(fit_frame(&pairs));
        }
        let kd = &self.kinds[k];
        let (m, offset) = kd.frame.unwrap_or((Matrix3::identity(), Vector3::zeros()));
        let tol = MATCH_TOL * kd.min_radius();
        for idx in a..b {
            let i = self.rows[idx] as usize;
            let id = s.id[i];
            let known = match usize::try_from(id) {
                Ok(d) if d < DENSE_IDS => self.member_of_id.get(d).copied().filter(|j| *j != UNSEEN),
                _ => self.member_of_far_id.get(&id).copied(),
            };
            let j = match known {
                Some(j) => j as usize,
                None => {
                    // First sight of this sphere: find its template slot and check it is there.
                    let p = m * body(i) + offset;
                    let (j, off) = kd.rel.iter().enumerate().map(|(j, t)| (j, (p - t).norm())).fold((0, f64::INFINITY), |best, x| if x.1 < best.1 { x } else { best });
                    if !(off <= tol) {
                        return Err(BookError::Mismatch { tag, kind, id, off, r: kd.template.spheres[j].r });
                    }
                    match usize::try_from(id) {
                        Ok(d) if d < DENSE_IDS => {
                            if d >= self.member_of_id.len() {
                                self.member_of_id.resize(d + 1, UNSEEN);
                            }
                            self.member_of_id[d] = j as u16;
                        }
                        _ => {
                            self.member_of_far_id.insert(id, j as u16);
                        }
                    }
                    j
                }
            };
            self.member[i] = j as u16;
            self.volume_scale[i] = kd.volume_scale;
        }
        let to_template = m * r.transpose();
        self.to_template.push(to_template);
        // union centroid in space: xcm + R M^T (-offset)
        let centroid = xcm - r * (m.transpose() * offset);
        self.centroid.push([centroid.x, centroid.y, centroid.z]);
        Ok(())
    }
}

/// Rotation M and offset t with template = M body + t, least squares over the pairs (Kabsch).
fn fit_frame(pairs: &[(Vector3<f64>, Vector3<f64>)]) -> (Matrix3<f64>, Vector3<f64>) {
    let n = pairs.len().max(1) as f64;
    let cb = pairs.iter().fold(Vector3::zeros(), |s, p| s + p.0) / n;
    let ct = pairs.iter().fold(Vector3::zeros(), |s, p| s + p.1) / n;
    let h = pairs.iter().fold(Matrix3::zeros(), |h, (b, t)| h + (b - cb) * (t - ct).transpose());
    let svd = h.svd(true, true);
    let (Some(u), Some(vt)) = (svd.u, svd.v_t) else { return (Matrix3::identity(), ct - cb) };
    let mut d = Matrix3::identity();
    if (vt.transpose() * u.transpose()).determinant() < 0.0 {
        d[(2, 2)] = -1.0;
    }
    let m = vt.transpose() * d * u.transpose();
    (m, ct - m * cb)
}

#[cfg(test)]
mod tests;
