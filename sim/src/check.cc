#include "check.h"

#include <cmath>
#include <stdexcept>

namespace intentsim::sim {

void Require(bool ok, const std::string& what) {
  if (!ok) throw std::invalid_argument(what);
}

void ThrowViolated(std::string_view type, std::string_view field, double value,
                   std::string_view constraint) {
  throw std::invalid_argument(std::string(type) + "::" + std::string(field) + " = " +
                              std::to_string(value) +
                              ". Violated constraint: " + std::string(constraint));
}

void CheckRange(std::string_view type, std::string_view field, double value, double lo, double hi) {
  if (std::isfinite(value) && value >= lo && value <= hi) return;
  ThrowViolated(type, field, value,
                std::to_string(lo) + " <= " + std::string(field) + " <= " + std::to_string(hi));
}

void CheckOrder(std::string_view type, std::string_view lo_field, double lo,
                std::string_view hi_field, double hi) {
  if (lo <= hi) return;
  throw std::invalid_argument(
      std::string(type) + "::" + std::string(lo_field) + " = " + std::to_string(lo) + ", " +
      std::string(hi_field) + " = " + std::to_string(hi) +
      ". Violated constraint: " + std::string(lo_field) + " <= " + std::string(hi_field));
}

}  // namespace intentsim::sim
