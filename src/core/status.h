// Internal helpers for building Status values with formatted messages.
#pragma once

#include <string>

#include "quadzip/types.h"

namespace quadzip {

inline Status make_error(Error code, std::string message) {
  return Status{code, std::move(message)};
}

// Forwards a failed Result's status from the enclosing function.
#define QZ_TRY_ASSIGN(lhs, expr)                 \
  auto lhs##_result = (expr);                    \
  if (!lhs##_result.ok()) return lhs##_result.status(); \
  auto lhs = std::move(lhs##_result).value()

}  // namespace quadzip
