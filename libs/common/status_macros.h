// Status helpers for libraries that return absl::Status / absl::StatusOr.
// Debian 12's Abseil lacks the status macros, so signmap defines its own.
#pragma once

#include "absl/status/status.h"
#include "absl/status/statusor.h"

#define SIGNMAP_CONCAT_INNER_(a, b) a##b
#define SIGNMAP_CONCAT_(a, b) SIGNMAP_CONCAT_INNER_(a, b)

// RETURN_IF_ERROR(expr): returns the status of `expr` from the enclosing
// function when it is not OK.
#define RETURN_IF_ERROR(expr)                          \
  do {                                                 \
    const ::absl::Status signmap_status_ = (expr);     \
    if (!signmap_status_.ok()) return signmap_status_; \
  } while (0)

// ASSIGN_OR_RETURN(lhs, expr): evaluates `expr` (a StatusOr<T>); on error
// returns its status, otherwise moves the value into `lhs` (which may be a
// declaration such as `auto x`).
#define ASSIGN_OR_RETURN(lhs, expr) \
  SIGNMAP_ASSIGN_OR_RETURN_IMPL_(SIGNMAP_CONCAT_(signmap_statusor_, __LINE__), lhs, expr)

#define SIGNMAP_ASSIGN_OR_RETURN_IMPL_(statusor, lhs, expr) \
  auto statusor = (expr);                                   \
  if (!statusor.ok()) return std::move(statusor).status();  \
  lhs = std::move(statusor).value()
