#pragma once
/// @file wire_stream_totals.hpp
/// What a sender reports in its closing `bye` message: how the run ended and how much it sent,
/// so that a receiver can verify it got everything (the schema-level twin of the recorder's run
/// status; the recorder converts).
#include <cstdint>
#include <string>

namespace drumbeat::schema {

struct StreamTotals {
    bool complete = false;         ///< true when the run reached its end time normally
    std::string reason;            ///< why it ended ("complete", "stability guard: ...", ...)
    double end_time = 0;           ///< s, simulation time reached
    std::uint64_t events = 0;      ///< events sent in `events` messages over the whole stream
    std::uint64_t frames = 0;      ///< `frame` messages sent
    std::uint64_t ledger_rows = 0; ///< ledger rows sent in `ledger` messages

    friend bool operator==(const StreamTotals&, const StreamTotals&) = default;
};

} // namespace drumbeat::schema
