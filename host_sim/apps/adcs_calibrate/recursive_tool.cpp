// adcs-calibrate recursive (recursive_tool.hpp).
#include "recursive_tool.hpp"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <memory>
#include <vector>

#include "adcs/status.h"
#include "adcs_sim/env/ephemeris.hpp"
#include "adcs_sim/env/time.hpp"
#include "calibration/diode_cal.h"
#include "calibration/mag_cal.h"
#include "csv.hpp"
#include "math/att_math.h"
#include "estimation/triad.h"
#include "models/albedo.h"

namespace adcs::calibrate
{

namespace
{

constexpr double kPi = 3.14159265358979323846;
constexpr double kDeg = kPi / 180.0;
constexpr double kGm = 3.986004418e14;
constexpr double kRe = 6378137.0;

double angle_deg(const double a[3], const double b[3])
{
    const double na = std::sqrt(a[0] * a[0] + a[1] * a[1] + a[2] * a[2]);
    const double nb = std::sqrt(b[0] * b[0] + b[1] * b[1] + b[2] * b[2]);
    const double c = (a[0] * b[0] + a[1] * b[1] + a[2] * b[2]) / (na * nb);
    return std::acos(std::max(-1.0, std::min(1.0, c))) / kDeg;
}

// Angle [deg] between unit quaternions (either sign).
double quat_angle_deg(const double p[4], const float q[4])
{
    double d = 0.0;
    for (int i = 0; i < 4; ++i) {
        d += p[i] * static_cast<double>(q[i]);
    }
    return 2.0 * std::acos(std::min(1.0, std::fabs(d))) / kDeg;
}

} // namespace

nlohmann::json run_recursive(const RecursiveOptions &o)
{
    const CsvTable mag = read_csv(o.dir + "/mag.csv"), gyro = read_csv(o.dir + "/gyro.csv"),
                   diodes = read_csv(o.dir + "/diodes.csv"),
                   ref = read_csv(o.dir + "/reference.csv");
    const std::size_t n = mag.rows.size();
    if (gyro.rows.size() != n || diodes.rows.size() != n || ref.rows.size() != n || n < 100) {
        throw InputError(o.dir + ": mag.csv, gyro.csv, diodes.csv and reference.csv must have " +
                         "the same number of rows (>= 100)");
    }
    nlohmann::json truth;
    {
        std::ifstream f(o.dir + "/truth.json");
        if (!f) {
            throw InputError(o.dir + "/truth.json: cannot open the file");
        }
        try {
            f >> truth;
        } catch (const std::exception &e) {
            throw InputError(o.dir + "/truth.json: " + e.what());
        }
    }
    const std::string epoch = truth.value("epoch_utc", std::string("2027-03-15T06:00:00Z"));
    const double alt = truth.contains("orbit") ? truth["orbit"].value("altitude_m", 420e3) : 420e3;
    const double period = 2.0 * kPi * std::sqrt(std::pow(kRe + alt, 3) / kGm);
    const adcs::sim::Instant t0 = adcs::sim::instant_from_iso_utc(epoch);

    // 1. Magnetometer calibration on the whole log (firmware solver).
    auto mc = std::make_unique<mag_cal_t>();
    mag_cal_reset(mc.get());
    const std::size_t cm[4] = {mag.index("mx_nT"), mag.index("my_nT"), mag.index("mz_nT"),
                               mag.index("bref_nT")};
    for (std::size_t k = 0; k < MAG_CAL_MAX_SAMPLES; ++k) {
        const std::size_t idx = n <= MAG_CAL_MAX_SAMPLES ? k : (k * n) / MAG_CAL_MAX_SAMPLES;
        if (idx >= n) {
            break;
        }
        const auto &r = mag.rows[idx];
        const float m[3] = {static_cast<float>(r[cm[0]]), static_cast<float>(r[cm[1]]),
                            static_cast<float>(r[cm[2]])};
        (void)mag_cal_add(mc.get(), m, static_cast<float>(r[cm[3]]));
    }
    mag_cal_params_t mp;
    mag_cal_report_t mrep;
    if (mag_cal_solve(mc.get(), &mp, &mrep) != ADCS_OK) {
        throw InputError(o.dir + "/mag.csv: magnetometer calibration refused: " +
                         mag_cal_status_name(mrep.status));
    }

    const std::size_t cg[3] = {gyro.index("gx_rad_s"), gyro.index("gy_rad_s"),
                               gyro.index("gz_rad_s")};
    const std::size_t cr[11] = {ref.index("q_w"),     ref.index("q_x"),     ref.index("q_y"),
                                ref.index("q_z"),     ref.index("bx_N_nT"), ref.index("by_N_nT"),
                                ref.index("bz_N_nT"), ref.index("sx_N"),    ref.index("sy_N"),
                                ref.index("sz_N"),    ref.index("shadow")};
    const bool have_r = ref.has("rx_N_m") && ref.has("ry_N_m") && ref.has("rz_N_m");
    const std::size_t crr[3] = {have_r ? ref.index("rx_N_m") : 0, have_r ? ref.index("ry_N_m") : 0,
                                have_r ? ref.index("rz_N_m") : 0};
    std::vector<std::size_t> ci;
    for (int j = 1; j <= 8 && diodes.has("i" + std::to_string(j)); ++j) {
        ci.push_back(diodes.index("i" + std::to_string(j)));
    }
    const std::size_t ct = mag.index("t_s");

    sun_sensor_config_t nominal;
    sun_sensor_config_default(&nominal);
    nominal.n_diodes = static_cast<uint8_t>(ci.size());
    sun_sensor_t ss;
    if (sun_sensor_init(&ss, &nominal) != ADCS_OK) {
        throw InputError(o.dir + "/diodes.csv: unusable number of diodes");
    }

    auto calibrated_mag = [&](std::size_t k, float out[3]) {
        const auto &r = mag.rows[k];
        const float m[3] = {static_cast<float>(r[cm[0]]), static_cast<float>(r[cm[1]]),
                            static_cast<float>(r[cm[2]])};
        mag_cal_apply(&mp, m, out);
    };

    // 2. TRIAD at the first sunlit sample with a good nominal sun vector.
    mekf_config_t mcfg;
    mekf_config_default(&mcfg);
    mekf_t att;
    (void)mekf_init(&att, &mcfg);
    std::size_t k0 = n;
    for (std::size_t k = 0; k < n && k0 == n; ++k) {
        float cur[8] = {0};
        for (std::size_t j = 0; j < ci.size(); ++j) {
            cur[j] = static_cast<float>(diodes.rows[k][ci[j]]);
        }
        sun_sensor_result_t sr;
        ss.eclipse = 0u;
        (void)sun_sensor_solve(&ss, cur, static_cast<uint8_t>(ci.size()), 0xFFu, &sr);
        if (sr.quality != SUN_QUALITY_GOOD || ref.rows[k][cr[10]] < 0.999) {
            continue;
        }
        float b[3], q[4], P[9];
        calibrated_mag(k, b);
        const float bN[3] = {static_cast<float>(ref.rows[k][cr[4]]),
                             static_cast<float>(ref.rows[k][cr[5]]),
                             static_cast<float>(ref.rows[k][cr[6]])};
        const float sN[3] = {static_cast<float>(ref.rows[k][cr[7]]),
                             static_cast<float>(ref.rows[k][cr[8]]),
                             static_cast<float>(ref.rows[k][cr[9]])};
        // Anchor on the magnetometer (the more accurate vector before calibration).
        if (triad_solve(b, bN, static_cast<float>(o.sigma_mag_deg * kDeg), sr.sun_B, sN,
                        static_cast<float>(5.0 * kDeg), static_cast<float>(10.0 * kDeg), q,
                        P) == ADCS_OK &&
            mekf_set_attitude(&att, q, P) == ADCS_OK) {
            k0 = k;
        }
    }
    if (k0 == n) {
        throw InputError(o.dir + ": no sunlit sample gives a TRIAD attitude");
    }

    // 3. The recursive filter.
    diode_cal_config_t dcfg;
    diode_cal_config_default(&dcfg);
    dcfg.sigma_mag_rad = static_cast<float>(o.sigma_mag_deg * kDeg);
    dcfg.albedo_model = (have_r && o.albedo_model) ? 1u : 0u;
    auto dc = std::make_unique<diode_cal_t>();
    if (diode_cal_start(dc.get(), &dcfg, &att, &nominal) != ADCS_OK) {
        throw InputError(o.dir + ": diode_cal_start refused the TRIAD attitude");
    }
    const bool have_truth = truth.contains("diodes") && truth["diodes"].is_array() &&
                            truth["diodes"].size() == ci.size();
    auto param_errors = [&](double &scale_pct, double &normal_deg) {
        scale_pct = 0.0;
        normal_deg = 0.0;
        for (std::size_t j = 0; j < ci.size(); ++j) {
            float nB[3], sc;
            (void)diode_cal_diode(dc.get(), static_cast<uint8_t>(j), nB, &sc, nullptr, nullptr);
            const auto &tj = truth["diodes"][j];
            const double tn[3] = {tj["normal_B"][0].get<double>(), tj["normal_B"][1].get<double>(),
                                  tj["normal_B"][2].get<double>()};
            const double en[3] = {nB[0], nB[1], nB[2]};
            scale_pct = std::max(
                scale_pct,
                100.0 * std::fabs(static_cast<double>(sc) / tj["scale_uA"].get<double>() - 1.0));
            normal_deg = std::max(normal_deg, angle_deg(tn, en));
        }
    };
    // The running calibration's sun vector on one row, as adcs-calibrate diodes evaluates
    // (rows with a current above 5 % of the scale, no residual, condition or eclipse gate),
    // without and with the on-board albedo correction at the filter's attitude.
    const std::size_t cs[3] = {diodes.index("sun_x_B"), diodes.index("sun_y_B"),
                               diodes.index("sun_z_B")};
    std::vector<double> err_raw, err_alb;
    auto eval_running = [&](const diode_cal_input_t &in, std::size_t k) {
        sun_sensor_config_t cal;
        mekf_t now;
        sun_sensor_t s;
        if (diode_cal_result(dc.get(), &cal, &now) != ADCS_OK) {
            return;
        }
        cal.max_residual = 1e6f;
        cal.max_condition = 1e6f;
        cal.eclipse_enter = 0.0f;
        cal.eclipse_exit = 1e-6f;
        if (sun_sensor_init(&s, &cal) != ADCS_OK) {
            return;
        }
        float cur[8] = {0}, mx = 0.0f, mean_c = 0.0f;
        for (std::size_t j = 0; j < ci.size(); ++j) {
            cur[j] = in.current[j];
            mx = std::max(mx, cur[j]);
            mean_c += cal.scale_uA[j] / static_cast<float>(ci.size());
        }
        if (!(mx > 0.05f * mean_c)) {
            return;
        }
        const double st[3] = {diodes.rows[k][cs[0]], diodes.rows[k][cs[1]], diodes.rows[k][cs[2]]};
        const uint8_t nd = static_cast<uint8_t>(ci.size());
        sun_sensor_result_t res;
        (void)sun_sensor_solve(&s, cur, nd, 0xFFu, &res);
        if (res.quality != SUN_QUALITY_INVALID) {
            const double e[3] = {res.sun_B[0], res.sun_B[1], res.sun_B[2]};
            err_raw.push_back(angle_deg(e, st));
        }
        if (!have_r) {
            return;
        }
        adcs_albedo_config_t ac = dcfg.albedo;
        float rB[3], sB[3], A[8][3];
        att_quat_rotate(now.q_BN, in.r_N, rB);
        att_quat_rotate(now.q_BN, in.sun_N, sB);
        if (adcs_albedo_vectors(&ac, rB, sB, static_cast<const float(*)[3]>(cal.normal_B), nd, A) !=
            ADCS_OK) {
            return;
        }
        const float kirr = in.irradiance_rel > 0.0f ? in.irradiance_rel : 1.0f;
        for (std::size_t j = 0; j < ci.size(); ++j) {
            cur[j] -= cal.scale_uA[j] * kirr * att_dot3(cal.normal_B[j], A[j]);
        }
        s.eclipse = 0u;
        (void)sun_sensor_solve(&s, cur, nd, 0xFFu, &res);
        if (res.quality != SUN_QUALITY_INVALID) {
            const double e[3] = {res.sun_B[0], res.sun_B[1], res.sun_B[2]};
            err_alb.push_back(angle_deg(e, st));
        }
    };
    nlohmann::json history = nlohmann::json::array();
    double conv_t = -1.0, next_report = 0.0, att_err_deg = 0.0;
    double conv_scale_pct = -1.0, conv_normal_deg = -1.0;
    const double t_start = mag.rows[k0][ct];
    int steps = 0, errors = 0;
    for (std::size_t k = k0 + 1; k < n; ++k) {
        diode_cal_input_t in{};
        const double t = mag.rows[k][ct];
        in.dt_s = static_cast<float>(t - mag.rows[k - 1][ct]);
        for (int i = 0; i < 3; ++i) {
            // Instantaneous rate samples at both ends: the trapezoid over (k-1, k].
            in.gyro_B_rad_s[i] =
                static_cast<float>(0.5 * (gyro.rows[k - 1][cg[i]] + gyro.rows[k][cg[i]]));
            in.mag_N[i] = static_cast<float>(ref.rows[k][cr[4 + i]]);
            in.sun_N[i] = static_cast<float>(ref.rows[k][cr[7 + i]]);
        }
        calibrated_mag(k, in.mag_B);
        in.mag_valid = 1u;
        const double d = adcs::sim::sun_position_gcrf_m(adcs::sim::add_seconds(t0, t)).norm() /
                         adcs::sim::kAstronomicalUnit_m;
        in.irradiance_rel = static_cast<float>(1.0 / (d * d));
        in.n_diodes = static_cast<uint8_t>(ci.size());
        in.valid_mask = 0xFFu;
        for (std::size_t j = 0; j < ci.size(); ++j) {
            in.current[j] = static_cast<float>(diodes.rows[k][ci[j]]);
        }
        if (have_r) {
            for (int i = 0; i < 3; ++i) {
                in.r_N[i] = static_cast<float>(ref.rows[k][crr[i]]);
            }
        }
        // The on-board shadow model decides; penumbra counts as eclipse.
        in.eclipse = ref.rows[k][cr[10]] < 0.999 ? 1u : 0u;
        if (diode_cal_step(dc.get(), &in) != ADCS_OK) {
            ++errors;
            continue;
        }
        ++steps;
        if (o.eval_from_s >= 0.0 && t >= o.eval_from_s) {
            eval_running(in, k);
        }
        const double orbits = (t - t_start) / period;
        if (conv_t < 0.0 && diode_cal_converged(dc.get())) {
            conv_t = t - t_start;
            if (have_truth) {
                param_errors(conv_scale_pct, conv_normal_deg);
            }
        }
        const double qt[4] = {ref.rows[k][cr[0]], ref.rows[k][cr[1]], ref.rows[k][cr[2]],
                              ref.rows[k][cr[3]]};
        att_err_deg = quat_angle_deg(qt, dc->att.q_BN);
        if (orbits >= next_report || k + 1 == n) {
            nlohmann::json h = {{"orbits", orbits},
                                {"progress_pct", diode_cal_progress_pct(dc.get())},
                                {"converged", diode_cal_converged(dc.get()) == 1},
                                {"attitude_err_deg", att_err_deg}};
            if (have_truth) {
                double s, nd;
                param_errors(s, nd);
                h["max_scale_err_pct"] = s;
                h["max_normal_err_deg"] = nd;
            }
            history.push_back(h);
            next_report += o.report_every_orbits;
        }
    }
    nlohmann::json j;
    j["orbit_period_s"] = period;
    j["steps"] = steps;
    j["step_errors"] = errors;
    j["mag_cal"] = {{"status", mag_cal_status_name(mrep.status)},
                    {"residual_rms_nT", mrep.residual_rms_nT}};
    j["converged"] = conv_t >= 0.0;
    j["converged_after_orbits"] = conv_t >= 0.0 ? conv_t / period : -1.0;
    j["diode_updates"] = dc->n_diode_updates;
    j["diode_gated"] = dc->n_diode_gated;
    j["final_attitude_err_deg"] = att_err_deg;
    j["diodes"] = nlohmann::json::array();
    for (std::size_t i = 0; i < ci.size(); ++i) {
        float nB[3], sc, sn, ssc;
        (void)diode_cal_diode(dc.get(), static_cast<uint8_t>(i), nB, &sc, &sn, &ssc);
        float az, el;
        diode_cal_azel_from_normal(nB, &az, &el);
        j["diodes"].push_back({{"scale", sc},
                               {"azimuth_rad", az},
                               {"elevation_rad", el},
                               {"sigma_scale", ssc},
                               {"sigma_normal_rad", sn}});
    }
    if (have_truth) {
        double s, nd;
        param_errors(s, nd);
        j["max_scale_err_pct"] = s;
        j["max_normal_err_deg"] = nd;
        j["at_convergence"] = {{"max_scale_err_pct", conv_scale_pct},
                               {"max_normal_err_deg", conv_normal_deg}};
    }
    j["history"] = history;
    j["albedo_model"] = dcfg.albedo_model == 1u;
    j["position_columns"] = have_r;
    if (o.eval_from_s >= 0.0) {
        auto stats = [](std::vector<double> v) {
            nlohmann::json r = {{"n", v.size()}};
            if (v.empty()) {
                return r;
            }
            double sum = 0.0, sum2 = 0.0;
            for (double x : v) {
                sum += x;
            }
            const double mean = sum / static_cast<double>(v.size());
            for (double x : v) {
                sum2 += (x - mean) * (x - mean);
            }
            std::sort(v.begin(), v.end());
            const std::size_t h = v.size() / 2;
            r["mean"] = mean;
            r["std"] = v.size() > 1 ? std::sqrt(sum2 / static_cast<double>(v.size() - 1)) : 0.0;
            r["median"] = v.size() % 2 == 1 ? v[h] : 0.5 * (v[h - 1] + v[h]);
            return r;
        };
        j["eval_running"] = {{"from_s", o.eval_from_s},
                             {"uncorrected", stats(err_raw)},
                             {"albedo_corrected", stats(err_alb)}};
    }
    return j;
}

} // namespace adcs::calibrate
