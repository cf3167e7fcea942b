// adcs-sim field: the IGRF geomagnetic field at one point and instant.
//   adcs-sim field --model igrf14 --date 2027-03-01T12:00:00Z --lat-deg 45
//       --lon-deg 10 --alt-km 500 [--frame ned|itrf|gcrf] [--eop FILE]
//       [--allow-extrapolation] [--json]
// JSON: frame ned -> {"north_nT", "east_nT", "down_nT"} (geodetic NED);
// frames itrf and gcrf -> {"x_nT", "y_nT", "z_nT"}. GCRF uses the zero EOP
// unless --eop names an IERS finals2000A file. Bad arguments, including a
// date outside the model's validity without --allow-extrapolation, exit 2;
// a missing data file exits 1 (main.cpp).
#include <cmath>
#include <cstdio>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>

#include "adcs_sim/env/eop.hpp"
#include "adcs_sim/env/frames.hpp"
#include "adcs_sim/env/igrf.hpp"
#include "adcs_sim/env/time.hpp"
#include "commands.hpp"

namespace adcs::sim::cli
{

namespace
{

struct FieldOptions {
    std::string model = "igrf14";
    std::string date;
    double lat_deg = 0.0;
    double lon_deg = 0.0;
    double alt_km = 0.0;
    std::string frame = "ned";
    std::string eop_path;
    bool allow_extrapolation = false;
    bool json = false;
};

int run_field(const FieldOptions &o)
{
    constexpr double kDeg = 3.14159265358979323846 / 180.0;
    if (!std::isfinite(o.lat_deg) || std::fabs(o.lat_deg) > 90.0) {
        throw UsageError("--lat-deg: " + std::to_string(o.lat_deg) + " is outside -90..90");
    }
    if (!std::isfinite(o.lon_deg) || std::fabs(o.lon_deg) > 360.0) {
        throw UsageError("--lon-deg: " + std::to_string(o.lon_deg) + " is outside -360..360");
    }
    if (!std::isfinite(o.alt_km) || o.alt_km < -1000.0 || o.alt_km > 100000.0) {
        throw UsageError("--alt-km: " + std::to_string(o.alt_km) + " is outside -1000..100000 km");
    }
    Instant t;
    try {
        t = instant_from_iso_utc(o.date);
    } catch (const std::invalid_argument &e) {
        throw UsageError(std::string("--date: ") + e.what());
    }
    const IgrfGeneration gen =
        o.model == "igrf13" ? IgrfGeneration::igrf13 : IgrfGeneration::igrf14;
    const IgrfModel model = IgrfModel::load(gen);
    const double year = decimal_year_utc(t);
    IgrfCoefficients c;
    try {
        model.coefficients(year, o.allow_extrapolation, c);
    } catch (const std::out_of_range &e) {
        throw UsageError(std::string("--date: ") + o.date + " (" + std::to_string(year) +
                         ") is outside " + o.model + "'s validity " +
                         std::to_string(model.first_year()).substr(0, 6) + " - " +
                         std::to_string(model.last_year()).substr(0, 6) +
                         "; pass --allow-extrapolation to extrapolate");
    }
    const Geodetic g{o.lat_deg * kDeg, o.lon_deg * kDeg, o.alt_km * 1000.0};
    nlohmann::json out;
    char line[256];
    if (o.frame == "ned") {
        const FieldNed b = igrf_field_ned_nT(c, g.lat_rad, g.lon_rad, g.height_m);
        out["north_nT"] = b.north_nT;
        out["east_nT"] = b.east_nT;
        out["down_nT"] = b.down_nT;
        std::snprintf(
            line, sizeof line, "north %.1f nT, east %.1f nT, down %.1f nT (|B| %.1f nT)",
            b.north_nT, b.east_nT, b.down_nT,
            std::sqrt(b.north_nT * b.north_nT + b.east_nT * b.east_nT + b.down_nT * b.down_nT));
    } else {
        const Eigen::Vector3d r_E = geodetic_to_itrf_m(g);
        Eigen::Vector3d b = igrf_field_itrf_nT(c, r_E);
        if (o.frame == "gcrf") {
            const EopTable eop = o.eop_path.empty() ? EopTable::zero() : EopTable::load(o.eop_path);
            EarthOrientation eo;
            try {
                eo = earth_orientation(t, eop);
            } catch (const std::out_of_range &e) {
                throw UsageError(std::string("--date: ") + e.what());
            }
            b = eo.dcm_EN.transpose() * b;
        }
        out["x_nT"] = b.x();
        out["y_nT"] = b.y();
        out["z_nT"] = b.z();
        std::snprintf(line, sizeof line, "x %.1f nT, y %.1f nT, z %.1f nT (|B| %.1f nT)", b.x(),
                      b.y(), b.z(), b.norm());
    }
    if (o.json) {
        std::cout << out.dump() << "\n";
    } else {
        std::cout << (gen == IgrfGeneration::igrf14 ? "IGRF-14 " : "IGRF-13 ") << to_iso_utc(t)
                  << " lat " << o.lat_deg << " deg, lon " << o.lon_deg << " deg, alt " << o.alt_km
                  << " km, " << o.frame << ": " << line << "\n";
    }
    return 0;
}

const Registrar registrar("field", [](CLI::App &app) -> std::function<int()> {
    auto o = std::make_shared<FieldOptions>();
    app.description(
        "IGRF geomagnetic field at a WGS84 point: geodetic NED, ITRF or GCRF vector [nT]");
    app.add_option("--model", o->model, "igrf14 (default, valid 1900-2030) or igrf13 (1900-2025)")
        ->check(CLI::IsMember({"igrf14", "igrf13"}));
    app.add_option("--date", o->date, "UTC instant, ISO 8601: 2027-03-01T12:00:00Z")->required();
    app.add_option("--lat-deg", o->lat_deg, "geodetic latitude [deg], -90..90")->required();
    app.add_option("--lon-deg", o->lon_deg, "east longitude [deg]")->required();
    app.add_option("--alt-km", o->alt_km, "height above the WGS84 ellipsoid [km]")->required();
    app.add_option("--frame", o->frame,
                   "ned (north/east/down, default), itrf or gcrf (x/y/z); gcrf uses the zero EOP "
                   "unless --eop")
        ->check(CLI::IsMember({"ned", "itrf", "gcrf"}));
    app.add_option("--eop", o->eop_path, "IERS finals2000A file for --frame gcrf")
        ->check(CLI::ExistingFile);
    app.add_flag("--allow-extrapolation", o->allow_extrapolation,
                 "accept dates outside the model's validity (secular variation continued)");
    app.add_flag("--json", o->json, "print one JSON object instead of a sentence");
    return [o] { return run_field(*o); };
});

} // namespace

} // namespace adcs::sim::cli
