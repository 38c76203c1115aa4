/// @file progress.h
/// @brief Progress reports and cancellation for long work (like OpenVDB's interrupter).
#pragma once
#include <cstddef>
#include <functional>
#include <string>

#include "uos/core/error.h"

namespace uos {

/// @brief Called with a stage name and the fraction done in [0, 1].
/// Returning false asks the work to stop; the work then throws uos::Cancelled.
using ProgressCallback = std::function<bool(const std::string& stage, double fraction)>;

/// @brief Wraps an optional callback. A long call reports one fraction of its whole work,
/// 0 to 1, with the name of the stage it is in: each step of a pipeline reports 0 to 1 through
/// a slice() of its caller's Progress, which maps that onto the step's part of the whole.
/// The library calls report() only from the thread that called it, never from workers.
class Progress {
public:
    Progress() = default;
    explicit Progress(ProgressCallback cb) : cb_(std::move(cb)) {}

    /// @brief Report that @p stage is @p fraction (0 to 1) of this Progress's part done;
    /// the callback receives the fraction of the whole. Throws Cancelled when asked to stop.
    void report(const std::string& stage, double fraction) const {
        if (!cb_) return;
        const double f = fraction < 0 ? 0.0 : fraction > 1 ? 1.0 : fraction;
        if (!cb_(prefix_.empty() ? stage : prefix_ + stage, lo_ + f * (hi_ - lo_))) throw Cancelled();
    }
    /// @brief The part from @p lo to @p hi (fractions of this one's part, 0 <= lo <= hi <= 1):
    /// its reports of 0 to 1 arrive at the callback as this part's lo to hi.
    Progress slice(double lo, double hi) const {
        Progress p = *this;
        p.lo_ = lo_ + lo * (hi_ - lo_);
        p.hi_ = lo_ + hi * (hi_ - lo_);
        return p;
    }
    /// @brief The @p index -th of @p count equal parts (a loop over items).
    Progress part(std::size_t index, std::size_t count) const {
        return count == 0 ? *this : slice(double(index) / double(count), double(index + 1) / double(count));
    }
    /// @brief The same part, its stage names prefixed by @p prefix and ": " (one item of a
    /// loop whose reports should say which item they are about, e.g. a robot's link).
    Progress named(const std::string& prefix) const {
        Progress p = *this;
        p.prefix_ = prefix_ + prefix + ": ";
        return p;
    }
    /// @brief True when a callback is attached.
    bool active() const { return static_cast<bool>(cb_); }

private:
    ProgressCallback cb_;
    double lo_ = 0.0, hi_ = 1.0;
    std::string prefix_;  ///< put before every stage name (named())
};

}  // namespace uos
