// "udp": adcs-fw-posix listening on UDP loopback (--link udp:HOST:PORT),
// one frame per datagram both ways. With port 0 the firmware binds a free
// port and reports it on its stdout ("udp-port N"), which we read through a
// pipe before the first frame.
#include <arpa/inet.h>
#include <cerrno>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <cstring>
#include <fcntl.h>
#include <memory>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include "adcs/frame.h"
#include "child_process.hpp"
#include "transport_table.hpp"

namespace adcs::sim::sil
{
namespace
{

class UdpTransport : public Transport
{
  public:
    explicit UdpTransport(const TransportOptions &o)
    {
        struct sockaddr_in fw {
        };
        fw.sin_family = AF_INET;
        if (::inet_pton(AF_INET, o.host.c_str(), &fw.sin_addr) != 1) {
            throw std::invalid_argument("udp: host '" + o.host + "' is not an IPv4 address");
        }
        if (o.port < 0 || o.port > 65535) {
            throw std::invalid_argument("udp: port " + std::to_string(o.port) +
                                        " is outside 0..65535");
        }
        int pipe_fd = -1;
        child_ = start_piped_firmware(o, "udp:" + o.host + ":" + std::to_string(o.port), "udp",
                                      &pipe_fd);
        int port = o.port;
        if (port == 0) {
            port = read_port(pipe_fd, o.startup_timeout);
        }
        ::close(pipe_fd);
        fw.sin_port = htons(static_cast<std::uint16_t>(port));
        fd_ = ::socket(AF_INET, SOCK_DGRAM | SOCK_CLOEXEC, 0);
        if (fd_ < 0) {
            throw_errno("udp: socket");
        }
        // connect() fixes the peer: datagrams from anywhere else are dropped.
        if (::connect(fd_, reinterpret_cast<const struct sockaddr *>(&fw), sizeof fw) != 0) {
            throw_errno("udp: connect");
        }
    }
    ~UdpTransport() override
    {
        if (fd_ >= 0) {
            ::close(fd_);
        }
        if (child_) {
            ::kill(child_->pid(), SIGTERM);
        }
    }
    std::string name() const override { return "udp"; }

    void send_frame(const std::vector<std::uint8_t> &frame) override
    {
        ssize_t w;
        do {
            w = ::send(fd_, frame.data(), frame.size(), 0);
        } while (w < 0 && errno == EINTR);
        // ECONNREFUSED: the firmware's port is not (yet) open; the datagram is
        // lost as UDP loses datagrams, and the lockstep retry covers it.
        if (w < 0 && errno != ECONNREFUSED) {
            throw_errno("udp: send");
        }
    }

    std::optional<std::vector<std::uint8_t>>
    receive_frame(std::chrono::microseconds timeout) override
    {
        const auto deadline = std::chrono::steady_clock::now() + timeout;
        for (;;) {
            if (!wait_frame_readable(fd_, deadline, child_.get(), "udp")) {
                return std::nullopt;
            }
            std::vector<std::uint8_t> buf(ADCS_FRAME_MAX_ENCODED + 64u);
            const ssize_t n = ::recv(fd_, buf.data(), buf.size(), 0);
            if (n < 0) {
                if (errno == EINTR || errno == ECONNREFUSED) {
                    continue;
                }
                throw_errno("udp: recv");
            }
            if (n == 0) {
                continue;
            }
            buf.resize(static_cast<std::size_t>(n));
            return buf;
        }
    }

  private:
    int read_port(int fd, std::chrono::milliseconds timeout)
    {
        const std::string line =
            read_startup_line(*child_, fd, timeout,
                              "udp: the firmware did not report its port within the start-up "
                              "timeout",
                              "udp: the firmware ended before reporting its port");
        unsigned port = 0;
        if (std::sscanf(line.c_str(), "udp-port %u", &port) != 1 || port == 0 || port > 65535) {
            throw TransportError("udp: unexpected start-up line from the firmware: " + line);
        }
        return static_cast<int>(port);
    }

    int fd_ = -1;
    std::unique_ptr<ChildProcess> child_;
};

} // namespace

std::unique_ptr<Transport> make_udp_transport(const TransportOptions &options)
{
    return std::make_unique<UdpTransport>(options);
}

} // namespace adcs::sim::sil
