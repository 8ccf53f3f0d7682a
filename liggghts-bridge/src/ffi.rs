// SPDX-License-Identifier: GPL-3.0-or-later
//! Raw declarations of the LIGGGHTS C library interface (/usr/include/liggghts/library.h), two
//! functions of its CFD coupling interface (library_cfd_coupling.h, which has C++ linkage: bound
//! by their mangled names, checked with `nm -D libliggghts.so`) and the MPI calls the bridge
//! needs. Use [`crate::lammps::Lammps`] instead of these.

use std::os::raw::{c_char, c_int, c_void};

extern "C" {
    pub fn lammps_open_no_mpi(argc: c_int, argv: *mut *mut c_char, ptr: *mut *mut c_void);
    pub fn lammps_close(ptr: *mut c_void);
    pub fn lammps_file(ptr: *mut c_void, path: *const c_char);
    pub fn lammps_command(ptr: *mut c_void, cmd: *const c_char) -> *mut c_char;
    pub fn lammps_extract_global(ptr: *mut c_void, name: *const c_char) -> *mut c_void;
    pub fn lammps_extract_atom(ptr: *mut c_void, name: *const c_char) -> *mut c_void;
    pub fn lammps_extract_fix(
        ptr: *mut c_void,
        id: *const c_char,
        style: c_int,
        kind: c_int,
        i: c_int,
        j: c_int,
    ) -> *mut c_void;

    pub fn lammps_extract_compute(ptr: *mut c_void, id: *const c_char, style: c_int, kind: c_int) -> *mut c_void;

    pub fn MPI_Initialized(flag: *mut c_int) -> c_int;
    pub fn MPI_Finalized(flag: *mut c_int) -> c_int;
    pub fn MPI_Finalize() -> c_int;
}

extern "C" {
    /// `void data_liggghts_to_of(const char *name, const char *type, void *lmp, void *&data,
    /// const char *datatype)`: a tag-indexed global copy of a per-atom or per-body property on
    /// every rank (an MPI_Allreduce; collective). `data` is a `T**` whose first row holds
    /// `len1 * len2` values.
    #[link_name = "_Z19data_liggghts_to_ofPKcS0_PvRS1_S0_"]
    pub fn data_liggghts_to_of(name: *const c_char, kind: *const c_char, ptr: *mut c_void, data: *mut *mut c_void, datatype: *const c_char);
    /// `int liggghts_get_maxtag(void *lmp)`: the highest atom tag (global).
    #[link_name = "_Z19liggghts_get_maxtagPv"]
    pub fn liggghts_get_maxtag(ptr: *mut c_void) -> c_int;
    /// `int liggghts_get_maxtag_ms(void *lmp)`: the highest body tag of fix multisphere (global;
    /// 0 without the fix).
    #[link_name = "_Z22liggghts_get_maxtag_msPv"]
    pub fn liggghts_get_maxtag_ms(ptr: *mut c_void) -> c_int;
}
