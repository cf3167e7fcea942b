// "can" and "canfd": the frames over Linux SocketCAN (docs/can.md). The
// transport starts adcs-fw-posix with --link can:IFACE (or canfd:IFACE),
// waits for its "can-ready IFACE" line, and talks to it on the same
// interface: frames from the host under CAN id HOST_SIM -> FIRMWARE, answers
// under FIRMWARE -> HOST_SIM, each frame cut into segments by common/'s
// adcs_can_tx_t and put back together by adcs_can_rx_t. Options: device =
// the interface (else $ADCS_CAN_DEVICE, else "vcan0"; canfd needs MTU 72); extra["can.firmware"] =
// "external" talks to a firmware someone else started on that interface. Only one SIL per interface
// at a time: the ids are fixed per node pair. Built where <linux/can.h> exists; elsewhere the
// transport table does not list them (transport_table.hpp).
#include "transport_table.hpp"

#ifdef ADCS_SIM_HAVE_SOCKETCAN

#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <chrono>
#include <csignal>
#include <cstring>
#include <fcntl.h>
#include <linux/can.h>
#include <linux/can/raw.h>
#include <memory>
#include <net/if.h>
#include <poll.h>
#include <sys/ioctl.h>
#include <sys/socket.h>
#include <unistd.h>

#include "adcs/can_seg.h"
#include "adcs/messages.h"
#include "adcs/status.h"
#include "child_process.hpp"

namespace adcs::sim::sil
{
namespace
{

class CanTransport : public Transport
{
  public:
    CanTransport(const TransportOptions &o, bool fd_mode) : fd_mode_(fd_mode)
    {
        const char *env = std::getenv("ADCS_CAN_DEVICE");
        iface_ = !o.device.empty() ? o.device : env != nullptr && env[0] != '\0' ? env : "vcan0";
        if (iface_.size() >= IFNAMSIZ) {
            throw std::invalid_argument(name() + ": interface name '" + iface_ + "' is too long");
        }
        const auto ext = o.extra.find("can.firmware");
        if (ext != o.extra.end() && ext->second != "child" && ext->second != "external") {
            throw std::invalid_argument(
                name() + ": can.firmware must be 'child' or 'external', not '" + ext->second + "'");
        }
        const bool external = ext != o.extra.end() && ext->second == "external";
        std::uint32_t tx_id = 0, rx_id = 0;
        (void)adcs_can_id(ADCS_NODE_HOST_SIM, ADCS_NODE_FIRMWARE, &tx_id);
        (void)adcs_can_id(ADCS_NODE_FIRMWARE, ADCS_NODE_HOST_SIM, &rx_id);
        tx_id_ = tx_id;
        (void)adcs_can_tx_init(&tx_, fd_mode_ ? ADCS_CAN_FD : ADCS_CAN_CLASSIC);
        adcs_can_rx_init(&rx_);
        try {
            open_socket(rx_id);
            if (!external) {
                start_firmware(o);
            }
        } catch (...) {
            // No destructor runs for a half-built object: release the socket here
            // (a started child is stopped by its own destructor).
            if (fd_ >= 0) {
                ::close(fd_);
                fd_ = -1;
            }
            throw;
        }
    }

    ~CanTransport() override
    {
        // The lockstep counts frames; what the CAN layer dropped below them
        // (lost, reordered, malformed segments) is said here, once.
        const std::uint32_t dropped = adcs_can_rx_total_rejected(&rx_.stats);
        if (dropped != 0u) {
            std::fprintf(stderr,
                         "%s: %s: reassembly dropped %u messages (lost %u, order %u, overflow %u, "
                         "format %u)\n",
                         name().c_str(), iface_.c_str(), static_cast<unsigned>(dropped),
                         static_cast<unsigned>(rx_.stats.rejected[ADCS_CAN_REJECT_LOST]),
                         static_cast<unsigned>(rx_.stats.rejected[ADCS_CAN_REJECT_ORDER]),
                         static_cast<unsigned>(rx_.stats.rejected[ADCS_CAN_REJECT_OVERFLOW]),
                         static_cast<unsigned>(rx_.stats.rejected[ADCS_CAN_REJECT_FORMAT]));
        }
        if (fd_ >= 0) {
            ::close(fd_);
        }
        if (child_) {
            ::kill(child_->pid(), SIGTERM);
        }
    }

