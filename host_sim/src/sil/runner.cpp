// The SIL runner; runner.hpp and docs/sil.md.
#include "adcs_sim/sil/runner.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <limits>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include "adcs/frame.h"
#include "adcs/params.h"
#include "adcs_sim/calibrated_sensors.hpp"
#include "adcs_sim/random.hpp"
#include "adcs_sim/sil/fault_transport.hpp"
#include "adcs_sim/sil/lockstep.hpp"
#include "sil_models.hpp"

namespace adcs::sim::sil
{

RunObserver::~RunObserver() = default;

namespace
{

constexpr double kDeg = 3.14159265358979323846 / 180.0;
const double kNaN = std::numeric_limits<double>::quiet_NaN();

void make_dirs(const std::string &path)
{
    std::string cur;
    std::size_t start = 0;
    while (start <= path.size()) {
        const std::size_t slash = path.find('/', start);
        cur = path.substr(0, slash);
        if (!cur.empty()) {
            if (::mkdir(cur.c_str(), 0777) != 0 && errno != EEXIST) {
                throw std::runtime_error("cannot create folder " + cur + ": " +
                                         std::strerror(errno));
            }
        }
        if (slash == std::string::npos) {
            break;
        }
        start = slash + 1;
    }
}

double angle_deg(const Eigen::Vector3d &a, const Eigen::Vector3d &b)
{
    const double na = a.norm(), nb = b.norm();
    if (!(na > 0.0) || !(nb > 0.0)) {
        return kNaN;
    }
    // atan2 of |a x b| and a.b: accurate at small angles.
    return std::atan2(a.cross(b).norm(), a.dot(b)) / kDeg;
}

// Mean and standard deviation of a sample.
nlohmann::json stats(const std::vector<double> &v)
{
    if (v.empty()) {
        return {{"mean", nullptr}, {"std", nullptr}, {"n", 0}};
    }
    double s = 0.0;
    for (double x : v) {
        s += x;
    }
    const double mean = s / static_cast<double>(v.size());
    double ss = 0.0;
    for (double x : v) {
        ss += (x - mean) * (x - mean);
    }
    const double sd = v.size() > 1 ? std::sqrt(ss / static_cast<double>(v.size() - 1)) : 0.0;
    return {{"mean", mean}, {"std", sd}, {"n", v.size()}};
}

double rms(const std::vector<double> &v)
{
    double s = 0.0;
    for (double x : v) {
        s += x * x;
    }
    return v.empty() ? kNaN : std::sqrt(s / static_cast<double>(v.size()));
}

double percentile(std::vector<double> v, double p)
{
    if (v.empty()) {
        return kNaN;
    }
    const auto idx = static_cast<std::size_t>(std::ceil(p * static_cast<double>(v.size()))) - 1u;
    std::nth_element(v.begin(), v.begin() + static_cast<long>(idx), v.end());
    return v[idx];
}

nlohmann::json num_or_null(double v)
{
    return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr);
}

bool in_operations(int mode)
{
    return mode == ADCS_ADCS_MODE_SUN_POINT || mode == ADCS_ADCS_MODE_NADIR_POINT ||
           mode == ADCS_ADCS_MODE_ESTIMATE;
}

// Fast fixed-format CSV writing: the time series is the runner's largest cost
// after the dynamics, so fields go through one buffer and one fwrite per row.
class CsvWriter
{
  public:
    explicit CsvWriter(const std::string &path) : path_(path)
    {
        f_ = std::fopen(path.c_str(), "w");
        if (f_ == nullptr) {
            throw std::runtime_error("cannot write " + path + ": " + std::strerror(errno));
        }
    }
    ~CsvWriter()
    {
        if (f_ != nullptr) {
            std::fclose(f_);
        }
    }
    CsvWriter(const CsvWriter &) = delete;
    CsvWriter &operator=(const CsvWriter &) = delete;
    void header(const std::string &h) { std::fprintf(f_, "%s\n", h.c_str()); }
    void d(double v)
    {
        sep();
        n_ += static_cast<std::size_t>(std::snprintf(buf_ + n_, sizeof buf_ - n_, "%.9g", v));
    }
    void u(unsigned long long v)
    {
        sep();
        n_ += static_cast<std::size_t>(std::snprintf(buf_ + n_, sizeof buf_ - n_, "%llu", v));
    }
    void end_row()
    {
        buf_[n_++] = '\n';
        if (std::fwrite(buf_, 1, n_, f_) != n_) {
            throw std::runtime_error("cannot write " + path_);
        }
        n_ = 0;
        first_ = true;
    }
    void close()
    {
        if (f_ != nullptr && std::fclose(f_) != 0) {
            f_ = nullptr;
            throw std::runtime_error("cannot write " + path_);
        }
        f_ = nullptr;
    }

