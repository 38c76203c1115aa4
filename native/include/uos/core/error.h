/// @file error.h
/// @brief The exceptions every entry point of the library throws.
#pragma once
#include <stdexcept>
#include <string>

namespace uos {

/// @brief Bad input or a failed step: the message says what is wrong and with what.
class Error : public std::runtime_error {
public:
    explicit Error(const std::string& what) : std::runtime_error(what) {}
};

/// @brief The caller's progress callback asked to stop.
class Cancelled : public Error {
public:
    Cancelled() : Error("cancelled") {}
};

}  // namespace uos
