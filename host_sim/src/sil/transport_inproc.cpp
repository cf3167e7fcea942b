// inproc: the firmware's link layer (firmware/link/adcs_link.h) in this
// process. The bytes go through adcs_link_rx and come back from
// adcs_link_take_tx exactly as a byte stream would carry them.
#include <memory>

#include "adcs/status.h"
#include "link/adcs_link.h"
#include "transport_table.hpp"

namespace adcs::sim::sil
{
namespace
{

class InprocTransport : public Transport
{
  public:
    InprocTransport() : link_(std::make_unique<adcs_link_t>())
    {
        adcs_config_t cfg;
        adcs_config_default(&cfg);
        if (adcs_link_init(link_.get(), &cfg) != ADCS_OK) {
            throw TransportError("inproc: adcs_link_init refused the default configuration");
        }
    }
    std::string name() const override { return "inproc"; }
    void send_frame(const std::vector<std::uint8_t> &frame) override
    {
        std::size_t off = 0;
        std::uint8_t tx[ADCS_LINK_TX_CAP];
        while (off < frame.size()) {
            const int used = adcs_link_rx(link_.get(), frame.data() + off, frame.size() - off);
            if (used < 0) {
                throw TransportError("inproc: adcs_link_rx failed");
            }
            off += static_cast<std::size_t>(used);
            const std::size_t n = adcs_link_take_tx(link_.get(), tx, sizeof tx);
            cutter_.push(tx, n);
        }
    }
    std::optional<std::vector<std::uint8_t>> receive_frame(std::chrono::microseconds) override
    {
        // Everything the firmware answers is produced inside send_frame.
        return cutter_.pop();
    }

  private:
    std::unique_ptr<adcs_link_t> link_;
    FrameCutter cutter_;
};

} // namespace

std::unique_ptr<Transport> make_inproc_transport(const TransportOptions &)
{
    return std::make_unique<InprocTransport>();
}

} // namespace adcs::sim::sil
