#include "adcs_sim/dynamics/tle.hpp"

#include <erfa.h>

#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <sstream>
#include <stdexcept>
#include <vector>

namespace adcs::sim
{

namespace
{

constexpr std::size_t kLineColumns = 69;

// Columns are 1-based and inclusive, as every TLE format description counts
// them (Spacetrack Report No. 3, sec. 11; Vallado et al. 2006).
struct Field {
    int line;          // 1 or 2
    std::size_t first; // first column, 1-based
    std::size_t last;  // last column, inclusive
    const char *what;  // field name for messages
};

[[noreturn]] void fail(const Field &f, const std::string &text, const std::string &why)
{
    std::ostringstream msg;
    msg << "TLE line " << f.line << ", columns " << f.first << "-" << f.last << " (" << f.what
        << "): " << why << ", got '" << text << "'";
    throw std::invalid_argument(msg.str());
}

std::string cut(const std::string &line, const Field &f)
{
    return line.substr(f.first - 1, f.last - f.first + 1);
}

std::string trim(const std::string &s)
{
    std::size_t b = 0;
    std::size_t e = s.size();
    while (b < e && std::isspace(static_cast<unsigned char>(s[b])) != 0) {
        ++b;
    }
    while (e > b && std::isspace(static_cast<unsigned char>(s[e - 1])) != 0) {
        --e;
    }
    return s.substr(b, e - b);
}

bool all_digits(const std::string &s)
{
    if (s.empty()) {
        return false;
    }
    for (char c : s) {
        if (std::isdigit(static_cast<unsigned char>(c)) == 0) {
            return false;
        }
    }
    return true;
}

// A right-justified unsigned integer, leading blanks allowed; blank_value if
// the whole field is blank and blank_value >= 0.
long parse_uint(const std::string &line, const Field &f, long blank_value = -1)
{
    const std::string raw = cut(line, f);
    const std::string t = trim(raw);
    if (t.empty() && blank_value >= 0) {
        return blank_value;
    }
    if (!all_digits(t)) {
        fail(f, raw, "expected an unsigned integer");
    }
    return std::strtol(t.c_str(), nullptr, 10);
}

// A decimal number with optional sign and an explicit point ("-.00000084",
// " 34.2682"). Leading blanks allowed, nothing else.
double parse_decimal(const std::string &line, const Field &f)
{
    const std::string raw = cut(line, f);
    std::string t = trim(raw);
    std::size_t i = 0;
    if (i < t.size() && (t[i] == '+' || t[i] == '-')) {
        ++i;
    }
    bool digits = false;
    bool point = false;
    for (; i < t.size(); ++i) {
        if (std::isdigit(static_cast<unsigned char>(t[i])) != 0) {
            digits = true;
        } else if (t[i] == '.' && !point) {
            point = true;
        } else {
            fail(f, raw, "expected a decimal number");
        }
    }
    if (!digits) {
        fail(f, raw, "expected a decimal number");
    }
    errno = 0;
    const double v = std::strtod(t.c_str(), nullptr);
    if (errno != 0 || !std::isfinite(v)) {
        fail(f, raw, "number out of range");
    }
    return v;
}

// Digits with an assumed leading decimal point ("1859667" -> 0.1859667).
double parse_assumed_point(const std::string &line, const Field &f)
{
    const std::string raw = cut(line, f);
    const std::string t = trim(raw);
    if (!all_digits(t)) {
        fail(f, raw, "expected digits with an assumed leading decimal point");
    }
    return std::strtod(("0." + t).c_str(), nullptr);
}

// The packed exponential form " 28098-4" = +0.28098e-4 (sign or blank,
// mantissa digits with assumed leading point, exponent sign, one digit).
double parse_packed_exponent(const std::string &line, const Field &f)
{
    const std::string raw = cut(line, f);
    std::string t = trim(raw);
    if (t.empty()) {
        fail(f, raw, "expected a packed exponential like ' 12345-4'");
    }
    double sign = 1.0;
    if (t[0] == '-' || t[0] == '+') {
        sign = (t[0] == '-') ? -1.0 : 1.0;
        t = t.substr(1);
    }
    if (t.size() < 3) {
        fail(f, raw, "expected a packed exponential like ' 12345-4'");
    }
    const std::string mantissa = t.substr(0, t.size() - 2);
    const char esign = t[t.size() - 2];
    const char edigit = t[t.size() - 1];
    if (!all_digits(mantissa) || (esign != '-' && esign != '+') ||
        std::isdigit(static_cast<unsigned char>(edigit)) == 0) {
        fail(f, raw, "expected a packed exponential like ' 12345-4'");
    }
    const int exponent = (esign == '-' ? -1 : 1) * (edigit - '0');
    return sign * std::strtod(("0." + mantissa).c_str(), nullptr) * std::pow(10.0, exponent);
}

// Catalogue number, 5 digits, or Alpha-5 (a letter A-Z without I and O for
// the ten-thousands, 18 SDS convention for numbers 100000-339999).
long parse_satnum(const std::string &line, const Field &f)
{
    const std::string raw = cut(line, f);
    const char lead = raw[0];
    if (std::isupper(static_cast<unsigned char>(lead)) != 0) {
        if (lead == 'I' || lead == 'O') {
            fail(f, raw, "Alpha-5 catalogue numbers do not use I or O");
        }
        const std::string rest = raw.substr(1);
        if (!all_digits(rest)) {
            fail(f, raw, "expected an Alpha-5 catalogue number");
        }
        long value = lead - 'A' + 10;
        if (lead > 'I') {
            --value;
        }
        if (lead > 'O') {
            --value;
        }
        return value * 10000 + std::strtol(rest.c_str(), nullptr, 10);
    }
    return parse_uint(line, f);
}

void check_range(const std::string &line, const Field &f, double value, double lo, double hi,
                 bool hi_inclusive)
{
    if (!(value >= lo) || (hi_inclusive ? !(value <= hi) : !(value < hi))) {
        std::ostringstream why;
        why << "value " << value << " outside [" << lo << ", " << hi << (hi_inclusive ? "]" : ")");
        fail(f, cut(line, f), why.str());
    }
}

std::string clean_line(const std::string &line)
{
    std::string s = line;
    while (!s.empty() &&
           (s.back() == '\r' || s.back() == '\n' || s.back() == ' ' || s.back() == '\t')) {
        s.pop_back();
    }
    return s;
}

void check_shape(const std::string &line, int number, bool verify_checksum)
{
    if (line.size() != kLineColumns) {
        std::ostringstream msg;
        msg << "TLE line " << number << ": expected " << kLineColumns
            << " columns (after trimming trailing blanks), got " << line.size() << ": '" << line
            << "'";
        throw std::invalid_argument(msg.str());
    }
    for (std::size_t i = 0; i < line.size(); ++i) {
        const auto c = static_cast<unsigned char>(line[i]);
        if (c < 0x20 || c > 0x7e) {
            std::ostringstream msg;
            msg << "TLE line " << number << ", column " << (i + 1)
                << ": non-printable or non-ASCII character (code " << static_cast<int>(c) << ")";
            throw std::invalid_argument(msg.str());
        }
    }
    if (line[0] != static_cast<char>('0' + number) || line[1] != ' ') {
        std::ostringstream msg;
        msg << "TLE line " << number << ", columns 1-2: expected '" << number << " ', got '"
            << line.substr(0, 2) << "'";
        throw std::invalid_argument(msg.str());
    }
    // The blank columns between fields (a shifted field would otherwise be
    // read silently with wrong digits).
    static const std::vector<std::size_t> kBlank1 = {2, 9, 18, 33, 44, 53, 62, 64};
    static const std::vector<std::size_t> kBlank2 = {2, 8, 17, 26, 34, 43, 52};
    for (std::size_t col : (number == 1) ? kBlank1 : kBlank2) {
        if (line[col - 1] != ' ') {
            std::ostringstream msg;
            msg << "TLE line " << number << ", column " << col
                << ": expected a blank between fields, got '" << line[col - 1] << "'";
            throw std::invalid_argument(msg.str());
        }
    }
    if (verify_checksum) {
        const Field f{number, 69, 69, "checksum"};
        const long given = parse_uint(line, f);
        const int computed = tle_checksum(line);
        if (given != computed) {
            fail(f, line.substr(68, 1),
                 "checksum mismatch: the first 68 columns sum to " + std::to_string(computed));
        }
    }
}

} // namespace

int tle_checksum(const std::string &line)
{
    if (line.size() < 68) {
        throw std::invalid_argument("tle_checksum: line shorter than 68 columns: '" + line + "'");
    }
    int sum = 0;
    for (std::size_t i = 0; i < 68; ++i) {
        const char c = line[i];
        if (c >= '0' && c <= '9') {
            sum += c - '0';
        } else if (c == '-') {
            sum += 1;
        }
    }
    return sum % 10;
}

TleElements parse_tle(const std::string &line1_in, const std::string &line2_in,
                      const TleParseOptions &options)
{
    const std::string l1 = clean_line(line1_in);
    const std::string l2 = clean_line(line2_in);
    check_shape(l1, 1, options.verify_checksum);
    check_shape(l2, 2, options.verify_checksum);

    TleElements el;

    // Line 1.
    el.satnum = parse_satnum(l1, {1, 3, 7, "catalogue number"});
    const char cls = l1[7];
    if (cls != 'U' && cls != 'C' && cls != 'S' && cls != ' ') {
        fail({1, 8, 8, "classification"}, std::string(1, cls), "expected U, C, S or blank");
    }
    el.classification = (cls == ' ') ? 'U' : cls;
    el.intl_designator = trim(l1.substr(9, 8));
    const Field f_year{1, 19, 20, "epoch year"};
    const std::string year_text = cut(l1, f_year);
    if (!all_digits(year_text)) {
        fail(f_year, year_text, "expected two digits");
    }
    const long yy = std::strtol(year_text.c_str(), nullptr, 10);
    // Two-digit year rule of 18 SDS (Vallado et al. 2006): 57-99 -> 19xx.
    el.epoch_year = static_cast<int>(yy >= 57 ? 1900 + yy : 2000 + yy);

    const Field f_day{1, 21, 32, "epoch day of year"};
    const std::string day_raw = cut(l1, f_day);
    const std::string day_text = trim(day_raw);
    const std::size_t point = day_text.find('.');
    const std::string day_int_text = day_text.substr(0, point);
    const std::string day_frac_text =
        (point == std::string::npos) ? std::string() : day_text.substr(point + 1);
    if (!all_digits(day_int_text) || (!day_frac_text.empty() && !all_digits(day_frac_text))) {
        fail(f_day, day_raw, "expected a day of year like '179.78495062'");
    }
    const long day_int = std::strtol(day_int_text.c_str(), nullptr, 10);
    const double day_frac =
        day_frac_text.empty() ? 0.0 : std::strtod(("0." + day_frac_text).c_str(), nullptr);
    const bool leap =
        (el.epoch_year % 4 == 0 && el.epoch_year % 100 != 0) || el.epoch_year % 400 == 0;
    if (day_int < 1 || day_int > (leap ? 366 : 365)) {
        fail(f_day, day_raw,
             "day of year outside 1.." + std::to_string(leap ? 366 : 365) + " for " +
                 std::to_string(el.epoch_year));
    }
    el.epoch_day_of_year = static_cast<double>(day_int) + day_frac;
    double djm0 = 0.0;
    double djm = 0.0;
    if (eraCal2jd(el.epoch_year, 1, 1, &djm0, &djm) != 0) {
        fail(f_year, year_text, "ERFA rejected the year");
    }
    // JD of Jan 1 00:00 is djm0 + djm; day 1.0 is that instant.
    el.epoch_utc_jd1 = djm0 + djm + static_cast<double>(day_int - 1);
    el.epoch_utc_jd2 = day_frac;

    el.ndot_over_2_rev_day2 = parse_decimal(l1, {1, 34, 43, "first derivative of mean motion / 2"});
    el.nddot_over_6_rev_day3 =
        parse_packed_exponent(l1, {1, 45, 52, "second derivative of mean motion / 6"});
    el.bstar_per_earth_radii = parse_packed_exponent(l1, {1, 54, 61, "B* drag term"});
    el.ephemeris_type = static_cast<int>(parse_uint(l1, {1, 63, 63, "ephemeris type"}, 0));
    el.element_set_number = static_cast<int>(parse_uint(l1, {1, 65, 68, "element set number"}, 0));

    // Line 2.
    const Field f_sat2{2, 3, 7, "catalogue number"};
    const long satnum2 = parse_satnum(l2, f_sat2);
    if (satnum2 != el.satnum) {
        fail(f_sat2, cut(l2, f_sat2),
             "catalogue number differs from line 1 (" + std::to_string(el.satnum) + ")");
    }
    const Field f_inc{2, 9, 16, "inclination"};
    el.inclination_deg = parse_decimal(l2, f_inc);
    check_range(l2, f_inc, el.inclination_deg, 0.0, 180.0, true);
    const Field f_raan{2, 18, 25, "right ascension of the ascending node"};
    el.raan_deg = parse_decimal(l2, f_raan);
    check_range(l2, f_raan, el.raan_deg, 0.0, 360.0, true);
    el.eccentricity = parse_assumed_point(l2, {2, 27, 33, "eccentricity"});
    const Field f_argp{2, 35, 42, "argument of perigee"};
    el.arg_perigee_deg = parse_decimal(l2, f_argp);
    check_range(l2, f_argp, el.arg_perigee_deg, 0.0, 360.0, true);
    const Field f_ma{2, 44, 51, "mean anomaly"};
    el.mean_anomaly_deg = parse_decimal(l2, f_ma);
    check_range(l2, f_ma, el.mean_anomaly_deg, 0.0, 360.0, true);
    const Field f_n{2, 53, 63, "mean motion"};
    el.mean_motion_rev_day = parse_decimal(l2, f_n);
    if (!(el.mean_motion_rev_day > 0.0)) {
        fail(f_n, cut(l2, f_n), "mean motion must be positive");
    }
    el.rev_number = parse_uint(l2, {2, 64, 68, "revolution number"}, 0);
    return el;
}

TleElements parse_tle(const std::string &name_line, const std::string &line1,
                      const std::string &line2, const TleParseOptions &options)
{
    TleElements el = parse_tle(line1, line2, options);
    std::string name = trim(clean_line(name_line));
    // CelesTrak's 3LE form prefixes the name with "0 ".
    if (name.size() >= 2 && name[0] == '0' && name[1] == ' ') {
        name = trim(name.substr(2));
    }
    el.name = name;
    return el;
}

TleElements parse_tle_text(const std::string &text, const TleParseOptions &options)
{
    std::vector<std::string> lines;
    std::istringstream in(text);
    std::string line;
    while (std::getline(in, line)) {
        if (!trim(line).empty()) {
            lines.push_back(line);
        }
    }
    if (lines.size() == 2) {
        return parse_tle(lines[0], lines[1], options);
    }
    if (lines.size() == 3) {
        return parse_tle(lines[0], lines[1], lines[2], options);
    }
    throw std::invalid_argument("TLE text: expected 2 or 3 non-blank lines, got " +
                                std::to_string(lines.size()));
}

} // namespace adcs::sim
