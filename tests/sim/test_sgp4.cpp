// Golden tests of the TLE parser, SGP4/SDP4 and the TEME -> GCRF rotation.
//
// SGP4: every case and time step of the published verification set of
// Vallado et al. 2006 (tests/golden/sim/sgp4/SGP4-VER.TLE with the output of
// their C++ code, tcppver.out; provenance in tests/golden/sim/sgp4/README.md),
// and the same states from python-sgp4 2.27 at full double precision
// (python_sgp4_states.csv). tcppver.out prints 8 decimals of km and 9 of km/s,
// so agreement with it cannot be shown below 5e-9 km / 5e-10 km/s.
// TEME -> GCRF: against skyfield's TEME frame (teme_gcrs.csv). Every threshold
// sits just above the measured value (docs/models/sgp4.md) and far below the
// metre level that orbit initialisation needs.
#include "adcs_sim/dynamics/sgp4.hpp"
#include "adcs_sim/dynamics/teme.hpp"
#include "adcs_sim/env/time.hpp"
#include "adcs_sim/dynamics/tle.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <map>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

// cmocka last: its fail() macro would rewrite std::ios::fail in the headers.
// cmocka.h has no C++ linkage guard of its own.
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
extern "C" {
#include <cmocka.h>
}

using adcs::sim::parse_tle;
using adcs::sim::Sgp4;
using adcs::sim::Sgp4Status;
using adcs::sim::TleElements;
using adcs::sim::TleParseOptions;

