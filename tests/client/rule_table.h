// Helpers of the rules tests that break each rule once in a case file and
// once on the wire (trim_rules_test, geometry_rules_test,
// whole_case_rules_test).
#pragma once

#include <gtest/gtest.h>

#include <functional>
#include <map>
#include <set>
#include <string>
#include <vector>

#include "absl/strings/str_cat.h"
#include "client/case_file.h"
#include "proto/convert/case_convert.h"
#include "rotortrim/v1/trim.pb.h"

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
// to another entry's place (" (line N)", " (controls[N])", " (case.rotors[N])").
inline std::string RuleOf(const std::string& error, int prefixes) {
  std::string rest = error;
  for (int i = 0; i < prefixes; ++i) rest = rest.substr(rest.find(": ") + 2);
  for (const char* open : {" (line ", " (first on line ", " (controls[", " (case.rotors["}) {
    if (const size_t at = rest.rfind(open); at != std::string::npos && rest.back() == ')') {
      rest.erase(at);
    }
  }
  return rest;
}

// One rule broken in a case file (the lines replaced) and on the wire (the
// valid request changed).
template <typename Rule>
struct Row {
  Rule rule;
  std::map<int, std::string> edits;  // the case file's lines replaced
  std::string parse_error;           // after "FILE:"; empty: no case-file form
  bool typed;                        // the YAML typing refuses the value before the rule is reached
  std::function<void(v1::TrimRequest*)> wire;
  std::string wire_error;
};

// Each row's errors in both forms: the parser's at FILE:LINE and the key, the
// converter's at the wire field, the same rule in both (unless `typed`); and
// every rule before Rule::kCount_ broken by some row.
template <typename Rule>
void ExpectEachRuleInBothForms(const std::vector<std::string>& lines, const std::string& file,
                               const std::vector<Row<Rule>>& rows) {
  absl::StatusOr<v1::TrimRequest> valid = client::ParseCaseText(CaseText(lines, {}), file);
  ASSERT_TRUE(valid.ok()) << valid.status();
  ASSERT_TRUE(convert::ValidateRequest(*valid).ok()) << convert::ValidateRequest(*valid).status();
  std::set<Rule> broken;
  for (const Row<Rule>& row : rows) {
    const int rule = static_cast<int>(row.rule);
    if (!row.parse_error.empty()) {
      absl::StatusOr<v1::TrimRequest> parsed =
          client::ParseCaseText(CaseText(lines, row.edits), file);
      ASSERT_FALSE(parsed.ok()) << "rule " << rule << " accepted in a case file";
      EXPECT_EQ(parsed.status().message(), absl::StrCat(file, ":", row.parse_error))
          << "rule " << rule;
      if (!row.typed) {
        EXPECT_EQ(RuleOf(row.parse_error, 2), RuleOf(row.wire_error, 1)) << "rule " << rule;
      }
    }
    v1::TrimRequest request = *valid;
    row.wire(&request);
    absl::StatusOr<convert::ValidatedRequest> v = convert::ValidateRequest(request);
    ASSERT_FALSE(v.ok()) << "rule " << rule << " accepted on the wire";
    EXPECT_EQ(v.status().message(), row.wire_error) << "rule " << rule;
    broken.insert(row.rule);
  }
  for (int r = 0; r < static_cast<int>(Rule::kCount_); ++r) {
    EXPECT_TRUE(broken.count(static_cast<Rule>(r))) << "rule " << r << " is not broken";
  }
}

}  // namespace rotortrim::rule_table
