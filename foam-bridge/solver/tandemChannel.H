// SPDX-License-Identifier: GPL-3.0-or-later
//
// tandem channel, fluid peer side: attach to the coupler's shared-memory segment and take turns
// over the inherited socket, or (TANDEM_CHANNEL_TCP set) connect to the coupler over TCP and keep
// a private copy of the segment that every message brings up to date (channel/src/tcp.rs). Pure
// POSIX + tandem_channel.h, no OpenFOAM: it must be included before fvCFD.H (OpenFOAM's headers define names that clash with system headers otherwise), and
// keeping it free of physics means the solver's equations never depend on the transport.
//
// Protocol (see channel/src/layout.rs): HELLO(value = cells) once attached and the initial outputs
// are written; then STEP -> DONE(value = cells) per coupling step; STOP -> BYE. On failure the text
// goes to Header::message and ERROR is sent. EOF on the socket means the coupler is gone: exit at
// once, there is nobody to report to.
//
// Decomposed (tandemPisoFoam -parallel under mpirun, TANDEM_CHANNEL_SOCKET set): every rank has a
// channel of its own, found by its MPI rank from the launcher's environment (the rank is needed
// before MPI is initialised, so that even argument errors reach the coupler); its rows are the
// rank's local cells, and the coupler maps them to the global mesh (cellProcAddressing).

#ifndef tandemChannel_H
#define tandemChannel_H

#include <cerrno>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <ctime>

#include <fcntl.h>
#include <netdb.h>
#include <netinet/in.h>
#include <netinet/tcp.h>
#include <signal.h>
#include <sys/mman.h>
#include <sys/prctl.h>
#include <sys/socket.h>
#include <sys/stat.h>
#include <sys/un.h>
#include <unistd.h>

#include "tandem_channel.h"

namespace tandem
{

class FluidChannel
{
    int fd_ = -1;
    Header* h_ = nullptr;
    std::size_t bytes_ = 0;
    std::string name_;
    //- Over TCP: the segment is private and travels with every message.
    bool tcp_ = false;

    [[noreturn]] static void die(const std::string& what)
    {
        // Before attaching there is no segment to write into: stderr is all the coupler gets.
        std::fprintf(stderr, "tandemPisoFoam: channel: %s\n", what.c_str());
        std::exit(2);
    }

    void writeAll(const void* buf, std::size_t n)
    {
        const char* p = static_cast<const char*>(buf);
        while (n > 0)
        {
            // MSG_NOSIGNAL: a vanished coupler must give EPIPE here, not kill us with SIGPIPE
            // before we can say why.
            ssize_t w = ::send(fd_, p, n, MSG_NOSIGNAL);
            if (w < 0 && errno == ENOTSOCK) w = ::write(fd_, p, n);
            if (w < 0)
            {
                if (errno == EINTR) continue;
                std::fprintf(stderr, "tandemPisoFoam: channel: send failed: %s (coupler gone?)\n",
                             std::strerror(errno));
                std::_Exit(3);
            }
            p += w;
            n -= static_cast<std::size_t>(w);
        }
    }

    //- Fills buf; EOF or a read error ends the process (the coupler is gone).
    void readAll(void* buf, std::size_t n)
    {
        char* p = static_cast<char*>(buf);
        std::size_t got = 0;
        while (got < n)
        {
            ssize_t r = ::read(fd_, p + got, n - got);
            if (r == 0)
            {
                std::fprintf(stderr, "tandemPisoFoam: channel: coupler closed the socket, exiting\n");
                std::_Exit(3);
            }
            if (r < 0)
            {
                if (errno == EINTR) continue;
                std::fprintf(stderr, "tandemPisoFoam: channel: read failed: %s\n", std::strerror(errno));
                std::_Exit(3);
            }
            got += static_cast<std::size_t>(r);
        }
    }

    static std::uint64_t elemBytes(std::uint32_t elem) { return elem == ELEM_F64 ? 8 : 4; }

    //- Bytes of the rows in use of array d (count, or clump_count for per-clump arrays).
    std::uint64_t rowsBytes(const ArrayDesc& d) const
    {
        const bool perClump = d.id >= CLUMP_TAG && d.id <= CLUMP_INERTIA;
        std::uint64_t rows = perClump ? h_->clump_count : h_->count;
        if (rows > h_->capacity) rows = h_->capacity;
        return rows*d.ncomp*elemBytes(d.elem);
    }