    std::string name() const override { return fd_mode_ ? "canfd" : "can"; }

    // The bytes are cut at each 0x00 as a stream receiver would cut them, and
    // each piece goes out as one segmented CAN message: a frame as the
    // lockstep sends it is one piece; leading delimiters (which flush
    // byte-stream receivers; on CAN a new segment index 0 does that) send
    // nothing; bytes after the last delimiter get one so they still reach the
    // firmware's decoder, which rejects and counts them like a stream would.
    void send_frame(const std::vector<std::uint8_t> &frame) override
    {
        std::size_t start = 0;
        while (start < frame.size()) {
            std::size_t end = start;
            while (end < frame.size() && frame[end] != 0u) {
                ++end;
            }
            if (end == start) {
                ++start; // an empty piece: a delimiter alone
                continue;
            }
            if (end < frame.size()) {
                send_piece(frame.data() + start, end + 1u - start);
            } else {
                std::vector<std::uint8_t> piece(frame.begin() + static_cast<std::ptrdiff_t>(start),
                                                frame.end());
                piece.push_back(0u);
                send_piece(piece.data(), piece.size());
            }
            start = end + 1u;
        }
    }

    std::optional<std::vector<std::uint8_t>>
    receive_frame(std::chrono::microseconds timeout) override
    {
        const auto deadline = std::chrono::steady_clock::now() + timeout;
        for (;;) {
            if (!wait_frame_readable(fd_, deadline, child_.get(), name())) {
                return std::nullopt;
            }
            struct canfd_frame f;
            const ssize_t n = ::read(fd_, &f, sizeof f);
            if (n < 0) {
                if (errno == EINTR || errno == EAGAIN) {
                    continue;
                }
                throw_errno(name() + ": read on " + iface_);
            }
            const bool classic = n == static_cast<ssize_t>(CAN_MTU);
            if ((!classic && n != static_cast<ssize_t>(CANFD_MTU)) ||
                f.len > (classic ? CAN_MAX_DLEN : CANFD_MAX_DLEN)) {
                throw TransportError(name() + ": a CAN frame of unexpected size " +
                                     std::to_string(n) + " on " + iface_);
            }
            std::uint8_t *frame = nullptr;
            std::size_t frame_len = 0;
            if (adcs_can_rx_push(&rx_, f.data, f.len, &frame, &frame_len, nullptr) == 1) {
                return std::vector<std::uint8_t>(frame, frame + frame_len);
            }
        }
    }

  private:
    void start_firmware(const TransportOptions &o)
    {
        int pipe_fd = -1;
        child_ = start_piped_firmware(o, name() + ":" + iface_, name(), &pipe_fd);
        try {
            wait_ready(pipe_fd, o.startup_timeout);
        } catch (...) {
            ::close(pipe_fd);
            throw;
        }
        ::close(pipe_fd);
    }

    void send_piece(const std::uint8_t *piece, std::size_t len)
    {
        const int r = adcs_can_tx_begin(&tx_, piece, len);
        if (r != ADCS_OK) {
            throw std::invalid_argument(name() + ": cannot segment a " + std::to_string(len) +
                                        "-byte frame: " + adcs_status_name(r));
        }
        for (;;) {
            struct canfd_frame f;
            std::memset(&f, 0, sizeof f);
            std::size_t dlen = 0;
            if (adcs_can_tx_next(&tx_, f.data, sizeof f.data, &dlen) != 1) {
                return;
            }
            f.can_id = tx_id_;
            f.len = static_cast<std::uint8_t>(dlen);
            write_can(f);
        }
    }

