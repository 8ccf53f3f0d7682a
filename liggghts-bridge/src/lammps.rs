// SPDX-License-Identifier: GPL-3.0-or-later
//! A safe wrapper around one LIGGGHTS instance in this process.
//!
//! Borrowing rules carry the one hazard of the C interface: per-atom pointers are only valid until
//! the next command (a `run` may reallocate or reorder the arrays). Every accessor borrows the
//! [`Lammps`] value and every command needs `&mut self`, so a stale pointer cannot survive a `run`.
//!
//! An input error inside LIGGGHTS calls `MPI_Finalize` and `exit(1)`: the process ends there, after
//! LIGGGHTS has written `ERROR: ...` to its screen and log (C stdio is flushed by `exit`).

use crate::ffi;
use std::ffi::{CString, NulError};
use std::os::raw::{c_char, c_int, c_void};
use std::path::Path;

#[derive(Debug, thiserror::Error)]
pub enum LammpsError {
    #[error("LIGGGHTS could not be started (lammps_open_no_mpi returned no instance)")]
    Open,
    #[error("text passed to LIGGGHTS contains a NUL byte: {0}")]
    Nul(#[from] NulError),
    #[error("path is not valid UTF-8: {0}")]
    Path(String),
    #[error("LIGGGHTS has no global quantity '{0}'")]
    NoGlobal(&'static str),
}

/// Where LIGGGHTS writes its log and screen output.
#[derive(Debug, Clone)]
pub struct Output {
    pub log: String,
    /// `None`: the process's stdout. (`-screen none` is not offered: it segfaults in insert/pack.)
    pub screen: Option<String>,
}

pub struct Lammps {
    handle: *mut c_void,
    /// LAMMPS may keep pointers into argv; keep the strings alive as long as the instance.
    _args: Vec<CString>,
}

/// Rows of an `n x 3` per-atom `double**` array, read-only.
pub struct Rows<'a> {
    rows: &'a [*mut f64],
}

impl Rows<'_> {
    pub fn get(&self, i: usize) -> [f64; 3] {
        let r = self.rows[i];
        // SAFETY: each row pointer of a LIGGGHTS per-atom array addresses 3 doubles; the borrow on
        // `Lammps` keeps the array alive and unmodified (no command can run meanwhile).
        unsafe { [*r, *r.add(1), *r.add(2)] }
    }

    /// All rows as one `3 n` slice when they lie back to back (LIGGGHTS allocates its 2-d
    /// per-atom arrays as one block, so this is the normal case): then a publish is one memcpy.
    pub fn contiguous(&self) -> Option<&[f64]> {
        let first = *self.rows.first()?;
        // SAFETY: the check proves every row pointer is first + 3 i, so the n rows of 3 doubles
        // each are one allocation of 3 n doubles, alive and unmodified while `self` borrows it.
        back_to_back(self.rows).then(|| unsafe { std::slice::from_raw_parts(first as *const f64, 3 * self.rows.len()) })
    }
}

/// Whether row i starts 3 i doubles after row 0 for every row (one block of n x 3).
fn back_to_back(rows: &[*mut f64]) -> bool {
    let Some(&first) = rows.first() else { return false };
    rows.iter().enumerate().all(|(i, &r)| r == first.wrapping_add(3 * i))
}

/// Rows of an `n x 3` per-atom `double**` array, writable.
pub struct RowsMut<'a> {
    rows: &'a [*mut f64],
}

impl RowsMut<'_> {
    pub fn get(&self, i: usize) -> [f64; 3] {
        let r = self.rows[i];
        // SAFETY: as in `Rows::get`.
        unsafe { [*r, *r.add(1), *r.add(2)] }
    }

    pub fn set(&mut self, i: usize, v: [f64; 3]) {
        let r = self.rows[i];
        // SAFETY: as in `Rows::get`; the `&mut Lammps` borrow behind this value makes the write
        // exclusive (LIGGGHTS runs only inside commands, on this thread).
        unsafe {
            *r = v[0];
            *r.add(1) = v[1];
            *r.add(2) = v[2];
        }
    }

    /// Like [`Rows::contiguous`], writable: an apply is one memcpy.
    pub fn contiguous_mut(&mut self) -> Option<&mut [f64]> {
        let first = *self.rows.first()?;
        // SAFETY: as in `Rows::contiguous`; the `&mut Lammps` borrow behind this value makes the
        // access exclusive.
        back_to_back(self.rows).then(|| unsafe { std::slice::from_raw_parts_mut(first, 3 * self.rows.len()) })
    }
}

