// The message of the uos::Error a call throws, for tests that check what an error says.
#pragma once
#include <gtest/gtest.h>

#include <functional>
#include <string>

#include "uos/core/error.h"

namespace uos::test {

/// The message of the uos::Error @p f throws (a failure, and "", when it throws none).
inline std::string error_of(const std::function<void()>& f) {
    try {
        f();
    } catch (const Error& e) {
        return e.what();
    }
    ADD_FAILURE() << "no uos::Error";
    return "";
}

}  // namespace uos::test
