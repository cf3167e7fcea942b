// Micro-benchmark of the per-step environment calls: IGRF coefficient
// interpolation and synthesis (degree 13), Earth orientation (cached and
// full), Sun and Moon. Prints ns per call (best of 5). Not a test.
#include <cmath>
#include <cstdio>

#include "bench_timer.hpp"
#include "adcs_sim/env/eop.hpp"
#include "adcs_sim/env/ephemeris.hpp"
#include "adcs_sim/env/frames.hpp"
#include "adcs_sim/env/igrf.hpp"

namespace
{

} // namespace

int main()
{
    using namespace adcs::sim;
    const IgrfModel model = IgrfModel::load(IgrfGeneration::igrf14);
    const EopTable eop = EopTable::zero();
    EarthOrientationCache cache(eop);
    const Instant t0 = instant_from_iso_utc("2027-03-01T12:00:00Z");
    IgrfCoefficients c = model.coefficients(2027.2);
    double sink = 0.0;
    const double coeff = bench::ns_per_call(200000, [&](int i) {
        model.coefficients(2027.2 + i * 1e-9, false, c);
        sink += c.g[1];
    });
    const double itrf = bench::ns_per_call(200000, [&](int i) {
        const double a = i * 0.001;
        sink +=
            igrf_field_itrf_nT(c, Eigen::Vector3d(6.9e6 * std::cos(a), 6.9e6 * std::sin(a), 1.0e6))
                .x();
    });
    const double ned = bench::ns_per_call(
        100000, [&](int i) { sink += igrf_field_ned_nT(c, 0.7, i * 0.001, 500e3).north_nT; });
    const double cached = bench::ns_per_call(
        200000, [&](int i) { sink += cache.at(add_seconds(t0, i * 0.1)).dcm_EN(0, 1); });
    const double full = bench::ns_per_call(2000, [&](int i) {
        sink += earth_orientation(add_seconds(t0, i * 0.1), eop).dcm_EN(0, 1);
    });
    const double sun = bench::ns_per_call(
        20000, [&](int i) { sink += sun_position_gcrf_m(add_seconds(t0, i * 0.1)).x(); });
    const double moon = bench::ns_per_call(
        20000, [&](int i) { sink += moon_position_gcrf_m(add_seconds(t0, i * 0.1)).x(); });
    std::printf("bench_env: IGRF coefficients at a date     %9.1f ns/call\n", coeff);
    std::printf("bench_env: IGRF field, ITRF vector (d13)   %9.1f ns/call\n", itrf);
    std::printf("bench_env: IGRF field, geodetic NED        %9.1f ns/call\n", ned);
    std::printf("bench_env: EarthOrientationCache::at       %9.1f ns/call\n", cached);
    std::printf("bench_env: earth_orientation (full 2000A)  %9.1f ns/call\n", full);
    std::printf("bench_env: sun_position_gcrf_m (eraEpv00)  %9.1f ns/call\n", sun);
    std::printf("bench_env: moon_position_gcrf_m (Moon98)   %9.1f ns/call\n", moon);
    std::printf("bench_env: (checksum %.6e)\n", sink);
    return 0;
}