/// The local data of a compute: one value per row, or rows of `ncomp` values behind row pointers.
pub enum LocalRows<'a> {
    Vector(&'a [f64]),
    Array { rows: &'a [*const f64], ncomp: usize },
}

impl LocalRows<'_> {
    /// Copies the rows, row-major, into `dst` (`rows * ncomp` long).
    pub fn copy_to(&self, dst: &mut [f64]) {
        match self {
            LocalRows::Vector(v) => dst.copy_from_slice(v),
            LocalRows::Array { rows, ncomp } => {
                for (row, &p) in dst.chunks_exact_mut(*ncomp).zip(rows.iter()) {
                    // SAFETY: each row pointer addresses at least ncomp doubles (the contract of
                    // `Lammps::compute_local`), alive while the borrow on Lammps lasts.
                    row.copy_from_slice(unsafe { std::slice::from_raw_parts(p, *ncomp) });
                }
            }
        }
    }

    /// The value in row `i`, column `k`.
    pub fn get(&self, i: usize, k: usize) -> f64 {
        match self {
            LocalRows::Vector(v) => v[i],
            LocalRows::Array { rows, ncomp } => {
                assert!(k < *ncomp);
                // SAFETY: as in `copy_to`; k < ncomp checked.
                unsafe { *rows[i].add(k) }
            }
        }
    }
}

fn cstr(s: &str) -> Result<CString, LammpsError> {
    Ok(CString::new(s)?)
}

impl Lammps {
    /// Starts LIGGGHTS (initialising MPI as a singleton if needed) with `-echo none` and the given
    /// log and screen targets. The caller sets the working directory first.
    pub fn open(out: &Output) -> Result<Lammps, LammpsError> {
        let mut words = vec!["liggghts".to_string(), "-echo".into(), "none".into(), "-log".into(), out.log.clone()];
        if let Some(screen) = &out.screen {
            words.push("-screen".into());
            words.push(screen.clone());
        }
        let args = words.iter().map(|w| cstr(w)).collect::<Result<Vec<_>, _>>()?;
        let mut argv: Vec<*mut c_char> = args.iter().map(|a| a.as_ptr() as *mut c_char).collect();
        argv.push(std::ptr::null_mut());
        let mut handle: *mut c_void = std::ptr::null_mut();
        // SAFETY: argv holds `args.len()` valid NUL-terminated strings (kept alive in the returned
        // value) followed by NULL, as main() would receive; `handle` is a valid out-pointer.
        unsafe { ffi::lammps_open_no_mpi(args.len() as c_int, argv.as_mut_ptr(), &mut handle) };
        if handle.is_null() {
            return Err(LammpsError::Open);
        }
        Ok(Lammps { handle, _args: args })
    }

    /// Executes an input script (any error in it ends the process, see the module docs).
    pub fn file(&mut self, path: &Path) -> Result<(), LammpsError> {
        let p = path.to_str().ok_or_else(|| LammpsError::Path(path.display().to_string()))?;
        let c = cstr(p)?;
        // SAFETY: live instance, valid C string.
        unsafe { ffi::lammps_file(self.handle, c.as_ptr()) };
        Ok(())
    }

    /// Executes one command.
    pub fn command(&mut self, cmd: &str) -> Result<(), LammpsError> {
        let c = cstr(cmd)?;
        // SAFETY: live instance, valid C string; the returned pointer (the command word, owned by
        // LIGGGHTS) is not used.
        unsafe { ffi::lammps_command(self.handle, c.as_ptr()) };
        Ok(())
    }

    fn global(&self, name: &'static str) -> Option<*mut c_void> {
        let c = CString::new(name).ok()?;
        // SAFETY: live instance, valid C string; NULL means unknown.
        let p = unsafe { ffi::lammps_extract_global(self.handle, c.as_ptr()) };
        (!p.is_null()).then_some(p)
    }

    /// Spheres owned by this rank.
    pub fn nlocal(&self) -> Result<usize, LammpsError> {
        let p = self.global("nlocal").ok_or(LammpsError::NoGlobal("nlocal"))?;
        // SAFETY: "nlocal" is `int atom->nlocal`.
        let n = unsafe { *(p as *const c_int) };
        Ok(n.max(0) as usize)
    }

    /// MPI ranks LIGGGHTS runs on: the product of its processor grid (`comm->procgrid`, set by
    /// create_box or read_data; 0 before a box exists).
    pub fn nprocs(&self) -> Result<usize, LammpsError> {
        let mut n = 1usize;
        for name in ["procx", "procy", "procz"] {
            let p = self.global(name).ok_or(LammpsError::NoGlobal(name))?;
            // SAFETY: "procx/y/z" are `int comm->procgrid[3]`.
            n *= unsafe { *(p as *const c_int) }.max(0) as usize;
        }
        Ok(n)
    }

