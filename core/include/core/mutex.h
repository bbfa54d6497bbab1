// A mutex that clang's thread-safety analysis understands (ABSL_GUARDED_BY,
// ABSL_EXCLUSIVE_LOCKS_REQUIRED on what it protects) and ThreadSanitizer
// sees: it is a std::mutex, whose pthread calls TSan intercepts. (Debian's
// absl::Mutex is not built with TSan's annotations, so TSan would see no
// ordering through it.) Waits take a std::condition_variable and a
// predicate, as std::condition_variable::wait does.
#pragma once

#include <chrono>
#include <condition_variable>
#include <mutex>

#include "absl/base/thread_annotations.h"

namespace rotortrim::core {

class ABSL_LOCKABLE Mutex {
 public:
  void Lock() ABSL_EXCLUSIVE_LOCK_FUNCTION() { mu_.lock(); }
  void Unlock() ABSL_UNLOCK_FUNCTION() { mu_.unlock(); }

  // Blocks on `cv` until `ready()` holds; held on entry and on return.
  template <class Predicate>
  void Wait(std::condition_variable& cv, Predicate ready) ABSL_EXCLUSIVE_LOCKS_REQUIRED(this) {
    std::unique_lock<std::mutex> lock(mu_, std::adopt_lock);
    cv.wait(lock, ready);
    lock.release();
  }
  // As Wait, for at most `timeout`; returns ready().
  template <class Rep, class Period, class Predicate>
  bool WaitFor(std::condition_variable& cv, std::chrono::duration<Rep, Period> timeout,
               Predicate ready) ABSL_EXCLUSIVE_LOCKS_REQUIRED(this) {
    std::unique_lock<std::mutex> lock(mu_, std::adopt_lock);
    const bool result = cv.wait_for(lock, timeout, ready);
    lock.release();
    return result;
  }

 private:
  std::mutex mu_;
};

// Holds a Mutex for its scope.
class ABSL_SCOPED_LOCKABLE MutexLock {
 public:
  explicit MutexLock(Mutex* mu) ABSL_EXCLUSIVE_LOCK_FUNCTION(mu) : mu_(mu) { mu_->Lock(); }
  ~MutexLock() ABSL_UNLOCK_FUNCTION() { mu_->Unlock(); }
  MutexLock(const MutexLock&) = delete;
  MutexLock& operator=(const MutexLock&) = delete;

 private:
  Mutex* mu_;
};

}  // namespace rotortrim::core
