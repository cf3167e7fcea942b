// The real environment and force models behind the propagator (orbit_models.hpp).
#include "adcs_sim/dynamics/orbit_models.hpp"

#include <cmath>
#include <sstream>
#include <stdexcept>

#include "adcs_sim/env/data_path.hpp"
#include "adcs_sim/env/ephemeris.hpp"
#include "adcs_sim/dynamics/forces.hpp"

namespace adcs::sim
{

EopEnvironment::EopEnvironment(std::shared_ptr<const EopTable> eop, double cip_node_step_s)
    : eop_(eop ? std::move(eop) : throw std::invalid_argument("EopEnvironment: EOP table is null")),
      cache_(*eop_, cip_node_step_s)
{
}

void EopEnvironment::earth_orientation(Instant t, Eigen::Matrix3d &dcm_EN,
                                       Eigen::Vector3d &omega_EN_E_rad_s)
{
    const EarthOrientation eo = cache_.at(t);
    dcm_EN = eo.dcm_EN;
    omega_EN_E_rad_s = eo.omega_EN_E_rad_s;
}

Eigen::Vector3d EopEnvironment::sun_N_m(Instant t)
{
    return sun_position_gcrf_m(t, false);
}

Eigen::Vector3d EopEnvironment::moon_N_m(Instant t)
{
    return moon_position_gcrf_m(t);
}

namespace
{

// Harris-Priester drag as Orekit evaluates it (so that the Orekit comparison
// tests our propagator, not two readings of the model): the density at the
// radial height above the WGS84 ellipsoid (atmosphere.hpp,
// wgs84_radial_height_m) with the bulge geometry in ITRF, the atmosphere
// co-rotating with ITRF: v_rel = v_N - omega x r_N (Montenbruck & Gill 2000,
// eq. 3.98).
class HarrisPriesterDrag : public ForceModel
{
  public:
    HarrisPriesterDrag(double exponent, double cd, double area_m2, double mass_kg)
        : hp_(exponent), cd_(cd), area_(area_m2), mass_(mass_kg)
    {
    }
    Eigen::Vector3d acceleration_N(const ForceContext &c) override
    {
        const double h = wgs84_radial_height_m(c.r_E_m);
        const Eigen::Vector3d sun_E = c.dcm_EN * c.sun_N_m;
        const double rho = hp_.density_kg_m3(h, c.r_E_m, sun_E);
        if (rho == 0.0) {
            return Eigen::Vector3d::Zero();
        }
        const Eigen::Vector3d omega_N = c.dcm_EN.transpose() * c.omega_EN_E_rad_s;
        return drag_acceleration_N(c.r_N_m, c.v_N_m_s, omega_N, rho, cd_, area_, mass_);
    }
    const char *name() const override { return "Harris-Priester drag"; }
    bool needs_sun() const override { return true; }

  private:
    HarrisPriester hp_;
    double cd_, area_, mass_;
};

// Cannonball SRP; the visible fraction of the Sun from the conical shadow of
// the WGS84 ellipsoid (Orekit's OccultationEngine limb construction,
// forces.hpp shadow_fraction_ellipsoid) or of a sphere of 6378137 m.
class CannonballSrp : public ForceModel
{
  public:
    CannonballSrp(double cr, double area_m2, double mass_kg, ShadowModel shadow)
        : cr_(cr), area_(area_m2), mass_(mass_kg), shadow_(shadow)
    {
    }
    Eigen::Vector3d acceleration_N(const ForceContext &c) override
    {
        const double nu = shadow_ == ShadowModel::wgs84_ellipsoid
                              ? shadow_fraction_ellipsoid(c.r_E_m, c.dcm_EN * c.sun_N_m)
                              : shadow_fraction(c.r_N_m, c.sun_N_m);
        return srp_acceleration_N(c.r_N_m, c.sun_N_m, nu, cr_, area_, mass_);
    }
    const char *name() const override { return "solar radiation pressure"; }
    bool needs_sun() const override { return true; }

