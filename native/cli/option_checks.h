// Checks of numeric options in the CLI's own words (CLI11's print a range's open end as a
// 310-digit number and call a word that is not a number "out of range").
#pragma once
#include <CLI/CLI.hpp>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>

namespace uos::cli {

/// @p text as a finite number (the whole text), or false.
inline bool finite_number(const std::string& text, double& value) {
    if (text.empty()) return false;
    char* end = nullptr;
    value = std::strtod(text.c_str(), &end);
    return end == text.c_str() + text.size() && std::isfinite(value);
}

/// A finite number >= 0.
inline CLI::Validator non_negative_number() {
    return CLI::Validator(
        [](std::string& text) -> std::string {
            double v;
            if (!finite_number(text, v)) return "'" + text + "' is not a finite number";
            return v >= 0 ? "" : "must be >= 0, got " + text;
        },
        "NUMBER >= 0");
}

/// A finite number in [@p lo, @p hi] (whole when @p whole).
inline CLI::Validator number_in(double lo, double hi, bool whole = false) {
    const auto bound = [](double x) {
        char text[32];
        std::snprintf(text, sizeof text, "%g", x);
        return std::string(text);
    };
    const std::string range = bound(lo) + " to " + bound(hi);
    return CLI::Validator(
        [=](std::string& text) -> std::string {
            double v;
            if (!finite_number(text, v) || (whole && v != std::floor(v)))
                return "'" + text + "' is not a" + std::string(whole ? " whole" : "") + " number";
            return v >= lo && v <= hi ? "" : "must be " + range + ", got " + text;
        },
        (whole ? "INT in " : "NUMBER in ") + range);
}

}  // namespace uos::cli
