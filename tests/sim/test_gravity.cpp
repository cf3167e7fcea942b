// Tests of host_sim/src/env/gravity.cpp: golden accelerations against three
// independent references (tools/golden/gen_gravity.py), degree-0 and J2 limits,
// poles and equator, time-variable coefficients, file and argument errors.
#include <cmath>
#include <cstdio>
#include <stdexcept>
#include <string>

#include "adcs_sim/env/data_path.hpp"
#include "adcs_sim/env/gravity.hpp"
#include "forces_test_util.hpp"

// cmocka last: its fail() macro would clash with the C++ standard headers.
#include <stdarg.h>
#include <stddef.h>
#include <setjmp.h>
#include <stdint.h>
extern "C" {
#include <cmocka.h>
}
#include <cstring>

using adcs::sim::GravityCoefficients;
using adcs::sim::GravityField;
using adcs::sim::IcgemGravityModel;
using Eigen::Vector3d;

namespace
{

const IcgemGravityModel &eigen6s()
{
    static const IcgemGravityModel model =
        IcgemGravityModel::load(adcs::sim::data_file("gravity/eigen-6s_d70.gfc"));
    return model;
}

// The golden epoch: the CSV header names JD(TT).
GravityCoefficients golden_coefficients(const forces_test::Csv &csv)
{
    const double jd = csv.comment_value("epoch_jd_tt");
    return eigen6s().coefficients_at(adcs::sim::Instant{jd, 0.0});
}

void check_golden(const char *path, int degree)
{
    const forces_test::Csv csv = forces_test::read_csv(path);
    const GravityCoefficients co = golden_coefficients(csv);
    // The loader's time-variable evaluation against the generator's own.
    const double c20 = csv.comment_value("C20");
    const double c21 = csv.comment_value("C21");
    const double s22 = csv.comment_value("S22");
    const double c50 = csv.comment_value("C50");
    assert_true(std::fabs(co.C(2, 0) - c20) <= 1e-15 * std::fabs(c20));
    assert_true(std::fabs(co.C(2, 1) - c21) <= 1e-15 * std::fabs(c21) + 1e-30);
    assert_true(std::fabs(co.S(2, 2) - s22) <= 1e-15 * std::fabs(s22));
    assert_true(std::fabs(co.C(5, 0) - c50) <= 1e-15 * std::fabs(c50));
    // ... and against Orekit's reading of the same model (t0 at 12:00 TT).
    assert_true(std::fabs(co.C(2, 0) - csv.comment_value("orekit_C20")) <= 1e-15 * std::fabs(c20));
    assert_true(std::fabs(co.C(2, 1) - csv.comment_value("orekit_C21")) <= 1e-15 * std::fabs(c21));
    assert_true(std::fabs(co.S(2, 2) - csv.comment_value("orekit_S22")) <= 1e-15 * std::fabs(s22));
    assert_true(std::fabs(co.C(5, 0) - csv.comment_value("orekit_C50")) <= 1e-15 * std::fabs(c50));
    assert_true(co.gm_m3_s2 == csv.comment_value("GM"));
    assert_true(co.radius_m == csv.comment_value("R"));

    const GravityField field(co, degree, degree);
    assert_true(csv.rows.size() >= 50);
    double worst_ref = 0.0;
    double worst_sht = 0.0;
    double worst_ore = 0.0;
    for (const auto &row : csv.rows) {
        const Vector3d r(row[csv.col("x_m")], row[csv.col("y_m")], row[csv.col("z_m")]);
        const Vector3d ref(row[csv.col("ref_ax")], row[csv.col("ref_ay")], row[csv.col("ref_az")]);
        const Vector3d sht(row[csv.col("shtools_ax")], row[csv.col("shtools_ay")],
                           row[csv.col("shtools_az")]);
        const Vector3d ore(row[csv.col("orekit_ax")], row[csv.col("orekit_ay")],
                           row[csv.col("orekit_az")]);
        const Vector3d a = field.acceleration_E(r);
        worst_ref = std::fmax(worst_ref, (a - ref).norm() / ref.norm());
        worst_sht = std::fmax(worst_sht, (a - sht).norm() / ref.norm());
        worst_ore = std::fmax(worst_ore, (a - ore).norm() / ref.norm());
    }
    std::printf("gravity d/o %d: %zu points, max |a - ref|/|a| = %.3e, max |a - pyshtools|/|a| "
                "= %.3e, max |a - orekit|/|a| = %.3e\n",
                degree, csv.rows.size(), worst_ref, worst_sht, worst_ore);
    assert_true(worst_ref < 1e-12);
    assert_true(worst_sht < 1e-12);
    assert_true(worst_ore < 1e-12);
}

void test_golden_d20(void **state)
{
    (void)state;
    check_golden("tests/golden/sim/gravity_d20.csv", 20);
}

void test_golden_d70(void **state)
{
    (void)state;
    check_golden("tests/golden/sim/gravity_d70.csv", 70);
}

const Vector3d kPoints[] = {
    {6878137.0, 0.0, 0.0}, {-1200e3, 5200e3, 4100e3}, {3000e3, -3000e3, -5600e3},
    {0.0, 0.0, 7000e3},    {0.0, 0.0, -6900e3},       {4800e3, 4800e3, 1.0},
    {1e-3, -2e-3, 7100e3}, {7378137.0, 1.0, -1.0},
};

void test_degree_zero_is_point_mass(void **state)
{
    (void)state;
    const GravityCoefficients co = eigen6s().coefficients_at_years_since_j2000(25.0);
    const GravityField d0(co, 0, 0);
    const GravityField pm = GravityField::point_mass(co.gm_m3_s2);
    for (const Vector3d &r : kPoints) {
        const Vector3d a = d0.acceleration_E(r);
        const Vector3d b = pm.acceleration_E(r);
        const Vector3d hand = -co.gm_m3_s2 / std::pow(r.norm(), 3) * r;
        assert_true((a - b).norm() <= 1e-15 * b.norm()); // a few ulps
        assert_true((b - hand).norm() <= 1e-15 * b.norm());
    }
}

void test_j2_closed_form(void **state)
{
    (void)state;
    const GravityCoefficients co = eigen6s().coefficients_at_years_since_j2000(25.0);
    // Only C00 and C20 in degree 2 order 0 (C10 = 0 in the file).
    const GravityField zonal2(co, 2, 0);
    const GravityField j2 = GravityField::j2_only(co.gm_m3_s2, co.radius_m, co.j2());
    assert_true(std::fabs(co.j2() - 1.0826e-3) < 1e-6);
    for (const Vector3d &r : kPoints) {
        const Vector3d a = zonal2.acceleration_E(r);
        const Vector3d b = j2.acceleration_E(r);
        assert_true((a - b).norm() <= 1e-15 * b.norm());
    }
    // Hand-computed: on the equator at r, a_x = -GM/r^2 (1 + 3/2 J2 (R/r)^2).
    const double rr = 7000e3;
    const Vector3d a = j2.acceleration_E(Vector3d(rr, 0.0, 0.0));
    const double hand =
        -co.gm_m3_s2 / (rr * rr) * (1.0 + 1.5 * co.j2() * co.radius_m * co.radius_m / (rr * rr));
    assert_true(std::fabs(a.x() - hand) <= 1e-15 * std::fabs(hand));
    assert_true(a.y() == 0.0 && a.z() == 0.0);
    // Over the pole, a_z = -GM/r^2 (1 - 3 J2 (R/r)^2).
    const Vector3d ap = j2.acceleration_E(Vector3d(0.0, 0.0, rr));
    const double hand_p =
        -co.gm_m3_s2 / (rr * rr) * (1.0 - 3.0 * co.j2() * co.radius_m * co.radius_m / (rr * rr));
    assert_true(std::fabs(ap.z() - hand_p) <= 1e-15 * std::fabs(hand_p));
    assert_true(ap.x() == 0.0 && ap.y() == 0.0);
}

void test_pole_and_equator(void **state)
{
    (void)state;
    const GravityCoefficients co = eigen6s().coefficients_at_years_since_j2000(25.0);
    const GravityField full(co, 70, 70);
    const GravityField zonal(co, 70, 0);
    const double rr = 6378137.0 + 500e3;
    // Exactly at the poles: finite; zonal terms give no horizontal component.
    for (double sign : {1.0, -1.0}) {
        const Vector3d pole(0.0, 0.0, sign * rr);
        const Vector3d az = zonal.acceleration_E(pole);
        assert_true(az.x() == 0.0 && az.y() == 0.0);
        assert_true(std::isfinite(full.acceleration_E(pole).norm()));
        // Continuity: 1 mm from the pole the full field changes by a tiny amount.
        const Vector3d near(1e-3, 0.0, sign * rr);
        const Vector3d d = full.acceleration_E(near) - full.acceleration_E(pole);
        assert_true(d.norm() < 1e-9 * full.acceleration_E(pole).norm());
    }
    // Zonal field is symmetric under reflection about the equator for even
    // degrees only; a field of even zonals gives a_z = 0 on the equator.
    GravityCoefficients even = co;
    for (int n = 1; n <= 70; n += 2) {
        even.c[GravityCoefficients::index(n, 0)] = 0.0;
    }
    const GravityField even_zonal(even, 70, 0);
    const Vector3d eq =
        even_zonal.acceleration_E(Vector3d(rr * std::cos(0.7), rr * std::sin(0.7), 0.0));
    assert_true(std::fabs(eq.z()) <= 1e-16 * eq.norm());
    // Reflection z -> -z of an even-zonal field mirrors a_z.
    const Vector3d p(3000e3, -2000e3, 5000e3);
    const Vector3d a1 = even_zonal.acceleration_E(p);
    const Vector3d a2 = even_zonal.acceleration_E(Vector3d(p.x(), p.y(), -p.z()));
    assert_true(std::fabs(a1.x() - a2.x()) <= 1e-15 * a1.norm());
    assert_true(std::fabs(a1.z() + a2.z()) <= 1e-15 * a1.norm());
    // Lower order at the same degree: the difference is the tesseral part only, small.
    const Vector3d pe(rr, 0.0, 0.0);
    assert_true((full.acceleration_E(pe) - zonal.acceleration_E(pe)).norm() <
                1e-4 * full.acceleration_E(pe).norm());
}

// Truncating the order must equal zeroing the higher-order coefficients.
void test_truncated_order(void **state)
{
    (void)state;
    const GravityCoefficients co = eigen6s().coefficients_at_years_since_j2000(25.0);
    const int cases[][2] = {{70, 0}, {20, 5}, {70, 69}, {3, 1}};
    for (const auto &nm : cases) {
        GravityCoefficients zeroed = co;
        for (int n = 0; n <= 70; ++n) {
            for (int m = nm[1] + 1; m <= n; ++m) {
                zeroed.c[GravityCoefficients::index(n, m)] = 0.0;
                zeroed.s[GravityCoefficients::index(n, m)] = 0.0;
            }
        }
        const GravityField truncated(co, nm[0], nm[1]);
        const GravityField full(zeroed, nm[0], nm[0]);
        for (const Vector3d &r : kPoints) {
            const Vector3d a = truncated.acceleration_E(r);
            const Vector3d b = full.acceleration_E(r);
            assert_true((a - b).norm() <= 1e-15 * b.norm());
        }
        assert_true(truncated.degree() == nm[0] && truncated.order() == nm[1]);
    }
}

void test_time_variable_terms(void **state)
{
    (void)state;
    // C20 lines of the file (gfct t0 = 20050101, trnd, acos/asin at 1 and 0.5 yr).
    const double gfct = -4.84165299820e-04;
    const double trnd = -1.26059939709e-11;
    const double acos1 = 4.10019292536e-11;
    const double asin1 = 5.32367408468e-11;
    const double acos2 = 3.33920225943e-11;
    const double asin2 = -2.44369818145e-11;
    // t0 = 20050101 is read as 2005-01-01T12:00 TT = JD 2453372.0 (Orekit's convention).
    const double t0_years = (2453372.0 - 2451545.0) / 365.25;
    const auto at_t0 = eigen6s().coefficients_at_years_since_j2000(t0_years);
    assert_true(std::fabs(at_t0.C(2, 0) - (gfct + acos1 + acos2)) < 1e-19);
    const auto later = eigen6s().coefficients_at_years_since_j2000(t0_years + 0.25);
    const double hand = gfct + trnd * 0.25 + asin1 * 1.0 + acos1 * 0.0 + asin2 * 0.0 - acos2;
    assert_true(std::fabs(later.C(2, 0) - hand) < 1e-19);
    // The Instant form is the same rule.
    const auto via_instant =
        eigen6s().coefficients_at(adcs::sim::Instant{2453372.0, 365.25 * 0.25});
    assert_true(std::fabs(via_instant.C(2, 0) - hand) < 1e-19);
    // Static terms (degree > 50) do not move.
    assert_true(at_t0.C(60, 3) == later.C(60, 3));
    assert_true(at_t0.C(0, 0) == 1.0);
    assert_true(at_t0.max_degree == 70 && at_t0.model_name == "EIGEN-6S" &&
                at_t0.tide_system == "tide_free");
}

// Expect load() of `text` to throw with a message containing `needle`.
void expect_load_error(const std::string &name, const std::string &text, const std::string &needle)
{
    const std::string path = forces_test::write_temp(name, text);
    try {
        (void)IcgemGravityModel::load(path);
    } catch (const std::runtime_error &e) {
        const std::string what = e.what();
        if (what.find(needle) == std::string::npos) {
            std::printf("message '%s' lacks '%s'\n", what.c_str(), needle.c_str());
            fail();
        }
        return;
    }
    std::printf("no error for %s\n", name.c_str());
    fail();
}

const std::string kHead = "begin_of_head\nearth_gravity_constant 3.986004415E+14\n"
                          "radius 6378136.46\nmax_degree 2\nnorm fully_normalized\nend_of_head\n";

void test_file_errors(void **state)
{
    (void)state;
    const std::string good = kHead + "gfc 0 0 1.0 0.0\ngfc 2 0 -4.8e-4 0.0 1e-12 0\n";
    // The minimal file loads.
    const auto m = IcgemGravityModel::load(forces_test::write_temp("good.gfc", good));
    assert_true(m.max_degree() == 2);
    // "yyyymmdd.hhmm" is taken at that time: 20050101.0000 is 12 h before 20050101.
    const std::string tv = kHead + "gfct 2 0 -4.8e-4 0 0 0 %s\ntrnd 2 0 1e-11 0\n";
    char buf[512];
    std::snprintf(buf, sizeof buf, tv.c_str(), "20050101.0000");
    const auto midnight = IcgemGravityModel::load(forces_test::write_temp("hhmm.gfc", buf));
    std::snprintf(buf, sizeof buf, tv.c_str(), "20050101");
    const auto noon = IcgemGravityModel::load(forces_test::write_temp("noon.gfc", buf));
    const double y = 10.0;
    const double diff = midnight.coefficients_at_years_since_j2000(y).C(2, 0) -
                        noon.coefficients_at_years_since_j2000(y).C(2, 0);
    assert_true(std::fabs(diff - 1e-11 * 0.5 / 365.25) < 1e-19); // ulp of 4.8e-4 is 5e-20
    expect_load_error("hhmm_bad.gfc", kHead + "gfct 2 0 -4.8e-4 0 0 0 20050101.2500\n",
                      "bad t0 '20050101.2500'");
    expect_load_error("empty.gfc", "", "empty.gfc: no 'end_of_head'");
    try {
        (void)IcgemGravityModel::load("build/tests-sim/tmp/does-not-exist.gfc");
        fail();
    } catch (const std::runtime_error &e) {
        assert_non_null(std::strstr(e.what(), "does-not-exist.gfc: cannot open"));
    }
    expect_load_error("nohead.gfc", "gfc 0 0 1.0 0.0\n", "no 'end_of_head'");
    expect_load_error("noradius.gfc",
                      "begin_of_head\nearth_gravity_constant 3.9e14\nmax_degree 2\nend_of_head\n",
                      "noradius.gfc: missing header key(s): radius");
    expect_load_error(
        "norm.gfc",
        "earth_gravity_constant 3.9e14\nradius 6.4e6\nmax_degree 2\nnorm unnormalized\n"
        "end_of_head\n",
        "unsupported normalisation 'norm unnormalized'");
    expect_load_error("badnum.gfc", kHead + "gfc 0 0 1.0 0.0\ngfc 2 0 -4.8x-4 0.0\n",
                      "badnum.gfc:8: bad number '-4.8x-4'");
    expect_load_error("badkey.gfc", kHead + "gfc 0 0 1.0 0.0\ngfx 2 0 1 0\n",
                      "badkey.gfc:8: unknown key 'gfx'");
    expect_load_error("deg.gfc", kHead + "gfc 3 0 1.0 0.0\n",
                      "deg.gfc:7: degree/order 3 0 outside 0 <= m <= n <= max_degree 2");
    expect_load_error("order.gfc", kHead + "gfc 1 2 1.0 0.0\n", "order.gfc:7: degree/order 1 2");
    expect_load_error("fields.gfc", kHead + "gfc 1 0 1.0\n",
                      "fields.gfc:7: 'gfc' line has 4 fields, expected 5 to 7");
    expect_load_error("dup.gfc", kHead + "gfc 1 0 1.0 0\ngfc 1 0 1.0 0\n",
                      "dup.gfc:8: duplicate coefficient 1 0");
    expect_load_error("orphan.gfc", kHead + "gfc 1 0 1.0 0\ntrnd 2 0 1e-11 0\n",
                      "orphan.gfc:8: 'trnd' term without a gfct line");
    expect_load_error("t0.gfc", kHead + "gfct 2 0 -4.8e-4 0 0 0 2005011\n",
                      "t0.gfc:7: bad t0 '2005011'");
    expect_load_error("period.gfc",
                      kHead + "gfct 2 0 -4.8e-4 0 0 0 20050101\nacos 2 0 1e-11 0 0 0 -1.0\n",
                      "period.gfc:8: bad period '-1.0'");
    expect_load_error("duptrend.gfc",
                      kHead +
                          "gfct 2 0 -4.8e-4 0 0 0 20050101\ntrnd 2 0 1e-11 0\ndot 2 0 1e-11 0\n",
                      "duptrend.gfc:9: duplicate trend term");
    expect_load_error("dupcos.gfc",
                      kHead + "gfct 2 0 -4.8e-4 0 0 0 20050101\nacos 2 0 1e-11 0 0 0 1.0\n"
                              "asin 2 0 1e-11 0 0 0 1.0\nacos 2 0 2e-11 0 0 0 1.0\n",
                      "dupcos.gfc:10: duplicate 'acos' term for this period");
    expect_load_error("header.gfc",
                      "earth_gravity_constant\nradius 6.4e6\nmax_degree 2\nend_of_head\n",
                      "header.gfc:1: header key 'earth_gravity_constant' needs exactly one value");
}

void test_argument_errors(void **state)
{
    (void)state;
    const GravityCoefficients co = eigen6s().coefficients_at_years_since_j2000(25.0);
    auto throws = [](auto &&f) {
        try {
            f();
        } catch (const std::invalid_argument &) {
            return true;
        }
        return false;
    };
    assert_true(throws([&] { GravityField f(co, 71, 0); }));
    assert_true(throws([&] { GravityField f(co, 20, 21); }));
    assert_true(throws([&] { GravityField f(co, -1, 0); }));
    assert_true(throws([&] { (void)GravityField::point_mass(0.0); }));
    assert_true(throws([&] { (void)GravityField::j2_only(3.9e14, -1.0, 1e-3); }));
    const GravityField f(co, 20, 20);
    assert_true(throws([&] { (void)f.acceleration_E(Vector3d::Zero()); }));
    assert_true(throws([&] { (void)f.acceleration_E(Vector3d(NAN, 0.0, 7e6)); }));
    assert_true(throws([&] { (void)eigen6s().coefficients_at_years_since_j2000(INFINITY); }));
}

} // namespace

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_golden_d20),
        cmocka_unit_test(test_golden_d70),
        cmocka_unit_test(test_degree_zero_is_point_mass),
        cmocka_unit_test(test_j2_closed_form),
        cmocka_unit_test(test_pole_and_equator),
        cmocka_unit_test(test_truncated_order),
        cmocka_unit_test(test_time_variable_terms),
        cmocka_unit_test(test_file_errors),
        cmocka_unit_test(test_argument_errors),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
