// Seeded random streams (random.hpp).
#include "adcs_sim/random.hpp"

#include <cmath>

namespace adcs::sim
{

std::uint64_t derive_seed(std::uint64_t seed, std::uint64_t stream)
{
    std::uint64_t z = seed + 0x9E3779B97F4A7C15ull * (stream + 1u);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    return z ^ (z >> 31);
}

double uniform01(std::mt19937_64 &g)
{
    return static_cast<double>(g() >> 11) * (1.0 / 9007199254740992.0);
}

double NormalStream::next()
{
    if (have_spare_) {
        have_spare_ = false;
        return spare_;
    }
    // Uniforms from the top 53 bits of the raw output: u1 in (0, 1] (the
    // logarithm needs it non-zero), u2 in [0, 1).
    constexpr double kScale = 1.0 / 9007199254740992.0; // 2^-53
    const double u1 = (static_cast<double>(rng_() >> 11) + 1.0) * kScale;
    const double u2 = static_cast<double>(rng_() >> 11) * kScale;
    const double rad = std::sqrt(-2.0 * std::log(u1));
    constexpr double kTwoPi = 6.283185307179586476925;
    spare_ = rad * std::sin(kTwoPi * u2);
    have_spare_ = true;
    return rad * std::cos(kTwoPi * u2);
}

} // namespace adcs::sim
