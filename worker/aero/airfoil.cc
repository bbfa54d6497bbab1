#include "worker/aero/airfoil.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <fstream>
#include <iterator>
#include <numbers>
#include <optional>
#include <sstream>
#include <string_view>
#include <system_error>
#include <utility>

#include "absl/status/status.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/string_view.h"
#include "core/rotor_geometry.h"
#include "worker/aero/builtin_airfoils.h"

namespace rotortrim::aero {
namespace {

constexpr double kPi = std::numbers::pi;
constexpr double kDegPerRad = 180.0 / kPi;

absl::string_view ToAbsl(std::string_view s) { return absl::string_view(s.data(), s.size()); }

// ---------------------------------------------------------------------------
// C81 parsing helpers.

constexpr int kC81FieldWidth = 7;
constexpr int kC81ValuesPerLine = 9;

bool IsBlank(char c) { return c == ' ' || c == '\t' || c == '\r'; }

absl::string_view TrimSpaces(absl::string_view s) {
  while (!s.empty() && IsBlank(s.front())) s.remove_prefix(1);
  while (!s.empty() && IsBlank(s.back())) s.remove_suffix(1);
  return s;
}

// The trimmed text of columns [start, start + width) of `line` (0-based);
// empty if the line is shorter or the columns are blank.
absl::string_view Columns(absl::string_view line, std::size_t start, std::size_t width) {
  if (start >= line.size()) return {};
  return TrimSpaces(line.substr(start, width));
}

std::optional<double> ParseDouble(absl::string_view token) {
  if (token.empty()) return std::nullopt;
  if (token.front() == '+') token.remove_prefix(1);
  double v = 0;
  const auto [ptr, ec] = std::from_chars(token.data(), token.data() + token.size(), v);
  if (ec != std::errc() || ptr != token.data() + token.size() || !std::isfinite(v)) {
    return std::nullopt;
  }
  return v;
}

std::optional<int> ParseInt(absl::string_view token) {
  if (token.empty()) return std::nullopt;
  if (token.front() == '+') token.remove_prefix(1);
  int v = 0;
  const auto [ptr, ec] = std::from_chars(token.data(), token.data() + token.size(), v);
  if (ec != std::errc() || ptr != token.data() + token.size()) return std::nullopt;
  return v;
}

std::vector<absl::string_view> SplitLines(absl::string_view text) {
  std::vector<absl::string_view> lines;
  std::size_t begin = 0;
  while (begin < text.size()) {
    std::size_t end = text.find('\n', begin);
    if (end == absl::string_view::npos) end = text.size();
    absl::string_view line = text.substr(begin, end - begin);
    if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
    lines.push_back(line);
    begin = end + 1;
  }
  return lines;
}

// Whitespace-separated tokens of a line.
std::vector<absl::string_view> Tokens(absl::string_view line) {
  std::vector<absl::string_view> out;
  std::size_t k = 0;
  while (k < line.size()) {
    while (k < line.size() && IsBlank(line[k])) ++k;
    const std::size_t start = k;
    while (k < line.size() && !IsBlank(line[k])) ++k;
    if (k > start) out.push_back(line.substr(start, k - start));
  }
  return out;
}

constexpr const char* kCountNames[6] = {"CL Mach count",  "CL angle count", "CD Mach count",
                                        "CD angle count", "CM Mach count",  "CM angle count"};

// Reader of the numbers of the three tables, in either layout. Lines are
// 0-based internally and reported 1-based.
class C81Reader {
 public:
  C81Reader(absl::string_view text, absl::string_view source)
      : source_(std::string(source)), lines_(SplitLines(text)) {}

  absl::Status Error(std::size_t line_index, absl::string_view what) const {
    return absl::InvalidArgumentError(absl::StrCat(source_, ":", line_index + 1, ": ", what));
  }

