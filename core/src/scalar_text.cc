#include "core/scalar_text.h"

#include <cctype>
#include <charconv>
#include <cmath>
#include <string>
#include <utility>

namespace rotortrim::core {

bool IsInfOrNan(std::string_view s) {
  if (!s.empty() && (s[0] == '+' || s[0] == '-')) s.remove_prefix(1);
  for (const char* w : {".inf", ".Inf", ".INF", ".nan", ".NaN", ".NAN"}) {
    if (s == w) return true;
  }
  return false;
}

bool IsDecimal(std::string_view s, bool integer) {
  size_t k = 0;
  if (k < s.size() && (s[k] == '+' || s[k] == '-')) ++k;
  const auto digits = [&] {
    const size_t start = k;
    while (k < s.size() && std::isdigit(static_cast<unsigned char>(s[k]))) ++k;
    return k - start;
  };
  const size_t int_start = k;
  const size_t int_digits = digits();
  if (int_digits > 1 && s[int_start] == '0') return false;
  if (integer) return int_digits > 0 && k == s.size();
  size_t frac_digits = 0;
  if (k < s.size() && s[k] == '.') {
    ++k;
    frac_digits = digits();
  }
  if (int_digits + frac_digits == 0) return false;
  if (k < s.size() && (s[k] == 'e' || s[k] == 'E')) {
    ++k;
    if (k < s.size() && (s[k] == '+' || s[k] == '-')) ++k;
    if (digits() == 0) return false;
  }
  return k == s.size();
}

bool DecodeNumber(std::string_view s, double* v) {
  if (IsInfOrNan(s)) {
    const bool negative = s[0] == '-';
    if (s[0] == '+' || s[0] == '-') s.remove_prefix(1);
    const bool nan = s[1] == 'n' || s[1] == 'N';
    *v = nan ? std::nan("") : (negative ? -HUGE_VAL : HUGE_VAL);
    return true;
  }
  if (!s.empty() && s[0] == '+') s.remove_prefix(1);
  const size_t digit = !s.empty() && s[0] == '-' ? 1 : 0;
  // from_chars would also read "inf", "nan" and "infinity".
  if (digit >= s.size() ||
      !(std::isdigit(static_cast<unsigned char>(s[digit])) || s[digit] == '.')) {
    return false;
  }
  const auto [end, ec] = std::from_chars(s.data(), s.data() + s.size(), *v);
  return ec == std::errc() && end == s.data() + s.size();
}

bool DecodeInteger(std::string_view s, int* v) {
  if (!s.empty() && s[0] == '+') s.remove_prefix(1);
  const auto [end, ec] = std::from_chars(s.data(), s.data() + s.size(), *v);
  return !s.empty() && ec == std::errc() && end == s.data() + s.size();
}

bool DecodeBool(std::string_view s, bool* v) {
  static constexpr std::pair<const char*, bool> kWords[] = {
      {"true", true}, {"false", false}, {"yes", true}, {"no", false},
      {"on", true},   {"off", false},   {"y", true},   {"n", false}};
  for (const auto& [word, value] : kWords) {
    const std::string lower = word;
    std::string upper = lower;
    std::string capital = lower;
    for (char& c : upper) c = static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
    capital[0] = upper[0];
    if (s == lower || s == upper || s == capital) {
      *v = value;
      return true;
    }
  }
  return false;
}

}  // namespace rotortrim::core
