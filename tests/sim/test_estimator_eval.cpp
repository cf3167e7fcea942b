// The open-loop estimator evaluation (estimator_eval.hpp): reproducible from
// its seed, seeds independent, bad configurations refused, and the CLI's
// exit codes. The accuracy itself is checked by the golden replay
// (tests/unit/test_replay.c) and reported in docs/estimator.md.
#include <cmath>
#include <cstdio>
#include <stdexcept>
#include <string>

#include "adcs_sim/eval/estimator_eval.hpp"
#include "env_test_support.hpp"

using namespace adcs::sim;

namespace
{

EstimatorEvalConfig short_run()
{
    EstimatorEvalConfig c;
    c.duration_s = 900.0;
    c.settle_s = 120.0;
    return c;
}

void test_reproducible(void **)
{
    const EstimatorEvalConfig c = short_run();
    const EstimatorEvalResult a = run_estimator_eval(c), b = run_estimator_eval(c);
    assert_int_equal(a.steps, 901);
    assert_true(a.first_init_s >= 0.0);
    assert_true(a.sunlit_rms_deg == b.sunlit_rms_deg && a.max_deg == b.max_deg &&
                a.bias_rms_deg_s == b.bias_rms_deg_s);
    EstimatorEvalConfig c2 = c;
    c2.seed = 2;
    const EstimatorEvalResult d = run_estimator_eval(c2);
    assert_true(d.sunlit_rms_deg != a.sunlit_rms_deg);
    // A short sunlit run still tracks to the target.
    assert_true(a.sunlit_rms_deg < 1.0 && d.sunlit_rms_deg < 1.0);
}

void test_bad_config(void **)
{
    const auto expect_invalid = [](EstimatorEvalConfig c) {
        bool thrown = false;
        try {
            (void)run_estimator_eval(c);
        } catch (const std::invalid_argument &) {
            thrown = true;
        }
        assert_true(thrown);
    };
    EstimatorEvalConfig c = short_run();
    c.dt_s = 0.0;
    expect_invalid(c);
    c = short_run();
    c.truth_dt_s = 0.3;
    expect_invalid(c);
    c = short_run();
    c.altitude_m = 50e3;
    expect_invalid(c);
    c = short_run();
    c.mag_noise_nT = -1.0;
    expect_invalid(c);
    c = short_run();
    c.epoch_utc = "2027-02-30T00:00:00Z";
    expect_invalid(c);
}

int run(const std::string &args)
{
    return envtest::run_cli("estimate " + args).status;
}

void test_cli(void **)
{
    assert_int_equal(run("--help"), 0);
    assert_int_equal(run("--duration-s 60 --json"), 0);
    assert_int_equal(run("--dt-s 0"), 2);
    assert_int_equal(run("--runs 0"), 2);
    assert_int_equal(run("--epoch yesterday"), 2);
    assert_int_equal(run("--bogus"), 2);
}

} // namespace

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_reproducible),
        cmocka_unit_test(test_bad_config),
        cmocka_unit_test(test_cli),
    };
    return cmocka_run_group_tests(tests, nullptr, nullptr);
}