  absl::Status Read(std::string* name, C81Table* cl, C81Table* cd, C81Table* cm) {
    if (lines_.empty() || TrimSpaces(lines_[0]).empty()) {
      return Error(0, "missing header (airfoil name, then the 6 table sizes)");
    }
    int counts[6];
    absl::Status s = ReadHeader(name, counts);
    if (!s.ok()) return s;
    for (int k = 0; k < 6; k += 2) {
      if (counts[k] < 1) {
        return Error(0, absl::StrCat(kCountNames[k], " must be >= 1 (got ", counts[k], ")"));
      }
      if (counts[k + 1] < 2) {
        return Error(0,
                     absl::StrCat(kCountNames[k + 1], " must be >= 2 (got ", counts[k + 1], ")"));
      }
    }
    s = CheckCountsAgainstInput(counts);
    if (!s.ok()) return s;
    s = ReadTable("CL", counts[0], counts[1], cl);
    if (s.ok()) s = ReadTable("CD", counts[2], counts[3], cd);
    if (s.ok()) s = ReadTable("CM", counts[4], counts[5], cm);
    return s;
  }

 private:
  // Before anything is allocated from them: each table's size within
  // kMaxC81TableValues, and the file long enough for every table (free
  // format: one token per number; fixed format: ceil(Mach count / 9) lines
  // for the Mach row and for each angle row).
  absl::Status CheckCountsAgainstInput(const int counts[6]) const {
    static constexpr const char* kTables[3] = {"CL", "CD", "CM"};
    std::uint64_t available = 0;
    if (fixed_) {
      available = lines_.size() - 1;
    } else {
      for (std::size_t k = 1; k < lines_.size(); ++k) available += Tokens(lines_[k]).size();
    }
    std::uint64_t needed = 0;
    for (int t = 0; t < 3; ++t) {
      const auto n_mach = static_cast<std::uint64_t>(counts[2 * t]);
      const auto n_alpha = static_cast<std::uint64_t>(counts[2 * t + 1]);
      if (n_mach * n_alpha > static_cast<std::uint64_t>(kMaxC81TableValues)) {
        return Error(0, absl::StrCat(kTables[t], " table size ", n_mach, " x ", n_alpha,
                                     " (Mach count x angle count) exceeds the maximum of ",
                                     kMaxC81TableValues, " values"));
      }
      const std::uint64_t per_row =
          fixed_ ? (n_mach + kC81ValuesPerLine - 1) / kC81ValuesPerLine : n_mach + 1;
      const std::uint64_t mach_row = fixed_ ? per_row : n_mach;
      const char* unit = fixed_ ? "lines" : "numbers";
      const auto too_short = [&](const std::string& count) {
        return Error(0, absl::StrCat(count, " needs ", needed, " ", unit,
                                     " after the header, the file holds only ", available,
                                     " (it ends at line ", lines_.size(),
                                     "): the header counts must match the tables present"));
      };
      needed += mach_row;
      if (needed > available) return too_short(absl::StrCat(kCountNames[2 * t], " ", n_mach));
      needed += n_alpha * per_row;
      if (needed > available) {
        return too_short(absl::StrCat(kCountNames[2 * t + 1], " ", n_alpha, " (with ",
                                      kCountNames[2 * t], " ", n_mach, ")"));
      }
    }
    return absl::OkStatus();
  }

  absl::Status ReadHeader(std::string* name, int counts[6]) {
    const absl::string_view header = lines_[0];
    // Fixed layout: six I2 counts in columns 31-42 and nothing after them.
    bool fixed = header.size() >= 42 && TrimSpaces(header.substr(42)).empty();
    for (int k = 0; fixed && k < 6; ++k) {
      const std::optional<int> v =
          ParseInt(Columns(header, 30 + 2 * static_cast<std::size_t>(k), 2));
      if (!v) {
        fixed = false;
      } else {
        counts[k] = *v;
      }
    }
    if (fixed) {
      fixed_ = true;
      *name = std::string(TrimSpaces(header.substr(0, 30)));
      return absl::OkStatus();
    }
    const std::vector<absl::string_view> tokens = Tokens(header);
    if (tokens.size() < 6) {
      return Error(0,
                   "header must hold the airfoil name and six table sizes (fixed format: A30 then "
                   "6I2 in columns 31-42; free format: name then six integers)");
    }
    for (int k = 0; k < 6; ++k) {
      const absl::string_view t = tokens[tokens.size() - 6 + k];
      const std::optional<int> v = ParseInt(t);
      if (!v) {
        return Error(0, absl::StrCat(kCountNames[k], " is not an integer: '", t, "'"));
      }
      counts[k] = *v;
    }
    std::string n;
    for (std::size_t k = 0; k + 6 < tokens.size(); ++k) {
      if (!n.empty()) n += " ";
      n += std::string(tokens[k]);
    }
    *name = n;
    fixed_ = false;
    line_ = 1;
    token_ = 0;
    return absl::OkStatus();
  }

