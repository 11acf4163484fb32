// SPDX-License-Identifier: MIT
#pragma once
// Fixed-capacity history: storage is allocated once at construction, push() never allocates.

#include <cstddef>
#include <vector>

namespace gyrogonio::detail {

template <class T>
class Ring {
 public:
  Ring() = default;
  explicit Ring(std::size_t capacity) : buf_(capacity == 0 ? 1 : capacity) {}

  void push(const T& v) noexcept {
    head_ = head_ + 1 == buf_.size() ? 0 : head_ + 1;
    buf_[head_] = v;
    if (size_ < buf_.size()) ++size_;
  }
  /// i-th most recent value: 0 is the newest. Precondition: i < size().
  const T& back(std::size_t i) const noexcept { return buf_[index(i)]; }
  T& back(std::size_t i) noexcept { return buf_[index(i)]; }
  /// The value the next push() overwrites (the oldest). Precondition: size() == capacity().
  const T& oldest() const noexcept { return buf_[head_ + 1 == buf_.size() ? 0 : head_ + 1]; }
  /// Storage position of back(0); with data(), for walking several rings of equal capacity in step.
  std::size_t head() const noexcept { return head_; }
  const T* data() const noexcept { return buf_.data(); }
  std::size_t size() const noexcept { return size_; }
  std::size_t capacity() const noexcept { return buf_.size(); }
  void clear() noexcept { size_ = 0; }

 private:
  std::size_t index(std::size_t i) const noexcept {
    return head_ >= i ? head_ - i : head_ + buf_.size() - i;
  }
  std::vector<T> buf_{T{}};
  std::size_t head_{0};
  std::size_t size_{0};
};

}  // namespace gyrogonio::detail
