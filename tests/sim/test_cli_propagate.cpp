// build/bin/adcs-sim propagate: JSON output against the library, the three
// ways of giving the initial state, --help, and the exit codes of bad
// arguments (2) and runtime failures (1). `make unit` builds the binary first.
#include <cmath>
#include <cstdio>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>

#include "adcs_sim/dynamics/kepler.hpp"
#include "adcs_sim/dynamics/orbit_models.hpp"
#include "adcs_sim/dynamics/propagator.hpp"
#include "adcs_sim/env/time.hpp"
#include "env_test_support.hpp"

using namespace adcs::sim;

namespace
{

const char *kEop = "tests/golden/sim/finals2000A_2026-06.txt";

using Run = envtest::CliRun;

Run run(const std::string &args)
{
    return envtest::run_cli("propagate " + args);
}

const std::string kState = "--epoch 2026-06-01T00:00:00Z --r-eci-m "
                           "2243508.9630123866,5424004.954415504,3422864.6489867806 "
                           "--v-eci-m-s -6115.278796844911,-372.3431125212187,4599.5949916519885";

// The CLI prints what the library computes with the same settings.
void test_json_matches_library(void **)
{
    const Run r =
        run(kState + " --duration-s 3000 --gravity-degree 8 --srp off --eop " + kEop + " --json");
    assert_int_equal(r.status, 0);
    const nlohmann::json j = nlohmann::json::parse(r.out);
    OrbitForceConfig c;
    c.degree = 8;
    c.order = 8;
    c.srp = false;
    const Instant epoch = instant_from_iso_utc("2026-06-01T00:00:00Z");
    auto env =
        std::make_shared<EopEnvironment>(std::make_shared<const EopTable>(EopTable::load(kEop)));
    auto dyn = make_orbit_dynamics(epoch, c, env);
    OrbitVector x0;
    x0 << 2243508.9630123866, 5424004.954415504, 3422864.6489867806, -6115.278796844911,
        -372.3431125212187, 4599.5949916519885;
    OrbitPropagator p(*dyn, x0);
    const OrbitVector x = p.propagate_to(3000.0);
    for (int i = 0; i < 3; ++i) {
        assert_true(std::abs(j.at("r_eci_m")[i].get<double>() - x(i)) < 1e-6);
        assert_true(std::abs(j.at("v_eci_m_s")[i].get<double>() - x(3 + i)) < 1e-9);
    }
    assert_true(j.at("final_epoch_utc").get<std::string>() == "2026-06-01T00:50:00.000Z");
    assert_int_equal(j.at("force_models").size(), 3); // gravity, drag, third bodies
}

// --kepler gives the same as the Cartesian state it stands for.
void test_kepler_input(void **)
{
    const KeplerElements el{6798137.0,       0.0005,          51.6 * M_PI / 180,
                            30 * M_PI / 180, 40 * M_PI / 180, 10 * M_PI / 180};
    Eigen::Vector3d r, v;
    cartesian_from_kepler(el, 3.986004415e14, r, v);
    char cart[400];
    std::snprintf(cart, sizeof cart, "--r-eci-m %.17g,%.17g,%.17g --v-eci-m-s %.17g,%.17g,%.17g",
                  r.x(), r.y(), r.z(), v.x(), v.y(), v.z());
    const std::string common =
        " --epoch 2026-06-01T00:00:00Z --duration-s 600 --gravity-model j2 --drag off --srp "
        "off --third-body off --json";
    const Run a = run("--kepler 6798137,0.0005,51.6,30,40,10" + common);
    const Run b = run(std::string(cart) + common);
    assert_int_equal(a.status, 0);
    assert_int_equal(b.status, 0);
    const nlohmann::json ja = nlohmann::json::parse(a.out), jb = nlohmann::json::parse(b.out);
    for (int i = 0; i < 3; ++i) {
        assert_true(
            std::abs(ja.at("r_eci_m")[i].get<double>() - jb.at("r_eci_m")[i].get<double>()) < 1e-5);
    }
}

// A TLE: the initial state is SGP4's at the TLE epoch (no --epoch needed).
void test_tle_input(void **)
{
    const std::string l1 = "1 25544U 98067A   26152.00000000  .00016717  00000-0  10270-3 0  9003";
    const std::string l2 = "2 25544  51.6416 247.4627 0006703 130.5360 325.0288 15.50125391563533";
    const Run r = run("--tle-line1 '" + l1 + "' --tle-line2 '" + l2 + "' --duration-s 60 --eop " +
                      kEop + " --json");
    if (r.status != 0) {
        std::printf("%s\n", r.out.c_str());
    }
    assert_int_equal(r.status, 0);
    const nlohmann::json j = nlohmann::json::parse(r.out);
    assert_true(j.at("epoch_utc").get<std::string>() == "2026-06-01T00:00:00.000Z");
    const double rn =
        std::hypot(j.at("r0_eci_m")[0].get<double>(), j.at("r0_eci_m")[1].get<double>(),
                   j.at("r0_eci_m")[2].get<double>());
    assert_true(rn > 6.6e6 && rn < 6.9e6);
    // A wrong checksum is a usage error.
    const std::string bad = l1.substr(0, 68) + "0";
    assert_int_equal(
        run("--tle-line1 '" + bad + "' --tle-line2 '" + l2 + "' --duration-s 60").status, 2);
}

void test_exit_codes(void **)
{
    const std::string ok = kState + " --duration-s 10";
    assert_int_equal(run("--help").status, 0);
    assert_int_equal(run(ok).status, 0);
    const char *bad[] = {
        "--epoch 2026-06-01T00:00:00Z --duration-s 10", // no initial state
        "--epoch 2026-06-01T00:00:00Z --kepler 6.8e6,0.001,51.6,0,0,0 --r-eci-m 7e6,0,0 "
        "--v-eci-m-s 0,7.5e3,0 "
        "--duration-s 10", // two initial states
        "--epoch 2026-13-01T00:00:00Z --kepler 6.8e6,0.001,51.6,0,0,0 --duration-s 10",
        "--epoch 2026-06-01T00:00:00Z --r-eci-m 1,2 --v-eci-m-s 1,2,3 --duration-s 10",
        "--epoch 2026-06-01T00:00:00Z --kepler 6.8e6,0.001,51.6,0,0,0 --duration-s 10 "
        "--drag maybe",
        "--epoch 2026-06-01T00:00:00Z --kepler 6.8e6,0.001,51.6,0,0,0 --duration-s 10 "
        "--gravity-degree 90",
        "--epoch 2026-06-01T00:00:00Z --kepler 6.8e6,1.5,51.6,0,0,0 --duration-s 10",
        "--epoch 2026-06-01T00:00:00Z --kepler 6.8e6,0.001,51.6,0,0,0 --duration-s -5",
        "--epoch 2026-06-01T00:00:00Z --kepler 6.8e6,0.001,51.6,0,0,0 --duration-s 10 "
        "--mass-kg -1",
        "--epoch 2026-06-01T00:00:00Z --kepler 6.8e6,0.001,51.6,0,0,0 --duration-s 10 "
        "--gravity-model egm",
        "--epoch 2026-06-01T00:00:00Z --r-eci-m 1e3,0,0 --v-eci-m-s 0,7.5e3,0 --duration-s "
        "10", // inside the Earth
    };
    for (const char *b : bad) {
        const Run r = run(b);
        if (r.status != 2) {
            std::printf("expected exit 2 for '%s', got %d: %s\n", b, r.status, r.out.c_str());
        }
        assert_int_equal(r.status, 2);
        assert_true(r.out.find("adcs-sim:") != std::string::npos);
    }
    // A missing EOP file is a runtime failure.
    assert_int_equal(run(ok + " --eop /nonexistent/finals2000A.all").status, 1);
}

} // namespace

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_json_matches_library),
        cmocka_unit_test(test_kepler_input),
        cmocka_unit_test(test_tle_input),
        cmocka_unit_test(test_exit_codes),
    };
    return cmocka_run_group_tests(tests, nullptr, nullptr);
}
