// Compact decimal numbers for the descriptor files (docs/formats.md: <= 5 significant
// digits, shortest form, deterministic bytes). One formatter is the single source of truth:
// the in-memory descriptors are quantised through it (quantize_*), so writing and reading back
// a descriptor is lossless — the parsed doubles equal the in-memory ones bit for bit.
#pragma once

#include <string>

namespace skelform {

constexpr int kMaxSignificantDigits = 5;

// Shortest decimal text (JSON number syntax, no spaces) that parses back to exactly `value`
// using at most `max_digits` significant digits; when no such text exists, `value` rounded to
// `max_digits` significant digits. Fixed notation unless an exponent form is strictly shorter
// ("1e-5", "1.2e7"); "-0" is written "0". Non-finite values are a programming error -> "0".
std::string format_compact(double value, int max_digits = kMaxSignificantDigits);

// The double the text of format_compact(value, max_digits) parses to (idempotent).
double round_compact(double value, int max_digits = kMaxSignificantDigits);

// Round `value` to a multiple of `quantum` (a power of ten), then to <= max_digits significant
// digits, through the decimal text so the result is exactly what a reader will parse.
double quantize(double value, double quantum, int max_digits = kMaxSignificantDigits);

// 10^floor(log10(length)) * 10^-digits_below: the quantum that gives lengths up to `length`
// about `digits_below + 1` significant digits. length <= 0 or non-finite -> 1e-6.
double decimal_quantum(double length, int digits_below);

}  // namespace skelform
