// Two-line element sets (TLE) as published by 18 SDS / CelesTrak, parsed into
// mean elements for SGP4/SDP4 (sgp4.hpp). Column layout: Hoots & Roehrich,
// Spacetrack Report No. 3 (1980), and the format notes of Vallado, Crawford,
// Hujsak & Kelso, "Revisiting Spacetrack Report #3", AIAA 2006-6753.
#pragma once

#include <string>

namespace adcs::sim
{

// The mean elements of one TLE, in the units the format uses (SGP4 converts
// them). Angles are the TEME mean elements of the epoch (Kozai mean motion).
struct TleElements {
    std::string name;               // [-] optional line-0 name, trimmed ("" if none)
    long satnum = 0;                // [-] catalogue number (Alpha-5 letters decoded)
    char classification = 'U';      // [-] U, C or S (blank read as U)
    std::string intl_designator;    // [-] e.g. "58002B", trimmed, may be empty
    int epoch_year = 0;             // [-] four-digit year (two-digit rule: 57-99 -> 19xx)
    double epoch_day_of_year = 0.0; // [d] day of year, 1.0 = Jan 1 00:00 UTC
    double epoch_utc_jd1 = 0.0;     // [d] UTC Julian date, large part (midnight of the epoch day)
    double epoch_utc_jd2 = 0.0;     // [d] UTC Julian date, fraction of the epoch day
    double ndot_over_2_rev_day2 = 0.0;  // [rev/d^2] first derivative of mean motion / 2
    double nddot_over_6_rev_day3 = 0.0; // [rev/d^3] second derivative of mean motion / 6
    double bstar_per_earth_radii = 0.0; // [1/Earth radii] SGP4 drag term B*
    int ephemeris_type = 0;             // [-] 0 for SGP4 elements (blank read as 0)
    int element_set_number = 0;         // [-]
    double inclination_deg = 0.0;       // [deg] 0..180
    double raan_deg = 0.0;              // [deg] right ascension of ascending node, 0..360
    double eccentricity = 0.0;          // [-] 0 <= e < 1
    double arg_perigee_deg = 0.0;       // [deg] 0..360
    double mean_anomaly_deg = 0.0;      // [deg] 0..360
    double mean_motion_rev_day = 0.0;   // [rev/d] Kozai mean motion, > 0
    long rev_number = 0;                // [-] revolution number at epoch
};

// Options for parse_tle. The published verification set (SGP4-VER.TLE)
// deliberately carries bad checksums on its error-code cases, so checking can
// be turned off; it is on by default.
struct TleParseOptions {
    bool verify_checksum = true;
};

// The modulo-10 checksum of the first 68 columns of a TLE line: digits count
// their value, '-' counts 1, everything else 0. Needs line.size() >= 68.
int tle_checksum(const std::string &line);

// Parse a TLE from two lines, or three with a leading name line. Trailing
// whitespace and '\r' are ignored; each element line must then have exactly 69
// columns. Checks line numbers, matching catalogue numbers, checksums (unless
// disabled), every numeric field's syntax and range. Throws
// std::invalid_argument naming the line, the columns, the field and the text.
TleElements parse_tle(const std::string &line1, const std::string &line2,
                      const TleParseOptions &options = {});
TleElements parse_tle(const std::string &name_line, const std::string &line1,
                      const std::string &line2, const TleParseOptions &options = {});

// The same from one text block of two or three lines ('\n' or "\r\n" separated).
TleElements parse_tle_text(const std::string &text, const TleParseOptions &options = {});

} // namespace adcs::sim
