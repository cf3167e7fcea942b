// IGRF-14 and IGRF-13 against pyIGRF14 and ppigrf goldens (tools/golden/gen_igrf.py),
// validity and extrapolation rules, table errors, poles.
#include <cmath>

#include "adcs_sim/env/data_path.hpp"
#include "adcs_sim/env/frames.hpp"
#include "adcs_sim/env/igrf.hpp"
#include "env_test_support.hpp"

using namespace adcs::sim;

namespace
{

constexpr double kDeg = M_PI / 180.0;
// Per component: docs/models/igrf.md, "Accuracy against independent implementations".
constexpr double kTolNt = 0.1;

// Max |ours - reference| over one golden file and a set of reference columns.
double golden_max_error(IgrfGeneration gen, const char *file, const char *prefix)
{
    const IgrfModel model = IgrfModel::load(gen);
    const envtest::Csv csv = envtest::read_csv(file);
    assert_true(csv.rows.size() >= 200);
    const std::string p(prefix);
    double worst = 0.0;
    for (size_t i = 0; i < csv.rows.size(); ++i) {
        const Instant t = instant_from_iso_utc(csv.str(i, "iso_utc"));
        const double year = decimal_year_utc(t);
        assert_true(std::fabs(year - csv.num(i, "decimal_year")) < 1e-9);
        const IgrfCoefficients c = model.coefficients(year);
        const FieldNed b =
            igrf_field_ned_nT(c, csv.num(i, "lat_deg") * kDeg, csv.num(i, "lon_deg") * kDeg,
                              csv.num(i, "alt_km") * 1000.0);
        worst = std::fmax(worst, std::fabs(b.north_nT - csv.num(i, p + "north_nT")));
        worst = std::fmax(worst, std::fabs(b.east_nT - csv.num(i, p + "east_nT")));
        worst = std::fmax(worst, std::fabs(b.down_nT - csv.num(i, p + "down_nT")));
    }
    return worst;
}

void test_igrf14_vs_pyigrf14(void **)
{
    const double e = golden_max_error(IgrfGeneration::igrf14, "tests/golden/sim/igrf14.csv", "");
    std::printf("igrf14 vs pyIGRF14: max |error| %.4f nT over 250 points\n", e);
    assert_true(e < kTolNt);
}

void test_igrf14_vs_ppigrf(void **)
{
    const double e =
        golden_max_error(IgrfGeneration::igrf14, "tests/golden/sim/igrf14.csv", "ppigrf_");
    std::printf("igrf14 vs ppigrf: max |error| %.4f nT over 250 points\n", e);
    assert_true(e < kTolNt);
}

void test_igrf13_vs_pyigrf14(void **)
{
    const double e = golden_max_error(IgrfGeneration::igrf13, "tests/golden/sim/igrf13.csv", "");
    std::printf("igrf13 vs pyIGRF14 (IGRF-13 table): max |error| %.4f nT over 250 points\n", e);
    assert_true(e < kTolNt);
}

void test_validity_span(void **)
{
    const IgrfModel m14 = IgrfModel::load(IgrfGeneration::igrf14);
    const IgrfModel m13 = IgrfModel::load(IgrfGeneration::igrf13);
    assert_true(m14.first_year() == 1900.0 && m14.last_year() == 2030.0);
    assert_true(m13.first_year() == 1900.0 && m13.last_year() == 2025.0);
    std::string msg =
        envtest::expect_throw<std::out_of_range>([&] { (void)m14.coefficients(2030.001); });
    assert_true(envtest::contains(msg, "2030") && envtest::contains(msg, "allow_extrapolation"));
    envtest::expect_throw<std::out_of_range>([&] { (void)m14.coefficients(1899.999); });
    envtest::expect_throw<std::out_of_range>([&] { (void)m13.coefficients(2025.001); });
    envtest::expect_throw<std::invalid_argument>([&] { (void)m14.coefficients(NAN, true); });
    // The span's ends are valid.
    (void)m14.coefficients(1900.0);
    (void)m14.coefficients(2030.0);
    (void)m13.coefficients(2025.0);
}

void test_interpolation_and_extrapolation(void **)
{
    const IgrfModel m = IgrfModel::load(IgrfGeneration::igrf14);
    const int g10 = igrf_index(1, 0), h11 = igrf_index(1, 1);
    // Table values (data/igrf/igrf14coeffs.txt): g10 2020 -29403.41, 2025 -29350.0, SV 12.6.
    assert_true(std::fabs(m.coefficients(2020.0).g[g10] - -29403.41) < 1e-9);
    assert_true(std::fabs(m.coefficients(2022.5).g[g10] - 0.5 * (-29403.41 + -29350.0)) < 1e-9);
    assert_true(std::fabs(m.coefficients(2027.0).g[g10] - (-29350.0 + 2.0 * 12.6)) < 1e-9);
    // Beyond 2030 only with the flag, continuing the secular variation.
    assert_true(std::fabs(m.coefficients(2032.0, true).g[g10] - (-29350.0 + 7.0 * 12.6)) < 1e-9);
    assert_true(std::fabs(m.coefficients(2032.0, true).h[h11] - (4545.5 + 7.0 * -21.5)) < 1e-9);
    // Before 1900 the first interval's slope: g10 1900 -31543, 1905 -31464.
    assert_true(std::fabs(m.coefficients(1899.0, true).g[g10] - (-31543.0 - 79.0 / 5.0)) < 1e-9);
    // Degree 11-13 are zero in the 1990 epoch (degree-10 models before 2000).
    assert_true(m.coefficients(1990.0).g[igrf_index(13, 5)] == 0.0);
    assert_true(m.coefficients(2025.0).h[igrf_index(13, 13)] == -0.5);
}

void test_missing_file_names_path(void **)
{
    std::string msg = envtest::expect_throw<std::runtime_error>(
        [] { (void)IgrfModel::load(std::string("data/igrf/no-such-table.txt")); });
    assert_true(envtest::contains(msg, "data/igrf/no-such-table.txt"));
}

void test_malformed_tables(void **)
{
    const std::string head = "# test\nc/s deg ord IGRF IGRF SV\ng/h n m 2020.0 2025.0 2025-30\n";
    std::string good;
    for (int n = 1; n <= 2; ++n) {
        for (int m = 0; m <= n; ++m) {
            good += "g " + std::to_string(n) + " " + std::to_string(m) + " 1 2 0.1\n";
            if (m > 0) {
                good += "h " + std::to_string(n) + " " + std::to_string(m) + " 1 2 0.1\n";
            }
        }
    }
    const IgrfModel ok = IgrfModel::load(envtest::write_temp("igrf_ok.txt", head + good));
    assert_true(ok.last_year() == 2030.0);
    struct Case {
        const char *name;
        std::string text;
        const char *expect;
    } cases[] = {
        {"igrf_bad_value.txt", head + good + "g 3 0 1 x 0.1\n", "igrf_bad_value.txt:12"},
        {"igrf_bad_count.txt", head + "g 1 0 1 2\n", "igrf_bad_count.txt:4"},
        {"igrf_bad_order.txt", head + "h 1 0 1 2 3\n", "igrf_bad_order.txt:4"},
        {"igrf_dup.txt", head + good + "g 1 1 1 2 3\n", "repeated"},
        {"igrf_missing.txt", head + "g 1 0 1 2 3\ng 1 1 1 2 3\n", "lacks coefficient h"},
        {"igrf_no_sv.txt", "c/s a\ng/h n m 2020.0 2025.0\n", "igrf_no_sv.txt:2"},
        {"igrf_sv_start.txt", "c/s a\ng/h n m 2020.0 2025.0 2020-25\n", "secular variation starts"},
        {"igrf_no_header.txt", "g 1 0 1 2 3\n", "igrf_no_header.txt:1"},
        {"igrf_empty.txt", "# nothing\n", "no 'c/s'"},
    };
    for (const Case &c : cases) {
        const std::string path = envtest::write_temp(c.name, c.text);
        std::string msg =
            envtest::expect_throw<std::runtime_error>([&] { (void)IgrfModel::load(path); });
        if (!envtest::contains(msg, c.expect)) {
            fail_msg("%s: message '%s' lacks '%s'", c.name, msg.c_str(), c.expect);
        }
    }
}

void test_poles_are_finite_and_continuous(void **)
{
    const IgrfCoefficients c = IgrfModel::load(IgrfGeneration::igrf14).coefficients(2026.0);
    for (double lat : {90.0, -90.0}) {
        for (double lon : {0.0, 37.0, -120.0}) {
            const FieldNed at = igrf_field_ned_nT(c, lat * kDeg, lon * kDeg, 500e3);
            const FieldNed near =
                igrf_field_ned_nT(c, (lat > 0 ? lat - 1e-7 : lat + 1e-7) * kDeg, lon * kDeg, 500e3);
            assert_true(std::isfinite(at.north_nT) && std::isfinite(at.east_nT) &&
                        std::isfinite(at.down_nT));
            assert_true(std::fabs(at.north_nT - near.north_nT) < 1e-3);
            assert_true(std::fabs(at.east_nT - near.east_nT) < 1e-3);
            assert_true(std::fabs(at.down_nT - near.down_nT) < 1e-3);
        }
    }
    // On the polar axis itself (ITRF), the vector is finite.
    const Eigen::Vector3d b = igrf_field_itrf_nT(c, Eigen::Vector3d(0.0, 0.0, 7.0e6));
    assert_true(b.allFinite() && b.norm() > 1e4);
}

void test_frames_consistency(void **)
{
    const IgrfCoefficients c = IgrfModel::load(IgrfGeneration::igrf14).coefficients(2027.2);
    const double lat = 51.3 * kDeg, lon = -3.1 * kDeg, h = 650e3;
    const Eigen::Vector3d r_E = geodetic_to_itrf_m(Geodetic{lat, lon, h});
    const Eigen::Vector3d b_E = igrf_field_itrf_nT(c, r_E);
    const FieldNed ned = igrf_field_ned_nT(c, lat, lon, h);
    const Eigen::Vector3d b_ned = dcm_ned_from_itrf(lat, lon) * b_E;
    assert_true(std::fabs(b_ned.x() - ned.north_nT) < 1e-9 &&
                std::fabs(b_ned.z() - ned.down_nT) < 1e-9);
    // Spherical components agree with the ITRF vector.
    double br = 0.0, bt = 0.0, bp = 0.0;
    const double rr = r_E.norm();
    igrf_field_spherical_nT(c, rr, std::acos(r_E.z() / rr), std::atan2(r_E.y(), r_E.x()), br, bt,
                            bp);
    assert_true(std::fabs(br - b_E.dot(r_E / rr)) < 1e-6);
    assert_true(std::fabs(std::sqrt(br * br + bt * bt + bp * bp) - b_E.norm()) < 1e-6);
    // GCRF: rotate with any Earth orientation and back.
    const EopTable eop = EopTable::zero();
    const EarthOrientation eo =
        earth_orientation(instant_from_iso_utc("2027-03-01T12:00:00Z"), eop);
    const Eigen::Vector3d r_N = eo.dcm_EN.transpose() * r_E;
    const Eigen::Vector3d b_N = igrf_field_gcrf_nT(c, eo, r_N);
    assert_true((eo.dcm_EN * b_N - b_E).norm() < 1e-6);
    envtest::expect_throw<std::invalid_argument>(
        [&] { (void)igrf_field_ned_nT(c, 91.0 * kDeg, 0.0, 0.0); });
    envtest::expect_throw<std::invalid_argument>(
        [&] { (void)igrf_field_itrf_nT(c, Eigen::Vector3d::Zero()); });
}

} // namespace

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_igrf14_vs_pyigrf14),
        cmocka_unit_test(test_igrf14_vs_ppigrf),
        cmocka_unit_test(test_igrf13_vs_pyigrf14),
        cmocka_unit_test(test_validity_span),
        cmocka_unit_test(test_interpolation_and_extrapolation),
        cmocka_unit_test(test_missing_file_names_path),
        cmocka_unit_test(test_malformed_tables),
        cmocka_unit_test(test_poles_are_finite_and_continuous),
        cmocka_unit_test(test_frames_consistency),
    };
    return cmocka_run_group_tests(tests, nullptr, nullptr);
}
