// Seeded random streams of the simulator.
//
// Seed policy: every random stream is a std::mt19937_64 seeded with an
// explicit 64-bit seed that the scenario passes in (no time- or device-based
// seeding anywhere), one stream per consumer (each sensor, the gyro-bias
// walk), so a run repeats bit for bit from its seed and a change in how one
// consumer draws leaves the others' sequences unchanged.
#pragma once

#include <Eigen/Dense>
#include <cstdint>
#include <random>

namespace adcs::sim
{

// The seed of stream number `stream` of a run seeded with `seed`: the
// SplitMix64 finaliser (Steele, Lea & Flood 2014) of seed + (stream + 1) times
// the golden-ratio increment, so neighbouring streams are uncorrelated.
std::uint64_t derive_seed(std::uint64_t seed, std::uint64_t stream);

// A uniform deviate in [0, 1) from the top 53 bits of the generator's raw
// output (bit for bit across standard libraries, unlike
// std::uniform_real_distribution).
double uniform01(std::mt19937_64 &g);

// Standard normal deviates by the Box-Muller transform from the generator's
// raw 64-bit output. std::normal_distribution is not specified bit for bit
// across standard libraries; this is (mt19937_64's sequence is fixed by the
// C++ standard).
class NormalStream
{
  public:
    explicit NormalStream(std::uint64_t seed) : rng_(seed) {}
    double next();
    // Three independent deviates times sigma.
    Eigen::Vector3d vec3(double sigma)
    {
        const double a = next();
        const double b = next();
        const double c = next();
        return sigma * Eigen::Vector3d(a, b, c);
    }

  private:
    std::mt19937_64 rng_;
    bool have_spare_ = false;
    double spare_ = 0.0;
};

} // namespace adcs::sim
