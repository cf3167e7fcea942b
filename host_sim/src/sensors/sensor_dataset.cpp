// Calibration data sets (sensor_dataset.hpp).
#include "adcs_sim/sensors/sensor_dataset.hpp"

#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <memory>
#include <nlohmann/json.hpp>
#include <stdexcept>

#include "adcs_sim/env/data_path.hpp"
#include "adcs_sim/env/eop.hpp"
#include "adcs_sim/dynamics/forces.hpp"
#include "adcs_sim/env/igrf.hpp"
#include "adcs_sim/dynamics/kepler.hpp"
#include "adcs_sim/dynamics/orbit_models.hpp"
#include "adcs_sim/dynamics/propagator.hpp"
#include "adcs_sim/env/time.hpp"

namespace adcs::sim
{
namespace
{

constexpr double kDeg = 3.14159265358979323846 / 180.0;
constexpr double kEarthRadius_m = 6378137.0; // WGS84 equatorial radius
constexpr double kGm_m3_s2 = 3.986004415e14; // EIGEN-6S GM (data/gravity)

struct Out {
    std::FILE *f = nullptr;
    std::string path;
    Out(const std::string &p, const std::string &header) : path(p)
    {
        f = std::fopen(p.c_str(), "w");
        if (f == nullptr) {
            throw std::runtime_error("cannot write " + p);
        }
        std::fprintf(f, "%s\n", header.c_str());
    }
    ~Out()
    {
        if (f != nullptr) {
            std::fclose(f);
        }
    }
    Out(const Out &) = delete;
    Out &operator=(const Out &) = delete;
};

void validate(const SensorDatasetConfig &c, int &substeps)
{
    auto bad = [](const std::string &what) {
        throw std::invalid_argument("sensor data set: " + what);
    };
    if (!(c.dt_s > 0.0) || c.dt_s > 600.0) {
        bad("dt_s must be in (0, 600] s");
    }
    if (!(c.truth_dt_s > 0.0) || c.truth_dt_s > c.dt_s) {
        bad("truth_dt_s must be in (0, dt_s]");
    }
    // The attitude is integrated in whole truth steps per sample.
    const double n = std::ceil(c.dt_s / c.truth_dt_s - 1e-9);
    substeps = static_cast<int>(n);
    if (!(c.duration_s > 0.0) || c.duration_s > 30.0 * 86400.0) {
        bad("duration_s must be in (0, 30 days]");
    }
    if (c.duration_s / c.dt_s > 2e7) {
        bad("more than 2e7 samples: raise dt_s or shorten duration_s");
    }
    if (!(c.altitude_m >= 200e3 && c.altitude_m <= 2000e3)) {
        bad("altitude must be within 200-2000 km");
    }
    if (!c.omega0_deg_s.allFinite() || c.omega0_deg_s.norm() > 360.0) {
        bad("omega0 must be finite and below 360 deg/s");
    }
    if (!(c.inertia_diag_kg_m2.minCoeff() > 0.0)) {
        bad("inertia must be positive");
    }
    if (!(c.diode_scale_err >= 0.0 && c.diode_scale_err < 0.5)) {
        bad("diode scale error must be in [0, 0.5)");
    }
    if (!(c.diode_normal_err_deg >= 0.0 && c.diode_normal_err_deg <= 20.0)) {
        bad("diode normal error must be in [0, 20] deg");
    }
    validate(c.sensors);
}

// The four CSV files of a data set and one row of each per sample.
struct DatasetFiles {
    Out mag, diodes, gyro, ref;
    std::size_t nd;
    DatasetFiles(const std::string &out_dir, std::size_t n_diodes)
        : mag(out_dir + "/mag.csv", "t_s,mx_nT,my_nT,mz_nT,bref_nT"),
          diodes(out_dir + "/diodes.csv", diode_header(n_diodes)),
          gyro(out_dir + "/gyro.csv", "t_s,gx_rad_s,gy_rad_s,gz_rad_s,wx_rad_s,wy_rad_s,wz_rad_s"),
          ref(out_dir + "/reference.csv",
              "t_s,q_w,q_x,q_y,q_z,bx_N_nT,by_N_nT,bz_N_nT,sx_N,sy_N,sz_N,shadow,rx_N_m,ry_N_m,"
              "rz_N_m"),
          nd(n_diodes)
    {
    }
    static std::string diode_header(std::size_t n)
    {
        std::string dh = "t_s,sun_x_B,sun_y_B,sun_z_B";
        for (std::size_t j = 0; j < n; ++j) {
            dh += ",i" + std::to_string(j + 1);
        }
        return dh;
    }
    // r: the suite's record of the sample; s, b_N [T], sun_N [m], nu: the truth.
    void write(double t_s, const SensorRecord &r, const TruthState &s, const Eigen::Vector3d &b_N,
               const Eigen::Vector3d &sun_N, double nu) const
    {
        std::fprintf(mag.f, "%.3f,%.6f,%.6f,%.6f,%.6f\n", t_s, r.mag_nT[0], r.mag_nT[1],
                     r.mag_nT[2], r.b_B_nT.norm());
        std::fprintf(diodes.f, "%.3f,%.9f,%.9f,%.9f", t_s, r.sun_B[0], r.sun_B[1], r.sun_B[2]);
        for (std::size_t j = 0; j < nd; ++j) {
            std::fprintf(diodes.f, ",%.9g", r.diode_uA[j]);
        }
        std::fprintf(diodes.f, "\n");
        std::fprintf(gyro.f, "%.3f,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g\n", t_s, r.gyro_rad_s[0],
                     r.gyro_rad_s[1], r.gyro_rad_s[2], r.omega_B_rad_s[0], r.omega_B_rad_s[1],
                     r.omega_B_rad_s[2]);
        const Eigen::Vector3d sun_rel = (sun_N - s.r_N_m).normalized();
        std::fprintf(ref.f,
                     "%.3f,%.12f,%.12f,%.12f,%.12f,%.6f,%.6f,%.6f,%.9f,%.9f,%.9f,%.6f,%.3f,%.3f,"
                     "%.3f\n",
                     t_s, s.q_BN[0], s.q_BN[1], s.q_BN[2], s.q_BN[3], b_N[0] * 1e9, b_N[1] * 1e9,
                     b_N[2] * 1e9, sun_rel[0], sun_rel[1], sun_rel[2], nu, s.r_N_m[0], s.r_N_m[1],
                     s.r_N_m[2]);
    }
};

// truth.json: the true sensor parameters, the seed, the orbit, the albedo used.
nlohmann::json truth_json(const SensorDatasetConfig &c, const SensorSuiteConfig &sc,
                          const std::string &albedo_source, long samples)
{
    const MagnetometerConfig &m = sc.mag;
    nlohmann::json j;
    j["seed"] = c.seed;
    j["mag"] = {{"a", m.a},
                {"b", m.b},
                {"c", m.c},
                {"rho_rad", m.rho_rad},
                {"phi_rad", m.phi_rad},
                {"lambda_rad", m.lambda_rad},
                {"rho_deg", m.rho_rad / kDeg},
                {"phi_deg", m.phi_rad / kDeg},
                {"lambda_deg", m.lambda_rad / kDeg},
                {"bias_nT", {m.bias_nT[0], m.bias_nT[1], m.bias_nT[2]}},
                {"noise_nT", m.noise_nT},
                {"lsb_nT", m.lsb_nT}};
    nlohmann::json dj = nlohmann::json::array();
    for (const DiodeConfig &d : sc.diodes.diodes) {
        const Eigen::Vector3d n = d.normal_B();
        dj.push_back({{"scale_uA", d.scale_uA},
                      {"azimuth_rad", d.azimuth_rad},
                      {"elevation_rad", d.elevation_rad},
                      {"azimuth_deg", d.azimuth_rad / kDeg},
                      {"elevation_deg", d.elevation_rad / kDeg},
                      {"normal_B", {n[0], n[1], n[2]}}});
    }
    j["diodes"] = dj;
    j["diode_noise_rel"] = sc.diodes.noise_rel;
    j["diode_convention"] =
        "n_B = [cos(el) cos(az), cos(el) sin(az), sin(el)]; az from +x towards +y, el from the "
        "x-y plane towards +z (host_sim/include/adcs_sim/sensors/photodiodes.hpp)";
    j["albedo"] = sc.diodes.albedo ? albedo_source : std::string("off");
    j["epoch_utc"] = c.epoch_utc;
    j["dt_s"] = c.dt_s;
    j["duration_s"] = c.duration_s;
    j["orbit"] = {{"altitude_m", c.altitude_m},
                  {"inclination_deg", c.inclination_deg},
                  {"raan_deg", c.raan_deg}};
    j["omega0_deg_s"] = {c.omega0_deg_s[0], c.omega0_deg_s[1], c.omega0_deg_s[2]};
    j["field_model"] = "IGRF-14";
    j["samples"] = samples;
    return j;
}

} // namespace

SensorDatasetResult write_sensor_dataset(const SensorDatasetConfig &c, const std::string &out_dir)
{
    int substeps = 1;
    validate(c, substeps);
    const double h = c.dt_s / substeps;
    const auto wall0 = std::chrono::steady_clock::now();
    std::error_code ec;
    std::filesystem::create_directories(out_dir, ec);
    if (ec) {
        throw std::runtime_error("cannot create " + out_dir + ": " + ec.message());
    }

    const Instant epoch = instant_from_iso_utc(c.epoch_utc);
    double u1 = 0.0, u2 = 0.0;
    to_utc_jd(epoch, u1, u2);
    const auto t0_us =
        static_cast<std::uint64_t>(std::llround(((u1 - 2440587.5) + u2) * 86400.0 * 1e6));

    auto env = std::make_shared<EopEnvironment>(std::make_shared<const EopTable>(EopTable::zero()));
    OrbitForceConfig forces;
    forces.gravity = GravityOption::j2;
    forces.drag = false;
    forces.srp = false;
    forces.third_body = false;
    auto dynamics = make_orbit_dynamics(epoch, forces, env);
    KeplerElements el;
    el.a_m = kEarthRadius_m + c.altitude_m;
    el.i_rad = c.inclination_deg * kDeg;
    el.raan_rad = c.raan_deg * kDeg;
    el.nu_rad = c.arg_lat_deg * kDeg;
    TruthState x0;
    cartesian_from_kepler(el, kGm_m3_s2, x0.r_N_m, x0.v_N_m_s);
    x0.q_BN = quat_from_axis_angle(Eigen::Vector3d(0.3, -0.5, 0.8), 0.7);
    x0.omega_BN_B_rad_s = c.omega0_deg_s * kDeg;
    AttitudeConfig ac;
    ac.inertia_B_kg_m2 = c.inertia_diag_kg_m2.asDiagonal();
    ac.seed = derive_seed(c.seed, 0);
    auto igrf =
        std::make_shared<const IgrfModel>(IgrfModel::load(data_file("igrf/igrf14coeffs.txt")));
    auto field = std::make_shared<IgrfFieldSource>(igrf, env);
    TruthPropagator truth(*dynamics, x0, ac, field);

    SensorSuiteConfig sc = c.sensors;
    sc.diodes.diodes = perturb_diodes(sc.diodes.diodes, c.diode_scale_err,
                                      c.diode_normal_err_deg * kDeg, derive_seed(c.seed, 300));
    SensorSuite suite(sc, c.seed);
    const std::size_t nd = sc.diodes.diodes.size();

    DatasetFiles files(out_dir, nd);

    SensorDatasetResult res;
    long sunlit = 0;
    const long n_samples = static_cast<long>(std::floor(c.duration_s / c.dt_s + 1e-9)) + 1;
    for (long k = 0; k < n_samples; ++k) {
        if (k > 0) {
            for (int j = 0; j < substeps; ++j) {
                truth.step(h);
            }
        }
        const double t_s = truth.time_s();
        const TruthState s = truth.state();
        const Instant t = truth.instant();
        const Eigen::Matrix3d dcm_EN = env->orientation(t).dcm_EN;
        const Eigen::Vector3d sun_N = env->sun_N_m(t);
        const double nu = shadow_fraction_ellipsoid(dcm_EN * s.r_N_m, dcm_EN * sun_N);
        const Eigen::Vector3d b_N = truth.b_N_T();
        const SensorTruth st =
            make_sensor_truth(t, t0_us + static_cast<std::uint64_t>(std::llround(t_s * 1e6)), s,
                              dcm_EN, b_N, sun_N, nu);
        suite.sample(st, c.dt_s);
        sunlit += nu > 0.5 ? 1 : 0;
        files.write(t_s, suite.last(), s, b_N, sun_N, nu);
        res.samples++;
    }

    const nlohmann::json j = truth_json(c, sc, suite.albedo_source(), res.samples);
    {
        std::ofstream tj(out_dir + "/truth.json");
        if (!tj) {
            throw std::runtime_error("cannot write " + out_dir + "/truth.json");
        }
        tj << j.dump(2) << "\n";
    }
    res.sunlit_fraction = static_cast<double>(sunlit) / static_cast<double>(res.samples);
    res.albedo_source = sc.diodes.albedo ? suite.albedo_source() : std::string("off");
    res.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
    return res;
}

} // namespace adcs::sim
