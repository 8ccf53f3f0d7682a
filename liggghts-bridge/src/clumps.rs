// SPDX-License-Identifier: GPL-3.0-or-later
//! The per-clump rows of the DEM channel, read from LIGGGHTS' `fix multisphere`.
//!
//! The fix keeps each body's state (class Multisphere, LIGGGHTS-PUBLIC 3.8 multisphere.cpp),
//! reachable through the C interface only via `compute <id> all multisphere property <name>`
//! (compute_rigid.cpp): its local vector (scalars) or array (vectors) holds one row per body
//! owned by this rank, in the fix's local body order, the same for every property. The bridge
//! creates one such compute per clump array the coupler put in the segment, after the user's
//! script; without clump arrays it creates nothing and publishes nothing.
//!
//! Two gaps of the C interface and how they are closed:
//! - The row count (`size_local_rows`) is not exported. Two `compute reduce` of the bodies'
//!   masses give it: sum / ave = count (ave is sum / count; the quotient is within a few ulps of
//!   the integer). That count is LIGGGHTS' global one, which equals the local one only on one
//!   rank: so the computes serve a serial LIGGGHTS, and several ranks take the route below.
//! - A compute re-evaluates only when the time step changed since its last evaluation. Every
//!   coupling step runs at least one DEM step, but an EXECUTE command (liggghtsCommands) need
//!   not, so after one the computes are deleted and created again.
//!
//! On several MPI ranks a clump's body lives on one rank (the one holding its reference point)
//! and its spheres on whichever ranks hold them, and no rank knows how many bodies it owns
//! through the C interface. There the bridge gathers each property into tag-indexed arrays
//! through LIGGGHTS' own MPI data coupling (`data_liggghts_to_of`, the route CFDEM reads
//! LIGGGHTS by; needs `fix couple/cfd ... mpi`, which the force fix needs anyway), and one rank
//! (the first of the processor grid) publishes every clump, the others none; the coupler joins
//! the ranks' clump rows as it joins their spheres. The data coupling cannot hand out "omega"
//! (a per-atom name too) or "quat" (4 components), so they come from the angular momentum, the
//! principal moments and the body axes ex/ey/ez, as LIGGGHTS derives them itself.
//!
//! LIGGGHTS initialises a compute only in the setup of a run (compute reduce looks its input up
//! there, and evaluating it before segfaults), so after creating them the bridge runs
//! `run 0 post no`: a setup without a time step, as every coupling step's `run N post no` does.

use crate::clumps_gathered::Gathered;
use crate::error::BridgeError;
use crate::lammps::Lammps;
use tandem_channel::{ArrayId, ElemType, Segment};

/// Channel array and the `compute multisphere` property it comes from (names from the
/// Multisphere constructor; `clumptype` is the `type` keyword of particletemplate/multisphere).
const PROPERTIES: [(ArrayId, &str); 8] = [
    (ArrayId::ClumpTag, "id_multisphere"),
    (ArrayId::ClumpType, "clumptype"),
    (ArrayId::ClumpX, "xcm"),
    (ArrayId::ClumpV, "vcm"),
    (ArrayId::ClumpOmega, "omega"),
    (ArrayId::ClumpOrientation, "quat"),
    (ArrayId::ClumpMass, "masstotal"),
    (ArrayId::ClumpInertia, "inertia"),
];

/// Ids of the computes the bridge adds (prefixed so they cannot collide with the user's).
const MASS: &str = "tandem_ms_masstotal";
const MASS_SUM: &str = "tandem_ms_count_sum";
const MASS_AVE: &str = "tandem_ms_count_ave";

fn compute_id(property: &str) -> String {
    format!("tandem_ms_{property}")
}

pub struct Clumps {
    /// The properties the segment has arrays for.
    wanted: Vec<(ArrayId, &'static str)>,
    /// Set when LIGGGHTS runs on several ranks (the computes serve one rank only).
    gathered: Option<Gathered>,
}

impl Clumps {
    /// `None` when the segment has no clump arrays. Fails (before HELLO) when the script has no
    /// `fix multisphere` (or, on several ranks, no coupling fix). Collective on several ranks.
    pub fn attach(lmp: &mut Lammps, seg: &Segment) -> Result<Option<Clumps>, BridgeError> {
        let wanted: Vec<_> = PROPERTIES.into_iter().filter(|(id, _)| seg.has(*id)).collect();
        if wanted.is_empty() {
            return Ok(None);
        }
        // fix multisphere points atom->molecule at its body array and, in post_create, adds the
        // per-atom properties 'existflag' and 'delflag' under exactly these fix ids. A compute
        // multisphere without the fix would end the process inside LIGGGHTS, so check first.
        let has_fix = lmp.atom_i32("molecule")?.is_some()
            && lmp.fix_f64_mut("existflag")?.is_some()
            && lmp.fix_f64_mut("delflag")?.is_some();
        if !has_fix {
            return Err(BridgeError::NoMultisphere);
        }
        if lmp.nprocs()? > 1 {
            return Ok(Some(Clumps { wanted, gathered: Some(Gathered::attach(lmp)?) }));
        }
        let clumps = Clumps { wanted, gathered: None };
        clumps.create(lmp)?;
        Ok(Some(clumps))
    }

