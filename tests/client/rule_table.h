// Helpers of the rules tests that break each rule once in a case file and
// once on the wire (trim_rules_test, geometry_rules_test).
#pragma once

#include <map>
#include <string>
#include <vector>

#include "absl/strings/str_cat.h"

namespace rotortrim::rule_table {

// The case file of `lines` (line k is lines[k - 1]) with some lines replaced
// (line -> text; "" leaves a comment, so the numbering stays).
inline std::string CaseText(const std::vector<std::string>& lines,
                            const std::map<int, std::string>& edits) {
  std::string out;
  for (int i = 0; i < static_cast<int>(lines.size()); ++i) {
    const auto e = edits.find(i + 1);
    const std::string& text = e == edits.end() ? lines[i] : e->second;
    absl::StrAppend(&out, text.empty() ? "# (left out)" : text, "\n");
  }
  return out;
}

// The rule of an error message after `prefixes` of "LINE: " and "PATH: "
// (a parser's error after the file: 2; the wire's: 1), without a reference
// to another entry's place (" (line N)", " (controls[N])").
inline std::string RuleOf(const std::string& error, int prefixes) {
  std::string rest = error;
  for (int i = 0; i < prefixes; ++i) rest = rest.substr(rest.find(": ") + 2);
  for (const char* open : {" (line ", " (controls["}) {
    if (const size_t at = rest.rfind(open); at != std::string::npos && rest.back() == ')') {
      rest.erase(at);
    }
  }
  return rest;
}

}  // namespace rotortrim::rule_table
