// Where the simulator finds the model files it ships under data/.
#pragma once

#include <string>

namespace adcs::sim
{

// Resolve a path relative to the repository's data/ folder, for example
// data_file("igrf/igrf14coeffs.txt"). Looks in $ADCS_DATA_DIR first, then in
// the source tree the binary was built from. Returns the path whether or not
// the file exists; loaders report a missing file with its full path.
std::string data_file(const std::string &relative);

} // namespace adcs::sim
