// SPDX-License-Identifier: GPL-3.0-or-later
//! Multi-sphere particles ("clumps"): rigid bodies built from overlapping or touching spheres,
//! integrated by LIGGGHTS' `fix multisphere`, with their fluid forces computed here.
//!
//! - [`template`]: a clump's spheres in its body frame (tandem's file, LIGGGHTS `.multisphere`).
//! - [`shapes`]: generators for the seed studies' shapes (cylinder, square, hexagon, torus, chain).
//! - [`geometry`]: union volume, volume-equivalent diameter, surface, sphericity, inertia,
//!   each sphere's free-surface fraction a_f.
//! - [`shading`]: what a flow direction sees of a clump: per sphere the shaded fraction of its
//!   frontal area a_sh (and a_bs, the same with the direction reversed), the distance s to the
//!   leading sphere; for the clump the crosswise and lengthwise sphericity.
//! - [`neighbours`]: how much a sphere's clump neighbours crowd it across and along a flow
//!   direction (n_perp, n_par; Stokes-far-field weights d_j / D_ij), which sees spheres side by
//!   side where the shading fractions cannot.
//! - [`table`]: [`shading`] precomputed over a grid of body-frame directions, looked up each step.
//! - [`liggghts`]: the template in its body frame and LIGGGHTS' `particletemplate/multisphere`
//!   command with the exact mass and inertia; [`report`]: what `tandem clump` prints.
//! - [`drag`]: clump drag laws, per clump (force at the centre of mass) or per sphere.
//! - [`resultant`]: a clump's force and torque from its spheres' loads, and a force at the
//!   centre of mass spread over the spheres without a spurious torque.
//! - [`restitution`]: the restitution LIGGGHTS gives a clump (its contacts are damped with the
//!   whole clump's mass) and the coefficient that gives the wanted one.
//!
//! Physics only: nothing here reads the case file or the channel (house rule of `drag/`).

pub mod bookkeeping;
mod disks;
pub mod drag;
pub mod geometry;
pub mod liggghts;
pub mod neighbours;
mod quadrature;
pub mod report;
pub mod resolution;
pub mod restitution;
pub mod resultant;
pub mod shading;
pub mod shapes;
pub mod table;
pub mod template;
#[cfg(test)]
mod test_rng;

pub use geometry::ClumpProperties;
pub use neighbours::NeighbourTensors;
pub use shading::DirectionalShading;
pub use table::ShadingTable;
pub use template::{ClumpTemplate, TemplateSphere};
