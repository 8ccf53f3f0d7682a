// SPDX-License-Identifier: GPL-3.0-or-later
//! Drag of one fixed particle (a sphere or a clump) by CFD with stock OpenFOAM v1912: the
//! reference data the multi-sphere drag model is calibrated on (`tandem drag-cfd`).
//!
//! - [`shape`]: the particle from a word (`chain2`, `torus12`, `file:PATH`, ...);
//! - [`body`]: the particle turned to the flow (+x), scaled to sphere diameter 1, and its STL
//!   (one solid, hence one wall patch, per sphere);
//! - [`settings`]: mesh and solver settings with their measured defaults, and the octree plan;
//! - [`dicts`]: blockMesh, snappyHexMesh, simpleFoam and function-object dictionaries;
//! - [`foam`]: the utilities as child processes with their logs, and their output files;
//! - [`case`]: one case, written, meshed, solved, read;
//! - [`dataset`]: the CSV of finished cases; [`batch`]: a plan of cases in parallel, resumable.
//!
//! Not physics: this module builds and runs external codes; `clumps/` stays free of it.

pub mod batch;
pub mod body;
pub mod case;
pub mod dataset;
pub mod dicts;
pub mod foam;
pub mod settings;
pub mod shape;

pub use batch::{BatchOptions, BatchSummary, Plan};
pub use body::Orientation;
pub use case::{CaseResult, CaseSpec};
pub use dataset::Row;
pub use settings::{CaseSettings, FlowSolver, MeshPlan, TransientSettings};
pub use shape::ShapeSpec;
