#include "adcs_sim/env/data_path.hpp"

#include <cstdlib>

#ifndef ADCS_SOURCE_DIR
#error "ADCS_SOURCE_DIR must name the repository root (the Makefile defines it)"
#endif

namespace adcs::sim
{

std::string data_file(const std::string &relative)
{
    const char *env = std::getenv("ADCS_DATA_DIR");
    std::string base = (env != nullptr && env[0] != '\0') ? std::string(env)
                                                          : std::string(ADCS_SOURCE_DIR) + "/data";
    return base + "/" + relative;
}

} // namespace adcs::sim
