// liblocus_tsan_absl_sync.so: makes Debian's Abseil synchronisation visible
// to ThreadSanitizer. Preloaded (LD_PRELOAD) into every test of the TSan
// tree (tests/CMakeLists.txt), never linked into a program.
//
// Why: Debian builds Abseil without -fsanitize=thread, so absl::Mutex,
// CondVar and Notification synchronise through atomics and futexes TSan
// never sees. Every ABSL_GUARDED_BY member two threads touch would then be
// reported as a race in Locus frames, true or not, and a suppression broad
// enough to silence them would also hide real races. Instead each entry
// point below is interposed: it calls the real Abseil function (found with
// dlsym(RTLD_NEXT)) and tells TSan what it did with the annotations Abseil
// itself makes in a TSan build (absl/base/internal/tsan_mutex_interface.h):
// a lock acquires, an unlock releases, and a wait (Await, CondVar::Wait)
// releases and reacquires. Accesses inside a lock, unlock or wait are not
// checked (the condition functions Abseil calls there run with the lock
// held). Notification::Notify releases and a wait for it acquires.
//
// Not modelled: Notification::HasBeenNotified (inline in the header; Locus
// does not use it), and the mutex's destruction (TSan forgets sync state of
// freed heap memory by itself). Reader-mode waits are modelled as exclusive
// (Locus takes no reader locks). tests/tsan/README.md says how this is
// proven: the deliberate-race test and its race-free twin.
//
// Compiled without sanitizers; the __tsan_* functions come from the TSan
// runtime of the instrumented program (weak: absent elsewhere, then this is
// a plain pass-through).

#include <dlfcn.h>

#include <cstdio>
#include <cstdlib>
#include <cstring>

#include "absl/synchronization/mutex.h"
#include "absl/synchronization/notification.h"
#include "absl/time/time.h"

extern "C" {
void __tsan_mutex_pre_lock(void* addr, unsigned flags) __attribute__((weak));
void __tsan_mutex_post_lock(void* addr, unsigned flags, int recursion) __attribute__((weak));
int __tsan_mutex_pre_unlock(void* addr, unsigned flags) __attribute__((weak));
void __tsan_mutex_post_unlock(void* addr, unsigned flags) __attribute__((weak));
void __tsan_acquire(void* addr) __attribute__((weak));
void __tsan_release(void* addr) __attribute__((weak));
}

namespace {

// Flag values of compiler-rt's include/sanitizer/tsan_interface.h.
constexpr unsigned kReadLock = 1 << 3;
constexpr unsigned kTryLock = 1 << 4;
constexpr unsigned kTryLockFailed = 1 << 5;

// Abseil's entry points call one another through the PLT (AwaitWithTimeout
// calls AwaitWithDeadline, Notification's waits call LockWhen* and Unlock),
// so a nested call would reach a wrapper below again and annotate the same
// lock twice: TSan then reports "unlock of an unlocked mutex" or "double
// lock". Only the outermost wrapper on a thread annotates (depth 1 while it
// runs).
thread_local int wrapper_depth = 0;
struct Nesting {
  Nesting() { ++wrapper_depth; }
  ~Nesting() { --wrapper_depth; }
  Nesting(const Nesting&) = delete;
  Nesting& operator=(const Nesting&) = delete;
};

bool Annotating() { return __tsan_mutex_pre_lock != nullptr && wrapper_depth == 1; }

void PreLock(const void* mu, unsigned flags) {
  if (Annotating()) __tsan_mutex_pre_lock(const_cast<void*>(mu), flags);
}
void PostLock(const void* mu, unsigned flags) {
  if (Annotating()) __tsan_mutex_post_lock(const_cast<void*>(mu), flags, 0);
}
void PreUnlock(const void* mu, unsigned flags) {
  if (Annotating()) __tsan_mutex_pre_unlock(const_cast<void*>(mu), flags);
}
void PostUnlock(const void* mu, unsigned flags) {
  if (Annotating()) __tsan_mutex_post_unlock(const_cast<void*>(mu), flags);
}
// A wait gives the mutex up and takes it back before it returns. TSan sees
// the release at once; the wait itself runs as the inside of an unlock
// (TSan ignores the thread's accesses there, as between any pre_ and post_
// annotation): the conditions Abseil evaluates meanwhile, on this thread
// with the lock held in truth, are not taken for unlocked reads. Then the
// reacquisition. (Abseil's own TSan build does the same dance in
// EvalConditionAnnotated.)
void BeginWait(const void* mu) { PreUnlock(mu, 0); }
void EndWait(const void* mu) {
  PostUnlock(mu, 0);
  PreLock(mu, 0);
  PostLock(mu, 0);
}

// The real Abseil function behind our definition at `ours`: the name of our
// own symbol (dladdr) is the mangled name, looked up past this library.
void* RealFunction(void* ours) {
  Dl_info info;
  if (dladdr(ours, &info) == 0 || info.dli_sname == nullptr) {
    std::fprintf(stderr, "liblocus_tsan_absl_sync: no symbol name for %p\n", ours);
    std::abort();
  }
  void* real = dlsym(RTLD_NEXT, info.dli_sname);
  if (real == nullptr) {
    std::fprintf(stderr, "liblocus_tsan_absl_sync: %s not found in Abseil\n", info.dli_sname);
    std::abort();
  }
  return real;
}

// The address of a non-virtual member function (Itanium ABI: the first word
// of the member pointer).
template <typename MemberFunction>
void* AddressOf(MemberFunction member) {
  static_assert(sizeof(member) >= sizeof(void*));
  void* address = nullptr;
  std::memcpy(&address, &member, sizeof(address));
  return address;
}

// The real function for member `member`, of C type `Fn` (this first),
// looked up once.
#define LOCUS_REAL(Fn, member)                                                    \
  static const auto real = reinterpret_cast<Fn>(RealFunction(AddressOf(member))); \
  const Nesting nesting

}  // namespace

