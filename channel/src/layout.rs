// SPDX-License-Identifier: GPL-3.0-or-later
//! The fixed, versioned layout of a channel segment. Mirrored field by field in
//! `foam-bridge/include/tandem_channel.h`; the test `layout_matches_cpp` compiles that header and
//! compares sizes, offsets, magic and version.
//!
//! A segment is a [`Header`] (exactly [`HEADER_BYTES`]) followed by arrays. Each array has `capacity`
//! rows of `ncomp` elements, row-major, and is found through the header's descriptor table, so the
//! coupler puts in a segment only the arrays the scene needs; a peer treats an absent input as its
//! default and does not compute an absent output.

/// "TANDEM01" read as a little-endian u64.
pub const MAGIC: u64 = u64::from_le_bytes(*b"TANDEM01");
/// Bumped on any change of this file.
pub const VERSION: u32 = 2;
pub const MAX_ARRAYS: usize = 32;
pub const MESSAGE_BYTES: usize = 1024;
pub const HEADER_BYTES: usize = 4096;
/// Arrays start on this alignment (a cache line) so rows never straddle segments oddly.
pub const ARRAY_ALIGN: usize = 64;
/// Bytes of the scalar fields before the descriptor table.
const FIXED_FIELD_BYTES: usize = 104;

#[repr(u32)]
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum PeerKind {
    Fluid = 1,
    Dem = 2,
}

#[repr(u32)]
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ElemType {
    F64 = 1,
    I32 = 2,
}

#[repr(u32)]
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Direction {
    /// Written by the coupler, read by the peer.
    ToPeer = 1,
    /// Written by the peer, read by the coupler.
    FromPeer = 2,
}

/// Array identifiers. Values are part of the protocol: never renumber, only add.
#[repr(u32)]
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum ArrayId {
    // fluid peer, rows = cells
    /// Fluid volume fraction eps (to fluid).
    VoidFraction = 1,
    /// Cell-averaged particle velocity, m/s (to fluid).
    Us = 2,
    /// Implicit momentum exchange coefficient, kg/(m^3 s), SI (to fluid).
    Ksl = 3,
    /// Explicit force density on the fluid, N/m^3, SI (to fluid).
    FExplicit = 4,
    /// Fluid velocity, m/s (from fluid).
    U = 10,
    /// Kinematic pressure p/rho, m^2/s^2 (from fluid).
    PKinematic = 11,
    /// Kinematic pressure gradient, m/s^2 (from fluid).
    GradPKinematic = 12,
    /// Divergence of the kinematic viscous + turbulent stress, m/s^2 (from fluid).
    DivTauKinematic = 13,
    /// Laminar kinematic viscosity, m^2/s (from fluid).
    Nu = 14,
    // DEM peer, rows = spheres (the peer's local order, valid from one DONE to the next STEP)
    Id = 20,
    Type = 21,
    /// Clump (body) tag of each sphere, -1 when not in a clump.
    Molecule = 22,
    Radius = 23,
    X = 24,
    V = 25,
    Omega = 26,
    /// Per-sphere mass as LIGGGHTS stores it (for clumps: the whole clump's mass, see facts).
    Mass = 27,
    /// Force on each sphere from the fluid, N (to DEM).
    Force = 30,
    /// Torque on each sphere from the fluid, N m (to DEM).
    Torque = 31,
    /// Drag coefficient K of each sphere, N s/m: the DEM integrates F = K (uf - v) every DEM step
    /// (LIGGGHTS per-atom 'Ksl' of `fix couple/cfd/force/implicit`) (to DEM).
    DragCoefficient = 32,
    /// Fluid velocity at each sphere for that drag, m/s (LIGGGHTS per-atom 'uf') (to DEM).
    FluidVelocity = 33,
    // DEM peer, rows = the rank's local clumps (header.clump_count; LIGGGHTS' local body order,
    // valid from one DONE to the next STEP), all from DEM. Present only when the case has clumps.
    /// Clump (body) tag: the value the Molecule of its spheres holds (LIGGGHTS id_multisphere).
    ClumpTag = 40,
    /// Template type: the `type` keyword of the clump's `fix particletemplate/multisphere`,
    /// 1-based (LIGGGHTS clumptype).
    ClumpType = 41,
    /// Centre of mass, m (xcm).
    ClumpX = 42,
    /// Centre-of-mass velocity, m/s (vcm).
    ClumpV = 43,
    /// Angular velocity in the space frame, rad/s (omega).
    ClumpOmega = 44,
    /// Orientation (quat): unit quaternion (w, x, y, z) rotating body-frame vectors into the
    /// space frame, sphere centre = ClumpX + R(q) d. The body frame is the one LIGGGHTS chose:
    /// principal axes of the template's inertia (right-handed), origin at its centre of mass;
    /// not the frame of the template file.
    ClumpOrientation = 45,
    /// Mass of the whole clump, kg (masstotal).
    ClumpMass = 46,
    /// Principal moments of inertia about the body-frame axes, kg m^2 (inertia).
    ClumpInertia = 47,
}

