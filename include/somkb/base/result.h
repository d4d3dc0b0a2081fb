// SPDX-License-Identifier: BSD-3-Clause
//
// Result<T> holds either a T or a non-OK Status (the shape of absl::StatusOr).
#pragma once

#include <cstdlib>
#include <optional>
#include <utility>

#include "somkb/base/status.h"

namespace somkb {

template <typename T>
class [[nodiscard]] Result {
 public:
  // Implicit from a value or from a non-OK status, so functions can `return x;`.
  Result(T value) : value_(std::move(value)) {}         // NOLINT(google-explicit-constructor)
  Result(Status status) : status_(std::move(status)) {  // NOLINT(google-explicit-constructor)
    if (status_.ok()) status_ = Status(StatusCode::kInternal, "Result built from an OK status");
  }

  bool ok() const { return status_.ok(); }
  const Status& status() const { return status_; }

  // Access requires ok(); calling them on an error aborts, as it is a bug.
  T& value() & {
    Check();
    return *value_;
  }
  const T& value() const& {
    Check();
    return *value_;
  }
  T&& value() && {
    Check();
    return std::move(*value_);
  }
  T& operator*() & { return value(); }
  const T& operator*() const& { return value(); }
  T&& operator*() && { return std::move(*this).value(); }
  T* operator->() { return &value(); }
  const T* operator->() const { return &value(); }

  // The value, or `fallback` when this holds an error.
  T value_or(T fallback) const& { return ok() ? *value_ : std::move(fallback); }

 private:
  void Check() const {
    if (!value_) std::abort();
  }
  Status status_;
  std::optional<T> value_;
};

}  // namespace somkb

// Declares `lhs` from a Result expression, or returns its error status.
#define SOMKB_ASSIGN_OR_RETURN(lhs, expr)                          \
  auto SOMKB_STATUS_CONCAT_(somkb_result_, __LINE__) = (expr);     \
  if (!SOMKB_STATUS_CONCAT_(somkb_result_, __LINE__).ok())         \
    return SOMKB_STATUS_CONCAT_(somkb_result_, __LINE__).status(); \
  lhs = std::move(SOMKB_STATUS_CONCAT_(somkb_result_, __LINE__)).value()