    fn create(&self, lmp: &mut Lammps) -> Result<(), BridgeError> {
        lmp.command(&format!("compute {MASS} all multisphere property masstotal"))?;
        lmp.command(&format!("compute {MASS_SUM} all reduce sum c_{MASS}"))?;
        lmp.command(&format!("compute {MASS_AVE} all reduce ave c_{MASS}"))?;
        for (_, property) in &self.wanted {
            if *property != "masstotal" {
                lmp.command(&format!("compute {} all multisphere property {property}", compute_id(property)))?;
            }
        }
        lmp.command("run 0 post no")?;
        Ok(())
    }

    /// Deletes and re-creates the computes, so that the next publication re-evaluates them at
    /// an unchanged time step (after an EXECUTE).
    pub fn refresh(&self, lmp: &mut Lammps) -> Result<(), BridgeError> {
        if self.gathered.is_some() {
            return Ok(()); // the data coupling reads the fix's containers as they are
        }
        for id in [MASS_AVE, MASS_SUM, MASS] {
            lmp.command(&format!("uncompute {id}"))?;
        }
        for (_, property) in &self.wanted {
            if *property != "masstotal" {
                lmp.command(&format!("uncompute {}", compute_id(property)))?;
            }
        }
        self.create(lmp)
    }

    /// Copies the local clumps into the clump arrays; returns their number. Collective on
    /// several ranks.
    pub fn publish(&mut self, lmp: &mut Lammps, seg: &mut Segment) -> Result<usize, BridgeError> {
        if let Some(g) = &mut self.gathered {
            return g.publish(lmp, seg);
        }
        let n = local_count(lmp)?;
        let cap = seg.capacity();
        if n > cap {
            return Err(BridgeError::ClumpCapacity { n, cap });
        }
        if n == 0 {
            return Ok(0);
        }
        for (id, property) in &self.wanted {
            let (ncomp, elem, _) = id.shape();
            let ncomp = ncomp as usize;
            let cid = if *property == "masstotal" { MASS.to_string() } else { compute_id(property) };
            // SAFETY: n is the number of bodies this rank owns (local_count; one rank), which is
            // the local row count of every compute multisphere evaluated at this state, and
            // ncomp is the length of the property (id.shape() mirrors the Multisphere containers).
            let rows =
                unsafe { lmp.compute_local(&cid, n, ncomp)? }.ok_or_else(|| BridgeError::ClumpCompute(cid.clone()))?;
            match elem {
                ElemType::F64 => {
                    let dst = seg.f64s_mut(*id).ok_or(BridgeError::Protocol(format!("segment lost array {id:?}")))?;
                    rows.copy_to(&mut dst[..n * ncomp]);
                }
                ElemType::I32 => {
                    let dst = seg.i32s_mut(*id).ok_or(BridgeError::Protocol(format!("segment lost array {id:?}")))?;
                    // Integer properties come as doubles holding exact small integers.
                    for (i, d) in dst[..n].iter_mut().enumerate() {
                        *d = rows.get(i, 0) as i32;
                    }
                }
            }
        }
        Ok(n)
    }
}

/// Bodies owned by this (the only) rank: sum / ave of their masses (module docs).
fn local_count(lmp: &mut Lammps) -> Result<usize, BridgeError> {
    // Evaluate the mass compute first, so both reductions see this state's rows (compute reduce
    // evaluates its input only when the input's invoked flag is clear, which a run resets).
    // SAFETY: zero rows are read.
    let _ = unsafe { lmp.compute_local(MASS, 0, 1)? };
    let missing = |id: &str| BridgeError::ClumpCompute(id.to_string());
    let sum = lmp.compute_scalar(MASS_SUM)?.ok_or_else(|| missing(MASS_SUM))?;
    let ave = lmp.compute_scalar(MASS_AVE)?.ok_or_else(|| missing(MASS_AVE))?;
    // Masses are positive: a zero sum means no bodies (ave is then 0 as well).
    if sum <= 0.0 {
        return Ok(0);
    }
    let ratio = sum / ave;
    let n = ratio.round();
    if !(n.is_finite() && n >= 1.0 && (ratio - n).abs() <= 1e-6 * n) {
        return Err(BridgeError::ClumpCompute(format!("{MASS_SUM} / {MASS_AVE} = {sum:e} / {ave:e} is no body count")));
    }
    Ok(n as usize)
}