impl ArrayId {
    pub const ALL: [ArrayId; 29] = [
        ArrayId::VoidFraction,
        ArrayId::Us,
        ArrayId::Ksl,
        ArrayId::FExplicit,
        ArrayId::U,
        ArrayId::PKinematic,
        ArrayId::GradPKinematic,
        ArrayId::DivTauKinematic,
        ArrayId::Nu,
        ArrayId::Id,
        ArrayId::Type,
        ArrayId::Molecule,
        ArrayId::Radius,
        ArrayId::X,
        ArrayId::V,
        ArrayId::Omega,
        ArrayId::Mass,
        ArrayId::Force,
        ArrayId::Torque,
        ArrayId::DragCoefficient,
        ArrayId::FluidVelocity,
        ArrayId::ClumpTag,
        ArrayId::ClumpType,
        ArrayId::ClumpX,
        ArrayId::ClumpV,
        ArrayId::ClumpOmega,
        ArrayId::ClumpOrientation,
        ArrayId::ClumpMass,
        ArrayId::ClumpInertia,
    ];

    /// The per-clump arrays (rows = header.clump_count), for a case with clumps.
    pub const CLUMP: [ArrayId; 8] = [
        ArrayId::ClumpTag,
        ArrayId::ClumpType,
        ArrayId::ClumpX,
        ArrayId::ClumpV,
        ArrayId::ClumpOmega,
        ArrayId::ClumpOrientation,
        ArrayId::ClumpMass,
        ArrayId::ClumpInertia,
    ];

    /// Whether the rows of this array are clumps (header.clump_count) rather than cells or
    /// spheres (header.count).
    pub fn per_clump(self) -> bool {
        ArrayId::CLUMP.contains(&self)
    }

    /// Components per row, element type and direction: fixed by the protocol.
    pub fn shape(self) -> (u32, ElemType, Direction) {
        use ArrayId::*;
        use Direction::*;
        use ElemType::*;
        match self {
            VoidFraction | Ksl => (1, F64, ToPeer),
            Us | FExplicit => (3, F64, ToPeer),
            U | GradPKinematic | DivTauKinematic => (3, F64, FromPeer),
            PKinematic | Nu => (1, F64, FromPeer),
            Id | Type | Molecule => (1, I32, FromPeer),
            Radius | Mass => (1, F64, FromPeer),
            X | V | Omega => (3, F64, FromPeer),
            Force | Torque | FluidVelocity => (3, F64, ToPeer),
            DragCoefficient => (1, F64, ToPeer),
            ClumpTag | ClumpType => (1, I32, FromPeer),
            ClumpMass => (1, F64, FromPeer),
            ClumpX | ClumpV | ClumpOmega | ClumpInertia => (3, F64, FromPeer),
            ClumpOrientation => (4, F64, FromPeer),
        }
    }

    pub fn from_u32(v: u32) -> Option<ArrayId> {
        ArrayId::ALL.into_iter().find(|a| *a as u32 == v)
    }
}

#[repr(C)]
#[derive(Debug, Clone, Copy, Default)]
pub struct ArrayDesc {
    pub id: u32,
    pub ncomp: u32,
    pub elem: u32,
    pub direction: u32,
    /// Byte offset from the start of the segment.
    pub offset: u64,
    pub reserved: u64,
}

