// The firmware's on-board albedo model (firmware/models/albedo.h: uniform Lambertian
// sphere, Gauss-Legendre quadrature over the sunlit visible cap) against the
// simulator's reference, Bhanderi's cell model summed over every cell of a uniform
// 0.3 grid of the TOMS layout (albedo_full_grid, docs/models/albedo.md), over random
// geometries; the subsolar nadir case against the closed form; the error returns.
// Prints the error table by quadrature order that docs/estimator.md quotes.
#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <random>

#include "adcs/status.h"
#include "adcs_sim/env/albedo.hpp"
#include "env_test_support.hpp"
#include "models/albedo.h"

using namespace adcs::sim;

namespace
{

Eigen::Vector3d random_unit(std::mt19937_64 &g)
{
    std::normal_distribution<double> n(0.0, 1.0);
    Eigen::Vector3d v(n(g), n(g), n(g));
    return v.normalized();
}

struct Errors {
    double max_abs = 0.0;     // [-] worst |a_fw - a_ref|, relative to the direct irradiance
    double rms_abs = 0.0;     // [-] rms of the same over every (geometry, normal) pair
    double max_rel_big = 0.0; // [-] worst relative error where a_ref > 0.05
    double a_max = 0.0;       // [-] largest a_ref seen
    int n = 0;
};

// count random geometries at 300-800 km, each with the six cube faces in a random
// attitude and four random normals.
Errors compare(const adcs_albedo_config_t &cfg, int count, std::uint64_t seed)
{
    const auto grid = std::make_shared<const ReflectivityGrid>(ReflectivityGrid::uniform(0.3));
    std::mt19937_64 g(seed);
    std::uniform_real_distribution<double> alt(300e3, 800e3);
    AlbedoCells cells;
    Errors e;
    double ss = 0.0;
    for (int k = 0; k < count; ++k) {
        const Eigen::Vector3d r = (kAlbedoEarthRadius_m + alt(g)) * random_unit(g);
        Eigen::Vector3d s = random_unit(g);
        if (k % 3 == 0) {
            // a third of the cases with the Sun above the local horizon plane, where
            // the albedo is largest
            s = (s + 1.5 * r.normalized()).normalized();
        }
        albedo_full_grid(*grid, r, 1.496e11 * s, cells);
        const Eigen::Matrix3d Rb = Eigen::Quaterniond::UnitRandom().toRotationMatrix();
        float normals[10][3], rf[3], sf[3], A[10][3];
        Eigen::Vector3d nd[10];
        for (int j = 0; j < 10; ++j) {
            if (j < 6) {
                Eigen::Vector3d f = Eigen::Vector3d::Zero();
                f[j / 2] = (j % 2 == 0) ? 1.0 : -1.0;
                nd[j] = Rb * f;
            } else {
                nd[j] = random_unit(g);
            }
            for (int i = 0; i < 3; ++i) {
                normals[j][i] = static_cast<float>(nd[j][i]);
            }
        }
        for (int i = 0; i < 3; ++i) {
            rf[i] = static_cast<float>(r[i]);
            sf[i] = static_cast<float>(s[i]);
        }
        // two calls of up to eight diodes
        assert_int_equal(adcs_albedo_vectors(&cfg, rf, sf, normals, 8u, A), ADCS_OK);
        assert_int_equal(adcs_albedo_vectors(&cfg, rf, sf, normals + 8, 2u, A + 8), ADCS_OK);
        for (int j = 0; j < 10; ++j) {
            const double ref = albedo_sensor_irradiance(cells, nd[j]) / kSolarIrradianceAm0_W_m2;
            const double fw = static_cast<double>(normals[j][0]) * A[j][0] +
                              static_cast<double>(normals[j][1]) * A[j][1] +
                              static_cast<double>(normals[j][2]) * A[j][2];
            const double d = std::fabs(fw - ref);
            e.max_abs = std::max(e.max_abs, d);
            ss += d * d;
            ++e.n;
            e.a_max = std::max(e.a_max, ref);
            if (ref > 0.05) {
                e.max_rel_big = std::max(e.max_rel_big, d / ref);
            }
        }
    }
    e.rms_abs = std::sqrt(ss / e.n);
    return e;
}

void test_against_full_grid(void **)
{
    adcs_albedo_config_t cfg;
    adcs_albedo_config_default(&cfg);
    cfg.rho = 0.3f; // the reference's uniform reflectivity (the firmware default is 0.4)
    const Errors e = compare(cfg, 400, 7);
    std::printf("fw albedo (%u rings x %u sectors) vs full grid (uniform 0.3), %d diode cases: "
                "max abs %.4f, rms %.5f (of the direct irradiance; largest albedo %.4f), "
                "max rel where albedo > 0.05: %.3f\n",
                cfg.rings, cfg.sectors, e.n, e.max_abs, e.rms_abs, e.a_max, e.max_rel_big);
    // Measured 2026-12-13: see docs/estimator.md ("Earth albedo on board").
    assert_true(e.max_abs < 0.006);
    assert_true(e.rms_abs < 0.0015);
    assert_true(e.a_max > 0.2); // the cases reach the nadir-facing maximum
}

void test_order_table(void **)
{
    // Error by quadrature order (fewer geometries): printed for the documentation, and
    // the error must fall with the order.
    adcs_albedo_config_t cfg;
    adcs_albedo_config_default(&cfg);
    cfg.rho = 0.3f; // the reference's uniform reflectivity (the firmware default is 0.4)
    double coarse = 0.0, fine = 0.0;
    for (unsigned nr = 2; nr <= 8; nr += 1) {
        for (unsigned ns = 2; ns <= 8; ns += 2) {
            cfg.rings = static_cast<uint8_t>(nr);
            cfg.sectors = static_cast<uint8_t>(ns);
            const Errors e = compare(cfg, 60, 11);
            std::printf("order rings %u sectors %u: max abs %.4f rms %.5f\n", nr, ns, e.max_abs,
                        e.rms_abs);
            if (nr == 2 && ns == 2) {
                coarse = e.rms_abs;
            }
            if (nr == 8 && ns == 8) {
                fine = e.rms_abs;
            }
        }
    }
    assert_true(fine < 0.25 * coarse);
}

void test_subsolar_nadir_closed_form(void **)
{
    adcs_albedo_config_t cfg;
    adcs_albedo_config_default(&cfg);
    cfg.rho = 0.3f; // the reference's uniform reflectivity (the firmware default is 0.4)
    for (double h : {300e3, 420e3, 600e3, 800e3}) {
        const double rr = kAlbedoEarthRadius_m + h;
        const double ref = albedo_uniform_subsolar_nadir_W_m2(0.3, rr, kAlbedoEarthRadius_m,
                                                              kSolarIrradianceAm0_W_m2) /
                           kSolarIrradianceAm0_W_m2;
        const float r[3] = {0.0f, 0.0f, static_cast<float>(rr)};
        const float s[3] = {0.0f, 0.0f, 1.0f};
        const float n[1][3] = {{0.0f, 0.0f, -1.0f}};
        float A[1][3];
        assert_int_equal(adcs_albedo_vectors(&cfg, r, s, n, 1u, A), ADCS_OK);
        const double fw = -static_cast<double>(A[0][2]);
        std::printf("subsolar nadir plate at %.0f km: fw %.6f closed form %.6f (rel %.2e)\n",
                    h / 1e3, fw, ref, (fw - ref) / ref);
        assert_true(std::fabs(fw - ref) < 2e-3 * ref);
        // A nadir plate sees the whole cap: A is along nadir.
        assert_true(std::fabs(A[0][0]) < 1e-6f && std::fabs(A[0][1]) < 1e-6f);
    }
}

void test_dark_and_errors(void **)
{
    adcs_albedo_config_t cfg;
    adcs_albedo_config_default(&cfg);
    cfg.rho = 0.3f; // the reference's uniform reflectivity (the firmware default is 0.4)
    const float r[3] = {6791e3f, 0.0f, 0.0f};
    const float night[3] = {-1.0f, 0.0f, 0.0f}; // midnight: the whole visible cap is dark
    const float noon[3] = {1.0f, 0.0f, 0.0f};
    const float n[2][3] = {{-1.0f, 0.0f, 0.0f}, {1.0f, 0.0f, 0.0f}};
    float A[2][3];
    assert_int_equal(adcs_albedo_vectors(&cfg, r, night, n, 2u, A), ADCS_OK);
    for (int i = 0; i < 3; ++i) {
        assert_true(A[0][i] == 0.0f && A[1][i] == 0.0f);
    }
    assert_int_equal(adcs_albedo_vectors(&cfg, r, noon, n, 2u, A), ADCS_OK);
    assert_true(-A[0][0] > 0.2f);                                       // nadir face lit
    assert_true(A[1][0] == 0.0f && A[1][1] == 0.0f && A[1][2] == 0.0f); // zenith face: none
    // rho scales linearly
    {
        float A2[2][3];
        adcs_albedo_config_t c2 = cfg;
        c2.rho = 0.6f;
        assert_int_equal(adcs_albedo_vectors(&c2, r, noon, n, 2u, A2), ADCS_OK);
        assert_true(std::fabs(A2[0][0] - 2.0f * A[0][0]) < 1e-6f);
    }
    const float inside[3] = {6000e3f, 0.0f, 0.0f};
    const float zero[3] = {0.0f, 0.0f, 0.0f};
    const float nanv[3] = {NAN, 0.0f, 0.0f};
    assert_int_equal(adcs_albedo_vectors(nullptr, r, noon, n, 2u, A), ADCS_ERR_ARG);
    assert_int_equal(adcs_albedo_vectors(&cfg, r, noon, n, 2u, nullptr), ADCS_ERR_ARG);
    assert_int_equal(adcs_albedo_vectors(&cfg, r, noon, n, 9u, A), ADCS_ERR_ARG);
    assert_int_equal(adcs_albedo_vectors(&cfg, inside, noon, n, 2u, A), ADCS_ERR_RANGE);
    assert_true(A[0][0] == 0.0f); // zeroed on an error
    assert_int_equal(adcs_albedo_vectors(&cfg, r, zero, n, 2u, A), ADCS_ERR_RANGE);
    assert_int_equal(adcs_albedo_vectors(&cfg, nanv, noon, n, 2u, A), ADCS_ERR_NONFINITE);
    assert_int_equal(adcs_albedo_vectors(&cfg, r, nanv, n, 2u, A), ADCS_ERR_NONFINITE);
    adcs_albedo_config_t bad = cfg;
    bad.rings = 0u;
    assert_int_equal(adcs_albedo_vectors(&bad, r, noon, n, 2u, A), ADCS_ERR_RANGE);
    bad = cfg;
    bad.sectors = 9u;
    assert_int_equal(adcs_albedo_vectors(&bad, r, noon, n, 2u, A), ADCS_ERR_RANGE);
    bad = cfg;
    bad.rho = -0.1f;
    assert_int_equal(adcs_albedo_vectors(&bad, r, noon, n, 2u, A), ADCS_ERR_RANGE);
}

} // namespace

int main()
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_against_full_grid),
        cmocka_unit_test(test_order_table),
        cmocka_unit_test(test_subsolar_nadir_closed_form),
        cmocka_unit_test(test_dark_and_errors),
    };
    return cmocka_run_group_tests(tests, nullptr, nullptr);
}
