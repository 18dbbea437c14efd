#include "skelform/io/compact_number.h"

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>

namespace skelform {
namespace {

// Renders the digits of a "%.*e" string (d.ddddde±XX) in fixed and in exponent form and
// returns the shorter one (fixed on ties: it reads better).
std::string shortest_form(const char* sci) {
  // Split mantissa / exponent.
  std::string s(sci);
  bool negative = false;
  if (!s.empty() && s[0] == '-') {
    negative = true;
    s.erase(0, 1);
  }
  const std::size_t e = s.find('e');
  std::string mant = s.substr(0, e);
  int exp10 = std::atoi(s.c_str() + e + 1);
  std::string digits;
  for (char c : mant)
    if (c != '.') digits += c;
  // Strip trailing zeros of the digit string (keep at least one digit).
  while (digits.size() > 1 && digits.back() == '0') digits.pop_back();
  if (digits == "0") return "0";
  // value = 0.d1d2d3... * 10^(exp10+1), i.e. d1 is at position exp10.
  std::string fixed;
  const int n = int(digits.size());
  if (exp10 >= 0) {
    if (exp10 + 1 >= n) {
      fixed = digits + std::string(std::size_t(exp10 + 1 - n), '0');
    } else {
      fixed = digits.substr(0, std::size_t(exp10 + 1)) + "." + digits.substr(std::size_t(exp10 + 1));
    }
  } else {
    fixed = "0." + std::string(std::size_t(-exp10 - 1), '0') + digits;
  }
  std::string expo = digits.substr(0, 1);
  if (n > 1) expo += "." + digits.substr(1);
  expo += "e" + std::to_string(exp10);
  std::string best = expo.size() < fixed.size() ? expo : fixed;
  return negative ? "-" + best : best;
}

}  // namespace

std::string format_compact(double value, int max_digits) {
  if (!std::isfinite(value) || value == 0.0) return "0";
  if (max_digits < 1) max_digits = 1;
  if (max_digits > 17) max_digits = 17;
  char buf[64];
  // The fewest digits that reproduce the double exactly, capped at max_digits.
  for (int p = 1; p <= max_digits; ++p) {
    std::snprintf(buf, sizeof buf, "%.*e", p - 1, value);
    if (std::strtod(buf, nullptr) == value) return shortest_form(buf);
  }
  std::snprintf(buf, sizeof buf, "%.*e", max_digits - 1, value);
  return shortest_form(buf);
}

double round_compact(double value, int max_digits) {
  return std::strtod(format_compact(value, max_digits).c_str(), nullptr);
}

double quantize(double value, double quantum, int max_digits) {
  if (!std::isfinite(value)) return 0.0;
  if (quantum > 0.0 && std::isfinite(quantum)) {
    // Decimal places of the quantum (a power of ten): round through "%.*f" so the multiple is
    // the decimal one, not a binary approximation of it.
    const int places = int(std::lround(-std::log10(quantum)));
    if (places >= 0) {
      char buf[512];
      std::snprintf(buf, sizeof buf, "%.*f", places, value);
      value = std::strtod(buf, nullptr);
    } else {
      const double step = std::pow(10.0, -places);
      value = std::round(value / step) * step;
    }
  }
  return round_compact(value, max_digits);
}

double decimal_quantum(double length, int digits_below) {
  if (!(length > 0.0) || !std::isfinite(length)) return 1e-6;
  const int e = int(std::floor(std::log10(length))) - digits_below;
  // Exact power of ten as a double, via its decimal text.
  char buf[32];
  std::snprintf(buf, sizeof buf, "1e%d", e);
  return std::strtod(buf, nullptr);
}

}  // namespace skelform