/// Header flags (coupler-written).
pub mod flags {
    /// Fluid: pressure term -eps grad p (model A) instead of -grad p (model B).
    pub const MODEL_A: u32 = 1 << 0;
    /// Fluid: keep d(eps)/dt in the continuity equation, as the time derivative of eps
    /// (CFDEM `useDDTvoidfraction b`).
    pub const DDT_VOIDFRACTION: u32 = 1 << 1;
    /// Fluid: advance time and write fields, but do not solve the flow (CFDEM `solveFlow off`).
    pub const NO_FLOW_SOLVE: u32 = 1 << 2;
    /// Fluid: the start time is a resumed run's state: the eps read from it is the old-time eps
    /// of the first step (no fresh-start reset of d(eps)/dt).
    pub const RESUMED: u32 = 1 << 3;
    /// Fluid: d(eps)/dt in continuity taken as div(Us (1 - eps)), the particle-phase flux
    /// (CFDEM `useDDTvoidfraction a`); needs the Us array.
    pub const DDT_VOIDFRACTION_PARTICLE_FLUX: u32 = 1 << 4;
}

/// `status` of a fluid peer's DONE: bit set of what the step did besides stepping.
pub mod done_status {
    /// The peer wrote a time directory at the time it reached.
    pub const WROTE_TIME: i32 = 1 << 0;
}

#[repr(C)]
#[derive(Debug, Clone, Copy)]
pub struct Header {
    pub magic: u64,
    pub version: u32,
    /// A [`PeerKind`] value.
    pub peer: u32,
    pub total_bytes: u64,
    /// Rows reserved in every array (per-clump arrays too: a clump has at least one sphere).
    pub capacity: u64,
    /// Rows in use (cells, or the DEM peer's local spheres after its last step).
    pub count: u64,
    /// Rows in use of the per-clump arrays: the DEM peer's local clumps after its last step
    /// (peer-written; 0 when the segment has no clump arrays).
    pub clump_count: u64,
    /// Coupling step index (coupler-written before STEP).
    pub step: u64,
    /// Simulated time after the last completed step (peer-written).
    pub time: f64,
    /// The peer's own time step: CFD deltaT or DEM timestep (peer-written at HELLO).
    pub dt: f64,
    /// DEM steps per coupling step (coupler-written; fluid peers ignore it).
    pub substeps: u64,
    /// Fluid density, kg/m^3 (coupler-written; the fluid peer divides SI inputs by it).
    pub rho: f64,
    /// Cumulative seconds the peer spent copying to and from this segment (peer-written), so the
    /// coupler can book it as exchange rather than solver time. Computing what it copies (the
    /// fluid's grad p and div tau) is the solver's work and not included.
    pub peer_copy_seconds: f64,
    /// Bit set of [`flags`] (coupler-written).
    pub flags: u32,
    pub n_arrays: u32,
    pub arrays: [ArrayDesc; MAX_ARRAYS],
    /// NUL-terminated UTF-8 text from the peer (error details).
    pub message: [u8; MESSAGE_BYTES],
    pub reserved: [u8; HEADER_BYTES - FIXED_FIELD_BYTES - MAX_ARRAYS * 32 - MESSAGE_BYTES],
}

const _: () = assert!(std::mem::size_of::<Header>() == HEADER_BYTES);
const _: () = assert!(std::mem::size_of::<ArrayDesc>() == 32);
const _: () = assert!(std::mem::size_of::<Message>() == 16);

/// Message kinds on the turn-taking socket.
#[repr(u32)]
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Kind {
    /// Peer -> coupler, once attached; value = rows (cells or spheres); initial outputs written.
    Hello = 1,
    /// Coupler -> peer: read inputs, advance one coupling step, write outputs; value = step index.
    Step = 2,
    /// Peer -> coupler: step finished; value = rows now in use.
    Done = 3,
    /// Coupler -> peer: write final output and exit.
    Stop = 4,
    /// Peer -> coupler: stopped cleanly.
    Bye = 5,
    /// Peer -> coupler: failed; details in header.message; status = the peer's error code.
    Error = 6,
    /// Coupler -> DEM peer: execute the command in header.message (e.g. write_restart), reply
    /// DONE; CFDEM's liggghtsCommands.
    Execute = 7,
}

impl Kind {
    pub fn from_u32(v: u32) -> Option<Kind> {
        use Kind::*;
        [Hello, Step, Done, Stop, Bye, Error, Execute].into_iter().find(|k| *k as u32 == v)
    }
}

/// One turn-taking message: 16 bytes, native endianness (both ends share a machine).
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Message {
    pub kind: u32,
    pub status: i32,
    pub value: u64,
}