  // Free format: the next number, reading across lines.
  absl::Status NextToken(absl::string_view table, absl::string_view what, double* out) {
    while (line_ < lines_.size()) {
      if (tokens_line_ != line_) {
        line_tokens_ = Tokens(lines_[line_]);
        tokens_line_ = line_;
      }
      if (token_ < line_tokens_.size()) {
        const absl::string_view t = line_tokens_[token_++];
        last_line_ = line_;
        const std::optional<double> v = ParseDouble(t);
        if (!v)
          return Error(line_, absl::StrCat(table, " table: ", what, " is not a number: '", t, "'"));
        *out = *v;
        return absl::OkStatus();
      }
      ++line_;
      token_ = 0;
    }
    return Error(lines_.empty() ? 0 : lines_.size() - 1,
                 absl::StrCat(table, " table: file ends before ", what));
  }

  // Fixed format: `count` values of 7 columns each from line `pos_` starting at
  // column `first_col`, continuing on following lines at column 8, 9 a line.
  absl::Status ReadFixedValues(absl::string_view table, absl::string_view what, int count,
                               std::size_t first_col, std::vector<double>* out) {
    std::size_t col = first_col;
    int on_line = 0;
    for (int k = 0; k < count; ++k) {
      if (on_line == kC81ValuesPerLine) {
        ++pos_;
        col = kC81FieldWidth;
        on_line = 0;
      }
      if (pos_ >= lines_.size()) {
        return Error(lines_.size() - 1, absl::StrCat(table, " table: file ends before ", what));
      }
      const absl::string_view line = lines_[pos_];
      if (on_line == 0 && col == kC81FieldWidth && !Columns(line, 0, kC81FieldWidth).empty() &&
          k > 0) {
        return Error(pos_, absl::StrCat(table, " table: ", what,
                                        " continuation line must start with 7 blanks"));
      }
      const absl::string_view token = Columns(line, col, kC81FieldWidth);
      const std::optional<double> v = ParseDouble(token);
      if (!v) {
        return Error(pos_,
                     absl::StrCat(table, " table: ", what, " value ", k + 1, " (columns ", col + 1,
                                  "-", col + kC81FieldWidth, ") is ",
                                  token.empty() ? std::string("missing")
                                                : absl::StrCat("not a number: '", token, "'")));
      }
      out->push_back(*v);
      col += kC81FieldWidth;
      ++on_line;
    }
    last_line_ = pos_;
    ++pos_;
    return absl::OkStatus();
  }

  absl::Status ReadMachs(absl::string_view table, int n, std::vector<double>* out) {
    if (fixed_) return ReadFixedValues(table, "Mach row", n, kC81FieldWidth, out);
    for (int k = 0; k < n; ++k) {
      double v = 0;
      absl::Status s = NextToken(table, absl::StrCat("Mach number ", k + 1), &v);
      if (!s.ok()) return s;
      out->push_back(v);
    }
    return absl::OkStatus();
  }

