#pragma once
/// @file live_stream.hpp
/// drumbeat.live for the Python module: a stream received by recorder::StreamReceiver and fed to
/// the analyzer's LiveSource (the accumulation code of file replay), handed out one running
/// total at a time (docs/PYTHON.md "Live runs and the service").
#include "drumbeat/analyzer/live_source.hpp"
#include "drumbeat/recorder/stream_receiver.hpp"

#include <deque>
#include <memory>
#include <pybind11/pybind11.h>
#include <string>

namespace drumbeat::python {

namespace py = pybind11;

class LiveStream {
public:
    /// listen: bind `endpoint` (PULL, loopback or ipc only); else SUB-connect to a pub: stream.
    /// idle_timeout (s) > 0: end after that long without a message.
    LiveStream(const std::string& endpoint, bool listen, double every, const std::string& grid,
               const std::string& pairs, double idle_timeout);

    /// The next running total (dict), the final result (dict with "final": True), or None after
    /// it. Waits for messages with the GIL released; Ctrl-C raises KeyboardInterrupt.
    [[nodiscard]] py::object next();
    [[nodiscard]] std::string endpoint() const { return m_rx->endpoint(); }

private:
    std::unique_ptr<analyzer::LiveSource> m_live;
    std::unique_ptr<recorder::StreamReceiver> m_rx;
    std::deque<analyzer::LiveProgress> m_pending;
    double m_idle_timeout;
    bool m_done = false;
};

} // namespace drumbeat::python