  private:
    void sep()
    {
        if (!first_) {
            buf_[n_++] = ',';
        }
        first_ = false;
    }
    std::string path_;
    std::FILE *f_ = nullptr;
    char buf_[8192] = {};
    std::size_t n_ = 0;
    bool first_ = true;
};

const char *kCsvHeader =
    "t_s,mode,q_w,q_x,q_y,q_z,w_x_deg_s,w_y_deg_s,w_z_deg_s,rate_deg_s,bias_x_deg_s,bias_y_deg_s,"
    "bias_z_deg_s,sun_x_B,sun_y_B,sun_z_B,shadow,b_x_B_nT,b_y_B_nT,b_z_B_nT,r_x_E_km,r_y_E_km,"
    "r_z_E_km,mag_x_nT,mag_y_nT,mag_z_nT,gyro_x_rad_s,gyro_y_rad_s,gyro_z_rad_s,i1_uA,i2_uA,i3_uA,"
    "i4_uA,i5_uA,i6_uA,i7_uA,i8_uA,diode_mask,valid,coil_on,est_q_w,est_q_x,est_q_y,est_q_z,"
    "est_w_x_rad_s,est_w_y_rad_s,est_w_z_rad_s,est_bias_x_rad_s,est_bias_y_rad_s,est_bias_z_rad_s,"
    "est_sun_x_B,est_sun_y_B,est_sun_z_B,est_flags,fault,mag_cal_state,mag_cal_pct,diode_cal_state,"
    "diode_cal_pct,cov_att_x_rad2,cov_att_y_rad2,cov_att_z_rad2,cmd_mode,cmd_dipole_x_Am2,"
    "cmd_dipole_y_Am2,cmd_dipole_z_Am2,on_time_us,dipole_x_Am2,dipole_y_Am2,dipole_z_Am2,"
    "att_err_deg,sun_err_deg,point_err_deg";

void write_row(CsvWriter &w, const StepRecord &r)
{
    const WorldSample &s = r.truth;
    const adcs_sensor_packet_t &p = r.sensors;
    const adcs_telemetry_t &t = r.telemetry;
    w.d(r.t_s);
    w.u(static_cast<unsigned>(t.mode));
    for (int i = 0; i < 4; ++i) {
        w.d(s.x.q_BN[i]);
    }
    for (int i = 0; i < 3; ++i) {
        w.d(s.x.omega_BN_B_rad_s[i] / kDeg);
    }
    w.d(r.rate_deg_s);
    for (int i = 0; i < 3; ++i) {
        w.d(s.x.gyro_bias_B_rad_s[i] / kDeg);
    }
    for (int i = 0; i < 3; ++i) {
        w.d(s.sun_B[i]);
    }
    w.d(s.shadow);
    for (int i = 0; i < 3; ++i) {
        w.d(s.b_B_nT[i]);
    }
    for (int i = 0; i < 3; ++i) {
        w.d(s.r_E_m[i] * 1e-3);
    }
    for (float v : p.mag_B_nT) {
        w.d(static_cast<double>(v));
    }
    for (float v : p.gyro_B_rad_s) {
        w.d(static_cast<double>(v));
    }
    for (int j = 0; j < 8; ++j) {
        w.d(j < p.n_diodes ? static_cast<double>(p.diode_current_uA[j]) : 0.0);
    }
    w.u(p.diode_valid_mask);
    w.u(p.valid);
    w.u(p.coil_on ? 1u : 0u);
    for (float v : t.q_BN) {
        w.d(static_cast<double>(v));
    }
    for (float v : t.omega_BN_B_rad_s) {
        w.d(static_cast<double>(v));
    }
    for (float v : t.gyro_bias_B_rad_s) {
        w.d(static_cast<double>(v));
    }
    for (float v : t.sun_B) {
        w.d(static_cast<double>(v));
    }
    w.u(t.est);
    w.u(t.fault);
    w.u(static_cast<unsigned>(t.mag_cal_state));
    w.u(t.mag_cal_progress_pct);
    w.u(static_cast<unsigned>(t.diode_cal_state));
    w.u(t.diode_cal_progress_pct);
    for (int i = 0; i < 3; ++i) {
        w.d(static_cast<double>(t.cov_diag[i]));
    }
    w.u(static_cast<unsigned>(r.actuator.mode));
    for (float v : r.actuator.dipole_B_Am2) {
        w.d(static_cast<double>(v));
    }
    w.u(r.actuator.on_time_us);
    for (int i = 0; i < 3; ++i) {
        w.d(r.dipole_B_Am2[i]);
    }
    w.d(r.attitude_error_deg);
    w.d(r.sun_error_deg);
    w.d(r.pointing_error_deg);
    w.end_row();
}

// The plots: tools/plot_run.py with the system python3 (matplotlib from
// Debian). Returns the PNG names written, or why there are none.
nlohmann::json make_plots(const std::string &dir)
{
    std::string script = "tools/plot_run.py";
    struct stat st {
    };
    if (::stat(script.c_str(), &st) != 0) {
        script = std::string(ADCS_SOURCE_DIR) + "/tools/plot_run.py";
    }
    if (::stat(script.c_str(), &st) != 0) {
        return {{"written", nlohmann::json::array()}, {"note", "tools/plot_run.py not found"}};
    }
    // Debian's interpreter, which has python3-matplotlib, before any other
    // python3 on the PATH; $ADCS_PYTHON overrides both.
    std::string python = "python3";
    if (const char *env = std::getenv("ADCS_PYTHON"); env != nullptr && env[0] != '\0') {
        python = env;
    } else if (::access("/usr/bin/python3", X_OK) == 0) {
        python = "/usr/bin/python3";
    }
    const pid_t pid = ::fork();
    if (pid < 0) {
        return {{"written", nlohmann::json::array()}, {"note", "fork failed"}};
    }
    if (pid == 0) {
        ::execlp(python.c_str(), python.c_str(), script.c_str(), dir.c_str(),
                 static_cast<char *>(nullptr));
        ::_exit(127);
    }
    int status = 0;
    ::waitpid(pid, &status, 0);
    nlohmann::json written = nlohmann::json::array();
    std::ifstream list(dir + "/plots.txt");
    std::string line;
    while (std::getline(list, line)) {
        if (!line.empty()) {
            written.push_back(line);
        }
    }
    if (!WIFEXITED(status) || WEXITSTATUS(status) != 0) {
        return {{"written", written},
                {"note", WIFEXITED(status) && WEXITSTATUS(status) == 3
                             ? "python3-matplotlib is not installed (make deps installs it)"
                             : "tools/plot_run.py failed (see its message above)"}};
    }
    return {{"written", written}};
}

} // namespace

