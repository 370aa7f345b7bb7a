#pragma once
// Numbers as reports and messages print them, in one place (reports,
// pages, batch summaries and glb notes wrote their own copies).
#include <string>

namespace tryon {

/// v with exactly `digits` decimals ("%.*f"): fixed_text(0.5, 2) == "0.50".
std::string fixed_text(double v, int digits);

/// v with at most `digits` decimals, trailing zeros and a trailing point
/// removed: short_decimal(1.90, 2) == "1.9", short_decimal(2.0, 3) == "2".
std::string short_decimal(double v, int digits);

}  // namespace tryon
