// SPDX-License-Identifier: GPL-3.0-or-later
//! The DEM side of the channel: publish spheres, take forces, advance, repeat.
//!
//! Protocol (see tandem_channel::layout): after the user's script has run, publish the spheres and
//! send HELLO(nlocal). Then for each STEP: copy Force/Torque rows (same local order as the last
//! publication) into the `dragforce`/`hdtorque` arrays of `fix couple/cfd/force`, and
//! DragCoefficient/FluidVelocity rows into `Ksl`/`uf` of `fix couple/cfd/force/implicit`, `run
//! substeps`, publish, DONE(nlocal). STOP: close LIGGGHTS, BYE.
//!
//! With clump arrays in the segment the local clumps are published next to the spheres
//! (header.clump_count rows, see [`crate::clumps`]).

use crate::cli::RunStyle;
use crate::clumps::Clumps;
use crate::error::BridgeError;
use crate::lammps::Lammps;
use std::time::{Duration, Instant};
use tandem_channel::{ArrayId, Kind, Link, Message, PeerKind, Segment};

/// The coupler owns the timeouts; this side only waits "forever" (a dead coupler is EOF, and the
/// parent-death signal covers the rest).
const WAIT: Duration = Duration::from_secs(30 * 24 * 3600);

/// Where the per-sphere fluid inputs go: segment array, fix id, the per-atom array it feeds.
const INPUTS: [(ArrayId, &str, &str, &str); 2] = [
    (ArrayId::Force, "dragforce", "f", "forces"),
    (ArrayId::Torque, "hdtorque", "torque", "torques"),
];

/// Inputs of the drag LIGGGHTS integrates itself every DEM step (momentum = "implicit_particle"):
/// segment array and the per-atom property of `fix couple/cfd/force/implicit` it goes into.
/// That fix adds Ksl (uf - v) to f in post_force (v = the half-step velocity of velocity Verlet),
/// or with `CrankNicolson <alpha>` updates v in end_of_step; it adds `dragforce` as well.
const DRAG_COEFFICIENT: (ArrayId, &str) = (ArrayId::DragCoefficient, "Ksl");
const FLUID_VELOCITY: (ArrayId, &str) = (ArrayId::FluidVelocity, "uf");

pub struct Server {
    style: RunStyle,
    /// Whether LIGGGHTS has been set up since the script ended (fast style needs one full run).
    set_up: bool,
    /// Scratch for the fast style: new minus old input per sphere.
    delta: Vec<[f64; 3]>,
    /// The clump publisher, when the segment has clump arrays.
    clumps: Option<Clumps>,
}

impl Server {
    pub fn new(style: RunStyle) -> Server {
        Server { style, set_up: false, delta: Vec::new(), clumps: None }
    }

    /// Runs the whole conversation; on failure tells the coupler why (ERROR + header.message)
    /// before returning the error.
    pub fn serve(&mut self, lmp: &mut Lammps, seg: &mut Segment, link: &mut Link) -> Result<(), BridgeError> {
        match self.converse(lmp, seg, link) {
            Ok(()) => Ok(()),
            Err(e) => {
                if !matches!(e, BridgeError::Link(_)) {
                    seg.set_message(&e.to_string());
                    let _ = link.send_turn(Message { kind: Kind::Error as u32, status: e.code(), value: 0 }, seg);
                }
                Err(e)
            }
        }
    }