  private:
    double cr_, area_, mass_;
    ShadowModel shadow_;
};

class SunMoonPointMasses : public ForceModel
{
  public:
    Eigen::Vector3d acceleration_N(const ForceContext &c) override
    {
        return third_body_acceleration_N(c.r_N_m, c.sun_N_m, kGmSun_m3_s2) +
               third_body_acceleration_N(c.r_N_m, c.moon_N_m, kGmMoon_m3_s2);
    }
    const char *name() const override { return "Sun and Moon point masses"; }
    bool needs_sun() const override { return true; }
    bool needs_moon() const override { return true; }
};

void require_positive(double v, const char *what)
{
    if (!(v > 0.0) || !std::isfinite(v)) {
        std::ostringstream msg;
        msg << "orbit force configuration: " << what << " = " << v
            << " must be positive and finite";
        throw std::invalid_argument(msg.str());
    }
}

} // namespace

void validate(const OrbitForceConfig &c)
{
    if (c.gravity == GravityOption::spherical_harmonics) {
        if (c.degree < 0 || c.order < 0 || c.order > c.degree) {
            throw std::invalid_argument(
                "orbit force configuration: gravity degree " + std::to_string(c.degree) +
                " and order " + std::to_string(c.order) + " must satisfy 0 <= order <= degree");
        }
    }
    if (c.drag || c.srp) {
        require_positive(c.mass_kg, "mass_kg");
        require_positive(c.area_m2, "area_m2");
    }
    if (c.drag) {
        require_positive(c.cd, "cd");
    }
    if (c.srp && (!(c.cr >= 0.0) || !std::isfinite(c.cr))) {
        throw std::invalid_argument("orbit force configuration: cr = " + std::to_string(c.cr) +
                                    " must be >= 0");
    }
    require_positive(c.body_node_step_s, "body_node_step_s");
}

std::unique_ptr<OrbitDynamics> make_orbit_dynamics(Instant epoch, const OrbitForceConfig &config,
                                                   std::shared_ptr<OrbitEnvironment> environment)
{
    validate(config);
    auto dyn =
        std::make_unique<OrbitDynamics>(epoch, std::move(environment), config.body_node_step_s);
    const std::string file =
        config.gravity_file.empty() ? data_file("gravity/eigen-6s_d70.gfc") : config.gravity_file;
    const IcgemGravityModel model = IcgemGravityModel::load(file);
    const GravityCoefficients coeffs = model.coefficients_at(epoch);
    switch (config.gravity) {
    case GravityOption::point_mass:
        dyn->add(std::make_unique<FieldGravity>(GravityField::point_mass(coeffs.gm_m3_s2)));
        break;
    case GravityOption::j2:
        dyn->add(std::make_unique<FieldGravity>(
            GravityField::j2_only(coeffs.gm_m3_s2, coeffs.radius_m, coeffs.j2())));
        break;
    case GravityOption::spherical_harmonics:
        if (config.degree > model.max_degree()) {
            throw std::invalid_argument("orbit force configuration: gravity degree " +
                                        std::to_string(config.degree) + " exceeds the " +
                                        std::to_string(model.max_degree()) + " of " + file);
        }
        dyn->add(std::make_unique<FieldGravity>(GravityField(coeffs, config.degree, config.order)));
        break;
    }
    if (config.drag) {
        dyn->add(std::make_unique<HarrisPriesterDrag>(config.hp_exponent, config.cd, config.area_m2,
                                                      config.mass_kg));
    }
    if (config.srp) {
        dyn->add(std::make_unique<CannonballSrp>(config.cr, config.area_m2, config.mass_kg,
                                                 config.shadow));
    }
    if (config.third_body) {
        dyn->add(std::make_unique<SunMoonPointMasses>());
    }
    return dyn;
}

IgrfFieldSource::IgrfFieldSource(std::shared_ptr<const IgrfModel> model,
                                 std::shared_ptr<EopEnvironment> environment, double refresh_days)
    : model_(std::move(model)), env_(std::move(environment)), refresh_days_(refresh_days)
{
    if (!model_ || !env_) {
        throw std::invalid_argument("IgrfFieldSource: model and environment must not be null");
    }
    if (!(refresh_days > 0.0) || !std::isfinite(refresh_days)) {
        throw std::invalid_argument("IgrfFieldSource: refresh_days must be positive");
    }
}

Eigen::Vector3d IgrfFieldSource::b_N_T(Instant t, const Eigen::Vector3d &r_N_m)
{
    const double jd = t.tt1 + t.tt2;
    if (std::abs(jd - coeff_jd_) > refresh_days_) {
        model_->coefficients(decimal_year_utc(t), false, coeffs_);
        coeff_jd_ = jd;
    }
    return 1e-9 * igrf_field_gcrf_nT(coeffs_, env_->orientation(t), r_N_m);
}

} // namespace adcs::sim