    //- The rows in use of every array written in direction `writer`, in descriptor order.
    void writeRows(Direction writer)
    {
        for (std::uint32_t i = 0; i < h_->n_arrays; ++i)
        {
            const ArrayDesc& d = h_->arrays[i];
            if (d.direction == writer) writeAll(reinterpret_cast<char*>(h_) + d.offset, rowsBytes(d));
        }
    }

    void readRows(Direction writer)
    {
        for (std::uint32_t i = 0; i < h_->n_arrays; ++i)
        {
            const ArrayDesc& d = h_->arrays[i];
            if (d.direction == writer) readAll(reinterpret_cast<char*>(h_) + d.offset, rowsBytes(d));
        }
    }

    //- The coupler's frame after a message: its header (whose layout part must not change),
    //  then its arrays' rows in use.
    void readFrame()
    {
        static Header next;
        readAll(&next, sizeof next);
        const std::size_t fixed = offsetof(Header, count);
        const std::size_t table = offsetof(Header, arrays), tableEnd = offsetof(Header, message);
        if (std::memcmp(&next, h_, fixed) != 0
         || std::memcmp(reinterpret_cast<char*>(&next) + table, reinterpret_cast<char*>(h_) + table, tableEnd - table) != 0)
        {
            die("a frame from the coupler changed the segment's layout");
        }
        // Only the fields the coupler writes: ours may be newer than its copy of them.
        for (const FieldSpan& f : COUPLER_FIELDS)
        {
            std::memcpy(reinterpret_cast<char*>(h_) + f.offset, reinterpret_cast<char*>(&next) + f.offset, f.bytes);
        }
        readRows(TO_PEER);
    }

    //- Checks a mapped header and its descriptors against the mapping.
    void validate()
    {
        if (h_->magic != MAGIC) die("bad magic (not a tandem segment)");
        if (h_->version != VERSION)
            die("layout version " + std::to_string(h_->version) + ", this solver speaks " + std::to_string(VERSION));
        if (h_->peer != PEER_FLUID) die("segment is not for a fluid peer");
        if (h_->total_bytes > bytes_) die("header total_bytes exceeds the segment size");
        if (h_->n_arrays > MAX_ARRAYS) die("too many arrays in the descriptor table");
        for (std::uint32_t i = 0; i < h_->n_arrays; ++i)
        {
            const ArrayDesc& d = h_->arrays[i];
            if (d.offset < sizeof(Header) || d.offset + h_->capacity*d.ncomp*elemBytes(d.elem) > h_->total_bytes)
                die("array " + std::to_string(d.id) + " lies outside the segment");
        }
    }

