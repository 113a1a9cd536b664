// A table of per-entry values computed on first use and shared by threads (the renderer's
// per-texel irradiance and visibility). Values must be deterministic: a thread that finds an
// entry not yet published computes its own copy rather than wait, and only the thread that
// claims the entry writes it, so no two threads ever write one entry.
#pragma once

#include <atomic>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <vector>

namespace relume {

template <typename T>
class LazyTable {
 public:
  explicit LazyTable(size_t size) : values_(size), state_(new std::atomic<uint8_t>[size]) {
    for (size_t i = 0; i < size; ++i) state_[i].store(kEmpty, std::memory_order_relaxed);
  }

  size_t Size() const { return values_.size(); }

  // The value of entry i, calling compute() the first time (or while another thread is
  // publishing it).
  template <typename Compute>
  T Get(size_t i, const Compute& compute) const {
    uint8_t state = state_[i].load(std::memory_order_acquire);
    if (state == kReady) return values_[i];
    const T value = compute();
    if (state == kEmpty &&
        state_[i].compare_exchange_strong(state, kWriting, std::memory_order_acquire)) {
      values_[i] = value;
      state_[i].store(kReady, std::memory_order_release);
    }
    return value;
  }

 private:
  static constexpr uint8_t kEmpty = 0, kWriting = 1, kReady = 2;
  mutable std::vector<T> values_;
  std::unique_ptr<std::atomic<uint8_t>[]> state_;
};

}  // namespace relume
