// `adcs-sim run --lcm URL [--lcm-log] [--lcm-realtime X]`: the run published on
// LCM (docs/lcm.md) through an LcmObserver, added by run's extension hook.
#include <filesystem>
#include <memory>
#include <string>

#include "adcs_sim/eval/lcm_observer.hpp"
#include "commands.hpp"
#include "run_extensions.hpp"

namespace adcs::sim::cli
{
namespace
{

struct LcmRunOptions {
    std::string url;
    bool log = false;
    double realtime = 0.0;
};

const RunExtensionRegistrar reg([](CLI::App &app) {
    auto o = std::make_shared<LcmRunOptions>();
    app.add_option("--lcm", o->url,
                   "publish every step on LCM at this URL, e.g. "
                   "'udpm://239.255.76.67:7667?ttl=0' (docs/lcm.md); with --out the log goes "
                   "to DIR/run.lcmlog as well");
    app.add_flag("--lcm-log", o->log, "write DIR/run.lcmlog (needs --out), with or without --lcm");
    app.add_option("--lcm-realtime", o->realtime,
                   "publish no faster than X times real time (0: as fast as the run)")
        ->check(CLI::NonNegativeNumber);
    return [o](sil::RunOptions &ro) {
        if (o->url.empty() && !o->log) {
            if (o->realtime > 0.0) {
                throw UsageError("--lcm-realtime needs --lcm URL");
            }
            return;
        }
        if (o->log && ro.out_dir.empty()) {
            throw UsageError("--lcm-log needs --out DIR");
        }
        std::string log;
        if (!ro.out_dir.empty()) {
            std::filesystem::create_directories(ro.out_dir);
            log = (std::filesystem::path(ro.out_dir) / "run.lcmlog").string();
        }
        try {
            ro.observers.push_back(std::make_shared<LcmObserver>(o->url, log, o->realtime));
        } catch (const std::invalid_argument &e) {
            throw UsageError(e.what());
        }
    };
});

} // namespace
} // namespace adcs::sim::cli
