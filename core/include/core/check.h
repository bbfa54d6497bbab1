// Invariant checks. ROTORTRIM_CHECK(cond) aborts with the file, line and
// condition when `cond` is false, in every build: for invariants whose
// violation would corrupt results or the store. ROTORTRIM_DCHECK(cond) is the
// same in debug builds and compiles to nothing (without evaluating `cond`)
// under NDEBUG: for checks too costly for hot loops. Neither is for input
// validation (inputs get an absl::Status naming the field and the rule).
#pragma once

namespace rotortrim::core::internal {
[[noreturn]] void CheckFailed(const char* file, int line, const char* condition);
}  // namespace rotortrim::core::internal

#define ROTORTRIM_CHECK(condition)                                              \
  do {                                                                          \
    if (!(condition)) [[unlikely]] {                                            \
      ::rotortrim::core::internal::CheckFailed(__FILE__, __LINE__, #condition); \
    }                                                                           \
  } while (false)

#ifdef NDEBUG
#define ROTORTRIM_DCHECK(condition) \
  do {                              \
    if (false) {                    \
      (void)(condition);            \
    }                               \
  } while (false)
#else
#define ROTORTRIM_DCHECK(condition) ROTORTRIM_CHECK(condition)
#endif