    fn converse(&mut self, lmp: &mut Lammps, seg: &mut Segment, link: &mut Link) -> Result<(), BridgeError> {
        if seg.header().peer != PeerKind::Dem as u32 {
            return Err(BridgeError::Protocol(format!(
                "segment '{}' is for peer kind {}, not DEM ({})",
                seg.name(),
                seg.header().peer,
                PeerKind::Dem as u32
            )));
        }
        check_inputs(lmp, seg)?;
        if self.style == RunStyle::Fast && lmp.atom_i32("molecule")?.is_some() {
            return Err(BridgeError::FastWithClumps);
        }
        if self.style == RunStyle::Fast && (seg.has(DRAG_COEFFICIENT.0) || seg.has(FLUID_VELOCITY.0)) {
            return Err(BridgeError::FastWithImplicit);
        }
        self.clumps = Clumps::attach(lmp, seg)?;
        let n = self.publish(lmp, seg)?;
        seg.header_mut().dt = lmp.dt()?;
        link.send_turn(Message::new(Kind::Hello, n as u64), seg)?;
        loop {
            let msg = link.recv_turn(WAIT, None, seg)?;
            match msg.kind() {
                Some(Kind::Step) => {
                    let substeps = seg.header().substeps;
                    if substeps == 0 {
                        return Err(BridgeError::Protocol("STEP with header.substeps = 0".into()));
                    }
                    self.apply_inputs(lmp, seg)?;
                    let cmd = match (self.style, self.set_up) {
                        (RunStyle::Fast | RunStyle::FastRaw, true) => format!("run {substeps} pre no post no"),
                        (RunStyle::Plain, _) => format!("run {substeps}"),
                        _ => format!("run {substeps} post no"),
                    };
                    lmp.command(&cmd)?;
                    self.set_up = true;
                    let n = self.publish(lmp, seg)?;
                    link.send_turn(Message::new(Kind::Done, n as u64), seg)?;
                }
                Some(Kind::Execute) => {
                    // CFDEM's liggghtsCommands (write_restart, ...): the text is in the header.
                    let cmd = seg.message();
                    lmp.command(&cmd)?;
                    if let Some(clumps) = &self.clumps {
                        clumps.refresh(lmp)?;
                    }
                    // A command may re-initialise LIGGGHTS (write_restart calls init()): the next
                    // interval runs its setup rather than folding new inputs into a stale f.
                    self.set_up = false;
                    let n = self.publish(lmp, seg)?;
                    link.send_turn(Message::new(Kind::Done, n as u64), seg)?;
                }
                Some(Kind::Stop) => return Ok(()),
                _ => {
                    return Err(BridgeError::Protocol(format!(
                        "expected STEP or STOP from the coupler, got message kind {}",
                        msg.kind
                    )))
                }
            }
        }
    }

    /// Copies the spheres (and clumps) into the arrays the coupler put in the segment; sets
    /// count, clump_count and time.
    fn publish(&mut self, lmp: &mut Lammps, seg: &mut Segment) -> Result<usize, BridgeError> {
        let t0 = Instant::now();
        let n = lmp.nlocal()?;
        let cap = seg.capacity();
        if n > cap {
            return Err(BridgeError::Capacity { n, cap });
        }
        for (id, name) in [(ArrayId::Id, "id"), (ArrayId::Type, "type")] {
            if let Some(dst) = seg.i32s_mut(id) {
                let src = lmp.atom_i32(name)?.ok_or(BridgeError::MissingAtomArray(name))?;
                dst[..n].copy_from_slice(src);
            }
        }
        if let Some(dst) = seg.i32s_mut(ArrayId::Molecule) {
            match lmp.atom_i32("molecule")? {
                Some(src) => dst[..n].copy_from_slice(src),
                None => dst[..n].fill(-1),
            }
        }
        for (id, name) in [(ArrayId::Radius, "radius"), (ArrayId::Mass, "rmass")] {
            if let Some(dst) = seg.f64s_mut(id) {
                let src = lmp.atom_f64(name)?.ok_or(BridgeError::MissingAtomArray(name))?;
                dst[..n].copy_from_slice(src);
            }
        }
        for (id, name) in [(ArrayId::X, "x"), (ArrayId::V, "v"), (ArrayId::Omega, "omega")] {
            if let Some(dst) = seg.f64s_mut(id) {
                let src = lmp.atom_vec3(name)?.ok_or(BridgeError::MissingAtomArray(name))?;
                match src.contiguous() {
                    Some(all) => dst[..3 * n].copy_from_slice(&all[..3 * n]),
                    None => {
                        for (i, row) in dst[..3 * n].chunks_exact_mut(3).enumerate() {
                            row.copy_from_slice(&src.get(i));
                        }
                    }
                }
            }
        }
        let n_clumps = match &mut self.clumps {
            Some(clumps) => clumps.publish(lmp, seg)?,
            None => 0,
        };
        let time = lmp.time()?;
        let h = seg.header_mut();
        h.count = n as u64;
        h.clump_count = n_clumps as u64;
        h.time = time;
        h.peer_copy_seconds += t0.elapsed().as_secs_f64();
        Ok(n)
    }