  // One angle row: the angle, then n values. `*row_line` gets the line of the angle.
  absl::Status ReadRow(absl::string_view table, int row, int n, double* alpha,
                       std::size_t* row_line, std::vector<double>* out) {
    const std::string what = absl::StrCat("angle row ", row + 1);
    if (!fixed_) {
      absl::Status s = NextToken(table, absl::StrCat("the angle of ", what), alpha);
      if (!s.ok()) return s;
      *row_line = last_line_;
      for (int k = 0; k < n; ++k) {
        double v = 0;
        s = NextToken(table, absl::StrCat(what, " value ", k + 1), &v);
        if (!s.ok()) return s;
        out->push_back(v);
      }
      return absl::OkStatus();
    }
    if (pos_ >= lines_.size()) {
      return Error(lines_.size() - 1, absl::StrCat(table, " table: file ends before ", what));
    }
    *row_line = pos_;
    const absl::string_view token = Columns(lines_[pos_], 0, kC81FieldWidth);
    const std::optional<double> a = ParseDouble(token);
    if (!a) {
      return Error(pos_, absl::StrCat(table, " table: angle of ", what, " (columns 1-7) is ",
                                      token.empty() ? "missing" : "not a number"));
    }
    *alpha = *a;
    return ReadFixedValues(table, what, n, kC81FieldWidth, out);
  }

  std::size_t CurrentLine() const { return fixed_ ? pos_ : line_; }

  absl::Status ReadTable(absl::string_view table, int n_mach, int n_alpha, C81Table* out) {
    const std::size_t mach_line = CurrentLine();
    absl::Status s = ReadMachs(table, n_mach, &out->machs);
    if (!s.ok()) return s;
    for (int j = 1; j < n_mach; ++j) {
      if (!(out->machs[j] > out->machs[j - 1])) {
        return Error(last_line_,
                     absl::StrCat(table,
                                  " table: Mach numbers must be strictly "
                                  "increasing (value ",
                                  j + 1, " is ", out->machs[j], " after ", out->machs[j - 1], ")"));
      }
    }
    out->values.reserve(static_cast<std::size_t>(n_mach) * static_cast<std::size_t>(n_alpha));
    for (int i = 0; i < n_alpha; ++i) {
      double alpha = 0;
      std::size_t row_line = 0;
      s = ReadRow(table, i, n_mach, &alpha, &row_line, &out->values);
      if (!s.ok()) return s;
      if (!out->alphas_deg.empty() && !(alpha > out->alphas_deg.back())) {
        return Error(row_line, absl::StrCat(table, " table: angles must be strictly increasing (",
                                            alpha, " after ", out->alphas_deg.back(), ")"));
      }
      out->alphas_deg.push_back(alpha);
    }
    if (out->alphas_deg.front() > -180.0 || out->alphas_deg.back() < 180.0) {
      return Error(fixed_ ? mach_line : mach_line,
                   absl::StrCat(table, " table: angles must span -180..180 deg (got ",
                                out->alphas_deg.front(), "..", out->alphas_deg.back(), ")"));
    }
    return absl::OkStatus();
  }

