// Earth orientation parameters (EOP) from an IERS finals2000A file: polar
// motion, UT1-UTC and the celestial pole offsets dX, dY, interpolated
// linearly by MJD(UTC). Without a file every parameter is zero
// (EopTable::zero()): UT1 = UTC, no polar motion, the bare IAU 2006/2000A
// pole; that costs up to 0.9 s of UT1 (~400 m along track at the equator)
// and ~0.5" of polar motion (~15 m on the ground). docs/models/time-frames.md.
#pragma once

#include <string>
#include <vector>

#include "adcs_sim/env/time.hpp"

namespace adcs::sim
{

struct EopValues {
    double xp_rad = 0.0;          // [rad] polar motion x_p
    double yp_rad = 0.0;          // [rad] polar motion y_p
    double ut1_minus_utc_s = 0.0; // [s] UT1 - UTC
    double dx_rad = 0.0;          // [rad] celestial pole offset dX (IAU 2006/2000A)
    double dy_rad = 0.0;          // [rad] celestial pole offset dY
};

class EopTable
{
  public:
    // The all-zero table: valid at every date.
    static EopTable zero();

    // Read an IERS finals2000A file (fixed columns, IERS readme
    // "finals2000A"): MJD in columns 8-15, Bulletin A polar motion x, y
    // [arcsec] in 19-27 and 38-46, UT1-UTC [s] in 59-68, dX, dY [mas] in
    // 98-106 and 117-125. Bulletin A values are used throughout (they are
    // present on every line, final or predicted; Bulletin B columns are
    // ignored). Blank dX/dY (far predictions) count as zero. Lines without
    // polar motion or UT1 (the file's future placeholders) end the table;
    // data after them is an error. Throws std::runtime_error naming the file
    // (missing) or file:line (malformed field, MJD not increasing by days).
    static EopTable load(const std::string &path);

    bool is_zero() const { return mjd_.empty(); }
    double first_mjd() const; // [d] MJD(UTC) of the first row (zero table: -inf)
    double last_mjd() const;  // [d] MJD(UTC) of the last row (zero table: +inf)
    const std::string &path() const { return path_; }

    // Linear interpolation at MJD(UTC); UT1-UTC is interpolated across a
    // leap second without the 1 s step. Throws std::out_of_range naming the
    // MJD and the table's span when the date is outside it.
    EopValues at_mjd_utc(double mjd_utc) const;
    EopValues at(Instant t) const { return is_zero() ? EopValues{} : at_mjd_utc(mjd_utc(t)); }

  private:
    std::string path_;
    std::vector<double> mjd_;
    std::vector<EopValues> rows_;
};

} // namespace adcs::sim