    /// This rank's place in the processor grid (`comm->myloc`).
    pub fn grid_position(&self) -> Result<[usize; 3], LammpsError> {
        let mut at = [0usize; 3];
        for (k, name) in ["mylocx", "mylocy", "mylocz"].into_iter().enumerate() {
            let p = self.global(name).ok_or(LammpsError::NoGlobal(name))?;
            // SAFETY: "mylocx/y/z" are `int comm->myloc[3]`.
            at[k] = unsafe { *(p as *const c_int) }.max(0) as usize;
        }
        Ok(at)
    }

    /// The DEM time step, s.
    pub fn dt(&self) -> Result<f64, LammpsError> {
        let p = self.global("dt").ok_or(LammpsError::NoGlobal("dt"))?;
        // SAFETY: "dt" is `double update->dt`.
        Ok(unsafe { *(p as *const f64) })
    }

    pub fn ntimestep(&self) -> Result<i64, LammpsError> {
        let p = self.global("ntimestep").ok_or(LammpsError::NoGlobal("ntimestep"))?;
        // SAFETY: "ntimestep" is `bigint update->ntimestep` (int64_t in this build).
        Ok(unsafe { *(p as *const i64) })
    }

    /// Simulated time, s: `atime + (ntimestep - atimestep) * dt` when LIGGGHTS exports the
    /// accumulated time (correct across `timestep` changes), else `ntimestep * dt`.
    pub fn time(&self) -> Result<f64, LammpsError> {
        let dt = self.dt()?;
        let step = self.ntimestep()?;
        match (self.global("atime"), self.global("atimestep")) {
            (Some(at), Some(ats)) => {
                // SAFETY: "atime" is `double update->atime`, "atimestep" `bigint update->atimestep`.
                let (at, ats) = unsafe { (*(at as *const f64), *(ats as *const i64)) };
                Ok(at + (step - ats) as f64 * dt)
            }
            _ => Ok(step as f64 * dt),
        }
    }

    fn atom(&self, name: &str) -> Option<*mut c_void> {
        let c = CString::new(name).ok()?;
        // SAFETY: live instance, valid C string; NULL means absent (e.g. no molecule array).
        let p = unsafe { ffi::lammps_extract_atom(self.handle, c.as_ptr()) };
        (!p.is_null()).then_some(p)
    }

    /// A per-atom `int*` array ("id", "type", "molecule"), `nlocal` long.
    pub fn atom_i32(&self, name: &str) -> Result<Option<&[i32]>, LammpsError> {
        let n = self.nlocal()?;
        Ok(self.atom(name).map(|p| {
            // SAFETY: per-atom int arrays hold at least nmax >= nlocal entries; valid while self
            // is borrowed (no command can run).
            unsafe { std::slice::from_raw_parts(p as *const i32, n) }
        }))
    }

    /// A per-atom `double*` array ("radius", "rmass"), `nlocal` long.
    pub fn atom_f64(&self, name: &str) -> Result<Option<&[f64]>, LammpsError> {
        let n = self.nlocal()?;
        Ok(self.atom(name).map(|p| {
            // SAFETY: as in `atom_i32`, for double arrays.
            unsafe { std::slice::from_raw_parts(p as *const f64, n) }
        }))
    }