  std::string source_;
  std::vector<absl::string_view> lines_;
  bool fixed_ = true;
  std::size_t pos_ = 1;    // fixed format: next line to read
  std::size_t line_ = 1;   // free format: current line
  std::size_t token_ = 0;  // free format: next token on line_
  std::size_t tokens_line_ = static_cast<std::size_t>(-1);
  std::vector<absl::string_view> line_tokens_;
  std::size_t last_line_ = 0;  // line of the last number read
};

// Index k with x[k] <= q <= x[k+1] for q within [x.front(), x.back()], x of
// size >= 2.
std::size_t Interval(const std::vector<double>& x, double q) {
  const auto upper = std::upper_bound(x.begin(), x.end(), q);
  std::size_t k = static_cast<std::size_t>(std::distance(x.begin(), upper));
  if (k == 0) return 0;
  k -= 1;
  return std::min(k, x.size() - 2);
}

}  // namespace

double WrapAngle(double angle_rad) {
  // Already inside: remainder would return the value unchanged (and maps -pi
  // to -pi, then to pi below), so skip the libm call.
  if (angle_rad > -kPi && angle_rad <= kPi) return angle_rad;
  double r = std::remainder(angle_rad, 2.0 * kPi);
  if (r <= -kPi) r += 2.0 * kPi;
  return r;
}

Airfoil::Coeffs LinearAirfoil::At(double alpha_rad, double /*mach*/) const {
  // Reverse flow: the flow meets the trailing edge; map into (-90, 90] deg.
  double a = WrapAngle(alpha_rad);
  if (a > 0.5 * kPi) {
    a -= kPi;
  } else if (a <= -0.5 * kPi) {
    a += kPi;
  }
  const double mag = std::abs(a);
  const bool attached = mag <= 0.25 * kPi;
  const double cl_mag = attached ? mag : 0.5 * kPi - mag;
  Coeffs c;
  c.cl = lift_slope_ * std::copysign(cl_mag, a);
  c.dcl_dalpha = attached ? lift_slope_ : -lift_slope_;
  c.cd = cd0_;
  return c;
}

namespace {

// Where a Mach number falls in a table's Mach list: the columns j0, j1 and the
// weight of j1. `find` locates the interval of an in-range Mach number.
struct MachPlace {
  std::size_t j0 = 0, j1 = 0;
  double tm = 0;
  bool clamped = false;
};

template <typename Find>
MachPlace PlaceMach(const std::vector<double>& machs, double mach, const Find& find) {
  MachPlace p;
  const std::size_t nm = machs.size();
  if (nm > 1) {
    if (mach < machs.front()) {
      p.clamped = true;
    } else if (mach > machs.back()) {
      p.j0 = p.j1 = nm - 1;
      p.clamped = true;
    } else {
      p.j0 = find(mach);
      p.j1 = p.j0 + 1;
      p.tm = (mach - machs[p.j0]) / (machs[p.j1] - machs[p.j0]);
    }
  } else {
    p.clamped = mach != machs.front();
  }
  return p;
}

// Bilinear value and angle slope of table t in angle interval i at a Mach place.
C81Table::Sample Interpolate(const C81Table& t, std::size_t i, double alpha_deg,
                             const MachPlace& p) {
  const std::size_t nm = t.machs.size();
  const double da = t.alphas_deg[i + 1] - t.alphas_deg[i];
  const double ta = (alpha_deg - t.alphas_deg[i]) / da;
  const double* row = &t.values[i * nm];
  const double* next = row + nm;
  const double lo = row[p.j0] + p.tm * (row[p.j1] - row[p.j0]);
  const double hi = next[p.j0] + p.tm * (next[p.j1] - next[p.j0]);
  C81Table::Sample out;
  out.value = lo + ta * (hi - lo);
  out.slope_per_deg = (hi - lo) / da;
  out.mach_clamped = p.clamped;
  return out;
}

}  // namespace

C81Table::Sample C81Table::At(double alpha_deg, double mach) const {
  const MachPlace p = PlaceMach(machs, mach, [&](double m) { return Interval(machs, m); });
  return Interpolate(*this, Interval(alphas_deg, alpha_deg), alpha_deg, p);
}

C81Airfoil::GridIndex::GridIndex(const std::vector<double>& x) : x_(x.data()), n_(x.size()) {
  if (n_ < 2) return;
  double min_width = x[1] - x[0];
  for (std::size_t k = 1; k + 1 < n_; ++k) min_width = std::min(min_width, x[k + 1] - x[k]);
  const double span = x.back() - x.front();
  // About one grid point per bucket, at most 4096 buckets.
  const double want = std::ceil(span / min_width);
  const std::size_t buckets =
      std::isfinite(want) ? static_cast<std::size_t>(std::clamp(want, 1.0, 4096.0)) : 4096;
  origin_ = x.front();
  inv_width_ = static_cast<double>(buckets) / span;
  start_.resize(buckets);
  for (std::size_t b = 0; b < buckets; ++b) {
    start_[b] = static_cast<unsigned>(Interval(x, origin_ + static_cast<double>(b) / inv_width_));
  }
}

C81Airfoil::C81Airfoil(const C81Airfoil& other)
    : name_(other.name_), cl_(other.cl_), cd_(other.cd_), cm_(other.cm_) {
  BuildIndex();
}

C81Airfoil::C81Airfoil(C81Airfoil&& other) noexcept
    : name_(std::move(other.name_)),
      cl_(std::move(other.cl_)),
      cd_(std::move(other.cd_)),
      cm_(std::move(other.cm_)) {
  BuildIndex();
}

C81Airfoil& C81Airfoil::operator=(const C81Airfoil& other) {
  if (this == &other) return *this;
  name_ = other.name_;
  cl_ = other.cl_;
  cd_ = other.cd_;
  cm_ = other.cm_;
  BuildIndex();
  return *this;
}

C81Airfoil& C81Airfoil::operator=(C81Airfoil&& other) noexcept {
  if (this == &other) return *this;
  name_ = std::move(other.name_);
  cl_ = std::move(other.cl_);
  cd_ = std::move(other.cd_);
  cm_ = std::move(other.cm_);
  BuildIndex();
  return *this;
}

void C81Airfoil::BuildIndex() {
  const C81Table* tables[3] = {&cl_, &cd_, &cm_};
  for (int k = 0; k < 3; ++k) {
    alpha_[k] = tables[k]->alphas_deg.size() >= 2 ? GridIndex(tables[k]->alphas_deg) : GridIndex();
    mach_[k] = tables[k]->machs.size() >= 2 ? GridIndex(tables[k]->machs) : GridIndex();
  }
  shared_grid_ = cl_.alphas_deg == cd_.alphas_deg && cl_.alphas_deg == cm_.alphas_deg &&
                 cl_.machs == cd_.machs && cl_.machs == cm_.machs &&
                 cl_.values.size() == cd_.values.size() && cl_.values.size() == cm_.values.size() &&
                 cl_.values.size() == cl_.alphas_deg.size() * cl_.machs.size() &&
                 cl_.alphas_deg.size() >= 2;
  packed_.clear();
  uniform_.clear();
  uniform_alphas_ = uniform_machs_ = 0;
  inv_dalpha_.clear();
  inv_dmach_.clear();
  if (!shared_grid_) return;
  packed_.resize(3 * cl_.values.size());
  for (std::size_t k = 0; k < cl_.values.size(); ++k) {
    packed_[3 * k] = cl_.values[k];
    packed_[3 * k + 1] = cd_.values[k];
    packed_[3 * k + 2] = cm_.values[k];
  }
  for (std::size_t i = 0; i + 1 < cl_.alphas_deg.size(); ++i) {
    inv_dalpha_.push_back(1.0 / (cl_.alphas_deg[i + 1] - cl_.alphas_deg[i]));
  }
  for (std::size_t j = 0; j + 1 < cl_.machs.size(); ++j) {
    inv_dmach_.push_back(1.0 / (cl_.machs[j + 1] - cl_.machs[j]));
  }
  BuildUniform();
}

namespace {

// The step h of a uniform grid from x.front() to x.back() on which every
// point of x lies (to 1e-9 of a step), with at most max_points points; 0 if
// none (the smallest spacing, or half or a quarter of it, are tried).
double UniformStep(const std::vector<double>& x, std::size_t max_points) {
  if (x.size() < 2) return 0.0;
  double min_width = x[1] - x[0];
  for (std::size_t k = 1; k + 1 < x.size(); ++k) min_width = std::min(min_width, x[k + 1] - x[k]);
  for (double divisor : {1.0, 2.0, 4.0}) {
    const double h = min_width / divisor;
    const double n = (x.back() - x.front()) / h;
    if (!(n + 1.0 <= static_cast<double>(max_points))) return 0.0;
    bool on_grid = true;
    for (double v : x) {
      const double t = (v - x.front()) / h;
      on_grid = on_grid && std::abs(t - std::round(t)) <= 1e-9;
    }
    if (on_grid) return h;
  }
  return 0.0;
}

}  // namespace

void C81Airfoil::BuildUniform() {
  uniform_.clear();
  uniform_alphas_ = uniform_machs_ = 0;
  const std::vector<double>& alphas = cl_.alphas_deg;
  const std::vector<double>& machs = cl_.machs;
  const double ha = UniformStep(alphas, 4096);
  const double hm = machs.size() >= 2 ? UniformStep(machs, 256) : 1.0;
  if (ha == 0.0 || hm == 0.0) return;
  const std::size_t na =
      static_cast<std::size_t>(std::lround((alphas.back() - alphas.front()) / ha)) + 1;
  const std::size_t nm =
      machs.size() >= 2
          ? static_cast<std::size_t>(std::lround((machs.back() - machs.front()) / hm)) + 1
          : 1;
  alpha0_ = alphas.front();
  inv_h_alpha_ = 1.0 / ha;
  mach0_ = machs.front();
  mach_last_ = machs.back();
  inv_h_mach_ = 1.0 / hm;
  uniform_.resize(na * nm * 3);
  const C81Table* tables[3] = {&cl_, &cd_, &cm_};
  // Grid points exactly at the table's own points where they coincide.
  const auto snap = [](double v, const std::vector<double>& x, double h) {
    for (double p : x) {
      if (std::abs(p - v) <= 1e-9 * h) return p;
    }
    return v;
  };
  for (std::size_t i = 0; i < na; ++i) {
    const double a = snap(alpha0_ + static_cast<double>(i) * ha, alphas, ha);
    for (std::size_t j = 0; j < nm; ++j) {
      const double m = snap(mach0_ + static_cast<double>(j) * hm, machs, hm);
      for (int t = 0; t < 3; ++t) uniform_[(i * nm + j) * 3 + t] = tables[t]->At(a, m).value;
    }
  }
  uniform_alphas_ = na;
  uniform_machs_ = nm;
}

absl::StatusOr<C81Airfoil> C81Airfoil::Parse(std::string_view text, std::string_view source) {
  C81Reader reader(ToAbsl(text), ToAbsl(source));
  C81Airfoil airfoil;
  const absl::Status read = reader.Read(&airfoil.name_, &airfoil.cl_, &airfoil.cd_, &airfoil.cm_);
  if (!read.ok()) return read;
  airfoil.BuildIndex();
  return airfoil;
}

absl::StatusOr<C81Airfoil> C81Airfoil::ReadFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return absl::NotFoundError(absl::StrCat("cannot open C81 file '", path, "'"));
  std::ostringstream buffer;
  buffer << in.rdbuf();
  if (in.bad()) return absl::NotFoundError(absl::StrCat("cannot read C81 file '", path, "'"));
  return Parse(buffer.str(), path);
}

