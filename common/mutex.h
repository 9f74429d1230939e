// Mutex and MutexLock: std::mutex and std::lock_guard with the capability annotations of
// common/thread_annotations.h, so that clang's -Wthread-safety sees what they lock.
// Thread-safety: a Mutex is what makes other state thread-safe; MutexLock is one scope's lock.
#pragma once

#include <mutex>

#include "common/thread_annotations.h"

namespace dfc {

class DFC_CAPABILITY("mutex") Mutex {
 public:
  void lock() DFC_ACQUIRE() { mu_.lock(); }
  void unlock() DFC_RELEASE() { mu_.unlock(); }

 private:
  std::mutex mu_;
};

class DFC_SCOPED_CAPABILITY MutexLock {
 public:
  explicit MutexLock(Mutex& mu) DFC_ACQUIRE(mu) : mu_(mu) { mu_.lock(); }
  ~MutexLock() DFC_RELEASE() { mu_.unlock(); }
  MutexLock(const MutexLock&) = delete;
  MutexLock& operator=(const MutexLock&) = delete;

 private:
  Mutex& mu_;
};

}  // namespace dfc
