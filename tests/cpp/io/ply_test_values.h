// PLY bodies the tests write by hand: one value of any PLY type name in any of the three formats.
#pragma once
#include <gtest/gtest.h>

#include <cstdint>
#include <sstream>
#include <string>

#include "test_files.h"

namespace uos::test {

/// One value of the PLY type @p type (any of its names) appended to @p out in @p format.
inline void ply_value(std::string& out, const std::string& type, double v, const std::string& format) {
    if (format == "ascii") {
        std::ostringstream s;
        s.precision(17);
        s << v << ' ';
        out += s.str();
        return;
    }
    const bool big = format == "binary_big_endian";
    if (type == "char" || type == "int8") put<std::int8_t>(out, std::int8_t(v), big);
    else if (type == "uchar" || type == "uint8") put<std::uint8_t>(out, std::uint8_t(v), big);
    else if (type == "short" || type == "int16") put<std::int16_t>(out, std::int16_t(v), big);
    else if (type == "ushort" || type == "uint16") put<std::uint16_t>(out, std::uint16_t(v), big);
    else if (type == "int" || type == "int32") put<std::int32_t>(out, std::int32_t(v), big);
    else if (type == "uint" || type == "uint32") put<std::uint32_t>(out, std::uint32_t(v), big);
    else if (type == "float" || type == "float32") put<float>(out, float(v), big);
    else if (type == "double" || type == "float64") put<double>(out, v, big);
    else ADD_FAILURE() << "no PLY type " << type;
}

}  // namespace uos::test
