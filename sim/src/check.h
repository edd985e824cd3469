#pragma once
// Checks of the option and parameter structs of intentsim::sim (private): each throws
// std::invalid_argument with the field, its value and the violated constraint, as in
// "MotionParams::walk_speed = 9.000000. Violated constraint: 0.200000 <= walk_speed <= 3.000000".

#include <string>
#include <string_view>

namespace intentsim::sim {

/// Throws std::invalid_argument(`what`) unless `ok`.
void Require(bool ok, const std::string& what);

/// Throws std::invalid_argument "`type`::`field` = `value`. Violated constraint: `constraint`".
[[noreturn]] void ThrowViolated(std::string_view type, std::string_view field, double value,
                                std::string_view constraint);

/// Requires `value` finite and within [lo, hi]; the constraint reads "lo <= field <= hi".
void CheckRange(std::string_view type, std::string_view field, double value, double lo, double hi);

/// Requires lo <= hi; throws "`type`::`lo_field` = lo, `hi_field` = hi. Violated constraint:
/// lo_field <= hi_field".
void CheckOrder(std::string_view type, std::string_view lo_field, double lo,
                std::string_view hi_field, double hi);

}  // namespace intentsim::sim
