// Lock annotations that clang's -Wthread-safety analysis checks (no-ops for other compilers):
// which mutex guards a member, which functions need it held or must not hold it. With them the
// locking rules stated in a class's header are checked at compile time, not only read.
// tests/thread_safety_check.sh runs the analysis over the annotated files.
//
// std::mutex carries no annotations in libstdc++, so annotated classes use dfc::Mutex and
// dfc::MutexLock (common/mutex.h).
#pragma once

#if defined(__clang__)
#define DFC_THREAD_ANNOTATION(x) __attribute__((x))
#else
#define DFC_THREAD_ANNOTATION(x)
#endif

#define DFC_CAPABILITY(x) DFC_THREAD_ANNOTATION(capability(x))
#define DFC_SCOPED_CAPABILITY DFC_THREAD_ANNOTATION(scoped_lockable)
#define DFC_GUARDED_BY(x) DFC_THREAD_ANNOTATION(guarded_by(x))
#define DFC_PT_GUARDED_BY(x) DFC_THREAD_ANNOTATION(pt_guarded_by(x))
#define DFC_REQUIRES(...) DFC_THREAD_ANNOTATION(requires_capability(__VA_ARGS__))
#define DFC_EXCLUDES(...) DFC_THREAD_ANNOTATION(locks_excluded(__VA_ARGS__))
#define DFC_ACQUIRE(...) DFC_THREAD_ANNOTATION(acquire_capability(__VA_ARGS__))
#define DFC_RELEASE(...) DFC_THREAD_ANNOTATION(release_capability(__VA_ARGS__))
