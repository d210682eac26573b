#pragma once
// The studio's two threads (the window's and the controller's, which owns the planner) hand work
// and results to each other only through Qt's queued connections. Qt orders such a handover: the
// poster's writes happen before the call runs on the other side, and a blocking call's work
// happens before the poster goes on. ThreadSanitizer cannot see that ordering when Qt is not built
// with it (Debian's is not): Qt's event queues are locked inside libQt6Core. These annotations
// tell it what Qt guarantees, at our side of each handover, and do nothing in other builds:
//   - release(key) where we hand over (after the call object is built, before a signal's emit);
//   - acquire(key) where the other side takes it (when the call runs, when it is destroyed, when
//     an event posted to the window is delivered).
// Every acquire stands for a lock of Qt's that really orders it after the release. One key per
// controller serves both ways, so an acquire may also take releases that Qt orders only through
// a later post; a race between the threads' own accesses is still reported (checked: a counter
// both threads write unlocked is).
#include <QEvent>

#include <utility>

#if defined(__SANITIZE_THREAD__)
#define COLAV_TSAN 1
#elif defined(__has_feature)
#if __has_feature(thread_sanitizer)
#define COLAV_TSAN 1
#endif
#endif
#ifdef COLAV_TSAN
#include <sanitizer/tsan_interface.h>
#endif

namespace colav::gui::handover {

inline void release([[maybe_unused]] const void* key) {
#ifdef COLAV_TSAN
  __tsan_release(const_cast<void*>(key));
#endif
}

inline void acquire([[maybe_unused]] const void* key) {
#ifdef COLAV_TSAN
  __tsan_acquire(const_cast<void*>(key));
#endif
}

#ifdef COLAV_TSAN
#define COLAV_UNSEEN_BY_TSAN __attribute__((no_sanitize("thread")))
#else
#define COLAV_UNSEEN_BY_TSAN
#endif

// A value read without ThreadSanitizer's eye: the key that is about to be acquired, which the
// other thread wrote before its release (the read has to come before the acquire).
template <class T>
COLAV_UNSEEN_BY_TSAN T unseen(const T& value) {
  return value;
}

// Whether an event is a queued call or signal, read without ThreadSanitizer's eye: the event was
// written by the thread that posted it, and this is the read that decides whether to acquire.
COLAV_UNSEEN_BY_TSAN inline bool isQueuedCall(const QEvent* event) {
  return event->type() == QEvent::MetaCall;
}

// A call for another thread, as QMetaObject::invokeMethod carries it: it releases once it is
// built in Qt's call object (so Qt must move or copy it there, which invokeMethod does), acquires
// when it runs and releases when it is done, and acquires before what it carries is destroyed,
// which happens on whichever thread lets the call object go last.
template <class F>
class Carried {
 public:
  Carried(const void* key, F f) : key_(key), f_(std::move(f)) {}
  Carried(Carried&& other) noexcept : key_(other.key_), f_(std::move(other.f_)) { release(key_); }
  Carried(const Carried& other) : key_(other.key_), f_(other.f_) { release(key_); }
  Carried& operator=(const Carried&) = delete;
  Carried& operator=(Carried&&) = delete;
  ~Carried() { acquire(unseen(key_)); }

  void operator()() {
    acquire(unseen(key_));
    f_();
    release(key_);
  }

 private:
  const void* key_;
  F f_;
};

// A value a signal carries to another thread. Qt copies it into its event inside the emit, after
// the emitter's release, so it releases again once copied; it converts to what it carries, so
// the slots take the value itself.
template <class T>
class Handed {
 public:
  Handed() = default;
  Handed(T value, const void* key) : value_(std::move(value)), key_(key) {}
  Handed(const Handed& other) : value_(other.value_), key_(other.key_) {
    if (key_ != nullptr) release(key_);
  }
  Handed& operator=(const Handed&) = default;
  ~Handed() = default;

  operator const T&() const { return value_; }  // NOLINT(google-explicit-constructor)

 private:
  T value_{};
  const void* key_ = nullptr;
};

}  // namespace colav::gui::handover
