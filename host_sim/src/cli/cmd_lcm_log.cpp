// adcs-sim lcm-log read: an lcm-logger log of a SIL run read back with LCM's
// log API; per-channel counts and the decoded last messages (docs/lcm.md).
#include <iomanip>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "adcs_sim/eval/lcm_telemetry.hpp"
#include "commands.hpp"

namespace adcs::sim::cli
{
namespace
{

struct LcmLogOptions {
    std::string path;
    std::vector<std::string> all;
    bool json = false;
};

const Registrar reg("lcm-log", [](CLI::App &app) -> std::function<int()> {
    app.description("Read LCM logs written by lcm-logger during 'adcs-sim run --lcm URL'.");
    app.require_subcommand(1);
    CLI::App *read = app.add_subcommand(
        "read", "Per-channel event counts, types and the last decoded message of each channel.");
    auto o = std::make_shared<LcmLogOptions>();
    read->add_option("LOGFILE", o->path, "log file of lcm-logger")->required();
    read->add_option("--all", o->all,
                     "also print every decoded message of this channel (repeatable; '*': all "
                     "channels)");
    read->add_flag("--json", o->json, "print JSON");
    return [o]() {
        LcmLog log;
        try {
            log = read_lcm_log(o->path, o->all);
        } catch (const std::runtime_error &e) {
            throw UsageError(e.what());
        }
        const nlohmann::json j = to_json(log);
        if (o->json) {
            std::cout << j.dump(2) << "\n";
            return 0;
        }
        std::cout << o->path << ": " << log.events << " events\n";
        std::cout << std::left << std::setw(18) << "channel" << std::setw(28) << "type"
                  << std::right << std::setw(9) << "count" << std::setw(11) << "undecoded"
                  << "\n";
        for (const auto &[name, ch] : log.channels) {
            std::cout << std::left << std::setw(18) << name << std::setw(28) << ch.type
                      << std::right << std::setw(9) << ch.count << std::setw(11) << ch.undecoded
                      << "\n";
        }
        for (const auto &[name, ch] : log.channels) {
            if (!ch.last.is_null()) {
                std::cout << "last " << name << ": " << ch.last.dump() << "\n";
            }
            for (const auto &m : ch.all) {
                std::cout << name << ": " << m.dump() << "\n";
            }
        }
        return 0;
    };
});

} // namespace
} // namespace adcs::sim::cli