    void open_socket(std::uint32_t rx_id)
    {
        const unsigned idx = ::if_nametoindex(iface_.c_str());
        if (idx == 0u) {
            throw TransportError(name() + ": no CAN interface '" + iface_ + "' (" +
                                 std::strerror(errno) +
                                 "); this needs a kernel with vcan, see docs/can.md");
        }
        fd_ = ::socket(PF_CAN, SOCK_RAW | SOCK_CLOEXEC, CAN_RAW);
        if (fd_ < 0) {
            throw_errno(name() + ": socket(PF_CAN, SOCK_RAW, CAN_RAW)");
        }
        // Only the firmware's standard-id data frames reach this socket.
        struct can_filter filter {
        };
        filter.can_id = rx_id;
        filter.can_mask = CAN_SFF_MASK | CAN_EFF_FLAG | CAN_RTR_FLAG;
        if (::setsockopt(fd_, SOL_CAN_RAW, CAN_RAW_FILTER, &filter, sizeof filter) != 0) {
            throw_errno(name() + ": CAN_RAW_FILTER");
        }
        if (fd_mode_) {
            struct ifreq ifr {
            };
            std::memcpy(ifr.ifr_name, iface_.c_str(), iface_.size() + 1u);
            if (::ioctl(fd_, SIOCGIFMTU, &ifr) != 0) {
                throw_errno(name() + ": SIOCGIFMTU on " + iface_);
            }
            if (ifr.ifr_mtu != static_cast<int>(CANFD_MTU)) {
                throw TransportError(name() + ": " + iface_ + " has MTU " +
                                     std::to_string(ifr.ifr_mtu) + ", CAN FD needs " +
                                     std::to_string(CANFD_MTU));
            }
            const int on = 1;
            if (::setsockopt(fd_, SOL_CAN_RAW, CAN_RAW_FD_FRAMES, &on, sizeof on) != 0) {
                throw_errno(name() + ": CAN_RAW_FD_FRAMES");
            }
        }
        struct sockaddr_can addr {
        };
        addr.can_family = AF_CAN;
        addr.can_ifindex = static_cast<int>(idx);
        if (::bind(fd_, reinterpret_cast<const struct sockaddr *>(&addr), sizeof addr) != 0) {
            throw_errno(name() + ": bind to " + iface_);
        }
    }

    // One CAN frame; a full transmit queue (ENOBUFS) is waited out.
    void write_can(const struct canfd_frame &f)
    {
        const std::size_t mtu = fd_mode_ ? CANFD_MTU : CAN_MTU;
        for (int tries = 0;; ++tries) {
            const ssize_t w = ::write(fd_, &f, mtu);
            if (w == static_cast<ssize_t>(mtu)) {
                return;
            }
            if (w >= 0) {
                throw TransportError(name() + ": short write on " + iface_);
            }
            if (errno == EINTR) {
                continue;
            }
            if ((errno == ENOBUFS || errno == EAGAIN) && tries < 1000) {
                struct pollfd p {
                };
                p.fd = fd_;
                p.events = POLLOUT;
                (void)::poll(&p, 1, 1);
                continue;
            }
            throw_errno(name() + ": write on " + iface_);
        }
    }

    void wait_ready(int fd, std::chrono::milliseconds timeout)
    {
        const std::string line = read_startup_line(
            *child_, fd, timeout,
            name() + ": the firmware did not report 'can-ready' within the start-up timeout",
            name() + ": the firmware ended before it was ready");
        if (line.compare(0, 10, "can-ready ") != 0) {
            throw TransportError(name() + ": unexpected start-up line from the firmware: " + line);
        }
    }

    bool fd_mode_;
    std::string iface_;
    std::uint32_t tx_id_ = 0;
    int fd_ = -1;
    adcs_can_tx_t tx_{};
    adcs_can_rx_t rx_{};
    std::unique_ptr<ChildProcess> child_;
};

} // namespace

std::unique_ptr<Transport> make_can_transport(const TransportOptions &options)
{
    return std::make_unique<CanTransport>(options, false);
}

std::unique_ptr<Transport> make_canfd_transport(const TransportOptions &options)
{
    return std::make_unique<CanTransport>(options, true);
}

} // namespace adcs::sim::sil

#endif
