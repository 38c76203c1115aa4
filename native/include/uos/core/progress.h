/// @file progress.h
/// @brief Progress reports and cancellation for long work (like OpenVDB's interrupter).
#pragma once
#include <functional>
#include <string>

#include "uos/core/error.h"

namespace uos {

/// @brief Called with a stage name and the fraction done in [0, 1].
/// Returning false asks the work to stop; the work then throws uos::Cancelled.
using ProgressCallback = std::function<bool(const std::string& stage, double fraction)>;

/// @brief Wraps an optional callback. Each stage of a pipeline reports through one of these.
/// The library calls report() only from the thread that called it, never from workers.
class Progress {
public:
    Progress() = default;
    explicit Progress(ProgressCallback cb) : cb_(std::move(cb)) {}

    /// @brief Report that @p stage is @p fraction done; throws Cancelled when asked to stop.
    void report(const std::string& stage, double fraction) const {
        if (cb_ && !cb_(stage, fraction)) throw Cancelled();
    }
    /// @brief True when a callback is attached.
    bool active() const { return static_cast<bool>(cb_); }

private:
    ProgressCallback cb_;
};

}  // namespace uos
