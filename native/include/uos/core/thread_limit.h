/// @file thread_limit.h
/// @brief How many threads the library's parallel steps (TBB) may use in this process.
#pragma once
#include <cstddef>

namespace uos {

/// @brief Let the library use at most @p count threads from now on (0: no limit, one per
/// CPU). Several processes on one machine (a batch's pool) each set their share: TBB's
/// threads spin while they wait, so two processes that each take every core run slower
/// together than one alone. Process-wide; safe to call from any thread between calls.
void set_thread_limit(std::size_t count);

/// @brief The threads the library may use now (the limit, or TBB's default of one per CPU).
std::size_t thread_limit();

}  // namespace uos
