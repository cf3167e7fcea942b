// LCM: the generated types against the protocol structs, the publisher over
// UDP multicast on loopback, the log reader on logs written with LCM's log API,
// `adcs-sim lcm-log read` (exit codes, JSON), and a SIL run recorded by
// lcm-logger and read back against its timeseries.csv.
#include <cmath>
#include <csignal>
#include <filesystem>
#include <lcm/lcm-cpp.hpp>
#include <nlohmann/json.hpp>
#include <unistd.h>

#include "adcs_lcm/support.hpp"
#include "adcs_sim/eval/lcm_telemetry.hpp"
#include "env_test_support.hpp"

using namespace adcs::sim;

namespace
{

// A multicast URL on loopback with a port of this process, so concurrent test
// runs (other worktrees) do not hear each other.
std::string loopback_url()
{
    const int port = 20000 + static_cast<int>(getpid() % 20000);
    return "udpm://239.255.76.67:" + std::to_string(port) + "?ttl=0";
}

adcs_telemetry_t sample_telemetry(std::uint32_t step)
{
    adcs_telemetry_t t{};
    t.t_us = 1790000000000000ull + step * 100000ull;
    t.step = step;
    t.mode = ADCS_ADCS_MODE_ESTIMATE;
    const double a = 0.1 * step; // rotation about z by a [rad]
    t.q_BN[0] = static_cast<float>(std::cos(a / 2));
    t.q_BN[3] = static_cast<float>(std::sin(a / 2));
    for (int i = 0; i < 3; ++i) {
        t.omega_BN_B_rad_s[i] = 0.01f * static_cast<float>(i + 1);
        t.gyro_bias_B_rad_s[i] = 1e-4f;
        t.dipole_B_Am2[i] = -0.05f;
    }
    for (int i = 0; i < 6; ++i) {
        t.cov_diag[i] = 1e-6f;
    }
    t.sun_B[0] = 1.0f;
    t.est = ADCS_EST_FLAGS_INITIALISED | ADCS_EST_FLAGS_SUN_VALID;
    t.mag_cal_state = ADCS_CAL_STATE_CONVERGED;
    t.mag_cal_progress_pct = 100;
    t.rx_rejected = 3000000000u; // above int32: mapped to int64
    return t;
}

template <typename T>
void write_event(lcm::LogFile &f, std::int64_t n, const std::string &channel, const T &msg)
{
    std::vector<std::uint8_t> buf(static_cast<size_t>(msg.getEncodedSize()));
    assert_int_equal(msg.encode(buf.data(), 0, static_cast<int>(buf.size())), buf.size());
    lcm::LogEvent ev;
    ev.eventnum = n;
    ev.timestamp = 1000 + n;
    ev.channel = channel;
    ev.datalen = static_cast<std::int32_t>(buf.size());
    ev.data = buf.data();
    assert_int_equal(f.writeEvent(&ev), 0);
}

// Generated conversion: every field of the protocol struct lands in the LCM type.
void test_to_lcm_fields(void **)
{
    const adcs_telemetry_t t = sample_telemetry(7);
    const adcs_lcm::telemetry_t l = adcs_lcm::to_lcm(t);
    assert_true(l.t_us == static_cast<std::int64_t>(t.t_us));
    assert_int_equal(l.step, 7);
    assert_int_equal(l.mode, ADCS_ADCS_MODE_ESTIMATE);
    assert_int_equal(adcs_lcm::telemetry_t::ADCS_MODE_ESTIMATE, ADCS_ADCS_MODE_ESTIMATE);
    assert_int_equal(adcs_lcm::telemetry_t::EST_FLAGS_SUN_VALID, ADCS_EST_FLAGS_SUN_VALID);
    assert_true(adcs_lcm::telemetry_t::SCHEMA_HASH == ADCS_SCHEMA_HASH);
    assert_int_equal(adcs_lcm::telemetry_t::MSG_ID, ADCS_MSG_TELEMETRY);
    for (int i = 0; i < 4; ++i) {
        assert_true(l.q_BN[i] == t.q_BN[i]);
    }
    assert_true(l.rx_rejected == 3000000000ll);
    assert_int_equal(l.est, t.est);
    // A count array keeps only its counted rows.
    adcs_sensor_packet_t s{};
    s.n_diodes = 3;
    for (int i = 0; i < 8; ++i) {
        s.diode_current_uA[i] = static_cast<float>(10 * i);
    }
    const adcs_lcm::sensor_packet_t ls = adcs_lcm::to_lcm(s);
    assert_int_equal(ls.n_diodes, 3);
    assert_int_equal(ls.diode_current_uA.size(), 3);
    assert_true(ls.diode_current_uA[2] == 20.0f);
    // JSON: bytes as numbers, NaN as null.
    adcs_lcm::estimate_t e{};
    e.mode = 5;
    e.sun_error_deg = std::nan("");
    const nlohmann::json j = adcs_lcm::to_json(e);
    assert_true(j.at("mode").get<int>() == 5);
    assert_true(j.at("sun_error_deg").is_number_float());
    assert_true(nlohmann::json::parse(j.dump()).at("sun_error_deg").is_null());
}

void test_attitude_angle(void **)
{
    const double id[4] = {1, 0, 0, 0};
    const double a = 30.0 * M_PI / 180.0;
    const double qz[4] = {std::cos(a / 2), 0, 0, std::sin(a / 2)};
    const double qzn[4] = {-qz[0], -qz[1], -qz[2], -qz[3]}; // same rotation
    assert_true(std::fabs(attitude_angle_deg(qz, id) - 30.0) < 1e-12);
    assert_true(std::fabs(attitude_angle_deg(qzn, id) - 30.0) < 1e-12);
    assert_true(std::fabs(attitude_angle_deg(qz, qz)) < 1e-12);
    const double qx[4] = {0, 1, 0, 0}; // 180 deg about x
    assert_true(std::fabs(attitude_angle_deg(qx, id) - 180.0) < 1e-12);
}

// The reader on a log written with LCM's log API: counts, types, last values,
// a channel of undecodable bytes, --all.
void test_read_log(void **)
{
    const std::string path = "build/tests-sim/test_lcm_read.lcmlog";
    {
        lcm::LogFile f(path, "w");
        assert_true(f.good());
        std::int64_t n = 0;
        for (std::uint32_t k = 0; k < 5; ++k) {
            write_event(f, n++, "ADCS_TELEMETRY", adcs_lcm::to_lcm(sample_telemetry(k)));
            adcs_lcm::truth_t tr{};
            tr.step = k;
            tr.t_s = 0.1 * k;
            tr.q_BN[0] = 1.0;
            tr.r_N_m[0] = 6.8e6 + k;
            write_event(f, n++, "ADCS_TRUTH", tr);
        }
        adcs_lcm::run_summary_t s{};
        s.steps = 5;
        s.json = R"({"realtime_factor":1234.5})";
        write_event(f, n++, "ADCS_SUMMARY", s);
        adcs_lcm::heartbeat_t hb{}; // a type with no channel of its own, on a foreign channel
        write_event(f, n++, "OTHER", hb);
        lcm::LogEvent ev;
        std::uint8_t junk[12] = {1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12};
        ev.eventnum = n++;
        ev.timestamp = 99;
        ev.channel = "JUNK";
        ev.datalen = sizeof junk;
        ev.data = junk;
        assert_int_equal(f.writeEvent(&ev), 0);
    }
    const LcmLog log = read_lcm_log(path, {"ADCS_TRUTH"});
    assert_int_equal(log.events, 13);
    assert_int_equal(log.channels.size(), 5);
    const LcmChannelLog &tm = log.channels.at("ADCS_TELEMETRY");
    assert_int_equal(tm.count, 5);
    assert_string_equal(tm.type.c_str(), "adcs_lcm.telemetry_t");
    assert_int_equal(tm.last.at("step").get<int>(), 4);
    assert_true(tm.last.at("q_BN").at(3).get<double>() ==
                static_cast<double>(sample_telemetry(4).q_BN[3]));
    assert_true(tm.all.empty());
    const LcmChannelLog &tr = log.channels.at("ADCS_TRUTH");
    assert_int_equal(tr.all.size(), 5);
    assert_true(tr.all[3].at("r_N_m").at(0).get<double>() == 6.8e6 + 3);
    assert_string_equal(log.channels.at("OTHER").type.c_str(), "adcs_lcm.heartbeat_t");
    assert_string_equal(log.channels.at("JUNK").type.c_str(), "unknown");
    assert_int_equal(log.channels.at("JUNK").undecoded, 1);
    assert_true(log.channels.at("JUNK").last.is_null());
    const nlohmann::json sj =
        nlohmann::json::parse(log.channels.at("ADCS_SUMMARY").last.at("json").get<std::string>());
    assert_true(sj.at("realtime_factor").get<double>() == 1234.5);

    // The CLI prints the same, as JSON.
    const envtest::CliRun r = envtest::run_cli("lcm-log read " + path + " --json --all '*'");
    assert_int_equal(r.status, 0);
    const nlohmann::json j = nlohmann::json::parse(r.out);
    assert_int_equal(j.at("events").get<int>(), 13);
    assert_int_equal(j.at("channels").at("ADCS_TELEMETRY").at("count").get<int>(), 5);
    assert_int_equal(j.at("channels").at("ADCS_TELEMETRY").at("messages").size(), 5);
    assert_true(j.at("schema_hash").get<std::uint32_t>() == ADCS_SCHEMA_HASH);
    const envtest::CliRun t = envtest::run_cli("lcm-log read " + path);
    assert_int_equal(t.status, 0);
    assert_true(envtest::contains(t.out, "ADCS_TELEMETRY    adcs_lcm.telemetry_t"));
}

void test_read_errors(void **)
{
    const std::string missing = "build/tests-sim/no_such.lcmlog";
    std::remove(missing.c_str());
    std::string msg = envtest::expect_throw<std::runtime_error>([&] { read_lcm_log(missing); });
    assert_true(envtest::contains(msg, missing));
    const std::string text = envtest::write_temp("test_lcm_not_a_log.txt", "hello, not a log\n");
    msg = envtest::expect_throw<std::runtime_error>([&] { read_lcm_log(text); });
    assert_true(envtest::contains(msg, "holds no event"));
    assert_int_equal(envtest::run_cli("lcm-log read " + missing).status, 2);
    assert_int_equal(envtest::run_cli("lcm-log read " + text).status, 2);
    assert_int_equal(envtest::run_cli("lcm-log").status, 2);
    assert_int_equal(envtest::run_cli("lcm-log read").status, 2);
}

void test_bad_url(void **)
{
    const std::string msg =
        envtest::expect_throw<std::invalid_argument>([] { LcmPublisher p("nosuch://x"); });
    assert_true(envtest::contains(msg, "nosuch://x"));
}

// The publisher over UDP multicast on loopback, heard by a subscriber in this
// process: every channel, the estimate's errors computed against the truth.
void test_publish_loopback(void **)
{
    const std::string url = loopback_url();
    lcm::LCM sub(url);
    assert_true(sub.good());
    struct Heard {
        std::map<std::string, int> n;
        adcs_lcm::estimate_t est{};
        adcs_lcm::truth_t truth{};
        adcs_lcm::run_summary_t summary{};
        void on(const lcm::ReceiveBuffer *rb, const std::string &ch)
        {
            ++n[ch];
            if (ch == "ADCS_ESTIMATE") {
                assert_int_equal(est.decode(rb->data, 0, static_cast<int>(rb->data_size)),
                                 rb->data_size);
            } else if (ch == "ADCS_TRUTH") {
                assert_int_equal(truth.decode(rb->data, 0, static_cast<int>(rb->data_size)),
                                 rb->data_size);
            } else if (ch == "ADCS_SUMMARY") {
                assert_int_equal(summary.decode(rb->data, 0, static_cast<int>(rb->data_size)),
                                 rb->data_size);
            }
        }
    } heard;
    sub.subscribe(".*", &Heard::on, &heard);

    LcmPublisher pub(url);
    const adcs_telemetry_t tm = sample_telemetry(3); // 0.3 rad about z, sun_B = +x
    adcs_sensor_packet_t sp{};
    adcs_actuator_command_t ac{};
    LcmStep s;
    s.step = 3;
    s.t_s = 0.3;
    s.t_us = static_cast<std::int64_t>(tm.t_us);
    s.sensors = &sp;
    s.actuator = &ac;
    s.telemetry = &tm;
    s.truth.sun_B[1] = 1.0; // 90 deg from the estimate
    s.truth.omega_BN_B_rad_s[2] = 0.5;
    s.truth.gyro_bias_B_rad_s[0] = 2e-4;
    pub.publish_step(s);
    pub.publish_summary(nlohmann::json{{"x", 1}}, 4);
    for (int i = 0; i < 40 && heard.n.size() < 6; ++i) {
        sub.handleTimeout(100);
    }
    assert_int_equal(heard.n.size(), 6);
    for (const auto &c : adcs_lcm::kChannels) {
        assert_int_equal(heard.n[c.name], 1);
        assert_int_equal(pub.counts().at(c.name), 1);
    }
    assert_true(std::fabs(heard.est.attitude_error_deg - 0.3 * 180.0 / M_PI) < 1e-5);
    assert_true(std::fabs(heard.est.sun_error_deg - 90.0) < 1e-9);
    assert_true(std::fabs(heard.est.omega_error_B_rad_s[2] - (0.03 - 0.5)) < 1e-7);
    assert_true(std::fabs(heard.est.gyro_bias_error_B_rad_s[0] - (1e-4 - 2e-4)) < 1e-9);
    assert_int_equal(heard.est.mode, ADCS_ADCS_MODE_ESTIMATE);
    assert_int_equal(heard.truth.step, 3);
    assert_int_equal(heard.summary.steps, 4);
    assert_string_equal(heard.summary.json.c_str(), R"({"x":1})");
}

// A short SIL run published on UDP multicast (loopback) while lcm-logger
// records it (paced with --lcm-realtime); the log read back must hold one message per step on every
// per-step channel, equal to the run's timeseries.csv row by row, and the
// summary; DIR/run.lcmlog (the run's own log) must hold the same.
void test_logger_run(void **)
{
    const std::string dir = "build/tests-sim/lcm_run";
    std::filesystem::remove_all(dir);
    std::filesystem::create_directories(dir);
    const std::string url = loopback_url();
    const std::string log = dir + "/logger.lcmlog";
    const pid_t logger = fork();
    assert_true(logger >= 0);
    if (logger == 0) {
        const std::string u = "--lcm-url=" + url;
        std::freopen("/dev/null", "w", stdout); // its "Logger exiting"
        execlp("lcm-logger", "lcm-logger", "-q", "-f", u.c_str(), log.c_str(),
               static_cast<char *>(nullptr));
        _exit(127);
    }
    // Handshake: probe messages until the logger has written one (it flushes
    // every 100 ms), so it is subscribed before the run starts.
    {
        lcm::LCM probe(url);
        assert_true(probe.good());
        adcs_lcm::heartbeat_t hb{};
        bool heard = false;
        for (int i = 0; i < 200 && !heard; ++i) {
            probe.publish("TEST_PROBE", &hb);
            usleep(50000);
            heard = std::filesystem::exists(log) && std::filesystem::file_size(log) > 0;
        }
        if (!heard) {
            kill(logger, SIGKILL);
            fail_msg("lcm-logger on %s wrote nothing within 10 s", url.c_str());
        }
    }
    // Paced at 20x real time: unpaced, the run outruns the logger's socket
    // buffer and the kernel drops datagrams (docs/lcm.md).
    const envtest::CliRun r =
        envtest::run_cli("run --duration-s 20 --no-plots --quiet --out " + dir + "/out --lcm '" +
                         url + "' --lcm-realtime 20 --json");
    usleep(300000); // the last datagrams reach the logger
    kill(logger, SIGINT);
    int st = 0;
    waitpid(logger, &st, 0);
    assert_int_equal(r.status, 0);
    assert_true(WIFEXITED(st) && WEXITSTATUS(st) == 0);

    const envtest::Csv csv = envtest::read_csv(dir + "/out/timeseries.csv");
    const size_t n = csv.rows.size();
    assert_true(n == 21); // steps at t = 0, 1, ..., 20 s
    std::ifstream sf(dir + "/out/summary.json");
    const nlohmann::json summary = nlohmann::json::parse(sf);
    assert_true(summary.at("realtime_factor").get<double>() < 21.0); // the pacing held it back
    const std::vector<std::string> per_step = {"ADCS_SENSORS", "ADCS_ACTUATOR", "ADCS_TELEMETRY",
                                               "ADCS_TRUTH", "ADCS_ESTIMATE"};
    for (const std::string &path : {log, dir + "/out/run.lcmlog"}) {
        const LcmLog l = read_lcm_log(path, {"*"});
        // the logger's log has the probes too
        assert_int_equal(l.channels.size(), path == log ? 7 : 6);
        for (const std::string &ch : per_step) {
            const LcmChannelLog &c = l.channels.at(ch);
            if (c.count != static_cast<std::int64_t>(n) || c.undecoded != 0) {
                fail_msg("%s: %s has %lld messages (%lld undecoded), timeseries.csv %zu rows",
                         path.c_str(), ch.c_str(), static_cast<long long>(c.count),
                         static_cast<long long>(c.undecoded), n);
            }
        }
        const LcmChannelLog &sm = l.channels.at("ADCS_SUMMARY");
        assert_int_equal(sm.count, 1);
        assert_int_equal(sm.last.at("steps").get<int>(), static_cast<int>(n));
        assert_true(nlohmann::json::parse(sm.last.at("json").get<std::string>()) == summary);
        const auto near = [](double a, double b) {
            return std::fabs(a - b) <= 1e-8 * std::max(1.0, std::fabs(b));
        };
        const auto f32 = [](const nlohmann::json &j) {
            return static_cast<float>(j.get<double>());
        };
        for (size_t i = 0; i < n; ++i) {
            const nlohmann::json &tr = l.channels.at("ADCS_TRUTH").all[i];
            const nlohmann::json &tm = l.channels.at("ADCS_TELEMETRY").all[i];
            const nlohmann::json &sp = l.channels.at("ADCS_SENSORS").all[i];
            const nlohmann::json &es = l.channels.at("ADCS_ESTIMATE").all[i];
            assert_int_equal(tr.at("step").get<long>(), static_cast<long>(i));
            assert_true(near(tr.at("t_s").get<double>(), csv.num(i, "t_s")));
            const char *q[4] = {"q_w", "q_x", "q_y", "q_z"};
            const char *eq[4] = {"est_q_w", "est_q_x", "est_q_y", "est_q_z"};
            for (int k = 0; k < 4; ++k) {
                assert_true(near(tr.at("q_BN").at(k).get<double>(), csv.num(i, q[k])));
                // float32 telemetry: exact through %.9g
                assert_true(f32(tm.at("q_BN").at(k)) == static_cast<float>(csv.num(i, eq[k])));
            }
            const char *sun[3] = {"sun_x_B", "sun_y_B", "sun_z_B"};
            const char *b[3] = {"b_x_B_nT", "b_y_B_nT", "b_z_B_nT"};
            const char *mag[3] = {"mag_x_nT", "mag_y_nT", "mag_z_nT"};
            for (int k = 0; k < 3; ++k) {
                assert_true(near(tr.at("sun_B").at(k).get<double>(), csv.num(i, sun[k])));
                assert_true(near(tr.at("b_B_nT").at(k).get<double>(), csv.num(i, b[k])));
                assert_true(f32(sp.at("mag_B_nT").at(k)) == static_cast<float>(csv.num(i, mag[k])));
            }
            assert_true(near(tr.at("shadow").get<double>(), csv.num(i, "shadow")));
            assert_int_equal(tm.at("mode").get<int>(), static_cast<int>(csv.num(i, "mode")));
            assert_int_equal(tm.at("est").get<int>(), static_cast<int>(csv.num(i, "est_flags")));
            const double e_csv = csv.num(i, "att_err_deg");
            if (std::isnan(e_csv)) {
                assert_true(es.at("attitude_error_deg").is_null() ||
                            std::isnan(es.at("attitude_error_deg").get<double>()));
            } else {
                assert_true(near(es.at("attitude_error_deg").get<double>(), e_csv));
            }
        }
    }
}

// The run's LCM options: bad URL, options without what they need, --lcm-log alone.
void test_run_options(void **)
{
    const std::string dir = "build/tests-sim/lcm_opts";
    std::filesystem::remove_all(dir);
    const std::string base = "run --duration-s 3 --no-plots --quiet ";
    envtest::CliRun r = envtest::run_cli(base + "--lcm nosuch://x");
    assert_int_equal(r.status, 2);
    assert_true(envtest::contains(r.out, "nosuch://x"));
    assert_int_equal(envtest::run_cli(base + "--lcm-realtime 5").status, 2);
    assert_int_equal(envtest::run_cli(base + "--lcm-log").status, 2);
    assert_int_equal(
        envtest::run_cli(base + "--lcm-log --out " + dir + " --lcm-realtime -1").status, 2);
    r = envtest::run_cli(base + "--lcm-log --out " + dir);
    assert_int_equal(r.status, 0);
    const LcmLog l = read_lcm_log(dir + "/run.lcmlog");
    assert_int_equal(l.channels.at("ADCS_TRUTH").count, 4);
    assert_int_equal(l.channels.at("ADCS_SUMMARY").count, 1);
}

} // namespace

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_to_lcm_fields), cmocka_unit_test(test_attitude_angle),
        cmocka_unit_test(test_read_log),      cmocka_unit_test(test_read_errors),
        cmocka_unit_test(test_bad_url),       cmocka_unit_test(test_publish_loopback),
        cmocka_unit_test(test_logger_run),    cmocka_unit_test(test_run_options),
    };
    return cmocka_run_group_tests(tests, nullptr, nullptr);
}
