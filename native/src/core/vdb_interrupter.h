// Private: adapts uos::Progress to OpenVDB's interrupter interface.
#pragma once
#include <openvdb/util/NullInterrupter.h>

#include <algorithm>
#include <atomic>
#include <exception>
#include <chrono>
#include <string>
#include <thread>

#include "uos/core/progress.h"

namespace uos::detail {

/// OpenVDB may ask wasInterrupted() from worker threads; only the thread that made this
/// interrupter talks to the Progress callback, the others read the flag it sets.
class VdbInterrupter : public openvdb::util::NullInterrupter {
public:
    VdbInterrupter(const Progress& progress, std::string stage)
        : progress_(progress), stage_(std::move(stage)), owner_(std::this_thread::get_id()) {}

    void start(const char* = nullptr) override {}
    void end() override {}
    bool wasInterrupted(int percent = -1) override {
        // OpenVDB asks very often: talk to the callback at most every 0.1 s.
        if (std::this_thread::get_id() == owner_ && !cancelled_ && due()) {
            try {
                // OpenVDB's steps each count their own percent, and many checks carry none:
                // report the most so far, so the fraction never goes back.
                if (percent >= 0) fraction_ = std::max(fraction_, percent / 100.0);
                progress_.report(stage_, fraction_);
            } catch (...) {  // Cancelled or the callback's own error: stop OpenVDB, rethrow later
                error_ = std::current_exception();
                cancelled_ = true;
            }
        }
        return cancelled_;
    }
    /// Rethrows the callback's error, or throws Cancelled when it asked to stop.
    void rethrow() const {
        if (error_) std::rethrow_exception(error_);
        if (cancelled_) throw Cancelled();
    }

private:
    bool due() {
        const auto now = std::chrono::steady_clock::now();
        if (now - last_ < std::chrono::milliseconds(100)) return false;
        last_ = now;
        return true;
    }

    const Progress& progress_;
    std::chrono::steady_clock::time_point last_{};
    double fraction_ = 0.0;  ///< the most reported so far (owner thread only)
    std::string stage_;
    std::thread::id owner_;
    std::atomic<bool> cancelled_{false};
    std::exception_ptr error_;
};

}  // namespace uos::detail