namespace absl {
ABSL_NAMESPACE_BEGIN

void Mutex::Lock() {
  LOCUS_REAL(void (*)(Mutex*), &Mutex::Lock);
  PreLock(this, 0);
  real(this);
  PostLock(this, 0);
}

void Mutex::Unlock() {
  LOCUS_REAL(void (*)(Mutex*), &Mutex::Unlock);
  PreUnlock(this, 0);
  real(this);
  PostUnlock(this, 0);
}

bool Mutex::TryLock() {
  LOCUS_REAL(bool (*)(Mutex*), &Mutex::TryLock);
  PreLock(this, kTryLock);
  const bool locked = real(this);
  PostLock(this, locked ? kTryLock : kTryLock | kTryLockFailed);
  return locked;
}

void Mutex::ReaderLock() {
  LOCUS_REAL(void (*)(Mutex*), &Mutex::ReaderLock);
  PreLock(this, kReadLock);
  real(this);
  PostLock(this, kReadLock);
}

void Mutex::ReaderUnlock() {
  LOCUS_REAL(void (*)(Mutex*), &Mutex::ReaderUnlock);
  PreUnlock(this, kReadLock);
  real(this);
  PostUnlock(this, kReadLock);
}

bool Mutex::ReaderTryLock() {
  LOCUS_REAL(bool (*)(Mutex*), &Mutex::ReaderTryLock);
  PreLock(this, kReadLock | kTryLock);
  const bool locked = real(this);
  PostLock(this, locked ? kReadLock | kTryLock : kReadLock | kTryLock | kTryLockFailed);
  return locked;
}

void Mutex::LockWhen(const Condition& cond) {
  LOCUS_REAL(void (*)(Mutex*, const Condition&), &Mutex::LockWhen);
  PreLock(this, 0);
  real(this, cond);
  PostLock(this, 0);
}

void Mutex::ReaderLockWhen(const Condition& cond) {
  LOCUS_REAL(void (*)(Mutex*, const Condition&), &Mutex::ReaderLockWhen);
  PreLock(this, kReadLock);
  real(this, cond);
  PostLock(this, kReadLock);
}

bool Mutex::LockWhenWithTimeout(const Condition& cond, Duration timeout) {
  LOCUS_REAL(bool (*)(Mutex*, const Condition&, Duration), &Mutex::LockWhenWithTimeout);
  PreLock(this, 0);
  const bool met = real(this, cond, timeout);
  PostLock(this, 0);  // held on return either way
  return met;
}

bool Mutex::LockWhenWithDeadline(const Condition& cond, Time deadline) {
  LOCUS_REAL(bool (*)(Mutex*, const Condition&, Time), &Mutex::LockWhenWithDeadline);
  PreLock(this, 0);
  const bool met = real(this, cond, deadline);
  PostLock(this, 0);
  return met;
}

bool Mutex::ReaderLockWhenWithTimeout(const Condition& cond, Duration timeout) {
  LOCUS_REAL(bool (*)(Mutex*, const Condition&, Duration), &Mutex::ReaderLockWhenWithTimeout);
  PreLock(this, kReadLock);
  const bool met = real(this, cond, timeout);
  PostLock(this, kReadLock);
  return met;
}

bool Mutex::ReaderLockWhenWithDeadline(const Condition& cond, Time deadline) {
  LOCUS_REAL(bool (*)(Mutex*, const Condition&, Time), &Mutex::ReaderLockWhenWithDeadline);
  PreLock(this, kReadLock);
  const bool met = real(this, cond, deadline);
  PostLock(this, kReadLock);
  return met;
}

void Mutex::Await(const Condition& cond) {
  LOCUS_REAL(void (*)(Mutex*, const Condition&), &Mutex::Await);
  BeginWait(this);
  real(this, cond);
  EndWait(this);
}

bool Mutex::AwaitWithTimeout(const Condition& cond, Duration timeout) {
  LOCUS_REAL(bool (*)(Mutex*, const Condition&, Duration), &Mutex::AwaitWithTimeout);
  BeginWait(this);
  const bool met = real(this, cond, timeout);
  EndWait(this);
  return met;
}

bool Mutex::AwaitWithDeadline(const Condition& cond, Time deadline) {
  LOCUS_REAL(bool (*)(Mutex*, const Condition&, Time), &Mutex::AwaitWithDeadline);
  BeginWait(this);
  const bool met = real(this, cond, deadline);
  EndWait(this);
  return met;
}

void CondVar::Wait(Mutex* mu) {
  LOCUS_REAL(void (*)(CondVar*, Mutex*), &CondVar::Wait);
  BeginWait(mu);
  real(this, mu);
  EndWait(mu);
}

bool CondVar::WaitWithTimeout(Mutex* mu, Duration timeout) {
  LOCUS_REAL(bool (*)(CondVar*, Mutex*, Duration), &CondVar::WaitWithTimeout);
  BeginWait(mu);
  const bool timed_out = real(this, mu, timeout);
  EndWait(mu);
  return timed_out;
}

bool CondVar::WaitWithDeadline(Mutex* mu, Time deadline) {
  LOCUS_REAL(bool (*)(CondVar*, Mutex*, Time), &CondVar::WaitWithDeadline);
  BeginWait(mu);
  const bool timed_out = real(this, mu, deadline);
  EndWait(mu);
  return timed_out;
}

void Notification::Notify() {
  LOCUS_REAL(void (*)(Notification*), &Notification::Notify);
  if (Annotating()) __tsan_release(this);
  real(this);
}

void Notification::WaitForNotification() const {
  LOCUS_REAL(void (*)(const Notification*), &Notification::WaitForNotification);
  real(this);
  if (Annotating()) __tsan_acquire(const_cast<Notification*>(this));
}

bool Notification::WaitForNotificationWithTimeout(Duration timeout) const {
  LOCUS_REAL(bool (*)(const Notification*, Duration),
             &Notification::WaitForNotificationWithTimeout);
  const bool notified = real(this, timeout);
  if (notified && Annotating()) __tsan_acquire(const_cast<Notification*>(this));
  return notified;
}

bool Notification::WaitForNotificationWithDeadline(Time deadline) const {
  LOCUS_REAL(bool (*)(const Notification*, Time), &Notification::WaitForNotificationWithDeadline);
  const bool notified = real(this, deadline);
  if (notified && Annotating()) __tsan_acquire(const_cast<Notification*>(this));
  return notified;
}

ABSL_NAMESPACE_END
}  // namespace absl
