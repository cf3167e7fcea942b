// Sun (eraEpv00) and Moon (eraMoon98) against skyfield + DE421
// (tools/golden/gen_ephemeris.py), 2020-2030.
#include <cmath>

#include "adcs_sim/env/ephemeris.hpp"
#include "env_test_support.hpp"

using namespace adcs::sim;

namespace
{

double angle_deg(const Eigen::Vector3d &a, const Eigen::Vector3d &b)
{
    return std::atan2(a.cross(b).norm(), a.dot(b)) * 180.0 / M_PI;
}

struct Errors {
    double sun_deg = 0.0, sun_lt_deg = 0.0, moon_deg = 0.0;
    double sun_range_rel = 0.0, moon_range_km = 0.0;
    size_t n = 0;
};

Errors measure()
{
    const envtest::Csv csv = envtest::read_csv("tests/golden/sim/ephemeris.csv");
    Errors e;
    e.n = csv.rows.size();
    for (size_t i = 0; i < csv.rows.size(); ++i) {
        const Instant t = instant_from_iso_utc(csv.str(i, "iso_utc"));
        // The same TT as skyfield (leap seconds agree).
        assert_true(std::fabs((t.tt1 + t.tt2) - csv.num(i, "tt_jd")) * 86400.0 < 1e-3);
        const Eigen::Vector3d sun(csv.num(i, "sun_x_m"), csv.num(i, "sun_y_m"),
                                  csv.num(i, "sun_z_m"));
        const Eigen::Vector3d sun_a(csv.num(i, "sun_astrometric_x_m"),
                                    csv.num(i, "sun_astrometric_y_m"),
                                    csv.num(i, "sun_astrometric_z_m"));
        const Eigen::Vector3d moon(csv.num(i, "moon_x_m"), csv.num(i, "moon_y_m"),
                                   csv.num(i, "moon_z_m"));
        const Eigen::Vector3d s = sun_position_gcrf_m(t), s_lt = sun_position_gcrf_m(t, true);
        const Eigen::Vector3d m = moon_position_gcrf_m(t);
        e.sun_deg = std::fmax(e.sun_deg, angle_deg(s, sun));
        e.sun_lt_deg = std::fmax(e.sun_lt_deg, angle_deg(s_lt, sun_a));
        e.moon_deg = std::fmax(e.moon_deg, angle_deg(m, moon));
        e.sun_range_rel = std::fmax(e.sun_range_rel, std::fabs(s.norm() / sun.norm() - 1.0));
        e.moon_range_km = std::fmax(e.moon_range_km, std::fabs(m.norm() - moon.norm()) / 1000.0);
    }
    return e;
}

void test_sun_direction(void **)
{
    const Errors e = measure();
    std::printf(
        "Sun vs skyfield DE421 over %zu epochs 2020-2030: geometric max %.2e deg (%.3f arcsec), "
        "light-time max %.2e deg, range max rel %.2e\n",
        e.n, e.sun_deg, e.sun_deg * 3600.0, e.sun_lt_deg, e.sun_range_rel);
    assert_true(e.n >= 100);
    assert_true(e.sun_deg < 0.01);
    assert_true(e.sun_lt_deg < 0.01);
    assert_true(e.sun_range_rel < 1e-6);
}

void test_moon_direction(void **)
{
    const Errors e = measure();
    std::printf("Moon vs skyfield DE421 over %zu epochs 2020-2030: max %.2e deg (%.1f arcsec), "
                "range max %.1f km\n",
                e.n, e.moon_deg, e.moon_deg * 3600.0, e.moon_range_km);
    assert_true(e.moon_deg < 0.1);
    assert_true(e.moon_range_km < 50.0);
}

void test_cache_matches_direct(void **)
{
    for (bool lt : {false, true}) {
        SunMoonCache cache(3600.0, lt);
        Instant t = instant_from_iso_utc("2024-02-28T21:00:00Z");
        double sun = 0.0, moon = 0.0;
        for (int i = 0; i < 300; ++i) {
            t = add_seconds(t, 1234.5);
            Eigen::Vector3d s, m;
            cache.at(t, s, m);
            sun = std::fmax(sun, angle_deg(s, sun_position_gcrf_m(t, lt)));
            moon = std::fmax(moon, angle_deg(m, moon_position_gcrf_m(t)));
        }
        std::printf("SunMoonCache (1 h nodes%s) vs direct: Sun %.2e rad, Moon %.2e rad\n",
                    lt ? ", light time" : "", sun * M_PI / 180.0, moon * M_PI / 180.0);
        // Moon: eraMoon98's velocity omits the ecliptic-precession coupling
        // (< 3 mm/s, ERFA note 7), which the Hermite nodes carry as ~1 m.
        assert_true(sun * M_PI / 180.0 < 1e-9 && moon * M_PI / 180.0 < 1e-8);
    }
    envtest::expect_throw<std::invalid_argument>([] { SunMoonCache bad(-1.0); });
}

} // namespace

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_sun_direction),
        cmocka_unit_test(test_moon_direction),
        cmocka_unit_test(test_cache_matches_direct),
    };
    return cmocka_run_group_tests(tests, nullptr, nullptr);
}
