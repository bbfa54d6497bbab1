// Scalars written as text (case-file values, an external layer's settings):
// the number, integer and boolean forms rotortrim accepts, in one place.
#pragma once

#include <string_view>

namespace rotortrim::core {

// YAML's spellings of infinity and not-a-number (".inf", "-.Inf", ".nan", ...).
bool IsInfOrNan(std::string_view s);

// A decimal number: [+-] digits (no leading zero unless the digit is the
// only one), and unless `integer` an optional fraction and exponent
// ("1", "-0.5", ".5", "3.", "1.2e-3").
bool IsDecimal(std::string_view s, bool integer);

// The number `s` spells (the decimal forms, and IsInfOrNan's as infinity and
// NaN); false unless all of `s` is one.
bool DecodeNumber(std::string_view s, double* v);

// The integer `s` spells; false unless all of `s` is one within int's range.
bool DecodeInteger(std::string_view s, int* v);

// YAML 1.1's booleans (true/false, yes/no, on/off, y/n), in lower case,
// upper case or capitalized.
bool DecodeBool(std::string_view s, bool* v);

}  // namespace rotortrim::core