impl Message {
    pub fn new(kind: Kind, value: u64) -> Message {
        Message { kind: kind as u32, status: 0, value }
    }

    pub fn kind(&self) -> Option<Kind> {
        Kind::from_u32(self.kind)
    }

    pub fn to_bytes(self) -> [u8; 16] {
        let mut b = [0u8; 16];
        b[0..4].copy_from_slice(&self.kind.to_ne_bytes());
        b[4..8].copy_from_slice(&self.status.to_ne_bytes());
        b[8..16].copy_from_slice(&self.value.to_ne_bytes());
        b
    }

    pub fn from_bytes(b: &[u8; 16]) -> Message {
        let word = |r: std::ops::Range<usize>| {
            let mut w = [0u8; 4];
            w.copy_from_slice(&b[r]);
            w
        };
        let mut v = [0u8; 8];
        v.copy_from_slice(&b[8..16]);
        Message {
            kind: u32::from_ne_bytes(word(0..4)),
            status: i32::from_ne_bytes(word(4..8)),
            value: u64::from_ne_bytes(v),
        }
    }
}

/// The header fields (byte offset, length) each side writes while the channel runs, by the
/// direction of the arrays it writes. Over TCP a frame carries the whole header, but the receiver
/// takes only the sender's fields: its own may be newer than the sender's copy of them (e.g.
/// `substeps`, set after the rank attached). `message` is either side's (the coupler's command
/// with EXECUTE, the peer's error with ERROR).
pub fn header_fields_written(writer: Direction) -> &'static [(usize, usize)] {
    use std::mem::offset_of;
    const COUPLER: [(usize, usize); 5] = [
        (offset_of!(Header, step), 8),
        (offset_of!(Header, substeps), 8),
        (offset_of!(Header, rho), 8),
        (offset_of!(Header, flags), 4),
        (offset_of!(Header, message), MESSAGE_BYTES),
    ];
    const PEER: [(usize, usize); 6] = [
        (offset_of!(Header, count), 8),
        (offset_of!(Header, clump_count), 8),
        (offset_of!(Header, time), 8),
        (offset_of!(Header, dt), 8),
        (offset_of!(Header, peer_copy_seconds), 8),
        (offset_of!(Header, message), MESSAGE_BYTES),
    ];
    match writer {
        Direction::ToPeer => &COUPLER,
        Direction::FromPeer => &PEER,
    }
}

/// Byte offsets of every header field, for the layout agreement test and the C++ mirror.
pub fn header_offsets() -> Vec<(&'static str, usize)> {
    use std::mem::offset_of;
    vec![
        ("magic", offset_of!(Header, magic)),
        ("version", offset_of!(Header, version)),
        ("peer", offset_of!(Header, peer)),
        ("total_bytes", offset_of!(Header, total_bytes)),
        ("capacity", offset_of!(Header, capacity)),
        ("count", offset_of!(Header, count)),
        ("clump_count", offset_of!(Header, clump_count)),
        ("step", offset_of!(Header, step)),
        ("time", offset_of!(Header, time)),
        ("dt", offset_of!(Header, dt)),
        ("substeps", offset_of!(Header, substeps)),
        ("rho", offset_of!(Header, rho)),
        ("peer_copy_seconds", offset_of!(Header, peer_copy_seconds)),
        ("flags", offset_of!(Header, flags)),
        ("n_arrays", offset_of!(Header, n_arrays)),
        ("arrays", offset_of!(Header, arrays)),
        ("message", offset_of!(Header, message)),
        ("reserved", offset_of!(Header, reserved)),
    ]
}

pub fn array_desc_offsets() -> Vec<(&'static str, usize)> {
    use std::mem::offset_of;
    vec![
        ("id", offset_of!(ArrayDesc, id)),
        ("ncomp", offset_of!(ArrayDesc, ncomp)),
        ("elem", offset_of!(ArrayDesc, elem)),
        ("direction", offset_of!(ArrayDesc, direction)),
        ("offset", offset_of!(ArrayDesc, offset)),
        ("reserved", offset_of!(ArrayDesc, reserved)),
    ]
}

pub fn message_offsets() -> Vec<(&'static str, usize)> {
    use std::mem::offset_of;
    vec![
        ("kind", offset_of!(Message, kind)),
        ("status", offset_of!(Message, status)),
        ("value", offset_of!(Message, value)),
    ]
}