    /// A per-atom `double**` array with 3 columns ("x", "v", "omega", "f", "torque").
    pub fn atom_vec3(&self, name: &str) -> Result<Option<Rows<'_>>, LammpsError> {
        let n = self.nlocal()?;
        Ok(self.atom(name).map(|p| {
            // SAFETY: a double** with at least nlocal row pointers, valid while self is borrowed.
            Rows { rows: unsafe { std::slice::from_raw_parts(p as *const *mut f64, n) } }
        }))
    }

    /// Like [`Lammps::atom_vec3`], writable (used for "f" and "torque").
    pub fn atom_vec3_mut(&mut self, name: &str) -> Result<Option<RowsMut<'_>>, LammpsError> {
        let n = self.nlocal()?;
        Ok(self.atom(name).map(|p| {
            // SAFETY: as in `atom_vec3`; &mut self makes the access exclusive.
            RowsMut { rows: unsafe { std::slice::from_raw_parts(p as *const *mut f64, n) } }
        }))
    }

    /// The per-atom array (style 1, type 2) of fix `id`, e.g. "dragforce" or "hdtorque" created by
    /// `fix couple/cfd/force`; `None` when there is no such fix. Rows are assumed to have 3 columns.
    pub fn fix_vec3_mut(&mut self, id: &str) -> Result<Option<RowsMut<'_>>, LammpsError> {
        let n = self.nlocal()?;
        let c = cstr(id)?;
        // SAFETY: live instance, valid C string; LIGGGHTS returns fix->array_atom (not a copy, not
        // to be freed) or NULL when the fix does not exist or has no per-atom array.
        let p = unsafe { ffi::lammps_extract_fix(self.handle, c.as_ptr(), 1, 2, 0, 0) };
        if p.is_null() {
            return Ok(None);
        }
        // SAFETY: a double** with at least nlocal row pointers (per-atom arrays grow with nmax).
        Ok(Some(RowsMut { rows: unsafe { std::slice::from_raw_parts(p as *const *mut f64, n) } }))
    }

    /// The per-atom vector (style 1, type 1: `fix->vector_atom`) of fix `id`, e.g. "Ksl" created by
    /// `fix couple/cfd/force/implicit`; `None` when there is no such fix or it has no per-atom
    /// vector (a per-atom array, like "uf", answers only to type 2).
    pub fn fix_f64_mut(&mut self, id: &str) -> Result<Option<&mut [f64]>, LammpsError> {
        let n = self.nlocal()?;
        let c = cstr(id)?;
        // SAFETY: live instance, valid C string; LIGGGHTS returns fix->vector_atom (not a copy,
        // not to be freed) or NULL.
        let p = unsafe { ffi::lammps_extract_fix(self.handle, c.as_ptr(), 1, 1, 0, 0) };
        if p.is_null() {
            return Ok(None);
        }
        // SAFETY: a double* with at least nlocal entries (per-atom vectors grow with nmax); the
        // &mut self borrow makes the access exclusive until the next command.
        Ok(Some(unsafe { std::slice::from_raw_parts_mut(p as *mut f64, n) }))
    }

    /// The global scalar of compute `id` (invoked if not current at this time step); `None` when
    /// there is no such compute or it has no global scalar.
    pub fn compute_scalar(&mut self, id: &str) -> Result<Option<f64>, LammpsError> {
        let c = cstr(id)?;
        // SAFETY: live instance, valid C string; style 0 type 0 returns &compute->scalar or NULL.
        let p = unsafe { ffi::lammps_extract_compute(self.handle, c.as_ptr(), 0, 0) };
        // SAFETY: a non-null result points at the compute's double scalar.
        Ok((!p.is_null()).then(|| unsafe { *(p as *const f64) }))
    }

    /// The first `n` rows of the local data of compute `id` (invoked if not current at this
    /// time step): its local vector when `ncomp` is 1, else its local array of `ncomp` columns.
    /// `None` when there is no such compute or it has no local data of that kind.
    ///
    /// # Safety
    /// `n` must not exceed the compute's current local rows (`size_local_rows`, which the C
    /// interface does not report) and `ncomp` must not exceed its columns: the rows are read
    /// as they are, without bounds.
    pub unsafe fn compute_local(&mut self, id: &str, n: usize, ncomp: usize) -> Result<Option<LocalRows<'_>>, LammpsError> {
        let c = cstr(id)?;
        let kind = if ncomp == 1 { 1 } else { 2 };
        // SAFETY: live instance, valid C string; style 2 returns compute->vector_local (type 1)
        // or compute->array_local (type 2) after invoking the compute, or NULL.
        let p = unsafe { ffi::lammps_extract_compute(self.handle, c.as_ptr(), 2, kind) };
        if p.is_null() {
            return Ok(None);
        }
        // SAFETY: the caller guarantees n rows of ncomp values; valid while self is borrowed.
        Ok(Some(if ncomp == 1 {
            LocalRows::Vector(unsafe { std::slice::from_raw_parts(p as *const f64, n) })
        } else {
            LocalRows::Array { rows: unsafe { std::slice::from_raw_parts(p as *const *const f64, n) }, ncomp }
        }))
    }

    /// The highest clump tag `fix multisphere` has given (the same on every rank); 0 without
    /// the fix.
    pub fn body_tag_max(&self) -> usize {
        // SAFETY: live instance; the function looks the fix up and returns 0 without one.
        unsafe { ffi::liggghts_get_maxtag_ms(self.handle) }.max(0) as usize
    }

    /// A per-body property of `fix multisphere` (a Multisphere container: "xcm", "masstotal",
    /// ...) for every clump, indexed by tag - 1 (`ncomp` values per clump; zeros for tags no
    /// rank holds), gathered from all ranks through the coupling fix's MPI data coupling
    /// (`data_liggghts_to_of`, as CFDEM reads LIGGGHTS). Collective: every rank calls it with
    /// the same arguments in the same order. Needs `fix couple/cfd ... mpi` (LIGGGHTS ends the
    /// process without one) and [`Lammps::prime_body_gather`] once before the first call.
    ///
    /// Only names that are not also per-atom names work: LIGGGHTS looks a name up among the atom
    /// arrays first and ends the process when a body property matches one ("omega", "density";
    /// its atom "angmom" is misspelt, so "angmom" reaches the bodies). Vectors must have 3
    /// components ("quat" cannot be gathered).
    pub fn gather_bodies_f64(&mut self, property: &str, ncomp: usize, out: &mut Vec<f64>) -> Result<(), LammpsError> {
        let kind = if ncomp == 1 { "scalar-multisphere" } else { "vector-multisphere" };
        let n = self.body_tag_max();
        out.clear();
        out.resize(n * ncomp, 0.0);
        if n == 0 {
            return Ok(());
        }
        // SAFETY: LIGGGHTS writes len1 * len2 values, len1 = the body map's size = body_tag_max()
        // read just now (nothing ran in between), len2 = ncomp, which it checks against the
        // container (1 or 3); `out` holds that many.
        unsafe { self.data_to_of(property, kind, out.as_mut_ptr() as *mut c_void, "double") }
    }

    /// [`Lammps::gather_bodies_f64`] for an integer scalar property ("clumptype").
    pub fn gather_bodies_i32(&mut self, property: &str, out: &mut Vec<i32>) -> Result<(), LammpsError> {
        let n = self.body_tag_max();
        out.clear();
        out.resize(n, 0);
        if n == 0 {
            return Ok(());
        }
        // SAFETY: as in gather_bodies_f64, one int per body.
        unsafe { self.data_to_of(property, "scalar-multisphere", out.as_mut_ptr() as *mut c_void, "int") }
    }

    /// LIGGGHTS' data coupling reads the multisphere data pointer before looking the property up
    /// and sets it only while looking up a name that is no atom array, so the first body gather
    /// of a process would end it ("requires a fix multisphere"). Gathering the per-atom
    /// `dragforce` of `fix couple/cfd/force` once (a name found past the multisphere lookup)
    /// sets it. Collective.
    pub fn prime_body_gather(&mut self) -> Result<(), LammpsError> {
        // SAFETY: live instance.
        let n = unsafe { ffi::liggghts_get_maxtag(self.handle) }.max(0) as usize;
        let mut buf = vec![0.0f64; 3 * n.max(1)];
        // SAFETY: a per-atom vector has len1 = the highest atom tag (read just now) and len2 = 3.
        unsafe { self.data_to_of("dragforce", "vector-atom", buf.as_mut_ptr() as *mut c_void, "double") }
    }

    /// # Safety
    /// `buf` must hold the `len1 * len2` values of the `datatype` LIGGGHTS writes for `name`.
    unsafe fn data_to_of(&mut self, name: &str, kind: &str, buf: *mut c_void, datatype: &str) -> Result<(), LammpsError> {
        let (n, k, d) = (cstr(name)?, cstr(kind)?, cstr(datatype)?);
        // The function takes a `T**` by reference and writes through its first row.
        let mut row: *mut c_void = buf;
        let mut data: *mut c_void = &mut row as *mut *mut c_void as *mut c_void;
        // SAFETY: live instance, valid C strings; `data` -> `row` -> the caller's buffer.
        unsafe { ffi::data_liggghts_to_of(n.as_ptr(), k.as_ptr(), self.handle, &mut data, d.as_ptr()) };
        Ok(())
    }

    /// Deletes the instance and finalises MPI (mpirun complains otherwise).
    pub fn close(mut self) {
        self.shutdown();
    }

    fn shutdown(&mut self) {
        if !self.handle.is_null() {
            // SAFETY: live instance, closed exactly once (handle nulled below).
            unsafe { ffi::lammps_close(self.handle) };
            self.handle = std::ptr::null_mut();
            finalize_mpi();
        }
    }
}

impl Drop for Lammps {
    fn drop(&mut self) {
        self.shutdown();
    }
}

/// `MPI_Finalize` if MPI is up and not yet finalised.
pub fn finalize_mpi() {
    let (mut init, mut fin): (c_int, c_int) = (0, 0);
    // SAFETY: the MPI query functions may be called at any time, also before MPI_Init.
    unsafe {
        ffi::MPI_Initialized(&mut init);
        ffi::MPI_Finalized(&mut fin);
        if init != 0 && fin == 0 {
            ffi::MPI_Finalize();
        }
    }
}
