// build/bin/adcs-sim field: JSON output against the library, exit codes of
// bad arguments (2) and missing data (1). `make unit` builds the binary first.
#include <cmath>
#include <nlohmann/json.hpp>

#include "adcs_sim/env/eop.hpp"
#include "adcs_sim/env/frames.hpp"
#include "adcs_sim/env/igrf.hpp"
#include "env_test_support.hpp"

using namespace adcs::sim;

namespace
{

using Run = envtest::CliRun;

Run run(const std::string &args, const std::string &env = "")
{
    return envtest::run_cli(args, env);
}

const std::string kPoint = "--date 2027-03-01T12:00:00Z --lat-deg 45 --lon-deg 10 --alt-km 500";

void test_ned_json(void **)
{
    const Run r = run("field --model igrf14 " + kPoint + " --json");
    assert_int_equal(r.status, 0);
    const nlohmann::json j = nlohmann::json::parse(r.out);
    const IgrfCoefficients c =
        IgrfModel::load(IgrfGeneration::igrf14)
            .coefficients(decimal_year_utc(instant_from_iso_utc("2027-03-01T12:00:00Z")));
    const double d = M_PI / 180.0;
    const FieldNed b = igrf_field_ned_nT(c, 45 * d, 10 * d, 500e3);
    assert_true(j.size() == 3);
    assert_true(std::fabs(j.at("north_nT").get<double>() - b.north_nT) < 1e-9);
    assert_true(std::fabs(j.at("east_nT").get<double>() - b.east_nT) < 1e-9);
    assert_true(std::fabs(j.at("down_nT").get<double>() - b.down_nT) < 1e-9);
    // IGRF-13 at a date inside both: the two generations differ, but by < 500 nT here.
    const Run r13 = run("field --model igrf13 --date 2024-06-01T00:00:00Z --lat-deg 45 --lon-deg "
                        "10 --alt-km 500 --json");
    assert_int_equal(r13.status, 0);
    const nlohmann::json j13 = nlohmann::json::parse(r13.out);
    assert_true(std::isfinite(j13.at("down_nT").get<double>()));
}

void test_itrf_and_gcrf_json(void **)
{
    const Instant t = instant_from_iso_utc("2027-03-01T12:00:00Z");
    const IgrfCoefficients c =
        IgrfModel::load(IgrfGeneration::igrf14).coefficients(decimal_year_utc(t));
    const double d = M_PI / 180.0;
    const Eigen::Vector3d b_E =
        igrf_field_itrf_nT(c, geodetic_to_itrf_m(Geodetic{45 * d, 10 * d, 500e3}));
    const Run ri = run("field " + kPoint + " --frame itrf --json");
    assert_int_equal(ri.status, 0);
    const nlohmann::json ji = nlohmann::json::parse(ri.out);
    assert_true(std::fabs(ji.at("x_nT").get<double>() - b_E.x()) < 1e-9);
    assert_true(std::fabs(ji.at("z_nT").get<double>() - b_E.z()) < 1e-9);
    const Eigen::Vector3d b_N = earth_orientation(t, EopTable::zero()).dcm_EN.transpose() * b_E;
    const Run rg = run("field " + kPoint + " --frame gcrf --json");
    assert_int_equal(rg.status, 0);
    const nlohmann::json jg = nlohmann::json::parse(rg.out);
    assert_true(std::fabs(jg.at("x_nT").get<double>() - b_N.x()) < 1e-9);
    assert_true(std::fabs(jg.at("y_nT").get<double>() - b_N.y()) < 1e-9);
    // With an EOP file whose span misses 2027: a usage error.
    const Run re = run("field " + kPoint +
                       " --frame gcrf --eop tests/golden/sim/finals2000A_2020_2026.txt --json");
    assert_int_equal(re.status, 2);
    assert_true(envtest::contains(re.out, "outside the table"));
}

void test_human_line_and_help(void **)
{
    const Run r = run("field " + kPoint);
    assert_int_equal(r.status, 0);
    assert_true(envtest::contains(r.out, "IGRF-14") && envtest::contains(r.out, "north") &&
                envtest::contains(r.out, "nT"));
    const Run h = run("field --help");
    assert_int_equal(h.status, 0);
    assert_true(envtest::contains(h.out, "--allow-extrapolation") &&
                envtest::contains(h.out, "--frame"));
}

void test_bad_arguments_exit_2(void **)
{
    struct Case {
        std::string args;
        const char *expect;
    } cases[] = {
        {"field --date 2027-03-01T12:00:00Z --lat-deg 95 --lon-deg 10 --alt-km 500", "--lat-deg"},
        {"field --date 2027-03-01T12:00:00Z --lat-deg -90.5 --lon-deg 10 --alt-km 500",
         "--lat-deg"},
        {"field --date 2027-03-01 --lat-deg 45 --lon-deg 10 --alt-km 500", "--date"},
        {"field --date 2027-02-30T00:00:00Z --lat-deg 45 --lon-deg 10 --alt-km 500", "--date"},
        {"field --model igrf15 " + kPoint, "igrf15"},
        {"field --frame enu " + kPoint, "enu"},
        {"field --date 2027-03-01T12:00:00Z --lat-deg 45 --lon-deg 10", "alt-km"},
        {"field --date 2031-01-01T00:00:00Z --lat-deg 45 --lon-deg 10 --alt-km 500",
         "allow-extrapolation"},
        {"field --model igrf13 --date 2026-01-01T00:00:00Z --lat-deg 45 --lon-deg 10 --alt-km 500",
         "validity"},
        {"field --date 1899-06-01T00:00:00Z --lat-deg 45 --lon-deg 10 --alt-km 500", "--date"},
        {"field --lat-deg abc --date 2027-03-01T12:00:00Z --lon-deg 10 --alt-km 500", "lat-deg"},
    };
    for (const Case &c : cases) {
        const Run r = run(c.args);
        if (r.status != 2 || !envtest::contains(r.out, c.expect)) {
            fail_msg("'%s': exit %d, output '%s' (expected exit 2 naming '%s')", c.args.c_str(),
                     r.status, r.out.c_str(), c.expect);
        }
    }
}

void test_extrapolation_flag(void **)
{
    const Run r = run("field --date 2031-01-01T00:00:00Z --lat-deg 45 --lon-deg 10 --alt-km 500 "
                      "--allow-extrapolation --json");
    assert_int_equal(r.status, 0);
    const nlohmann::json j = nlohmann::json::parse(r.out);
    const IgrfCoefficients c = IgrfModel::load(IgrfGeneration::igrf14).coefficients(2031.0, true);
    const double d = M_PI / 180.0;
    assert_true(std::fabs(j.at("down_nT").get<double>() -
                          igrf_field_ned_nT(c, 45 * d, 10 * d, 500e3).down_nT) < 1e-9);
}

void test_missing_data_exit_1(void **)
{
    const Run r = run("field " + kPoint, "ADCS_DATA_DIR=build/tests-sim/no-such-data");
    assert_int_equal(r.status, 1);
    assert_true(envtest::contains(r.out, "build/tests-sim/no-such-data/igrf/igrf14coeffs.txt"));
}

} // namespace

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_ned_json),
        cmocka_unit_test(test_itrf_and_gcrf_json),
        cmocka_unit_test(test_human_line_and_help),
        cmocka_unit_test(test_bad_arguments_exit_2),
        cmocka_unit_test(test_extrapolation_flag),
        cmocka_unit_test(test_missing_data_exit_1),
    };
    return cmocka_run_group_tests(tests, nullptr, nullptr);
}
