// The names a user gives things that end up in the store's columns, logs and
// tables: rotors and linked controls (plain names), and credentials (token
// file names, certificate common names). Each is checked where it enters.
#pragma once

#include <string_view>

namespace rotortrim::core {

inline constexpr char kPlainNameRule[] = "must be 1 to 64 letters, digits, '_' or '-'";

// A rotor's or a linked control's name: 1 to 64 of [A-Za-z0-9_-].
constexpr bool IsPlainName(std::string_view name) {
  if (name.empty() || name.size() > 64) return false;
  for (char c : name) {
    const bool ok = (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') ||
                    c == '_' || c == '-';
    if (!ok) return false;
  }
  return true;
}

inline constexpr char kSolverNameRule[] = "1-64 letters, digits, '_', '-', '.'";

// An external flow solver's name (a layer's `solver`, `--external NAME=...`):
// 1 to 64 of [A-Za-z0-9_.-].
constexpr bool IsSolverName(std::string_view name) {
  if (name.empty() || name.size() > 64) return false;
  for (char c : name) {
    const bool ok = (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') ||
                    c == '_' || c == '-' || c == '.';
    if (!ok) return false;
  }
  return true;
}

inline constexpr char kCredentialNameRule[] =
    "must be 1 to 64 letters, digits, '.', '_', '@' or '-'";

// A credential's name: 1 to 64 of [A-Za-z0-9._@-], not starting with '.'.
constexpr bool IsCredentialName(std::string_view name) {
  if (name.empty() || name.size() > 64 || name[0] == '.') return false;
  for (char c : name) {
    const bool ok = (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') ||
                    c == '_' || c == '-' || c == '.' || c == '@';
    if (!ok) return false;
  }
  return true;
}

}  // namespace rotortrim::core