Airfoil::Coeffs C81Airfoil::At(double alpha_rad, double mach) const {
  const double a_deg = WrapAngle(alpha_rad) * kDegPerRad;
  C81Table::Sample l, d, m;
  if (uniform()) return AtUniform(alpha_rad, mach);
  if (shared_grid_) {
    const std::vector<double>& machs = cl_.machs;
    const std::size_t nm = machs.size();
    const std::size_t i = alpha_[0].Find(a_deg);
    std::size_t j0 = 0, j1 = 0;
    double tm = 0;
    bool clamped = false;
    if (nm > 1) {
      if (mach < machs.front()) {
        clamped = true;
      } else if (mach > machs.back()) {
        j0 = j1 = nm - 1;
        clamped = true;
      } else {
        j0 = mach_[0].Find(mach);
        j1 = j0 + 1;
        tm = (mach - machs[j0]) * inv_dmach_[j0];
      }
    } else {
      clamped = mach != machs.front();
    }
    const double inv_da = inv_dalpha_[i];
    const double ta = (a_deg - cl_.alphas_deg[i]) * inv_da;
    return PackedCell(packed_.data(), nm, i, j0, j1, tm, ta, inv_da, clamped);
  } else {
    const C81Table* tables[3] = {&cl_, &cd_, &cm_};
    C81Table::Sample* out[3] = {&l, &d, &m};
    for (int k = 0; k < 3; ++k) {
      const MachPlace p =
          PlaceMach(tables[k]->machs, mach, [&](double q) { return mach_[k].Find(q); });
      *out[k] = Interpolate(*tables[k], alpha_[k].Find(a_deg), a_deg, p);
    }
  }
  Coeffs c;
  c.cl = l.value;
  c.cd = d.value;
  c.cm = m.value;
  c.dcl_dalpha = l.slope_per_deg * kDegPerRad;
  c.dcd_dalpha = d.slope_per_deg * kDegPerRad;
  c.mach_clamped = l.mach_clamped || d.mach_clamped || m.mach_clamped;
  return c;
}

