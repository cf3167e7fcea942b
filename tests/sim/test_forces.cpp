// Tests of host_sim/src/dynamics/forces.cpp: drag, solar radiation pressure with the
// conical Earth shadow (against Orekit 13.1.9, tools/golden/gen_srp.py, and
// hand-computed cases), third-body point masses.
#include <cmath>
#include <cstdio>
#include <stdexcept>

#include <Eigen/Geometry>

#include "adcs_sim/dynamics/forces.hpp"
#include "forces_test_util.hpp"

// cmocka last: its fail() macro would clash with the C++ standard headers.
#include <stdarg.h>
#include <stddef.h>
#include <setjmp.h>
#include <stdint.h>
extern "C" {
#include <cmocka.h>
}

using namespace adcs::sim;
using Eigen::Vector3d;

namespace
{

constexpr double kPi = 3.141592653589793;

template <class F> bool throws_arg(F &&f)
{
    try {
        f();
    } catch (const std::invalid_argument &) {
        return true;
    }
    return false;
}

// ------------------------------------------------------------------ drag

void test_drag_hand(void **state)
{
    (void)state;
    const Vector3d r(7000e3, 0.0, 0.0);
    const Vector3d v(0.0, 7500.0, 0.0);
    const Vector3d w(0.0, 0.0, 7.292115e-5);
    const double rho = 1e-12;
    const double cd = 2.2;
    const double area = 0.03;
    const double mass = 4.0;
    const Vector3d a = drag_acceleration_N(r, v, w, rho, cd, area, mass);
    // omega x r = (0, 510.44805, 0): v_rel = 6989.55195 m/s along +y.
    const double vr = 7500.0 - 7.292115e-5 * 7000e3;
    const double hand = -0.5 * 1e-12 * (2.2 * 0.03 / 4.0) * vr * vr;
    assert_true(std::fabs(a.y() - hand) < 1e-15 * std::fabs(hand));
    assert_true(a.x() == 0.0 && a.z() == 0.0);
    assert_true(std::fabs(hand + 4.0305e-7) < 1e-10); // -4.0305e-7 m/s^2
    // A general geometry: anti-parallel to v_rel with magnitude rho CdA/(2m) v_rel^2.
    const Vector3d r2(-2000e3, 5000e3, 4000e3);
    const Vector3d v2(-5000.0, -3000.0, 4500.0);
    const Vector3d a2 = drag_acceleration_N(r2, v2, w, rho, cd, area, mass);
    const Vector3d vrel = v2 - w.cross(r2);
    assert_true(std::fabs(a2.norm() - 0.5 * rho * cd * area / mass * vrel.squaredNorm()) <
                1e-15 * a2.norm());
    assert_true(a2.normalized().dot(vrel.normalized()) < -1.0 + 1e-15);
    // No atmosphere, no drag; a body co-rotating with the Earth feels none either.
    assert_true(drag_acceleration_N(r2, v2, w, 0.0, cd, area, mass).norm() == 0.0);
    assert_true(drag_acceleration_N(r2, w.cross(r2), w, rho, cd, area, mass).norm() == 0.0);
}

void test_drag_orekit_golden(void **state)
{
    (void)state;
    const auto csv = forces_test::read_csv("tests/golden/sim/drag.csv");
    const double area = csv.comment_value("area_m2");
    const double cd = csv.comment_value("cd");
    const double mass = csv.comment_value("mass_kg");
    assert_true(csv.rows.size() >= 40);
    double worst = 0.0;
    for (const auto &row : csv.rows) {
        const Vector3d r(row[csv.col("x_m")], row[csv.col("y_m")], row[csv.col("z_m")]);
        const Vector3d v(row[csv.col("vx_m_s")], row[csv.col("vy_m_s")], row[csv.col("vz_m_s")]);
        const Vector3d w(row[csv.col("wx_rad_s")], row[csv.col("wy_rad_s")],
                         row[csv.col("wz_rad_s")]);
        const Vector3d ref(row[csv.col("ax")], row[csv.col("ay")], row[csv.col("az")]);
        const Vector3d a = drag_acceleration_N(r, v, w, row[csv.col("rho_kg_m3")], cd, area, mass);
        worst = std::fmax(worst, (a - ref).norm() / ref.norm());
    }
    std::printf("drag vs Orekit DragForce: %zu states, max |a - a_orekit|/|a| = %.3e\n",
                csv.rows.size(), worst);
    assert_true(worst < 1e-12);
}

void test_drag_errors(void **state)
{
    (void)state;
    const Vector3d r(7e6, 0, 0);
    const Vector3d v(0, 7.5e3, 0);
    const Vector3d w(0, 0, 7.292115e-5);
    assert_true(throws_arg([&] { (void)drag_acceleration_N(r, v, w, -1e-12, 2.2, 0.03, 4.0); }));
    assert_true(throws_arg([&] { (void)drag_acceleration_N(r, v, w, 1e-12, 0.0, 0.03, 4.0); }));
    assert_true(throws_arg([&] { (void)drag_acceleration_N(r, v, w, 1e-12, 2.2, 0.0, 4.0); }));
    assert_true(throws_arg([&] { (void)drag_acceleration_N(r, v, w, 1e-12, 2.2, 0.03, 0.0); }));
    assert_true(throws_arg(
        [&] { (void)drag_acceleration_N(Vector3d(NAN, 0, 0), v, w, 1e-12, 2.2, 0.03, 4.0); }));
}

// ------------------------------------------------------------------ SRP

// M&G eqs. 3.85-3.87 as printed, in long double (64-bit mantissa): a
// reference for the penumbra with ~1e-12 rounding in nu.
double nu_long_double(const Vector3d &r, const Vector3d &s)
{
    long double rv[3], dv[3];
    long double rn = 0.0L, dn = 0.0L, dot = 0.0L;
    for (int i = 0; i < 3; ++i) {
        rv[i] = r[i];
        dv[i] = static_cast<long double>(s[i]) - rv[i];
        rn += rv[i] * rv[i];
        dn += dv[i] * dv[i];
        dot += rv[i] * dv[i];
    }
    rn = std::sqrt(rn);
    dn = std::sqrt(dn);
    const long double a = std::asin(static_cast<long double>(kSunRadius_m) / dn);
    const long double b = std::asin(static_cast<long double>(kEarthShadowRadius_m) / rn);
    const long double c = std::acos(-dot / (rn * dn));
    if (c >= a + b)
        return 1.0;
    if (c <= b - a)
        return 0.0;
    const long double x = (c * c + a * a - b * b) / (2.0L * c);
    const long double y = std::sqrt(a * a - x * x);
    const long double area = a * a * std::acos(x / a) + b * b * std::acos((c - x) / b) - c * y;
    return static_cast<double>(1.0L - area / (3.14159265358979323846264338327950288L * a * a));
}

void test_srp_orekit_golden(void **state)
{
    (void)state;
    const auto csv = forces_test::read_csv("tests/golden/sim/srp_shadow.csv");
    const double cr = csv.comment_value("cr");
    const double area = csv.comment_value("area_m2");
    const double mass = csv.comment_value("mass_kg");
    const double rs = csv.comment_value("sphere_radius_m");
    assert_true(csv.comment_value("sun_radius_m") == kSunRadius_m);
    assert_true(rs == kEarthShadowRadius_m);
    double worst_nu = 0.0;
    double worst_acc = 0.0;
    double worst_wgs84 = 0.0;
    double worst_ld = 0.0;
    double worst_ell = 0.0;
    double worst_f0 = 0.0;
    int penumbra = 0;
    int umbra = 0;
    for (const auto &row : csv.rows) {
        const Vector3d r(row[csv.col("x_m")], row[csv.col("y_m")], row[csv.col("z_m")]);
        const Vector3d s(row[csv.col("sun_x_m")], row[csv.col("sun_y_m")], row[csv.col("sun_z_m")]);
        const Vector3d a_ref(row[csv.col("ax")], row[csv.col("ay")], row[csv.col("az")]);
        const double nu_ref = row[csv.col("nu_sphere")];
        const double nu = shadow_fraction(r, s);
        penumbra += (nu_ref > 0.0 && nu_ref < 1.0) ? 1 : 0;
        umbra += (nu_ref == 0.0) ? 1 : 0;
        worst_nu = std::fmax(worst_nu, std::fabs(nu - nu_ref));
        worst_ld = std::fmax(worst_ld, std::fabs(nu - nu_long_double(r, s)));
        worst_wgs84 = std::fmax(worst_wgs84, std::fabs(nu - row[csv.col("nu_wgs84")]));
        // The ellipsoidal limb with Orekit's ITRF vectors, for Orekit's WGS84 shadow.
        const Vector3d r_e(row[csv.col("x_itrf_m")], row[csv.col("y_itrf_m")],
                           row[csv.col("z_itrf_m")]);
        const Vector3d s_e(row[csv.col("sun_x_itrf_m")], row[csv.col("sun_y_itrf_m")],
                           row[csv.col("sun_z_itrf_m")]);
        worst_ell = std::fmax(
            worst_ell, std::fabs(shadow_fraction_ellipsoid(r_e, s_e) - row[csv.col("nu_wgs84")]));
        // Flattening 0 is the sphere.
        worst_f0 =
            std::fmax(worst_f0, std::fabs(shadow_fraction_ellipsoid(r_e, s_e, rs, 0.0) - nu));
        const Vector3d a = srp_acceleration_N(r, s, cr, area, mass);
        // Relative to the full-sun magnitude so that umbra rows count too.
        const Vector3d full = srp_acceleration_N(r, s, 1.0, cr, area, mass);
        worst_acc = std::fmax(worst_acc, (a - a_ref).norm() / full.norm());
    }
    std::printf("srp vs Orekit: %zu points (%d penumbra, %d umbra): max |nu - nu_orekit| %.3e, "
                "max |a - a_orekit|/|a_sun| %.3e, max |nu - nu_long_double| %.3e; Orekit "
                "WGS84 shadow: spherical model max |dnu| %.3e, ellipsoidal limb max |dnu| %.3e "
                "(f = 0 vs sphere %.3e)\n",
                csv.rows.size(), penumbra, umbra, worst_nu, worst_acc, worst_ld, worst_wgs84,
                worst_ell, worst_f0);
    assert_true(penumbra >= 10 && umbra >= 10);
    // Against the long-double evaluation of the same equations: the rounding of
    // this implementation.
    assert_true(worst_ld < 1e-11);
    // Against Orekit: its maskingRatio evaluates the Earth segment as
    // b^2 acos((c - x)/b) - (c - x) sqrt(b^2 - (c - x)^2), whose cancellation
    // costs up to eps b^2 / (sqrt(2 (1 - (c-x)/b)) pi a^2) ~ 1e-9 in nu
    // (b ~ 1.2 rad, a ~ 4.7e-3 rad); measured 7.4e-10.
    assert_true(worst_nu < 1e-9);
    assert_true(worst_acc < 1e-9);
    assert_true(worst_ell < 1e-9);
    assert_true(worst_f0 < 1e-11);
}

void test_shadow_cases(void **state)
{
    (void)state;
    const Vector3d sun(1.496e11, 0.0, 0.0);
    // Sun side, terminator plane above the limb, and straight behind the Earth.
    assert_true(shadow_fraction(Vector3d(7e6, 0, 0), sun) == 1.0);
    assert_true(shadow_fraction(Vector3d(0, 7e6, 0), sun) == 1.0);
    assert_true(shadow_fraction(Vector3d(-7e6, 0, 0), sun) == 0.0);
    assert_true(shadow_fraction(Vector3d(-7e6, 0, 3e5), sun) == 0.0);

    // Hand case: equal apparent radii a = b and separation c = a. Two equal
    // discs at one radius apart overlap by a^2 (2 pi/3 - sqrt(3)/2), so
    // nu = 1 - (2 pi/3 - sqrt(3)/2)/pi = 1/3 + sqrt(3)/(2 pi) = 0.6089977810...
    const double r = 7e6;
    double theta = 0.0;
    double occ = 0.0;
    for (int i = 0; i < 50; ++i) {
        const Vector3d p = -r * Vector3d(std::cos(theta), std::sin(theta), 0.0);
        const Vector3d to_sun = sun - p;
        const double a = std::asin(kSunRadius_m / to_sun.norm());
        occ = r * std::sin(a);
        const double c = std::acos(-p.dot(to_sun) / (r * to_sun.norm()));
        theta += a - c;
    }
    const Vector3d p = -r * Vector3d(std::cos(theta), std::sin(theta), 0.0);
    const double hand = 1.0 / 3.0 + std::sqrt(3.0) / (2.0 * kPi);
    assert_true(std::fabs(hand - 0.6089977810442294) < 1e-15);
    assert_true(std::fabs(shadow_fraction(p, sun, occ) - hand) < 1e-10);

    // Annular: a small body (b = 1e-3 rad) centred on the Sun (a ~ 4.65e-3 rad).
    const Vector3d q(-1e6, 0.0, 0.0);
    const double b = 1e-3;
    const double a = std::asin(kSunRadius_m / (sun - q).norm());
    assert_true(std::fabs(shadow_fraction(q, sun, 1e6 * std::sin(b)) - (1.0 - b * b / (a * a))) <
                1e-14);

    // Penumbra continuity: walk across the shadow edge at 500 km in 1 m steps;
    // nu rises monotonically from 0 to 1 with no jump above the step's share.
    const double rr = 6878137.0;
    double prev = -1.0;
    double max_jump = 0.0;
    int inside = 0;
    // Behind the Earth, distance from the shadow axis 6.33e6 .. 6.43e6 m.
    for (double rho = 6.33e6; rho <= 6.43e6; rho += 1.0) {
        const Vector3d pt(-std::sqrt(rr * rr - rho * rho), rho, 0.0);
        const double nu = shadow_fraction(pt, sun);
        assert_true(nu >= 0.0 && nu <= 1.0);
        if (prev >= 0.0) {
            assert_true(nu >= prev - 1e-12);
            max_jump = std::fmax(max_jump, nu - prev);
        }
        inside += (nu > 0.0 && nu < 1.0) ? 1 : 0;
        prev = nu;
    }
    assert_true(prev == 1.0);
    assert_true(inside > 1000); // a penumbra band of several km
    assert_true(max_jump < 1e-3);
    std::printf("penumbra at 500 km (Sun in the orbit plane): %d m wide, max step %.3e per m\n",
                inside, max_jump);
    // Sun centre on the limb: a little over half the disc is visible (the limb is
    // convex). The Sun is put 1e6 times farther with a 1e6 times larger radius
    // (same apparent radius) so that its parallax does not move it off the limb.
    const double b_limb = std::asin(kEarthShadowRadius_m / rr);
    const Vector3d limb = -rr * Vector3d(std::cos(b_limb), std::sin(b_limb), 0.0);
    const double nu_limb =
        shadow_fraction(limb, 1e6 * sun, kEarthShadowRadius_m, 1e6 * kSunRadius_m);
    assert_true(nu_limb > 0.5 && nu_limb < 0.51);
}

void test_srp_hand(void **state)
{
    (void)state;
    // Sun at D_ref on +x, satellite 7000 km sunward: nu = 1, a along -x.
    const Vector3d sun(kSolarPressureRefDist_m, 0.0, 0.0);
    const Vector3d r(7000e3, 0.0, 0.0);
    const Vector3d a = srp_acceleration_N(r, sun, 1.5, 0.03, 4.0);
    const double d = kSolarPressureRefDist_m - 7000e3;
    const double hand =
        4.56e-6 * (kSolarPressureRefDist_m / d) * (kSolarPressureRefDist_m / d) * 1.5 * 0.03 / 4.0;
    assert_true(std::fabs(a.x() + hand) < 1e-15 * hand);
    assert_true(a.y() == 0.0 && a.z() == 0.0);
    assert_true(std::fabs(hand - 5.1300e-8) < 1e-11); // ~5.13e-8 m/s^2
    // Umbra: zero; half shadow halves it.
    assert_true(srp_acceleration_N(-r, sun, 1.5, 0.03, 4.0).norm() == 0.0);
    const Vector3d half = srp_acceleration_N(r, sun, 0.5, 1.5, 0.03, 4.0);
    assert_true(std::fabs(half.x() + 0.5 * hand) < 1e-15 * hand);
    // Errors.
    assert_true(throws_arg([&] { (void)srp_acceleration_N(r, sun, 1.5, 1.5, 0.03, 4.0); }));
    assert_true(throws_arg([&] { (void)srp_acceleration_N(r, sun, -0.1, 1.5, 0.03, 4.0); }));
    assert_true(throws_arg([&] { (void)srp_acceleration_N(r, sun, -1.0, 0.03, 4.0); }));
    assert_true(throws_arg([&] { (void)srp_acceleration_N(r, sun, 1.5, 0.0, 4.0); }));
    assert_true(throws_arg([&] { (void)srp_acceleration_N(r, sun, 1.5, 0.03, -4.0); }));
    assert_true(throws_arg([&] { (void)srp_acceleration_N(sun, sun, 1.0, 1.5, 0.03, 4.0); }));
    assert_true(throws_arg([&] { (void)shadow_fraction(Vector3d(6e6, 0, 0), sun); }));
    assert_true(throws_arg([&] { (void)shadow_fraction(r, sun, 0.0); }));
    assert_true(throws_arg([&] { (void)shadow_fraction(Vector3d(NAN, 0, 0), sun); }));
    assert_true(throws_arg([&] { (void)shadow_fraction_ellipsoid(Vector3d(0, 0, 6.35e6), sun); }));
    assert_true(throws_arg([&] { (void)shadow_fraction_ellipsoid(r, sun, 6378137.0, 1.0); }));
    // Sun exactly behind the Earth on the polar axis: umbra; in front: full sun.
    assert_true(shadow_fraction_ellipsoid(Vector3d(0, 0, -7e6), Vector3d(0, 0, 1.496e11)) == 0.0);
    assert_true(shadow_fraction_ellipsoid(Vector3d(0, 0, 7e6), Vector3d(0, 0, 1.496e11)) == 1.0);
}

// ------------------------------------------------------------------ third body

Vector3d naive_long_double(const Vector3d &r, const Vector3d &s, double gm)
{
    long double d[3], sv[3];
    long double dn = 0.0L;
    long double sn = 0.0L;
    for (int i = 0; i < 3; ++i) {
        d[i] = static_cast<long double>(s[i]) - static_cast<long double>(r[i]);
        sv[i] = s[i];
        dn += d[i] * d[i];
        sn += sv[i] * sv[i];
    }
    dn = std::sqrt(dn);
    sn = std::sqrt(sn);
    Vector3d out;
    for (int i = 0; i < 3; ++i) {
        out[i] = static_cast<double>(gm * (d[i] / (dn * dn * dn) - sv[i] / (sn * sn * sn)));
    }
    return out;
}

void test_third_body(void **state)
{
    (void)state;
    // On the Earth-Moon line: a = GM (1/(s - r)^2 - 1/s^2) along +x.
    const Vector3d r(7000e3, 0.0, 0.0);
    const Vector3d moon(384400e3, 0.0, 0.0);
    const Vector3d a = third_body_acceleration_N(r, moon, kGmMoon_m3_s2);
    const long double gm = kGmMoon_m3_s2;
    const long double hand =
        gm / ((384400e3L - 7000e3L) * (384400e3L - 7000e3L)) - gm / (384400e3L * 384400e3L);
    assert_true(std::fabs(a.x() - static_cast<double>(hand)) < 1e-14 * std::fabs(a.x()));
    // GM/s^2 ((1 - r/s)^-2 - 1) = 3.3180e-5 (2e + 3e^2 + 4e^3 + ...), e = r/s = 0.01821
    assert_true(std::fabs(a.x() - 1.24226e-6) < 1e-10);
    assert_true(a.y() == 0.0 && a.z() == 0.0);
    // General geometry against the direct formula in long double.
    const Vector3d pts[] = {{-2000e3, 5000e3, 4000e3}, {6678e3, 10.0, -3.0}, {0.0, 0.0, 42164e3}};
    const Vector3d bodies[] = {{1.2e11, -8.0e10, -3.4e10}, {-2.5e8, 2.9e8, 1.1e8}};
    const double gms[] = {kGmSun_m3_s2, kGmMoon_m3_s2};
    for (const Vector3d &p : pts) {
        for (int k = 0; k < 2; ++k) {
            const Vector3d x = third_body_acceleration_N(p, bodies[k], gms[k]);
            const Vector3d y = naive_long_double(p, bodies[k], gms[k]);
            assert_true((x - y).norm() < 1e-13 * y.norm());
        }
    }
    // At the Earth's centre the perturbation vanishes.
    assert_true(third_body_acceleration_N(Vector3d::Zero(), moon, kGmMoon_m3_s2).norm() < 1e-30);
    // Errors.
    assert_true(throws_arg([&] { (void)third_body_acceleration_N(r, Vector3d::Zero(), 1.0); }));
    assert_true(throws_arg([&] { (void)third_body_acceleration_N(moon, moon, 1.0); }));
    assert_true(throws_arg([&] { (void)third_body_acceleration_N(r, moon, 0.0); }));
    assert_true(
        throws_arg([&] { (void)third_body_acceleration_N(Vector3d(NAN, 0, 0), moon, 1.0); }));
}

void test_third_body_orekit_golden(void **state)
{
    (void)state;
    const auto csv = forces_test::read_csv("tests/golden/sim/third_body.csv");
    // The constants are Orekit's DE-440 values, bit for bit.
    assert_true(csv.comment_value("gm_sun") == kGmSun_m3_s2);
    assert_true(csv.comment_value("gm_moon") == kGmMoon_m3_s2);
    double worst_sun = 0.0;
    double worst_moon = 0.0;
    for (const auto &row : csv.rows) {
        auto v3 = [&](const char *x, const char *y, const char *z) {
            return Vector3d(row[csv.col(x)], row[csv.col(y)], row[csv.col(z)]);
        };
        const Vector3d r = v3("x_m", "y_m", "z_m");
        const Vector3d a_s =
            third_body_acceleration_N(r, v3("sun_x_m", "sun_y_m", "sun_z_m"), kGmSun_m3_s2);
        const Vector3d a_m =
            third_body_acceleration_N(r, v3("moon_x_m", "moon_y_m", "moon_z_m"), kGmMoon_m3_s2);
        const Vector3d ref_s = v3("sun_ax", "sun_ay", "sun_az");
        const Vector3d ref_m = v3("moon_ax", "moon_ay", "moon_az");
        worst_sun = std::fmax(worst_sun, (a_s - ref_s).norm() / ref_s.norm());
        worst_moon = std::fmax(worst_moon, (a_m - ref_m).norm() / ref_m.norm());
    }
    std::printf("third body vs Orekit ThirdBodyAttraction: %zu points, max rel. error Sun %.3e, "
                "Moon %.3e\n",
                csv.rows.size(), worst_sun, worst_moon);
    assert_true(csv.rows.size() >= 40);
    // Orekit forms the direct minus indirect term as written; for the Sun the two
    // terms cancel to |r|/|s| ~ 5e-5 of their size, so its rounding is ~1e4 ulp
    // (measured 4.2e-12); the Battin form here is checked to 1e-13 in long double.
    assert_true(worst_sun < 1e-10);
    assert_true(worst_moon < 1e-12);
}

} // namespace

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_drag_hand),    cmocka_unit_test(test_drag_orekit_golden),
        cmocka_unit_test(test_drag_errors),  cmocka_unit_test(test_srp_orekit_golden),
        cmocka_unit_test(test_shadow_cases), cmocka_unit_test(test_srp_hand),
        cmocka_unit_test(test_third_body),   cmocka_unit_test(test_third_body_orekit_golden),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
