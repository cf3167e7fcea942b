#include "adcs_sim/estimator_eval.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <memory>
#include <stdexcept>

#include "adcs/messages.h"
#include "adcs/status.h"
#include "adcs.h"
#include "adcs_sim/attitude.hpp"
#include "adcs_sim/calibrated_sensors.hpp"
#include "adcs_sim/random.hpp"
#include "adcs_sim/world.hpp"

namespace adcs::sim
{
namespace
{

constexpr double kDeg = 3.14159265358979323846 / 180.0;

void validate(const EstimatorEvalConfig &c, int &substeps)
{
    auto bad = [](const std::string &what) {
        throw std::invalid_argument("estimator eval: " + what);
    };
    if (!(c.dt_s > 0.0) || c.dt_s > 10.0) {
        bad("dt_s must be in (0, 10] s");
    }
    if (!(c.truth_dt_s > 0.0) || c.truth_dt_s > c.dt_s) {
        bad("truth_dt_s must be in (0, dt_s]");
    }
    const double n = std::round(c.dt_s / c.truth_dt_s);
    if (std::fabs(n * c.truth_dt_s - c.dt_s) > 1e-9 * c.dt_s) {
        bad("truth_dt_s must divide dt_s");
    }
    substeps = static_cast<int>(n);
    if (!(c.duration_s > 0.0) || c.duration_s > 30.0 * 86400.0) {
        bad("duration_s must be in (0, 30 days]");
    }
    if (!(c.altitude_m >= 200e3 && c.altitude_m <= 2000e3)) {
        bad("altitude_m must be within 200-2000 km");
    }
    if (!(c.inertia_diag_kg_m2.minCoeff() > 0.0)) {
        bad("inertia must be positive");
    }
    if (c.gyro_arw_deg_s_sqrt_hz < 0.0 || c.gyro_bias_rw_rad_s_sqrt_s < 0.0 ||
        c.mag_noise_nT < 0.0 || c.diode_noise_rel < 0.0 || c.gps_noise_m < 0.0 ||
        c.gyro_lsb_deg_s < 0.0 || c.mag_lsb_nT < 0.0) {
        bad("noise figures must be >= 0");
    }
    if (c.settle_s < 0.0) {
        bad("settle_s must be >= 0");
    }
    if (!(c.mag_scale.minCoeff() > 0.0) || !c.mag_bias_nT.allFinite()) {
        bad("mag_scale must be > 0 and mag_bias_nT finite");
    }
    for (double d : c.diode_scale) {
        if (!(d > 0.0)) {
            bad("diode_scale must be > 0");
        }
    }
    if (!(c.diode_tilt_deg >= 0.0 && c.diode_tilt_deg < 45.0)) {
        bad("diode_tilt_deg must be in [0, 45) deg");
    }
    if (!(c.coil_coupling_nT_per_Am2 >= 0.0) || !(c.point_settle_s >= 0.0)) {
        bad("coil_coupling_nT_per_Am2 and point_settle_s must be >= 0");
    }
}

// The pointing statistics of a list of errors [deg] with their sunlit flags.
PointingStats pointing_stats(std::vector<double> e, const std::vector<bool> &sunlit)
{
    PointingStats st;
    st.steps = static_cast<int>(e.size());
    if (e.empty()) {
        return st;
    }
    double sum = 0.0, sum2 = 0.0, sun2 = 0.0, ecl2 = 0.0;
    int ecl = 0;
    for (std::size_t i = 0; i < e.size(); ++i) {
        sum += e[i];
        sum2 += e[i] * e[i];
        if (sunlit[i]) {
            sun2 += e[i] * e[i];
            st.sunlit_steps++;
        } else {
            ecl2 += e[i] * e[i];
            ecl++;
        }
    }
    const double n = static_cast<double>(e.size());
    st.mean_deg = sum / n;
    st.rms_deg = std::sqrt(sum2 / n);
    st.std_deg = std::sqrt(std::max(0.0, sum2 / n - st.mean_deg * st.mean_deg));
    st.sunlit_rms_deg = st.sunlit_steps > 0 ? std::sqrt(sun2 / st.sunlit_steps) : 0.0;
    st.eclipse_rms_deg = ecl > 0 ? std::sqrt(ecl2 / ecl) : 0.0;
    st.max_deg = *std::max_element(e.begin(), e.end());
    const auto idx = static_cast<std::size_t>(std::ceil(0.95 * n)) - 1u;
    std::nth_element(e.begin(), e.begin() + static_cast<long>(idx), e.end());
    st.p95_deg = e[idx];
    return st;
}

Eigen::Vector3d face_vector(const float f[3])
{
    Eigen::Vector3d v(static_cast<double>(f[0]), static_cast<double>(f[1]),
                      static_cast<double>(f[2]));
    return v.normalized();
}

// The firmware's attitude and gyro-bias estimate from its telemetry, in double.
void telemetry_estimate(const adcs_telemetry_t &t, Quat &q_BN, Eigen::Vector3d &bias_B_rad_s)
{
    for (int i = 0; i < 4; ++i) {
        q_BN[i] = static_cast<double>(t.q_BN[i]);
    }
    for (int i = 0; i < 3; ++i) {
        bias_B_rad_s[i] = static_cast<double>(t.gyro_bias_B_rad_s[i]);
    }
}

struct CsvFile {
    std::FILE *f = nullptr;
    CsvFile(const std::string &path, const char *header)
    {
        f = std::fopen(path.c_str(), "w");
        if (f == nullptr) {
            throw std::runtime_error("cannot write " + path);
        }
        std::fprintf(f, "%s\n", header);
    }
    ~CsvFile()
    {
        if (f != nullptr) {
            std::fclose(f);
        }
    }
    CsvFile(const CsvFile &) = delete;
    CsvFile &operator=(const CsvFile &) = delete;
};

} // namespace

EstimatorEvalResult run_estimator_eval(const EstimatorEvalConfig &c, const std::string &record_dir)
{
    int substeps = 1;
    validate(c, substeps);
    const auto wall0 = std::chrono::steady_clock::now();

    // Truth and environment: the one stepping path of the simulator (world.hpp):
    // full orbit dynamics (20x20 gravity, drag, SRP, Sun and Moon), the rigid
    // body with gravity-gradient, residual-dipole and coil torques, IGRF-14,
    // ERFA Sun, conical WGS84 shadow.
    WorldConfig wc;
    wc.epoch_utc = c.epoch_utc;
    wc.altitude_m = c.altitude_m;
    wc.inclination_deg = c.inclination_deg;
    wc.raan_deg = c.raan_deg;
    wc.true_anomaly_deg = c.arg_lat_deg;
    wc.inertia_diag_kg_m2 = c.inertia_diag_kg_m2;
    wc.residual_dipole_A_m2 = c.residual_dipole_A_m2;
    wc.omega0_deg_s = c.omega0_deg_s;
    wc.gyro_bias0_deg_s = c.gyro_bias0_deg_s;
    wc.gyro_bias_rw_rad_s_sqrt_s = c.gyro_bias_rw_rad_s_sqrt_s;
    wc.truth_dt_s = c.truth_dt_s;
    wc.bias_walk_seed = derive_seed(c.seed, 0);
    World world(wc);
    // Sensors (calibrated_sensors.hpp), with the evaluation's optional simple errors.
    CalibratedSensorConfig sc;
    sc.gyro_arw_deg_s_sqrt_hz = c.gyro_arw_deg_s_sqrt_hz;
    sc.gyro_lsb_deg_s = c.gyro_lsb_deg_s;
    sc.mag_noise_nT = c.mag_noise_nT;
    sc.mag_lsb_nT = c.mag_lsb_nT;
    sc.diode_noise_rel = c.diode_noise_rel;
    sc.gps_noise_m = c.gps_noise_m;
    sc.mag_scale = c.mag_scale;
    sc.mag_bias_nT = c.mag_bias_nT;
    sc.diode_scale = c.diode_scale;
    sc.diode_tilt_deg = c.diode_tilt_deg;
    sc.coil_coupling_nT_per_Am2 = c.coil_coupling_nT_per_Am2;
    CalibratedSensors sensors(sc, c.seed);

    adcs_config_t cfg;
    adcs_config_default(&cfg);
    // The calibrated-sensor model has no Earth albedo: the on-board albedo model would
    // subtract light that is not there (ADCS_PARAM_ALBEDO_MODEL = 1 turns it on, for a test).
    cfg.albedo_model = 0u;
    auto fw = std::make_unique<adcs_t>();
    if (adcs_init(fw.get(), &cfg) != ADCS_OK) {
        throw std::runtime_error("estimator eval: adcs_init refused the default configuration");
    }
    for (const auto &[id, value] : c.params) {
        adcs_command_t cmd{};
        adcs_command_ack_t ack{};
        cmd.opcode = ADCS_CMD_OPCODE_PARAM_SET;
        cmd.param_id = id;
        cmd.param_value = value;
        if (adcs_command(fw.get(), &cmd, &ack) != ADCS_OK || ack.result != ADCS_CMD_RESULT_OK) {
            throw std::invalid_argument("estimator eval: the firmware refused PARAM_SET " +
                                        std::to_string(id) + " = " +
                                        std::to_string(static_cast<double>(value)) + " (result " +
                                        std::to_string(ack.result) + ")");
        }
    }

    adcs_actuator_command_t act{}; // the command in force over the next interval

    std::unique_ptr<CsvFile> sensors_csv, truth_csv;
    if (!record_dir.empty()) {
        sensors_csv = std::make_unique<CsvFile>(
            record_dir + "/sensors.csv",
            "t_us,dt_s,mag_x_nT,mag_y_nT,mag_z_nT,gyro_x_rad_s,gyro_y_rad_s,gyro_z_rad_s,n_diodes,"
            "i1_uA,i2_uA,i3_uA,i4_uA,i5_uA,i6_uA,i7_uA,i8_uA,diode_valid_mask,gps_x_m,gps_y_m,gps_"
            "z_m,"
            "valid,fault,coil_on");
        truth_csv = std::make_unique<CsvFile>(
            record_dir + "/truth.csv",
            "t_us,q_w,q_x,q_y,q_z,bias_x_rad_s,bias_y_rad_s,bias_z_rad_s,sunlit");
    }

    std::unique_ptr<CsvFile> loop_csv;
    if (!record_dir.empty() && c.closed_loop) {
        loop_csv = std::make_unique<CsvFile>(
            record_dir + "/loop.csv",
            "t_s,mode,rate_deg_s,m_x_Am2,m_y_Am2,m_z_Am2,on_time_us,sun_face_err_deg,nadir_face_"
            "err_deg,sunlit,mag_cal_state,diode_cal_state,fault,est,att_err_deg,bias_err_deg_s,"
            "lvlh_err_deg,lvlh_rx_deg,lvlh_ry_deg,lvlh_rz_deg,w_rel_x_deg_s,w_rel_y_deg_s,"
            "w_rel_z_deg_s,point_damping");
    }

    EstimatorEvalResult res;
    ClosedLoopResult &loop = res.loop;
    std::vector<double> errors, sun_err, nadir_err;
    std::vector<bool> sun_lit, nadir_lit;
    double sum_sun = 0.0, sum_ecl = 0.0, sum_bias = 0.0, field_sum = 0.0;
    int saturated_steps = 0, last_mode = -1;
    double mode_entered_s = 0.0;
    const Eigen::Vector3d sun_face = face_vector(cfg.ctrl.sun_face_B);
    const Eigen::Vector3d nadir_face = face_vector(cfg.ctrl.nadir_face_B);
    const long n_steps = static_cast<long>(std::floor(c.duration_s / c.dt_s + 1e-9)) + 1;
    for (long k = 0; k < n_steps; ++k) {
        if (k > 0) {
            // The command of the previous step: DIPOLE for on_time_us, then off. A substep
            // partly inside the on-time gets the average dipole.
            const double on_s = act.mode == ADCS_COIL_MODE_DIPOLE
                                    ? static_cast<double>(act.on_time_us) * 1e-6
                                    : 0.0;
            const Eigen::Vector3d m_cmd(static_cast<double>(act.dipole_B_Am2[0]),
                                        static_cast<double>(act.dipole_B_Am2[1]),
                                        static_cast<double>(act.dipole_B_Am2[2]));
            for (int j = 0; j < substeps; ++j) {
                if (c.closed_loop) {
                    const double t0 = j * c.truth_dt_s;
                    const double frac = std::clamp((on_s - t0) / c.truth_dt_s, 0.0, 1.0);
                    world.set_dipole_B(frac * m_cmd);
                }
                world.step_truth();
            }
        }
        const double t_s = static_cast<double>(k) * c.dt_s;
        const WorldSample w = world.sample();
        const TruthState &s = w.x;
        const Eigen::Matrix3d &dcm_BN = w.dcm_BN;
        const Eigen::Vector3d &sun_B = w.sun_B;
        const Eigen::Vector3d &b_B_nT = w.b_B_nT;
        const double nu = w.shadow;
        // Coils still on at this sample: the previous command's on-time covers the interval.
        const bool coil_on = c.closed_loop && k > 0 && act.mode == ADCS_COIL_MODE_DIPOLE &&
                             static_cast<double>(act.on_time_us) * 1e-6 >= c.dt_s;
        const Eigen::Vector3d coil_m(static_cast<double>(act.dipole_B_Am2[0]),
                                     static_cast<double>(act.dipole_B_Am2[1]),
                                     static_cast<double>(act.dipole_B_Am2[2]));
        const adcs_sensor_packet_t p = sensors.sample(w, c.dt_s, coil_on, coil_m);
        if (coil_on) {
            loop.coil_on_samples++;
        }

        // Through the codec, as every transport does.
        std::uint8_t buf[ADCS_SENSOR_PACKET_MAX_SIZE];
        std::size_t len = 0;
        adcs_input_t in{};
        if (adcs_sensor_packet_encode(&p, buf, sizeof buf, &len) != ADCS_OK ||
            adcs_sensor_packet_decode(buf, len, &in.sensors) != ADCS_OK) {
            throw std::runtime_error("estimator eval: sensor packet failed the codec at t = " +
                                     std::to_string(t_s) + " s");
        }
        in.dt_s = k == 0 ? 0.0f : static_cast<float>(c.dt_s);
        adcs_output_t out{};
        if (adcs_step(fw.get(), &in, &out) != ADCS_OK) {
            throw std::runtime_error(
                "estimator eval: adcs_step failed at t = " + std::to_string(t_s) + " s");
        }
        res.steps++;

        const bool sunlit = nu > 0.5;
        if (c.closed_loop) {
            // The actuator command through the codec, as every transport carries it.
            std::uint8_t abuf[ADCS_ACTUATOR_COMMAND_MAX_SIZE];
            std::size_t alen = 0;
            if (adcs_actuator_command_encode(&out.actuator, abuf, sizeof abuf, &alen) != ADCS_OK ||
                adcs_actuator_command_decode(abuf, alen, &act) != ADCS_OK) {
                throw std::runtime_error(
                    "estimator eval: actuator command failed the codec at t = " +
                    std::to_string(t_s) + " s");
            }
            const double rate_deg_s = s.omega_BN_B_rad_s.norm() / kDeg;
            const int mode = static_cast<int>(out.telemetry.mode);
            if (k == 0) {
                loop.omega0_deg_s = rate_deg_s;
                loop.min_field_nT = loop.max_field_nT = b_B_nT.norm();
            }
            loop.min_field_nT = std::min(loop.min_field_nT, b_B_nT.norm());
            loop.max_field_nT = std::max(loop.max_field_nT, b_B_nT.norm());
            field_sum += b_B_nT.norm();
            if (loop.detumble_time_s < 0.0 && rate_deg_s < 1.0) {
                loop.detumble_time_s = t_s;
            }
            if (mode != last_mode) {
                if (last_mode == ADCS_ADCS_MODE_DETUMBLE && loop.detumble_end_s < 0.0) {
                    loop.detumble_end_s = t_s;
                }
                loop.modes.push_back(ModeEvent{t_s, mode});
                last_mode = mode;
                mode_entered_s = t_s;
            }
            if ((out.telemetry.fault & ADCS_ADCS_FAULT_ACTUATOR_SATURATED) != 0u) {
                saturated_steps++;
            }
            const Eigen::Vector3d nadir_B = -(dcm_BN * s.r_N_m).normalized();
            const double sun_e = std::acos(std::clamp(sun_face.dot(sun_B), -1.0, 1.0)) / kDeg;
            const double nadir_e = std::acos(std::clamp(nadir_face.dot(nadir_B), -1.0, 1.0)) / kDeg;
            if (t_s - mode_entered_s >= c.point_settle_s) {
                if (mode == ADCS_ADCS_MODE_SUN_POINT) {
                    sun_err.push_back(sun_e);
                    sun_lit.push_back(sunlit);
                } else if (mode == ADCS_ADCS_MODE_NADIR_POINT) {
                    nadir_err.push_back(nadir_e);
                    nadir_lit.push_back(sunlit);
                }
            }
            loop.final_rate_deg_s = rate_deg_s;
            loop.final_mode = mode;
            loop.mag_cal_state = static_cast<int>(out.telemetry.mag_cal_state);
            loop.diode_cal_state = static_cast<int>(out.telemetry.diode_cal_state);
            if (loop_csv) {
                Quat q_fw;
                Eigen::Vector3d bias_fw;
                telemetry_estimate(out.telemetry, q_fw, bias_fw);
                std::fprintf(loop_csv->f,
                             "%.1f,%d,%.6g,%.6g,%.6g,%.6g,%u,%.6g,%.6g,%d,%d,%d,%u,%u,%.6g,%.6g",
                             t_s, mode, rate_deg_s, static_cast<double>(act.dipole_B_Am2[0]),
                             static_cast<double>(act.dipole_B_Am2[1]),
                             static_cast<double>(act.dipole_B_Am2[2]),
                             static_cast<unsigned>(act.on_time_us), sun_e, nadir_e, sunlit ? 1 : 0,
                             loop.mag_cal_state, loop.diode_cal_state,
                             static_cast<unsigned>(out.telemetry.fault),
                             static_cast<unsigned>(out.telemetry.est),
                             quat_angle_between(s.q_BN, q_fw) / kDeg,
                             (bias_fw - s.gyro_bias_B_rad_s).norm() / kDeg);
                // The true attitude relative to the LVLH frame T (z_T nadir, y_T minus the
                // orbit normal): rotation vector of R_BT in body axes, and the body rate
                // relative to T (omega_TN = h / |r|^2).
                const Eigen::Vector3d h_N = s.r_N_m.cross(s.v_N_m_s);
                const Eigen::Vector3d z_T = -s.r_N_m.normalized();
                const Eigen::Vector3d y_T = -h_N.normalized();
                Eigen::Matrix3d dcm_TN;
                dcm_TN.row(0) = y_T.cross(z_T).transpose();
                dcm_TN.row(1) = y_T.transpose();
                dcm_TN.row(2) = z_T.transpose();
                const Eigen::AngleAxisd aa(dcm_BN * dcm_TN.transpose());
                const Eigen::Vector3d rv = aa.angle() * aa.axis() / kDeg;
                const Eigen::Vector3d w_rel =
                    (s.omega_BN_B_rad_s - dcm_BN * (h_N / s.r_N_m.squaredNorm())) / kDeg;
                std::fprintf(loop_csv->f, ",%.6g,%.6g,%.6g,%.6g,%.6g,%.6g,%.6g,%u\n",
                             aa.angle() / kDeg, rv[0], rv[1], rv[2], w_rel[0], w_rel[1], w_rel[2],
                             static_cast<unsigned>(fw->point_damping));
            }
        }
        if (sensors_csv) {
            const adcs_sensor_packet_t &q = in.sensors;
            std::fprintf(sensors_csv->f, "%llu,%.9g", static_cast<unsigned long long>(q.t_us),
                         static_cast<double>(in.dt_s));
            for (float v : q.mag_B_nT) {
                std::fprintf(sensors_csv->f, ",%.9g", static_cast<double>(v));
            }
            for (float v : q.gyro_B_rad_s) {
                std::fprintf(sensors_csv->f, ",%.9g", static_cast<double>(v));
            }
            std::fprintf(sensors_csv->f, ",%u", static_cast<unsigned>(q.n_diodes));
            for (float v : q.diode_current_uA) {
                std::fprintf(sensors_csv->f, ",%.9g", static_cast<double>(v));
            }
            std::fprintf(sensors_csv->f, ",%u", static_cast<unsigned>(q.diode_valid_mask));
            for (float v : q.gps_r_E_m) {
                std::fprintf(sensors_csv->f, ",%.9g", static_cast<double>(v));
            }
            std::fprintf(sensors_csv->f, ",%u,%u,%u\n", static_cast<unsigned>(q.valid),
                         static_cast<unsigned>(q.fault), q.coil_on ? 1u : 0u);
            std::fprintf(truth_csv->f, "%llu,%.12g,%.12g,%.12g,%.12g,%.12g,%.12g,%.12g,%d\n",
                         static_cast<unsigned long long>(q.t_us), s.q_BN[0], s.q_BN[1], s.q_BN[2],
                         s.q_BN[3], s.gyro_bias_B_rad_s[0], s.gyro_bias_B_rad_s[1],
                         s.gyro_bias_B_rad_s[2], sunlit ? 1 : 0);
        }

        if ((out.telemetry.est & ADCS_EST_FLAGS_INITIALISED) == 0u) {
            continue;
        }
        if (res.first_init_s < 0.0) {
            res.first_init_s = t_s;
        }
        if (t_s - res.first_init_s < c.settle_s) {
            continue;
        }
        Quat q_est;
        Eigen::Vector3d bias_est;
        telemetry_estimate(out.telemetry, q_est, bias_est);
        const double e_deg = quat_angle_between(s.q_BN, q_est) / kDeg;
        errors.push_back(e_deg);
        sum_bias += (bias_est - s.gyro_bias_B_rad_s).squaredNorm();
        if (sunlit) {
            sum_sun += e_deg * e_deg;
            res.sunlit_steps++;
        } else {
            sum_ecl += e_deg * e_deg;
            res.eclipse_steps++;
        }
        res.innov_rejected = out.telemetry.innov_rejected;
        res.sensor_rejected = out.telemetry.sensor_rejected;
    }
    if (!errors.empty()) {
        res.sunlit_rms_deg = res.sunlit_steps > 0 ? std::sqrt(sum_sun / res.sunlit_steps) : 0.0;
        res.eclipse_rms_deg = res.eclipse_steps > 0 ? std::sqrt(sum_ecl / res.eclipse_steps) : 0.0;
        res.bias_rms_deg_s = std::sqrt(sum_bias / static_cast<double>(errors.size())) / kDeg;
        res.max_deg = *std::max_element(errors.begin(), errors.end());
        const auto idx =
            static_cast<std::size_t>(std::ceil(0.95 * static_cast<double>(errors.size()))) - 1u;
        std::nth_element(errors.begin(), errors.begin() + static_cast<long>(idx), errors.end());
        res.p95_deg = errors[idx];
    }
    if (c.closed_loop) {
        for (int i = 0; i < 3; ++i) {
            adcs_command_t cmd{};
            adcs_command_ack_t ack{};
            cmd.opcode = ADCS_CMD_OPCODE_PARAM_GET;
            cmd.param_id = static_cast<std::uint16_t>(ADCS_PARAM_RESIDUAL_DIPOLE_EST_X + i);
            if (adcs_command(fw.get(), &cmd, &ack) == ADCS_OK && ack.result == ADCS_CMD_RESULT_OK) {
                loop.residual_dipole_est_Am2[i] = static_cast<double>(ack.value);
            }
        }
    }
    if (c.closed_loop && res.steps > 0) {
        loop.mean_field_nT = field_sum / res.steps;
        loop.saturated_fraction = static_cast<double>(saturated_steps) / res.steps;
        loop.sun = pointing_stats(sun_err, sun_lit);
        loop.nadir = pointing_stats(nadir_err, nadir_lit);
    }
    res.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
    return res;
}

} // namespace adcs::sim