namespace
{

const char *const kVerTle = "tests/golden/sim/sgp4/SGP4-VER.TLE";
const char *const kVerOut = "tests/golden/sim/sgp4/tcppver.out";
const char *const kTemeCsv = "tests/golden/sim/sgp4/teme_gcrs.csv";
const char *const kPyStates = "tests/golden/sim/sgp4/python_sgp4_states.csv";

struct VerCase {
    std::string line1, line2; // 69 columns each
    double start_min = 0, stop_min = 0, step_min = 0;
};

struct VerLine {
    double t_min;
    double r_km[3];
    double v_km_s[3];
};

std::string strip_cr(std::string s)
{
    while (!s.empty() && (s.back() == '\r' || s.back() == '\n')) {
        s.pop_back();
    }
    return s;
}

std::vector<VerCase> read_cases()
{
    std::ifstream in(kVerTle);
    assert_true(in.good());
    std::vector<VerCase> out;
    std::string l;
    std::string pending;
    while (std::getline(in, l)) {
        l = strip_cr(l);
        if (l.empty() || l[0] == '#') {
            continue;
        }
        if (l[0] == '1') {
            pending = l;
            continue;
        }
        assert_true(l[0] == '2' && !pending.empty() && l.size() > 69);
        VerCase c;
        c.line1 = pending.substr(0, 69);
        c.line2 = l.substr(0, 69);
        std::istringstream extra(l.substr(69));
        extra >> c.start_min >> c.stop_min >> c.step_min;
        assert_true(static_cast<bool>(extra));
        out.push_back(c);
        pending.clear();
    }
    return out;
}

// tcppver.out: "<satnum> xx" then lines whose first 7 fields are t, r, v.
std::vector<std::vector<VerLine>> read_expected()
{
    std::ifstream in(kVerOut);
    assert_true(in.good());
    std::vector<std::vector<VerLine>> out;
    std::string l;
    while (std::getline(in, l)) {
        l = strip_cr(l);
        if (l.find("xx") != std::string::npos) {
            out.emplace_back();
            continue;
        }
        VerLine v{};
        std::istringstream s(l);
        s >> v.t_min >> v.r_km[0] >> v.r_km[1] >> v.r_km[2] >> v.v_km_s[0] >> v.v_km_s[1] >>
            v.v_km_s[2];
        assert_true(static_cast<bool>(s));
        assert_false(out.empty());
        out.back().push_back(v);
    }
    return out;
}

// The output times of one case as the published driver produces them: t = 0
// first, then start, start + step, ... <= stop (0 not repeated), and stop
// itself when the steps do not land on it.
std::vector<double> case_times(const VerCase &c)
{
    std::vector<double> t{0.0};
    double ts = c.start_min;
    while (ts <= c.stop_min) {
        if (!(ts == 0.0 && c.start_min == 0.0)) {
            t.push_back(ts);
        }
        ts += c.step_min;
    }
    if (ts - c.stop_min < c.step_min - 1e-6) {
        t.push_back(c.stop_min);
    }
    return t;
}

// The expected end of each error case of the verification set: the satellite
// and the error code at the first time the published output leaves out
// (the comments in SGP4-VER.TLE and the discussion of the cases in Vallado
// et al. 2006).
// Angle between host_sim's and skyfield's GCRS positions [mas]; set from
// the measured residual (docs/models/sgp4.md).
constexpr double kTemeToleranceMas = 40.0;
// Against Orekit's TEME -> GCRF (same 1976/1980 models) [mas].
constexpr double kTemeOrekitToleranceMas = 0.05;

// Against python-sgp4 at full precision (|dr|, |dv| norms); set from the
// measured agreement (docs/models/sgp4.md).
constexpr double kPyToleranceKm = 1e-9;
constexpr double kPyToleranceKm_s = 1e-12;

// Output times beyond this are the long-arc case (20413 at 1.8e6 min).
constexpr double kLongArcMin = 1.0e5;

struct ExpectedError {
    long satnum;
    double t_min;
    Sgp4Status status;
};

void test_tle_checksums_of_verification_set(void **)
{
    // The error-code cases 33333..33335 carry edited elements without a
    // corrected checksum; every other case must pass the check.
    int bad = 0;
    for (const VerCase &c : read_cases()) {
        try {
            (void)parse_tle(c.line1, c.line2);
        } catch (const std::invalid_argument &e) {
            const TleElements el = parse_tle(c.line1, c.line2, TleParseOptions{false});
            assert_true(el.satnum >= 33333 && el.satnum <= 33335);
            assert_non_null(std::strstr(e.what(), "checksum"));
            ++bad;
        }
    }
    assert_int_equal(bad, 3);
}

void test_verification_set(void **)
{
    const std::vector<VerCase> cases = read_cases();
    const std::vector<std::vector<VerLine>> expected = read_expected();
    assert_int_equal(cases.size(), expected.size());

    double max_dr_near = 0, max_dv_near = 0, max_dr_deep = 0, max_dv_deep = 0;
    double max_dr_long = 0, max_dv_long = 0;
    long worst_r_sat = 0;
    double worst_r_t = 0;
    int n_near = 0, n_deep = 0, n_long = 0;
    std::vector<ExpectedError> errors;
    for (std::size_t k = 0; k < cases.size(); ++k) {
        const TleElements el = parse_tle(cases[k].line1, cases[k].line2, TleParseOptions{false});
        const Sgp4 sat(el);
        const std::vector<VerLine> &exp = expected[k];
        std::size_t next = 0;
        for (double t : case_times(cases[k])) {
            const adcs::sim::Sgp4Result res = sat.propagate(t);
            if (res.status != Sgp4Status::ok) {
                errors.push_back({el.satnum, t, res.status});
                // An error at epoch: the published driver repeats the previous
                // case's line there; otherwise the output simply ends.
                const std::size_t expected_left = (t == 0.0) ? 1u : 0u;
                if (exp.size() - next != expected_left) {
                    std::printf("sat %ld: error %d at t=%.8f but %zu published lines remain\n",
                                el.satnum, static_cast<int>(res.status), t, exp.size() - next);
                    fail();
                }
                next = exp.size();
                break;
            }
            assert_true(next < exp.size());
            const VerLine &e = exp[next++];
            assert_true(std::fabs(e.t_min - t) < 1e-6);
            double dr = 0, dv = 0;
            for (int i = 0; i < 3; ++i) {
                dr = std::max(dr, std::fabs(res.state.r_TEME_km[i] - e.r_km[i]));
                dv = std::max(dv, std::fabs(res.state.v_TEME_km_s[i] - e.v_km_s[i]));
            }
            if (std::fabs(t) > kLongArcMin) {
                ++n_long;
                max_dr_long = std::max(max_dr_long, dr);
                max_dv_long = std::max(max_dv_long, dv);
            } else if (sat.deep_space()) {
                ++n_deep;
                max_dv_deep = std::max(max_dv_deep, dv);
                if (dr > max_dr_deep) {
                    max_dr_deep = dr;
                    worst_r_sat = el.satnum;
                    worst_r_t = t;
                }
            } else {
                ++n_near;
                max_dr_near = std::max(max_dr_near, dr);
                max_dv_near = std::max(max_dv_near, dv);
            }
        }
        if (next != exp.size()) {
            std::printf("sat %ld: %zu published lines not reproduced\n", el.satnum,
                        exp.size() - next);
            fail();
        }
    }
    std::printf("SGP4 verification: near-Earth %d states, max |dr| %.3e km, max |dv| %.3e km/s\n",
                n_near, max_dr_near, max_dv_near);
    std::printf("SGP4 verification: deep-space %d states, max |dr| %.3e km (sat %ld, t %.1f min),"
                " max |dv| %.3e km/s\n",
                n_deep, max_dr_deep, worst_r_sat, worst_r_t, max_dv_deep);
    std::printf("SGP4 verification: long arc (|t| > %.0f min) %d states, max |dr| %.3e km,"
                " max |dv| %.3e km/s\n",
                kLongArcMin, n_long, max_dr_long, max_dv_long);
    for (const ExpectedError &e : errors) {
        std::printf("SGP4 verification: sat %ld error %d (%s) at t = %.8f min\n", e.satnum,
                    static_cast<int>(e.status), adcs::sim::to_string(e.status), e.t_min);
    }
    // Per-component thresholds (see the file comment): the print precision
    // (5e-9 km, 5e-10 km/s) plus rounding; 2e-7 km for the 3.5-year arc of
    // 20413, where double rounding of ~1e3 rad secular angles shows.
    assert_true(n_near == 158 && n_deep == 439 && n_long == 69);
    assert_true(max_dr_near < 1e-8);
    assert_true(max_dv_near < 1e-9);
    assert_true(max_dr_deep < 1e-8);
    assert_true(max_dv_deep < 1e-9);
    assert_true(max_dr_long < 2e-7);
    assert_true(max_dv_long < 1e-9);
    const std::vector<ExpectedError> published = {
        {22312, 494.2028672, Sgp4Status::mean_eccentricity_out_of_range},
        {28350, 1560.0, Sgp4Status::mean_eccentricity_out_of_range},
        {28872, 55.0, Sgp4Status::decayed},
        {29141, 440.0, Sgp4Status::decayed},
        {33333, 25.0, Sgp4Status::semi_latus_rectum_negative},
        {33334, 0.0, Sgp4Status::perturbed_eccentricity_out_of_range},
        {20413, 1844345.0, Sgp4Status::decayed},
    };
    assert_int_equal(errors.size(), published.size());
    for (std::size_t i = 0; i < published.size(); ++i) {
        assert_int_equal(errors[i].satnum, published[i].satnum);
        assert_true(std::fabs(errors[i].t_min - published[i].t_min) < 1e-6);
        assert_int_equal(static_cast<int>(errors[i].status), static_cast<int>(published[i].status));
    }
}

void test_verification_set_vs_python_sgp4(void **)
{
    // The same cases and times against python-sgp4 2.27 (Vallado's current
    // C++) at full double precision.
    std::map<long, TleElements> elements;
    for (const VerCase &c : read_cases()) {
        const TleElements el = parse_tle(c.line1, c.line2, TleParseOptions{false});
        elements.emplace(el.satnum, el); // 20413 appears twice with the same elements
    }
    std::ifstream in(kPyStates);
    assert_true(in.good());
    std::string l;
    double max_dr = 0, max_dv = 0;
    long worst_sat = 0;
    double worst_t = 0;
    int n_states = 0, n_errors = 0;
    while (std::getline(in, l)) {
        if (l.empty() || l[0] == '#' || l.rfind("satnum", 0) == 0) {
            continue;
        }
        std::vector<std::string> f;
        std::stringstream ss(l);
        std::string cell;
        while (std::getline(ss, cell, ',')) {
            f.push_back(cell);
        }
        const long satnum = std::stol(f[0]);
        const double t = std::stod(f[1]);
        const int code = std::stoi(f[2]);
        assert_true(elements.count(satnum) == 1);
        const adcs::sim::Sgp4Result res = Sgp4(elements.at(satnum)).propagate(t);
        assert_int_equal(static_cast<int>(res.status), code);
        if (code != 0) {
            ++n_errors;
            continue;
        }
        assert_int_equal(f.size(), 9);
        Eigen::Vector3d r, v;
        for (int i = 0; i < 3; ++i) {
            r[i] = std::stod(f[3 + i]);
            v[i] = std::stod(f[6 + i]);
        }
        const double dr = (res.state.r_TEME_km - r).norm();
        const double dv = (res.state.v_TEME_km_s - v).norm();
        if (dr > max_dr) {
            max_dr = dr;
            worst_sat = satnum;
            worst_t = t;
        }
        max_dv = std::max(max_dv, dv);
        ++n_states;
    }
    std::printf("vs python-sgp4: %d states, %d error codes matched, max |dr| %.3e km "
                "(sat %ld, t %.1f min), max |dv| %.3e km/s\n",
                n_states, n_errors, max_dr, worst_sat, worst_t, max_dv);
    assert_int_equal(n_states, 666);
    assert_int_equal(n_errors, 7);
    assert_true(max_dr < kPyToleranceKm);
    assert_true(max_dv < kPyToleranceKm_s);
}

// ---------------------------------------------------------------- TLE parser

const char *const kL1 = "1 00005U 58002B   00179.78495062  .00000023  00000-0  28098-4 0  4753";
const char *const kL2 = "2 00005  34.2682 348.7242 1859667 331.7664  19.3264 10.82419157413667";

// Expect parse_tle to throw std::invalid_argument whose message contains all
// of the given fragments.
void expect_parse_error(const std::string &l1, const std::string &l2,
                        std::initializer_list<const char *> fragments)
{
    try {
        (void)parse_tle(l1, l2);
    } catch (const std::invalid_argument &e) {
        for (const char *f : fragments) {
            if (std::strstr(e.what(), f) == nullptr) {
                std::printf("message '%s' lacks '%s'\n", e.what(), f);
                fail();
            }
        }
        return;
    }
    std::printf("no error for:\n%s\n%s\n", l1.c_str(), l2.c_str());
    fail();
}

std::string with_checksum(std::string line)
{
    line[68] = static_cast<char>('0' + adcs::sim::tle_checksum(line));
    return line;
}

void test_tle_fields(void **)
{
    const TleElements el =
        adcs::sim::parse_tle_text(std::string("VANGUARD 1\r\n") + kL1 + "\r\n" + kL2 + "\r\n");
    assert_string_equal(el.name.c_str(), "VANGUARD 1");
    assert_int_equal(el.satnum, 5);
    assert_int_equal(el.classification, 'U');
    assert_string_equal(el.intl_designator.c_str(), "58002B");
    assert_int_equal(el.epoch_year, 2000);
    // 2000 day 179.78495062 = JD(2000-01-01 00:00) 2451544.5 + 178.78495062.
    assert_true(el.epoch_utc_jd1 == 2451722.5); // 2000-06-27 00:00 UTC
    assert_true(std::fabs(el.epoch_utc_jd2 - 0.78495062) < 1e-15);
    assert_true(std::fabs(el.ndot_over_2_rev_day2 - 0.00000023) < 1e-20);
    assert_true(std::fabs(el.nddot_over_6_rev_day3) == 0.0);
    assert_true(std::fabs(el.bstar_per_earth_radii - 0.28098e-4) < 1e-18);
    assert_int_equal(el.element_set_number, 475);
    assert_true(el.inclination_deg == 34.2682);
    assert_true(el.raan_deg == 348.7242);
    assert_true(std::fabs(el.eccentricity - 0.1859667) < 1e-16);
    assert_true(el.arg_perigee_deg == 331.7664);
    assert_true(el.mean_anomaly_deg == 19.3264);
    assert_true(el.mean_motion_rev_day == 10.82419157);
    assert_int_equal(el.rev_number, 41366);

    // Two-digit years: 57..99 -> 19xx, 00..56 -> 20xx.
    std::string l1 = kL1;
    l1.replace(18, 2, "57");
    assert_int_equal(parse_tle(with_checksum(l1), kL2).epoch_year, 1957);
    l1.replace(18, 2, "56");
    assert_int_equal(parse_tle(with_checksum(l1), kL2).epoch_year, 2056);
    // Negative B*, packed exponent with explicit sign.
    l1 = kL1;
    l1.replace(53, 8, "-13525-3");
    assert_true(std::fabs(parse_tle(with_checksum(l1), kL2).bstar_per_earth_radii + 0.13525e-3) <
                1e-18);
    // Alpha-5 catalogue number: A0001 = 100001, Z9999 = 339999.
    std::string a1 = kL1, a2 = kL2;
    a1.replace(2, 5, "A0001");
    a2.replace(2, 5, "A0001");
    assert_int_equal(parse_tle(with_checksum(a1), with_checksum(a2)).satnum, 100001);
    a1.replace(2, 5, "Z9999");
    a2.replace(2, 5, "Z9999");
    assert_int_equal(parse_tle(with_checksum(a1), with_checksum(a2)).satnum, 339999);
}

void test_tle_errors(void **)
{
    std::string l1 = kL1, l2 = kL2;
    // Checksum.
    l2[68] = '0';
    expect_parse_error(kL1, l2, {"line 2", "column", "69", "checksum"});
    // Length.
    expect_parse_error(std::string(kL1).substr(0, 60), kL2, {"line 1", "69 columns"});
    // Line numbers swapped.
    expect_parse_error(kL2, kL1, {"line 1", "columns 1-2"});
    // Bad eccentricity digits.
    l2 = kL2;
    l2.replace(26, 7, "18596x7");
    expect_parse_error(kL1, with_checksum(l2),
                       {"line 2", "columns 27-33", "eccentricity", "18596x7"});
    // Inclination out of range.
    l2 = kL2;
    l2.replace(8, 8, "194.2682");
    expect_parse_error(kL1, with_checksum(l2), {"line 2", "columns 9-16", "inclination"});
    // Mean motion zero.
    l2 = kL2;
    l2.replace(52, 11, " 0.00000000");
    expect_parse_error(kL1, with_checksum(l2), {"columns 53-63", "mean motion"});
    // Catalogue numbers differ.
    l2 = kL2;
    l2.replace(2, 5, "00006");
    expect_parse_error(kL1, with_checksum(l2), {"line 2", "columns 3-7", "differs"});
    // Day of year 367 / 366 in a common year.
    l1 = kL1;
    l1.replace(20, 12, "367.00000000");
    expect_parse_error(with_checksum(l1), kL2, {"line 1", "columns 21-32", "day of year"});
    l1.replace(18, 14, "01366.00000000");
    expect_parse_error(with_checksum(l1), kL2, {"day of year outside 1..365"});
    // Malformed packed exponent.
    l1 = kL1;
    l1.replace(53, 8, " 28098*4");
    expect_parse_error(with_checksum(l1), kL2, {"columns 54-61", "B*"});
    // A field shifted into the blank separator column.
    l1 = kL1;
    l1[32] = '0';
    expect_parse_error(with_checksum(l1), kL2, {"line 1", "column 33", "blank"});
    // Non-ASCII byte.
    l1 = kL1;
    l1[40] = static_cast<char>(0xA0);
    expect_parse_error(l1, kL2, {"line 1", "column 41", "non-printable"});
    // Wrong number of lines in a text block.
    try {
        (void)adcs::sim::parse_tle_text(kL1);
        fail();
    } catch (const std::invalid_argument &e) {
        assert_non_null(std::strstr(e.what(), "2 or 3"));
    }
}

void test_tle_mutations_never_crash(void **)
{
    // Every column of both lines replaced by each of a set of characters, and
    // every truncation: parse_tle either succeeds or throws
    // std::invalid_argument (run under ASan/UBSan this also checks bounds).
    // A successful parse must initialise SGP4 or be rejected as out of domain.
    const char subst[] = {' ', '-', '+', '.', '0', '9', 'x', 'A', 'I', '\t', '\x7f', '\xff'};
    int parsed = 0, rejected = 0;
    for (int which = 0; which < 2; ++which) {
        for (std::size_t col = 0; col < 69; ++col) {
            for (char c : subst) {
                std::string l1 = kL1, l2 = kL2;
                std::string &l = (which == 0) ? l1 : l2;
                l[col] = c;
                try {
                    const TleElements el = parse_tle(l1, l2, TleParseOptions{false});
                    try {
                        (void)Sgp4(el).propagate(0.0);
                    } catch (const std::invalid_argument &) {
                    }
                    ++parsed;
                } catch (const std::invalid_argument &) {
                    ++rejected;
                }
            }
        }
        for (std::size_t len = 0; len < 69; ++len) {
            const std::string l1 = (which == 0) ? std::string(kL1).substr(0, len) : kL1;
            const std::string l2 = (which == 1) ? std::string(kL2).substr(0, len) : kL2;
            try {
                (void)parse_tle(l1, l2, TleParseOptions{false});
                fail();
            } catch (const std::invalid_argument &) {
                ++rejected;
            }
        }
    }
    std::printf("TLE mutations: %d parsed, %d rejected with std::invalid_argument\n", parsed,
                rejected);
    assert_true(parsed > 0 && rejected > 0);
}

// ---------------------------------------------------------------- SGP4 API

void test_sgp4_errors_and_options(void **)
{
    // Domain errors at initialisation.
    TleElements el = parse_tle(kL1, kL2);
    TleElements bad = el;
    bad.eccentricity = 1.0;
    try {
        const Sgp4 s(bad);
        fail();
    } catch (const std::invalid_argument &e) {
        assert_non_null(std::strstr(e.what(), "eccentricity"));
    }
    bad = el;
    bad.mean_motion_rev_day = std::nan("");
    try {
        const Sgp4 s(bad);
        fail();
    } catch (const std::invalid_argument &e) {
        assert_non_null(std::strstr(e.what(), "non-finite"));
    }
    // Decay reported by propagate_or_throw as Sgp4Error with the status
    // (28872, verification case: decayed at 55 min).
    const TleElements minotaur =
        parse_tle("1 28872U 05037B   05333.02012661  .25992681  00000-0  24476-3 0  1534",
                  "2 28872  96.4736 157.9986 0303955 244.0492 110.6523 16.46015938 10708");
    const Sgp4 sat(minotaur);
    (void)sat.propagate_or_throw(50.0);
    try {
        (void)sat.propagate_or_throw(55.0);
        fail();
    } catch (const adcs::sim::Sgp4Error &e) {
        assert_int_equal(static_cast<int>(e.status()), static_cast<int>(Sgp4Status::decayed));
        assert_true(e.tsince_min() == 55.0);
        assert_non_null(std::strstr(e.what(), "28872"));
        assert_non_null(std::strstr(e.what(), "decayed"));
    }
    // The decayed state itself is kept (below one Earth radius).
    const adcs::sim::Sgp4Result r = sat.propagate(55.0);
    assert_true(r.status == Sgp4Status::decayed);
    assert_true(r.state.r_TEME_km.norm() < 6378.135);
    // Repeated and out-of-order calls give identical results (the deep-space
    // integrator restarts from epoch): GEO case 28626.
    const Sgp4 geo(
        parse_tle("1 28626U 05008A   06176.46683397 -.00000205  00000-0  10000-3 0  2190",
                  "2 28626   0.0019 286.9433 0000335  13.7918  55.6504  1.00270176  4891"));
    const Eigen::Vector3d a = geo.propagate_or_throw(1440.0).r_TEME_km;
    (void)geo.propagate_or_throw(-2000.0);
    const Eigen::Vector3d b = geo.propagate_or_throw(1440.0).r_TEME_km;
    assert_true((a - b).norm() == 0.0);
    // WGS-84 constants: a different but close orbit (the TLE was fitted with
    // WGS-72, so this is only for studies); a few hundred metres at epoch.
    const Sgp4 s72(el);
    const Sgp4 s84(el, adcs::sim::Sgp4Gravity::wgs84);
    const double d =
        (s72.propagate_or_throw(0.0).r_TEME_km - s84.propagate_or_throw(0.0).r_TEME_km).norm();
    std::printf("WGS-84 vs WGS-72 at epoch (sat 5): %.3f km\n", d);
    assert_true(d > 1e-4 && d < 2.0);
    // AFSPC mode: case 23599 ("Lyddane bug at > 280.5 min", SGP4-VER.TLE)
    // agrees with the improved mode before the node wraps and departs after,
    // where only the improved mode reproduces the verification output.
    const TleElements ariane =
        parse_tle("1 23599U 95029B   06171.76535463  .00085586  12891-6  12956-2 0  2905",
                  "2 23599   6.9327   0.2849 5782022 274.4436  25.2425  4.47796565123555");
    const Sgp4 ar_i(ariane);
    const Sgp4 ar_a(ariane, adcs::sim::Sgp4Gravity::wgs72, adcs::sim::Sgp4Mode::afspc);
    const double d_before =
        (ar_i.propagate_or_throw(260.0).r_TEME_km - ar_a.propagate_or_throw(260.0).r_TEME_km)
            .norm();
    const double d_after =
        (ar_i.propagate_or_throw(460.0).r_TEME_km - ar_a.propagate_or_throw(460.0).r_TEME_km)
            .norm();
    std::printf("AFSPC vs improved mode (sat 23599): %.3e km at 260 min, %.3f km at 460 min\n",
                d_before, d_after);
    assert_true(d_before < 1e-6);
    assert_true(d_after > 0.1);
}

// ---------------------------------------------------------------- TEME -> GCRF

struct TemeRow {
    double tsince_min;
    adcs::sim::Instant tt;
    Eigen::Vector3d r_teme_km, v_teme_km_s, r_gcrs_km, v_gcrs_km_s;
    Eigen::Vector3d r_gcrf_orekit_km;
    std::string line1, line2;
};

std::vector<TemeRow> read_teme_rows()
{
    std::ifstream in(kTemeCsv);
    assert_true(in.good());
    std::vector<TemeRow> rows;
    std::string l;
    while (std::getline(in, l)) {
        if (l.empty() || l[0] == '#' || l.rfind("satnum", 0) == 0) {
            continue;
        }
        std::vector<std::string> f;
        std::stringstream ss(l);
        std::string cell;
        while (std::getline(ss, cell, ',')) {
            f.push_back(cell);
        }
        assert_int_equal(f.size(), 21);
        TemeRow r;
        r.tsince_min = std::stod(f[1]);
        r.tt.tt1 = std::stod(f[2]);
        r.tt.tt2 = std::stod(f[3]);
        for (int i = 0; i < 3; ++i) {
            r.r_teme_km[i] = std::stod(f[4 + i]);
            r.v_teme_km_s[i] = std::stod(f[7 + i]);
            r.r_gcrs_km[i] = std::stod(f[10 + i]);
            r.v_gcrs_km_s[i] = std::stod(f[13 + i]);
            r.r_gcrf_orekit_km[i] = std::stod(f[16 + i]);
        }
        r.line1 = f[19];
        r.line2 = f[20];
        rows.push_back(r);
    }
    assert_int_equal(rows.size(), 8);
    return rows;
}

constexpr double kMasPerRad = 180.0 / 3.14159265358979323846 * 3600.0e3;

void test_teme_to_gcrf_vs_skyfield(void **)
{
    double max_angle_mas = 0.0, max_dr_m = 0.0, max_dv_m_s = 0.0, max_orekit_mas = 0.0;
    for (const TemeRow &row : read_teme_rows()) {
        const Eigen::Matrix3d m = adcs::sim::dcm_gcrf_from_teme(row.tt);
        assert_true((m * m.transpose() - Eigen::Matrix3d::Identity()).norm() < 1e-15);
        assert_true(std::fabs(m.determinant() - 1.0) < 1e-15);
        const adcs::sim::OrbitStateN s =
            adcs::sim::teme_km_to_gcrf(row.r_teme_km, row.v_teme_km_s, row.tt);
        const Eigen::Vector3d r_ref_m = row.r_gcrs_km * 1000.0;
        const double dr = (s.r_N_m - r_ref_m).norm();
        const double angle = dr / r_ref_m.norm() * kMasPerRad;
        const double dv = (s.v_N_m_s - row.v_gcrs_km_s * 1000.0).norm();
        std::printf("TEME->GCRF vs skyfield: TT %.5f  |r| %8.1f km  dr %.3f m  (%.2f mas)  "
                    "dv %.2e m/s\n",
                    row.tt.tt1 + row.tt.tt2, r_ref_m.norm() / 1000.0, dr, angle, dv);
        const double dr_orekit = (s.r_N_m - row.r_gcrf_orekit_km * 1000.0).norm();
        max_orekit_mas = std::max(max_orekit_mas, dr_orekit / r_ref_m.norm() * kMasPerRad);
        max_angle_mas = std::max(max_angle_mas, angle);
        max_dr_m = std::max(max_dr_m, dr);
        max_dv_m_s = std::max(max_dv_m_s, dv);
    }
    std::printf("TEME->GCRF vs skyfield: max %.2f mas, max dr %.3f m, max dv %.2e m/s\n",
                max_angle_mas, max_dr_m, max_dv_m_s);
    assert_true(max_angle_mas < kTemeToleranceMas);
    // The same angle applied to a 7.7 km/s LEO velocity: 40 mas -> 1.5e-3 m/s.
    assert_true(max_dv_m_s < 2e-3);
    // Orekit's TEME is built on the same IAU 1976/1980 theory.
    std::printf("TEME->GCRF vs Orekit: max %.3f mas\n", max_orekit_mas);
    assert_true(max_orekit_mas < kTemeOrekitToleranceMas);
}

void test_orbit_state_from_tle(void **)
{
    // Whole chain (parse, SGP4 to the instant from TT via UTC, rotation)
    // against python-sgp4 + skyfield.
    double max_dr_m = 0.0;
    for (const TemeRow &row : read_teme_rows()) {
        const adcs::sim::OrbitStateN s =
            adcs::sim::orbit_state_from_tle(row.line1, row.line2, row.tt);
        const adcs::sim::OrbitStateN s2 =
            adcs::sim::orbit_state_from_sgp4(Sgp4(parse_tle(row.line1, row.line2)), row.tt);
        assert_true(s2.r_N_m == s.r_N_m && s2.v_N_m_s == s.v_N_m_s);
        const double dr = (s.r_N_m - row.r_gcrs_km * 1000.0).norm();
        const double angle = dr / s.r_N_m.norm() * kMasPerRad;
        max_dr_m = std::max(max_dr_m, dr);
        assert_true(angle < kTemeToleranceMas);
        assert_true((s.v_N_m_s - row.v_gcrs_km_s * 1000.0).norm() < 1e-2);
    }
    std::printf("orbit_state_from_tle vs python-sgp4 + skyfield: max dr %.3f m\n", max_dr_m);
    // Errors pass through: bad TLE, decay.
    try {
        (void)adcs::sim::orbit_state_from_tle(kL2, kL1, adcs::sim::Instant{2451723.5, 0.0});
        fail();
    } catch (const std::invalid_argument &) {
    }
    try {
        (void)adcs::sim::orbit_state_from_tle(
            "1 28872U 05037B   05333.02012661  .25992681  00000-0  24476-3 0  1534",
            "2 28872  96.4736 157.9986 0303955 244.0492 110.6523 16.46015938 10708",
            adcs::sim::instant_from_iso_utc("2005-11-29T01:30:00Z"));
        fail();
    } catch (const adcs::sim::Sgp4Error &e) {
        assert_true(e.status() == Sgp4Status::decayed);
    }
}

void test_teme_rotation_rate_is_negligible(void **)
{
    // |d(dcm)/dt r| by central differences over +-60 s, for a GEO radius: the
    // velocity error of rotating v with the matrix alone.
    const adcs::sim::Instant t{2460311.0, 0.5};
    const double h_d = 60.0 / 86400.0;
    const Eigen::Matrix3d mp = adcs::sim::dcm_gcrf_from_teme({t.tt1, t.tt2 + h_d});
    const Eigen::Matrix3d mm = adcs::sim::dcm_gcrf_from_teme({t.tt1, t.tt2 - h_d});
    const Eigen::Matrix3d rate = (mp - mm) / 120.0;    // [1/s]
    const double omega = rate.norm() / std::sqrt(2.0); // |omega| for a rotation rate
    const double dv_geo = omega * 42164e3;
    std::printf("TEME rotation rate w.r.t. GCRF: %.2e rad/s -> %.2e m/s at GEO radius\n", omega,
                dv_geo);
    assert_true(omega < 2e-11);
    assert_true(dv_geo < 1e-3);
}

} // namespace

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_tle_fields),
        cmocka_unit_test(test_tle_errors),
        cmocka_unit_test(test_tle_mutations_never_crash),
        cmocka_unit_test(test_tle_checksums_of_verification_set),
        cmocka_unit_test(test_verification_set),
        cmocka_unit_test(test_verification_set_vs_python_sgp4),
        cmocka_unit_test(test_sgp4_errors_and_options),
        cmocka_unit_test(test_teme_to_gcrf_vs_skyfield),
        cmocka_unit_test(test_orbit_state_from_tle),
        cmocka_unit_test(test_teme_rotation_rate_is_negligible),
    };
    return cmocka_run_group_tests(tests, nullptr, nullptr);
}
