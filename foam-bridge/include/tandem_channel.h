// SPDX-License-Identifier: GPL-3.0-or-later
// C++ mirror of channel/src/layout.rs (the single definition). Keep field order, types and
// numbers identical; channel/tests/layout_matches_cpp.rs compiles this header and checks sizes,
// offsets, magic and version against the Rust side.
#ifndef TANDEM_CHANNEL_H
#define TANDEM_CHANNEL_H

#include <cstddef>
#include <cstdint>

namespace tandem
{

constexpr std::uint64_t MAGIC = 0x31304d45444e4154ULL;  // "TANDEM01" little-endian
constexpr std::uint32_t VERSION = 2;
constexpr std::size_t MAX_ARRAYS = 32;
constexpr std::size_t MESSAGE_BYTES = 1024;
constexpr std::size_t HEADER_BYTES = 4096;
constexpr std::size_t FIXED_FIELD_BYTES = 104;

constexpr const char* ENV_SHM = "TANDEM_SHM";
constexpr const char* ENV_CHANNEL_FD = "TANDEM_CHANNEL_FD";
// Under mpirun (link.rs ENV_CHANNEL_SOCKET): rank r attaches to the segment "<TANDEM_SHM>.r<r>"
// and connects to the abstract socket "<TANDEM_CHANNEL_SOCKET>.r<r>" (link.rs rank_name).
constexpr const char* ENV_CHANNEL_SOCKET = "TANDEM_CHANNEL_SOCKET";
// host:port of the coupler for a peer reaching it over TCP (channel/src/tcp.rs): the peer sends
// an attach record (MAGIC, VERSION, rank: u64, u32, u32), receives a frame of its segment (the
// header, then the rows in use of every TO_PEER array) into private memory, and from then on
// every message is followed by a frame of the sender's arrays.
constexpr const char* ENV_CHANNEL_TCP = "TANDEM_CHANNEL_TCP";

enum PeerKind : std::uint32_t { PEER_FLUID = 1, PEER_DEM = 2 };
enum ElemType : std::uint32_t { ELEM_F64 = 1, ELEM_I32 = 2 };
enum Direction : std::uint32_t { TO_PEER = 1, FROM_PEER = 2 };

// Array identifiers: values are protocol; shapes (components, type, direction) as in layout.rs.
enum ArrayId : std::uint32_t
{
    VOIDFRACTION = 1,       // 1 f64, to fluid
    US = 2,                 // 3 f64, to fluid, m/s
    KSL = 3,                // 1 f64, to fluid, kg/(m^3 s) SI
    F_EXPLICIT = 4,         // 3 f64, to fluid, N/m^3 SI
    U = 10,                 // 3 f64, from fluid, m/s
    P_KINEMATIC = 11,       // 1 f64, from fluid, m^2/s^2
    GRAD_P_KINEMATIC = 12,  // 3 f64, from fluid, m/s^2
    DIV_TAU_KINEMATIC = 13, // 3 f64, from fluid, m/s^2
    NU = 14,                // 1 f64, from fluid, m^2/s
    ID = 20,                // 1 i32, from DEM
    TYPE = 21,              // 1 i32, from DEM
    MOLECULE = 22,          // 1 i32, from DEM
    RADIUS = 23,            // 1 f64, from DEM
    X = 24,                 // 3 f64, from DEM
    V = 25,                 // 3 f64, from DEM
    OMEGA = 26,             // 3 f64, from DEM
    MASS = 27,              // 1 f64, from DEM
    FORCE = 30,             // 3 f64, to DEM, N
    TORQUE = 31,            // 3 f64, to DEM, N m
    DRAG_COEFFICIENT = 32,  // 1 f64, to DEM, N s/m (LIGGGHTS 'Ksl' of couple/cfd/force/implicit)
    FLUID_VELOCITY = 33,    // 3 f64, to DEM, m/s (LIGGGHTS 'uf')
    // rows = the DEM peer's local clumps (Header::clump_count)
    CLUMP_TAG = 40,         // 1 i32, from DEM: id_multisphere, the spheres' MOLECULE
    CLUMP_TYPE = 41,        // 1 i32, from DEM: template type (particletemplate/multisphere 'type')
    CLUMP_X = 42,           // 3 f64, from DEM, m: centre of mass
    CLUMP_V = 43,           // 3 f64, from DEM, m/s
    CLUMP_OMEGA = 44,       // 3 f64, from DEM, rad/s, space frame
    CLUMP_ORIENTATION = 45, // 4 f64, from DEM: unit quaternion (w,x,y,z), body -> space
    CLUMP_MASS = 46,        // 1 f64, from DEM, kg: whole clump
    CLUMP_INERTIA = 47      // 3 f64, from DEM, kg m^2: principal moments, body frame
};

// Components, element type and direction of every array (layout.rs ArrayId::shape).
struct ArrayShape
{
    ArrayId id;
    std::uint32_t ncomp;
    ElemType elem;
    Direction direction;
};

constexpr ArrayShape ARRAY_SHAPES[] =
{
    {VOIDFRACTION, 1, ELEM_F64, TO_PEER},
    {US, 3, ELEM_F64, TO_PEER},
    {KSL, 1, ELEM_F64, TO_PEER},
    {F_EXPLICIT, 3, ELEM_F64, TO_PEER},
    {U, 3, ELEM_F64, FROM_PEER},
    {P_KINEMATIC, 1, ELEM_F64, FROM_PEER},
    {GRAD_P_KINEMATIC, 3, ELEM_F64, FROM_PEER},
    {DIV_TAU_KINEMATIC, 3, ELEM_F64, FROM_PEER},
    {NU, 1, ELEM_F64, FROM_PEER},
    {ID, 1, ELEM_I32, FROM_PEER},
    {TYPE, 1, ELEM_I32, FROM_PEER},
    {MOLECULE, 1, ELEM_I32, FROM_PEER},
    {RADIUS, 1, ELEM_F64, FROM_PEER},
    {X, 3, ELEM_F64, FROM_PEER},
    {V, 3, ELEM_F64, FROM_PEER},
    {OMEGA, 3, ELEM_F64, FROM_PEER},
    {MASS, 1, ELEM_F64, FROM_PEER},
    {FORCE, 3, ELEM_F64, TO_PEER},
    {TORQUE, 3, ELEM_F64, TO_PEER},
    {DRAG_COEFFICIENT, 1, ELEM_F64, TO_PEER},
    {FLUID_VELOCITY, 3, ELEM_F64, TO_PEER},
    {CLUMP_TAG, 1, ELEM_I32, FROM_PEER},
    {CLUMP_TYPE, 1, ELEM_I32, FROM_PEER},
    {CLUMP_X, 3, ELEM_F64, FROM_PEER},
    {CLUMP_V, 3, ELEM_F64, FROM_PEER},
    {CLUMP_OMEGA, 3, ELEM_F64, FROM_PEER},
    {CLUMP_ORIENTATION, 4, ELEM_F64, FROM_PEER},
    {CLUMP_MASS, 1, ELEM_F64, FROM_PEER},
    {CLUMP_INERTIA, 3, ELEM_F64, FROM_PEER}
};

enum Flags : std::uint32_t
{
    FLAG_MODEL_A = 1u << 0,
    FLAG_DDT_VOIDFRACTION = 1u << 1,                // d(eps)/dt = fvc::ddt(eps) (CFDEM b)
    FLAG_NO_FLOW_SOLVE = 1u << 2,                   // CFDEM solveFlow off
    FLAG_RESUMED = 1u << 3,                         // start time is a resumed run's state
    FLAG_DDT_VOIDFRACTION_PARTICLE_FLUX = 1u << 4   // d(eps)/dt = div(Us (1 - eps)) (CFDEM a)
};

// DONE's status: bit set of what the step did besides stepping.
enum DoneStatus : std::int32_t
{
    DONE_WROTE_TIME = 1 << 0   // a time directory was written at the time reached
};

enum Kind : std::uint32_t
{
    HELLO = 1,  // peer -> coupler; value = rows; initial outputs written
    STEP = 2,   // coupler -> peer; value = step index
    DONE = 3,   // peer -> coupler; value = rows in use
    STOP = 4,   // coupler -> peer: write final output, exit
    BYE = 5,    // peer -> coupler
    ERROR = 6,  // peer -> coupler; details in Header::message
    EXECUTE = 7 // coupler -> DEM peer: run the command in Header::message, reply DONE
};

struct ArrayDesc
{
    std::uint32_t id;
    std::uint32_t ncomp;
    std::uint32_t elem;
    std::uint32_t direction;
    std::uint64_t offset;  // bytes from the start of the segment
    std::uint64_t reserved;
};

struct Header
{
    std::uint64_t magic;
    std::uint32_t version;
    std::uint32_t peer;
    std::uint64_t total_bytes;
    std::uint64_t capacity;
    std::uint64_t count;
    std::uint64_t clump_count;  // DEM: local clumps (rows of the CLUMP_* arrays)
    std::uint64_t step;
    double time;
    double dt;
    std::uint64_t substeps;
    double rho;
    double peer_copy_seconds;
    std::uint32_t flags;
    std::uint32_t n_arrays;
    ArrayDesc arrays[MAX_ARRAYS];
    char message[MESSAGE_BYTES];
    unsigned char reserved[HEADER_BYTES - FIXED_FIELD_BYTES - MAX_ARRAYS*sizeof(ArrayDesc) - MESSAGE_BYTES];
};

struct Message
{
    std::uint32_t kind;
    std::int32_t status;
    std::uint64_t value;
};

// Header fields each side writes while the channel runs (layout.rs header_fields_written):
// over TCP a frame carries the whole header, but the receiver takes only the sender's fields.
struct FieldSpan
{
    std::size_t offset;
    std::size_t bytes;
};

constexpr FieldSpan COUPLER_FIELDS[] =
{
    {offsetof(Header, step), 8}, {offsetof(Header, substeps), 8}, {offsetof(Header, rho), 8},
    {offsetof(Header, flags), 4}, {offsetof(Header, message), MESSAGE_BYTES}
};

constexpr FieldSpan PEER_FIELDS[] =
{
    {offsetof(Header, count), 8}, {offsetof(Header, clump_count), 8}, {offsetof(Header, time), 8},
    {offsetof(Header, dt), 8}, {offsetof(Header, peer_copy_seconds), 8},
    {offsetof(Header, message), MESSAGE_BYTES}
};

static_assert(sizeof(ArrayDesc) == 32, "ArrayDesc layout");
static_assert(sizeof(Header) == HEADER_BYTES, "Header layout");
static_assert(sizeof(Message) == 16, "Message layout");
static_assert(offsetof(Header, arrays) == FIXED_FIELD_BYTES, "Header fixed fields");

// Finds an array by id; returns nullptr when the coupler did not put it in the segment
// (an absent input means its default, an absent output is not computed).
inline void* findArray(Header* h, ArrayId id, std::uint32_t ncomp, ElemType elem)
{
    std::uint32_t n = h->n_arrays < MAX_ARRAYS ? h->n_arrays : MAX_ARRAYS;
    for (std::uint32_t i = 0; i < n; ++i)
    {
        const ArrayDesc& d = h->arrays[i];
        if (d.id == id)
        {
            if (d.ncomp != ncomp || d.elem != elem) return nullptr;
            return reinterpret_cast<unsigned char*>(h) + d.offset;
        }
    }
    return nullptr;
}

inline double* findF64(Header* h, ArrayId id, std::uint32_t ncomp)
{
    return static_cast<double*>(findArray(h, id, ncomp, ELEM_F64));
}

} // namespace tandem

#endif