    /// Writes Force/Torque rows into LIGGGHTS' `dragforce`/`hdtorque`. In the fast style, where
    /// the next run skips setup and starts from the stored f, the change is also added to f/torque.
    fn apply_inputs(&mut self, lmp: &mut Lammps, seg: &mut Segment) -> Result<(), BridgeError> {
        let t0 = Instant::now();
        let n = lmp.nlocal()?;
        let count = seg.header().count as usize;
        if n != count {
            return Err(BridgeError::Protocol(format!(
                "LIGGGHTS holds {n} spheres but {count} were published; the local order is stale"
            )));
        }
        let fold = self.style == RunStyle::Fast && self.set_up;
        for (id, fix, atom_array, what) in INPUTS {
            let Some(src) = seg.f64s(id) else { continue };
            let mut dst = lmp.fix_vec3_mut(fix)?.ok_or(BridgeError::NoForceFix { what, fix })?;
            self.delta.clear();
            if !fold {
                if let Some(all) = dst.contiguous_mut() {
                    all[..3 * n].copy_from_slice(&src[..3 * n]);
                    continue;
                }
            }
            for i in 0..n {
                let new = [src[3 * i], src[3 * i + 1], src[3 * i + 2]];
                if fold {
                    let old = dst.get(i);
                    self.delta.push([new[0] - old[0], new[1] - old[1], new[2] - old[2]]);
                }
                dst.set(i, new);
            }
            if fold {
                let mut acc = lmp.atom_vec3_mut(atom_array)?.ok_or(BridgeError::MissingAtomArray(atom_array))?;
                for (i, d) in self.delta.iter().enumerate() {
                    let f = acc.get(i);
                    acc.set(i, [f[0] + d[0], f[1] + d[1], f[2] + d[2]]);
                }
            }
        }
        if let Some(src) = seg.f64s(DRAG_COEFFICIENT.0) {
            let fix = DRAG_COEFFICIENT.1;
            let dst = lmp.fix_f64_mut(fix)?.ok_or(BridgeError::NoImplicitFix { fix })?;
            dst.copy_from_slice(&src[..n]);
        }
        if let Some(src) = seg.f64s(FLUID_VELOCITY.0) {
            let fix = FLUID_VELOCITY.1;
            let mut dst = lmp.fix_vec3_mut(fix)?.ok_or(BridgeError::NoImplicitFix { fix })?;
            match dst.contiguous_mut() {
                Some(all) => all[..3 * n].copy_from_slice(&src[..3 * n]),
                None => {
                    for i in 0..n {
                        dst.set(i, [src[3 * i], src[3 * i + 1], src[3 * i + 2]]);
                    }
                }
            }
        }
        seg.header_mut().peer_copy_seconds += t0.elapsed().as_secs_f64();
        Ok(())
    }
}

/// Fails before HELLO when the coupler will send inputs the script cannot take.
fn check_inputs(lmp: &mut Lammps, seg: &Segment) -> Result<(), BridgeError> {
    for (id, fix, _, what) in INPUTS {
        if seg.has(id) && lmp.fix_vec3_mut(fix)?.is_none() {
            return Err(BridgeError::NoForceFix { what, fix });
        }
    }
    if seg.has(DRAG_COEFFICIENT.0) && lmp.fix_f64_mut(DRAG_COEFFICIENT.1)?.is_none() {
        return Err(BridgeError::NoImplicitFix { fix: DRAG_COEFFICIENT.1 });
    }
    if seg.has(FLUID_VELOCITY.0) && lmp.fix_vec3_mut(FLUID_VELOCITY.1)?.is_none() {
        return Err(BridgeError::NoImplicitFix { fix: FLUID_VELOCITY.1 });
    }
    Ok(())
}