const std::vector<std::string>& BuiltinAirfoilNames() {
  static const std::vector<std::string>* const names = new std::vector<std::string>(
      std::begin(core::kBuiltinAirfoils), std::end(core::kBuiltinAirfoils));
  return *names;
}

std::string_view BuiltinAirfoilText(std::string_view name) {
  if (name == "naca0012") return std::string_view(kNaca0012C81);
  return {};
}

namespace {

// Parsed once per process (thread-safe static initialization), immutable.
const absl::StatusOr<std::shared_ptr<const Airfoil>>& BuiltinNaca0012() {
  static const absl::StatusOr<std::shared_ptr<const Airfoil>>* const parsed = [] {
    absl::StatusOr<C81Airfoil> a = C81Airfoil::Parse(kNaca0012C81, "builtin naca0012.c81");
    if (!a.ok()) return new absl::StatusOr<std::shared_ptr<const Airfoil>>(a.status());
    return new absl::StatusOr<std::shared_ptr<const Airfoil>>(
        std::make_shared<const C81Airfoil>(*std::move(a)));
  }();
  return *parsed;
}

}  // namespace

absl::StatusOr<std::shared_ptr<const Airfoil>> MakeAirfoil(const AirfoilSpec& spec,
                                                           std::string_view field_name) {
  const absl::string_view field = ToAbsl(field_name);
  switch (spec.kind) {
    case AirfoilSpec::Kind::kLinear: {
      if (!std::isfinite(spec.lift_slope_per_rad) || !(spec.lift_slope_per_rad > 0)) {
        return absl::InvalidArgumentError(
            absl::StrCat(field, ".lift_slope_per_rad must be finite and > 0 (got ",
                         spec.lift_slope_per_rad, ")"));
      }
      if (!std::isfinite(spec.cd0) || !(spec.cd0 >= 0)) {
        return absl::InvalidArgumentError(
            absl::StrCat(field, ".cd0 must be finite and >= 0 (got ", spec.cd0, ")"));
      }
      return std::make_shared<const LinearAirfoil>(spec.lift_slope_per_rad, spec.cd0);
    }
    case AirfoilSpec::Kind::kBuiltin: {
      if (spec.name == "naca0012") {
        const absl::StatusOr<std::shared_ptr<const Airfoil>>& a = BuiltinNaca0012();
        if (!a.ok()) {
          return absl::InternalError(absl::StrCat(field, ": ", a.status().message()));
        }
        return *a;
      }
      return absl::InvalidArgumentError(
          absl::StrCat(field, ": unknown builtin airfoil '", spec.name, "' (known: naca0012)"));
    }
    case AirfoilSpec::Kind::kC81File: {
      if (spec.name.empty()) {
        return absl::InvalidArgumentError(
            absl::StrCat(field, ".name must be the path of a C81 file (got an empty string)"));
      }
      absl::StatusOr<C81Airfoil> c81 = C81Airfoil::ReadFile(spec.name);
      if (!c81.ok()) {
        return absl::Status(c81.status().code(),
                            absl::StrCat(field, ".name: ", c81.status().message()));
      }
      return std::make_shared<const C81Airfoil>(*std::move(c81));
    }
  }
  return absl::InvalidArgumentError(absl::StrCat(field, ".kind is not a known airfoil kind (got ",
                                                 static_cast<int>(spec.kind), ")"));
}

}  // namespace rotortrim::aero
