// Micro-benchmark of GravityField::acceleration_E (EIGEN-6S) at degree/order
// 20 and 70 and of the point-mass and J2 forms: prints ns per call. Not a test.
#include <cmath>
#include <cstdio>
#include <vector>

#include "bench_timer.hpp"
#include "adcs_sim/env/data_path.hpp"
#include "adcs_sim/env/gravity.hpp"

namespace
{

// ns per acceleration, every point evaluated `repeats` times per timed run.
double ns_per_call(const adcs::sim::GravityField &field, const std::vector<Eigen::Vector3d> &pts,
                   int repeats, double &sink)
{
    const int n = repeats * static_cast<int>(pts.size());
    return bench::ns_per_call(n, [&](int i) {
        sink += field.acceleration_E(pts[static_cast<size_t>(i) % pts.size()]).x();
    });
}

} // namespace

int main()
{
    using adcs::sim::GravityField;
    const auto model =
        adcs::sim::IcgemGravityModel::load(adcs::sim::data_file("gravity/eigen-6s_d70.gfc"));
    const auto co = model.coefficients_at_years_since_j2000(27.0);
    std::vector<Eigen::Vector3d> pts;
    for (int i = 0; i < 64; ++i) { // points on a 500 km sphere, spread in latitude and longitude
        const double lat = std::asin(-1.0 + 2.0 * (i + 0.5) / 64.0);
        const double lon = 2.399963229728653 * i; // golden angle
        const double r = 6878137.0;
        pts.emplace_back(r * std::cos(lat) * std::cos(lon), r * std::cos(lat) * std::sin(lon),
                         r * std::sin(lat));
    }
    double sink = 0.0;
    const GravityField pm = GravityField::point_mass(co.gm_m3_s2);
    const GravityField j2 = GravityField::j2_only(co.gm_m3_s2, co.radius_m, co.j2());
    const GravityField d20(co, 20, 20);
    const GravityField d70(co, 70, 70);
    std::printf("bench_gravity: point mass      %8.1f ns/call\n",
                ns_per_call(pm, pts, 20000, sink));
    std::printf("bench_gravity: J2              %8.1f ns/call\n",
                ns_per_call(j2, pts, 20000, sink));
    std::printf("bench_gravity: degree/order 20 %8.1f ns/call\n",
                ns_per_call(d20, pts, 2000, sink));
    std::printf("bench_gravity: degree/order 70 %8.1f ns/call\n", ns_per_call(d70, pts, 200, sink));
    std::printf("bench_gravity: (checksum %.6e)\n", sink);
    return 0;
}
