// Seconds per stage, appended to a result's stage list as each stage ends.
#pragma once
#include <chrono>
#include <string>
#include <utility>
#include <vector>

namespace uos::detail {

class StageTimer {
public:
    explicit StageTimer(std::vector<std::pair<std::string, double>>& stages)
        : stages_(stages), t0_(std::chrono::steady_clock::now()) {}
    /// Record the time since the last lap (or construction) as @p stage.
    void lap(const std::string& stage) {
        const auto t = std::chrono::steady_clock::now();
        stages_.emplace_back(stage, std::chrono::duration<double>(t - t0_).count());
        t0_ = t;
    }

private:
    std::vector<std::pair<std::string, double>>& stages_;
    std::chrono::steady_clock::time_point t0_;
};

}  // namespace uos::detail
