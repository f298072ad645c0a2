// Numeric constants the library shares, so each file does not keep its own copy.
#pragma once
#include <numbers>

namespace wh {

inline constexpr double kPi = std::numbers::pi;

}  // namespace wh
