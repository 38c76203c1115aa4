/// @file number_text.h
/// @brief Numbers in error messages: a few significant digits, %g style (internal).
#pragma once
#include <sstream>
#include <string>

namespace uos::detail {

/// @p x with @p digits significant digits ("0.0125", "4e+09"), as printf's %g writes it.
inline std::string number_text(double x, int digits = 4) {
    std::ostringstream s;
    s.precision(digits);
    s << x;
    return s.str();
}

}  // namespace uos::detail