    //- Connects to the coupler at host:port, names this rank and receives the segment.
    void attachTcp(const std::string& address)
    {
        const std::string where = std::string(ENV_CHANNEL_TCP) + "=" + address;
        const std::size_t colon = address.rfind(':');
        if (colon == std::string::npos || colon == 0) die(where + ": expected host:port");
        std::string host = address.substr(0, colon);
        const std::string port = address.substr(colon + 1);
        if (host.size() > 2 && host.front() == '[' && host.back() == ']') host = host.substr(1, host.size() - 2);
        addrinfo hints{};
        hints.ai_family = AF_UNSPEC;
        hints.ai_socktype = SOCK_STREAM;
        addrinfo* found = nullptr;
        const int rc = ::getaddrinfo(host.c_str(), port.c_str(), &hints, &found);
        if (rc != 0) die(where + ": cannot resolve: " + ::gai_strerror(rc));
        std::string why = "no address";
        for (addrinfo* a = found; a && fd_ < 0; a = a->ai_next)
        {
            int s = ::socket(a->ai_family, a->ai_socktype | SOCK_CLOEXEC, a->ai_protocol);
            if (s < 0) { why = std::strerror(errno); continue; }
            if (::connect(s, a->ai_addr, a->ai_addrlen) == 0) fd_ = s;
            else { why = std::strerror(errno); ::close(s); }
        }
        ::freeaddrinfo(found);
        if (fd_ < 0) die(where + ": cannot connect: " + why);
        // A 16-byte message must leave at once; keep-alive ends a wait on a vanished host.
        const int on = 1, idle = 15, intvl = 5, cnt = 3;
        ::setsockopt(fd_, IPPROTO_TCP, TCP_NODELAY, &on, sizeof on);
        ::setsockopt(fd_, SOL_SOCKET, SO_KEEPALIVE, &on, sizeof on);
        ::setsockopt(fd_, IPPROTO_TCP, TCP_KEEPIDLE, &idle, sizeof idle);
        ::setsockopt(fd_, IPPROTO_TCP, TCP_KEEPINTVL, &intvl, sizeof intvl);
        ::setsockopt(fd_, IPPROTO_TCP, TCP_KEEPCNT, &cnt, sizeof cnt);
        tcp_ = true;
        name_ = "tcp://" + address;

        // Under mpirun each rank names itself (as liggghts-bridge does); serially rank 0.
        std::uint32_t rank = 0;
        for (const char* var : {"OMPI_COMM_WORLD_RANK", "PMIX_RANK", "PMI_RANK"})
        {
            if (const char* v = std::getenv(var)) { rank = static_cast<std::uint32_t>(std::strtoul(v, nullptr, 10)); break; }
        }
        unsigned char attach[16];
        const std::uint64_t magic = MAGIC;
        const std::uint32_t version = VERSION;
        std::memcpy(attach, &magic, 8);
        std::memcpy(attach + 8, &version, 4);
        std::memcpy(attach + 12, &rank, 4);
        writeAll(attach, sizeof attach);

        static Header first;
        readAll(&first, sizeof first);
        if (first.magic != MAGIC || first.version != VERSION || first.total_bytes < sizeof(Header))
            die(where + ": the coupler's first frame is not a tandem header of layout version " + std::to_string(VERSION));
        bytes_ = static_cast<std::size_t>(first.total_bytes);
        void* p = ::mmap(nullptr, bytes_, PROT_READ | PROT_WRITE, MAP_PRIVATE | MAP_ANONYMOUS, -1, 0);
        if (p == MAP_FAILED) die(std::string("mmap: ") + std::strerror(errno));
        h_ = static_cast<Header*>(p);
        std::memcpy(h_, &first, sizeof first);
        validate();
        readRows(TO_PEER);
    }

public:
    FluidChannel() = default;
    FluidChannel(const FluidChannel&) = delete;
    FluidChannel& operator=(const FluidChannel&) = delete;

    ~FluidChannel()
    {
        if (h_) ::munmap(h_, bytes_);
        if (fd_ >= 0) ::close(fd_);
    }

    //- True when the environment asks for channel mode.
    static bool requested()
    {
        return std::getenv(ENV_SHM) != nullptr || std::getenv(ENV_CHANNEL_FD) != nullptr
            || std::getenv(ENV_CHANNEL_SOCKET) != nullptr
            || std::getenv(ENV_CHANNEL_TCP) != nullptr;
    }

    //- This process's MPI rank from the launcher's environment (Open MPI, PMIx, MPICH/Hydra), as
    //  liggghts-bridge finds it.
    static long launcherRank()
    {
        for (const char* var : {"OMPI_COMM_WORLD_RANK", "PMIX_RANK", "PMI_RANK"})
        {
            const char* v = std::getenv(var);
            if (!v) continue;
            char* end = nullptr;
            long r = std::strtol(v, &end, 10);
            if (end == v || *end != '\0' || r < 0) die(std::string(var) + "='" + v + "' is not a rank number");
            return r;
        }
        die(std::string(ENV_CHANNEL_SOCKET) + " is set but no MPI rank variable (OMPI_COMM_WORLD_RANK, PMIX_RANK, PMI_RANK): start the solver under mpirun");
    }

    //- Connects to the abstract Unix socket `name` (no file on disk, nothing left by a crash).
    static int connectAbstract(const std::string& name)
    {
        int fd = ::socket(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC, 0);
        if (fd < 0) die(std::string("socket: ") + std::strerror(errno));
        sockaddr_un addr;
        std::memset(&addr, 0, sizeof addr);
        addr.sun_family = AF_UNIX;
        if (name.size() + 1 > sizeof addr.sun_path) die("socket name too long: " + name);
        // Abstract namespace: a leading NUL, the name without a terminator.
        std::memcpy(addr.sun_path + 1, name.data(), name.size());
        const socklen_t len = static_cast<socklen_t>(offsetof(sockaddr_un, sun_path) + 1 + name.size());
        if (::connect(fd, reinterpret_cast<sockaddr*>(&addr), len) != 0)
            die("connect(@" + name + "): " + std::strerror(errno));
        return fd;
    }