nlohmann::json flight_part(const nlohmann::json &summary)
{
    nlohmann::json j = summary;
    for (const char *k : {"realtime_factor", "wall_s", "transport", "plots", "out_dir"}) {
        j.erase(k);
    }
    return j;
}

nlohmann::json run(const RunOptions &o)
{
    const Scenario &sc = o.scenario;
    const std::string tname = o.transport.empty() ? sc.link.transport : o.transport;
    const auto wall0 = std::chrono::steady_clock::now();

    WorldConfig wc = sc.world;
    wc.bias_walk_seed = derive_seed(sc.seed, 0);
    World world(wc);
    const int substeps = world.substeps(sc.step_s);
    std::unique_ptr<SensorModel> sensors = make_sensor_model(sc);
    std::unique_ptr<ActuatorModel> actuators = make_actuator_model(sc);

    std::unique_ptr<Transport> transport = make_transport(tname, o.transport_options);
    FaultyTransport *faulty = nullptr;
    if (sc.link.drop_probability > 0.0 || sc.link.corrupt_probability > 0.0) {
        FaultConfig fc;
        fc.drop_probability = sc.link.drop_probability;
        fc.corrupt_probability = sc.link.corrupt_probability;
        fc.seed = derive_seed(sc.seed, 50);
        auto f = std::make_unique<FaultyTransport>(std::move(transport), fc);
        faulty = f.get();
        transport = std::move(f);
    }
    LockstepConfig lc;
    lc.timeout = std::chrono::microseconds(static_cast<long long>(sc.link.timeout_ms * 1e3));
    lc.max_retries = sc.link.max_retries;
    LockstepLink link(*transport, lc);

    std::unique_ptr<CsvWriter> csv;
    if (!o.out_dir.empty()) {
        make_dirs(o.out_dir);
        csv = std::make_unique<CsvWriter>(o.out_dir + "/timeseries.csv");
        csv->header(kCsvHeader);
    }
    for (const auto &obs : o.observers) {
        obs->on_start(sc);
    }

    // Metrics state.
    std::vector<double> err_all, err_sun, err_ecl, sun_before, sun_after;
    std::vector<std::pair<double, double>> mag_samples_unused;
    double first_init_s = -1.0, ops_start_s = -1.0;
    double below_since = -1.0, detumble_s = -1.0, diode_conv_s = -1.0, mag_conv_s = -1.0;
    nlohmann::json modes = nlohmann::json::array();
    int last_mode = -1;
    MagCalLog mag_log;
    std::vector<nlohmann::json> acks;

    // The firmware's pointing faces (PARAM_GET, docs/control.md), for the true pointing error.
    std::uint16_t cmd_seq = 1;
    auto face = [&](std::uint16_t first_id) {
        Eigen::Vector3d f;
        for (int i = 0; i < 3; ++i) {
            adcs_command_t c{};
            c.cmd_seq = cmd_seq++;
            c.opcode = ADCS_CMD_OPCODE_PARAM_GET;
            c.mode = ADCS_ADCS_MODE_BOOT;
            c.cal_target = ADCS_CAL_TARGET_NONE;
            c.param_id = static_cast<std::uint16_t>(first_id + i);
            const adcs_command_ack_t a = link.command(c);
            f[i] = a.result == ADCS_CMD_RESULT_OK ? static_cast<double>(a.value) : kNaN;
        }
        return f.allFinite() && f.norm() > 0.0 ? Eigen::Vector3d(f.normalized())
                                               : Eigen::Vector3d(kNaN, kNaN, kNaN);
    };
    const Eigen::Vector3d sun_face_B = face(ADCS_PARAM_SUN_FACE_X);
    const Eigen::Vector3d nadir_face_B = face(ADCS_PARAM_NADIR_FACE_X);
    std::vector<double> point_sun, point_sun_lit, point_nadir;
    double mode_entered_s = 0.0;

    const long n_steps = static_cast<long>(std::floor(sc.duration_s / sc.step_s + 1e-9)) + 1;
    const long progress_every = std::max(1L, n_steps / 500);
    std::size_t next_cmd = 0;
    StepRecord r;
    adcs_actuator_command_t last_cmd{};
    bool coils_on_at_sample = false;
    Eigen::Vector3d coil_current_at_sample = Eigen::Vector3d::Zero();
    for (long k = 0; k < n_steps; ++k) {
        const double t_s = static_cast<double>(k) * sc.step_s;
        while (next_cmd < sc.commands.size() && sc.commands[next_cmd].t_s <= t_s + 1e-9) {
            adcs_command_t c = sc.commands[next_cmd].cmd;
            c.cmd_seq = cmd_seq++;
            const adcs_command_ack_t a = link.command(c);
            acks.push_back({{"t_s", t_s},
                            {"opcode", adcs_cmd_opcode_name(c.opcode)},
                            {"param_id", c.param_id},
                            {"result", adcs_cmd_result_name(a.result)},
                            {"value", a.value}});
            ++next_cmd;
        }
        r.k = k;
        r.t_s = t_s;
        r.truth = world.sample();
        r.sensors = sensors->sample(r.truth, sc.step_s, coils_on_at_sample, coil_current_at_sample);
        const StepAnswer ans = link.step(r.sensors);
        r.actuator = ans.actuator;
        r.telemetry = ans.telemetry;
        last_cmd = ans.actuator;

        // Actuation over [t_k, t_k+1]. The dipole is piecewise constant: it
        // changes where a coil switches off (each coil its own on-time inside
        // on_time_us). A truth substep without a switch inside holds its
        // dipole; one with switches is integrated piece by piece, each piece
        // with its own dipole (TruthPropagator::step_pieces). Switches within
        // 1e-9 s of a substep boundary count as on it.
        actuators->command(r.actuator);
        const std::vector<double> switches = actuators->switch_times_s();
        Eigen::Vector3d sum = Eigen::Vector3d::Zero();
        const double h = sc.world.truth_dt_s;
        std::vector<TruthPropagator::DipolePiece> pieces;
        for (int j = 0; j < substeps; ++j) {
            const double a = j * h, b = (j + 1) * h;
            pieces.clear();
            double start = a;
            for (const double ts : switches) {
                if (ts > start + 1e-9 && ts < b - 1e-9) {
                    pieces.push_back({ts - start, actuators->mean_dipole_B_Am2(start, ts)});
                    start = ts;
                }
            }
            if (pieces.empty()) {
                const Eigen::Vector3d m = actuators->mean_dipole_B_Am2(a, b);
                sum += m;
                world.set_dipole_B(m);
                world.step_truth();
            } else {
                pieces.push_back({b - start, actuators->mean_dipole_B_Am2(start, b)});
                for (const TruthPropagator::DipolePiece &p : pieces) {
                    sum += p.dipole_B_A_m2 * (p.dt_s / h);
                }
                world.step_truth_pieces(pieces);
            }
        }
        r.dipole_B_Am2 = sum / substeps;
        r.coil_current_A = actuators->current_A_at(0.0);
        coils_on_at_sample = actuators->on_at(sc.step_s);
        coil_current_at_sample = actuators->current_A_at(sc.step_s);

        // Metrics of this step (truth at t_k against the answer to the packet of t_k).
        const WorldSample &w = r.truth;
        const adcs_telemetry_t &tm = r.telemetry;
        r.rate_deg_s = w.x.omega_BN_B_rad_s.norm() / kDeg;
        r.sunlit = w.shadow > 0.5;
        const int mode = static_cast<int>(tm.mode);
        if (mode != last_mode) {
            modes.push_back({{"t_s", t_s}, {"mode", adcs_adcs_mode_name(mode)}});
            last_mode = mode;
            mode_entered_s = t_s;
        }
        r.pointing_error_deg = kNaN;
        if (mode == ADCS_ADCS_MODE_SUN_POINT) {
            r.pointing_error_deg = angle_deg(sun_face_B, w.sun_B);
        } else if (mode == ADCS_ADCS_MODE_NADIR_POINT) {
            r.pointing_error_deg = angle_deg(nadir_face_B, -(w.dcm_BN * w.x.r_N_m));
        }
        if (std::isfinite(r.pointing_error_deg) &&
            t_s - mode_entered_s >= sc.metrics.point_settle_s) {
            if (mode == ADCS_ADCS_MODE_SUN_POINT) {
                point_sun.push_back(r.pointing_error_deg);
                if (w.shadow > 0.99) {
                    point_sun_lit.push_back(r.pointing_error_deg);
                }
            } else {
                point_nadir.push_back(r.pointing_error_deg);
            }
        }
        if (ops_start_s < 0.0 && in_operations(mode)) {
            ops_start_s = t_s;
        }
        r.attitude_error_deg = kNaN;
        if ((tm.est & ADCS_EST_FLAGS_INITIALISED) != 0u) {
            if (first_init_s < 0.0) {
                first_init_s = t_s;
            }
            Quat q;
            for (int i = 0; i < 4; ++i) {
                q[i] = static_cast<double>(tm.q_BN[i]);
            }
            r.attitude_error_deg = quat_angle_between(w.x.q_BN, q) / kDeg;
            const bool settled = t_s - first_init_s >= sc.metrics.settle_s;
            const bool phase_ok = ops_start_s >= 0.0;
            if (settled && phase_ok) {
                err_all.push_back(r.attitude_error_deg);
                (r.sunlit ? err_sun : err_ecl).push_back(r.attitude_error_deg);
            }
        }
        r.sun_error_deg = kNaN;
        if ((tm.est & ADCS_EST_FLAGS_SUN_VALID) != 0u && w.shadow > 0.99) {
            const Eigen::Vector3d s_est(static_cast<double>(tm.sun_B[0]),
                                        static_cast<double>(tm.sun_B[1]),
                                        static_cast<double>(tm.sun_B[2]));
            r.sun_error_deg = angle_deg(s_est, w.sun_B);
            if (std::isfinite(r.sun_error_deg)) {
                if (tm.diode_cal_state == ADCS_CAL_STATE_CONVERGED) {
                    sun_after.push_back(r.sun_error_deg);
                } else if (diode_conv_s < 0.0) {
                    sun_before.push_back(r.sun_error_deg);
                }
            }
        }
        if (diode_conv_s < 0.0 && tm.diode_cal_state == ADCS_CAL_STATE_CONVERGED) {
            diode_conv_s = t_s;
        }
        if (mag_conv_s < 0.0 && tm.mag_cal_state == ADCS_CAL_STATE_CONVERGED) {
            mag_conv_s = t_s;
        }
        if (r.rate_deg_s < sc.metrics.detumble_threshold_deg_s) {
            if (below_since < 0.0) {
                below_since = t_s;
            }
            if (detumble_s < 0.0 && t_s - below_since >= sc.metrics.detumble_hold_s) {
                detumble_s = below_since;
            }
        } else {
            below_since = -1.0;
        }
        mag_log.add(r);

        if (csv && k % sc.output.every_steps == 0) {
            write_row(*csv, r);
        }
        for (const auto &obs : o.observers) {
            obs->on_step(r);
        }
        if (o.progress && (k % progress_every == 0 || k == n_steps - 1)) {
            o.progress(t_s, sc.duration_s);
        }
    }
    (void)last_cmd;
    if (csv) {
        csv->close();
    }
    const double wall_s =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();

    // The firmware's calibration results, read over the link.
    nlohmann::json mag_cal = mag_log.summary(link, cmd_seq, *sensors);
    mag_cal["state"] = adcs_cal_state_name(r.telemetry.mag_cal_state);
    mag_cal["converged_at_s"] = mag_conv_s >= 0.0 ? nlohmann::json(mag_conv_s) : nullptr;

    nlohmann::json s;
    s["scenario"] = sc.name;
    s["scenario_file"] = sc.source;
    s["seed"] = sc.seed;
    s["transport"] = transport->name();
    s["duration_s"] = static_cast<double>(n_steps - 1) * sc.step_s;
    s["steps"] = n_steps;
    s["wall_s"] = wall_s;
    s["realtime_factor"] = wall_s > 0.0 ? s["duration_s"].get<double>() / wall_s : 0.0;
    s["attitude_error_deg"] = {
        {"sunlit_rms", num_or_null(rms(err_sun))},
        {"eclipse_rms", num_or_null(rms(err_ecl))},
        {"p95", num_or_null(percentile(err_all, 0.95))},
        {"max", err_all.empty()
                    ? nlohmann::json(nullptr)
                    : nlohmann::json(*std::max_element(err_all.begin(), err_all.end()))},
        {"sunlit_steps", err_sun.size()},
        {"eclipse_steps", err_ecl.size()},
        {"from_s", ops_start_s >= 0.0
                       ? nlohmann::json(std::max(ops_start_s, first_init_s + sc.metrics.settle_s))
                       : nullptr},
        {"note", "estimate against truth, in the operations modes (ESTIMATE, SUN_POINT, "
                 "NADIR_POINT) and at least settle_s after the first estimate"}};
    auto point_stats = [&](const std::vector<double> &v) {
        nlohmann::json j = stats(v);
        j["rms"] = num_or_null(rms(v));
        j["p95"] = num_or_null(percentile(v, 0.95));
        return j;
    };
    s["pointing_error_deg"] = {
        {"sun_point", point_stats(point_sun)},
        {"sun_point_sunlit", point_stats(point_sun_lit)},
        {"nadir_point", point_stats(point_nadir)},
        {"note", "true attitude: angle of the firmware's sun face to the Sun (nadir face to "
                 "nadir), steps in that mode at least point_settle_s after entering it"}};
    s["detumble_time_s"] = detumble_s >= 0.0 ? nlohmann::json(detumble_s) : nullptr;
    s["detumble"] = {{"initial_rate_deg_s", sc.world.omega0_deg_s.norm()},
                     {"threshold_deg_s", sc.metrics.detumble_threshold_deg_s},
                     {"hold_s", sc.metrics.detumble_hold_s}};
    s["mag_cal"] = mag_cal;
    s["diode_cal"] = {{"state", adcs_cal_state_name(r.telemetry.diode_cal_state)},
                      {"converged_at_s", diode_conv_s >= 0.0 ? nlohmann::json(diode_conv_s)
                                                             : nlohmann::json(nullptr)},
                      {"sun_error_before_deg", stats(sun_before)},
                      {"sun_error_after_deg", stats(sun_after)}};
    const PacketCounters &pc = link.counters();
    s["packets"] = {{"sent", pc.sent},
                    {"received", pc.received},
                    {"rejected", pc.rejected},
                    {"retries", pc.retries},
                    {"stale", pc.stale},
                    {"firmware_rejected", r.telemetry.rx_rejected},
                    {"injected_drops", faulty ? faulty->counters().dropped : 0u},
                    {"injected_corruptions", faulty ? faulty->counters().corrupted : 0u}};
    s["modes"] = modes;
    s["final_mode"] = adcs_adcs_mode_name(r.telemetry.mode);
    s["commands"] = acks;
    s["firmware"] = {{"sensor_rejected", r.telemetry.sensor_rejected},
                     {"innov_rejected", r.telemetry.innov_rejected},
                     {"cmd_rejected", r.telemetry.cmd_rejected},
                     {"fault", r.telemetry.fault}};
    s["sensor_model"] = sensors->describe();
    s["actuator_model"] = actuators->describe();
    if (!o.out_dir.empty()) {
        s["out_dir"] = o.out_dir;
        auto write_summary = [&] {
            std::ofstream out(o.out_dir + "/summary.json");
            out << s.dump(2) << "\n";
            if (!out) {
                throw std::runtime_error("cannot write " + o.out_dir + "/summary.json");
            }
        };
        write_summary(); // the plots read it
        if (o.plots && sc.output.plots) {
            s["plots"] = make_plots(o.out_dir);
            write_summary();
        }
    }
    for (const auto &obs : o.observers) {
        obs->on_end(s);
    }
    return s;
}

} // namespace adcs::sim::sil
