// SPDX-License-Identifier: GPL-3.0-or-later
//! tandem: CFD-DEM coupling of real OpenFOAM and real LIGGGHTS, with the physics in Rust.

pub mod mesh;
pub mod voidfraction;
pub mod drag;
pub mod dragcfd;
pub mod clumps;
pub mod forces;
pub mod self_induced;
pub mod rows;

pub mod binaries;
pub mod calibrate;
pub mod case;
pub mod cfdem;
pub mod compare;
pub mod coupling;
pub mod coupling_state;
pub mod dem_script;
pub mod embedded;
pub mod fluid_case;
pub mod foamdict;
pub mod models;
pub mod output;
pub mod peer;
pub mod plot;
pub mod probe;
pub mod progress;
pub mod rundir;
pub mod scene;
pub mod schedule;
pub mod study;
pub mod tutorials;