    bool active() const { return h_ != nullptr; }
    Header& header() { return *h_; }
    const std::string& name() const { return name_; }

    //- Maps the segment and validates it. Any problem is fatal: a half-attached peer would only
    //  produce confusing failures later.
    void attach()
    {
        // The coupler owns our lifetime: if it dies without closing the socket (SIGKILL of the
        // whole session), we must not linger holding the segment open.
        ::prctl(PR_SET_PDEATHSIG, SIGKILL);
        if (::getppid() == 1) die("parent already exited");

        if (const char* tcp = std::getenv(ENV_CHANNEL_TCP))
        {
            attachTcp(tcp);
            return;
        }

        const char* shm = std::getenv(ENV_SHM);
        const char* sock = std::getenv(ENV_CHANNEL_SOCKET);
        const char* fds = std::getenv(ENV_CHANNEL_FD);
        if (shm && sock)
        {
            const std::string rank = ".r" + std::to_string(launcherRank());
            name_ = shm + rank;
            fd_ = connectAbstract(sock + rank);
        }
        else
        {
            if (!shm || !fds) die(std::string("both ") + ENV_SHM + " and " + ENV_CHANNEL_FD + " (or " + ENV_CHANNEL_SOCKET + " under mpirun) must be set");
            name_ = shm;

            char* end = nullptr;
            long fd = std::strtol(fds, &end, 10);
            if (end == fds || *end != '\0' || fd < 0) die(std::string(ENV_CHANNEL_FD) + "='" + fds + "' is not a file descriptor");
            if (::fcntl(static_cast<int>(fd), F_GETFD) < 0) die(std::string(ENV_CHANNEL_FD) + "=" + fds + " is not open");
            fd_ = static_cast<int>(fd);
            // Keep the socket out of anything we might exec (OpenFOAM can spawn helpers).
            ::fcntl(fd_, F_SETFD, FD_CLOEXEC);
        }

        int sfd = ::shm_open(name_.c_str(), O_RDWR, 0);
        if (sfd < 0) die("shm_open(" + name_ + "): " + std::strerror(errno));
        struct stat st;
        if (::fstat(sfd, &st) != 0) die(std::string("fstat: ") + std::strerror(errno));
        if (static_cast<std::size_t>(st.st_size) < sizeof(Header)) die("segment smaller than its header");
        bytes_ = static_cast<std::size_t>(st.st_size);
        void* p = ::mmap(nullptr, bytes_, PROT_READ | PROT_WRITE, MAP_SHARED, sfd, 0);
        ::close(sfd);
        if (p == MAP_FAILED) die(std::string("mmap: ") + std::strerror(errno));
        h_ = static_cast<Header*>(p);

        validate();
    }

    //- Blocks until the coupler sends something (over TCP: and its frame). EOF or a read error
    //  ends the process.
    Message receive()
    {
        Message m;
        readAll(&m, sizeof m);
        if (tcp_) readFrame();
        return m;
    }

    void send(Kind kind, std::uint64_t value, std::int32_t status = 0)
    {
        Message m{static_cast<std::uint32_t>(kind), status, value};
        writeAll(&m, sizeof m);
        if (tcp_)
        {
            writeAll(h_, sizeof(Header));
            writeRows(FROM_PEER);
        }
    }

    //- Records the failure text in the header and tells the coupler. Safe before/without attach.
    void fail(const std::string& text, std::int32_t status = 1)
    {
        if (!h_) return;
        std::size_t n = text.size() < MESSAGE_BYTES - 1 ? text.size() : MESSAGE_BYTES - 1;
        std::memcpy(h_->message, text.data(), n);
        h_->message[n] = '\0';
        send(ERROR, 0, status);
    }

    double* f64(ArrayId id, std::uint32_t ncomp) { return findF64(h_, id, ncomp); }
};

//- Wall-clock seconds, for Header::peer_copy_seconds.
inline double nowSeconds()
{
    timespec ts;
    ::clock_gettime(CLOCK_MONOTONIC, &ts);
    return static_cast<double>(ts.tv_sec) + 1e-9*static_cast<double>(ts.tv_nsec);
}

} // namespace tandem

#endif
