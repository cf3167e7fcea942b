// adcs-calibrate mag (mag_tool.hpp).
#include "mag_tool.hpp"

#include <cmath>
#include <memory>
#include <nlopt.h>

#include "adcs/status.h"
#include "calibration/mag_cal.h"

namespace adcs::calibrate
{

MagSamples mag_samples_from_csv(const CsvTable &t)
{
    MagSamples s;
    const std::size_t cx = t.index("mx_nT"), cy = t.index("my_nT"), cz = t.index("mz_nT"),
                      cb = t.index("bref_nT");
    (void)t.index("t_s");
    const bool cur = t.has("ix_A") && t.has("iy_A") && t.has("iz_A");
    std::size_t ix = 0, iy = 0, iz = 0;
    if (cur) {
        ix = t.index("ix_A");
        iy = t.index("iy_A");
        iz = t.index("iz_A");
    }
    s.has_currents = cur;
    for (std::size_t k = 0; k < t.rows.size(); ++k) {
        const auto &r = t.rows[k];
        if (!(r[cb] > 0.0)) {
            throw InputError(t.path + ":" + std::to_string(t.line[k]) + ": column " +
                             std::to_string(cb + 1) + " (bref_nT): the reference magnitude " +
                             "must be positive");
        }
        s.m_nT.emplace_back(r[cx], r[cy], r[cz]);
        s.bref_nT.push_back(r[cb]);
        s.i_A.push_back(cur ? Eigen::Vector3d(r[ix], r[iy], r[iz]) : Eigen::Vector3d::Zero());
    }
    return s;
}

MagFit fit_mag_firmware(const MagSamples &s, bool coil_model, std::size_t &used)
{
    auto cal = std::make_unique<mag_cal_t>();
    mag_cal_reset(cal.get());
    mag_cal_config_t cfg;
    mag_cal_config_default(&cfg);
    cfg.coil_model = coil_model ? 1u : 0u;
    MagFit f;
    if (mag_cal_configure(cal.get(), &cfg) != ADCS_OK) {
        f.status = "CONFIG";
        return f;
    }
    const std::size_t n = s.m_nT.size();
    const std::size_t cap = MAG_CAL_MAX_SAMPLES;
    const std::size_t take = n < cap ? n : cap;
    used = 0;
    for (std::size_t k = 0; k < take; ++k) {
        // Evenly spread over the log when it is longer than the buffer.
        const std::size_t idx = take == n ? k : (k * n) / take;
        float m[3], i[3];
        for (int a = 0; a < 3; ++a) {
            m[a] = static_cast<float>(s.m_nT[idx][a]);
            i[a] = static_cast<float>(s.i_A[idx][a]);
        }
        if (mag_cal_add_currents(cal.get(), m, static_cast<float>(s.bref_nT[idx]), i) == ADCS_OK) {
            ++used;
        }
    }
    mag_cal_params_t p;
    mag_cal_report_t rep;
    mag_cal_params_identity(&p);
    (void)mag_cal_solve(cal.get(), &p, &rep);
    f.status = mag_cal_status_name(rep.status);
    f.iterations = rep.iterations;
    f.residual_rms_nT = rep.residual_rms_nT;
    f.condition = rep.condition;
    float x[MAG_CAL_N_MAX];
    mag_cal_params_to_vector(&p, x);
    const int np = coil_model ? MAG_CAL_N_MAX : MAG_CAL_N_BASE;
    for (int k = 0; k < np; ++k) {
        f.x.push_back(static_cast<double>(x[k]));
    }
    return f;
}

namespace
{

// The distortion matrix T of docs/calibration.md, "Model" (Springmann & Cutler 2012,
// eq. 9), written again in double (not the firmware's code).
Eigen::Matrix3d t_of(const std::vector<double> &x)
{
    Eigen::Matrix3d T;
    T << x[0], 0.0, 0.0, x[1] * std::sin(x[3]), x[1] * std::cos(x[3]), 0.0, x[2] * std::sin(x[5]),
        x[2] * std::sin(x[4]) * std::cos(x[5]), x[2] * std::cos(x[4]) * std::cos(x[5]);
    return T;
}

struct NloptData {
    const MagSamples *s;
    std::size_t n;
    double scale2; // normalisation of the objective
    int evals = 0;
};

double objective(unsigned n, const double *xv, double *grad, void *data)
{
    auto *d = static_cast<NloptData *>(data);
    (void)grad; // derivative-free algorithm
    d->evals++;
    std::vector<double> x(xv, xv + n);
    const Eigen::Matrix3d T = t_of(x);
    if (std::fabs(T.determinant()) < 1e-9) {
        return 1e30;
    }
    const Eigen::Matrix3d Ti = T.inverse();
    double sum = 0.0;
    for (std::size_t k = 0; k < d->s->m_nT.size(); ++k) {
        Eigen::Vector3d v = d->s->m_nT[k] - Eigen::Vector3d(x[6], x[7], x[8]);
        if (n > 9) {
            Eigen::Matrix3d K;
            for (int j = 0; j < 3; ++j) {
                for (int r = 0; r < 3; ++r) {
                    K(r, j) = x[9 + 3 * j + r];
                }
            }
            v -= K * d->s->i_A[k];
        }
        const double r = (Ti * v).norm() - d->s->bref_nT[k];
        sum += r * r;
    }
    return sum / d->scale2;
}

} // namespace

double mag_rms_nT(const MagSamples &s, const std::vector<double> &x)
{
    NloptData d{&s, x.size(), 1.0, 0};
    const double sum = objective(static_cast<unsigned>(x.size()), x.data(), nullptr, &d);
    return std::sqrt(sum / static_cast<double>(s.m_nT.size()));
}

MagFit fit_mag_nlopt(const MagSamples &s, bool coil_model)
{
    const unsigned n = coil_model ? 18u : 9u;
    double mean_b = 0.0;
    for (double b : s.bref_nT) {
        mean_b += b / static_cast<double>(s.bref_nT.size());
    }
    NloptData d{&s, n, mean_b * mean_b * static_cast<double>(s.m_nT.size()), 0};
    std::vector<double> x(n, 0.0), step(n, 0.0);
    x[0] = x[1] = x[2] = 1.0;
    for (unsigned k = 0; k < n; ++k) {
        step[k] = k < 3 ? 0.05 : (k < 6 ? 0.02 : (k < 9 ? 0.02 * mean_b : 0.2 * mean_b));
    }
    MagFit f;
    nlopt_opt opt = nlopt_create(NLOPT_LN_BOBYQA, n);
    if (opt == nullptr) {
        f.status = "NLOPT_CREATE_FAILED";
        return f;
    }
    nlopt_set_min_objective(opt, objective, &d);
    nlopt_set_initial_step(opt, step.data());
    nlopt_set_xtol_rel(opt, 1e-12);
    nlopt_set_ftol_rel(opt, 1e-15);
    nlopt_set_maxeval(opt, 200000);
    double fmin = 0.0;
    // Two passes: BOBYQA's trust region restarts from the first optimum.
    nlopt_result r = nlopt_optimize(opt, x.data(), &fmin);
    if (r > 0) {
        r = nlopt_optimize(opt, x.data(), &fmin);
    }
    nlopt_destroy(opt);
    f.x = x;
    f.iterations = d.evals;
    f.residual_rms_nT = mag_rms_nT(s, x);
    f.status = r > 0 ? "OK" : "NLOPT_FAILED(" + std::to_string(static_cast<int>(r)) + ")";
    return f;
}

nlohmann::json mag_fit_json(const MagFit &f)
{
    nlohmann::json j;
    if (f.x.size() >= 9) {
        j["a"] = f.x[0];
        j["b"] = f.x[1];
        j["c"] = f.x[2];
        j["rho_rad"] = f.x[3];
        j["phi_rad"] = f.x[4];
        j["lambda_rad"] = f.x[5];
        j["bias_nT"] = {f.x[6], f.x[7], f.x[8]};
    }
    if (f.x.size() == 18) {
        nlohmann::json K = nlohmann::json::array();
        for (int r = 0; r < 3; ++r) {
            K.push_back({f.x[9 + r], f.x[12 + r], f.x[15 + r]});
        }
        j["coil_nT_per_A"] = K;
    }
    j["residual_rms_nT"] = f.residual_rms_nT;
    j["iterations"] = f.iterations;
    j["status"] = f.status;
    return j;
}

} // namespace adcs::calibrate
