#include "live_stream.hpp"

#include "convert.hpp"
#include "drumbeat/analyzer/analysis_request.hpp"
#include "drumbeat/recorder/stream_endpoint.hpp"
#include "drumbeat/schema/error.hpp"

#include <chrono>
#include <fmt/format.h>

namespace drumbeat::python {

LiveStream::LiveStream(const std::string& endpoint, bool listen, double every,
                       const std::string& grid, const std::string& pairs, double idle_timeout)
    : m_idle_timeout(idle_timeout) {
    analyzer::LiveSourceOptions o;
    o.grids = {analyzer::parse_grid(grid, false)};
    o.pairs = pairs;
    o.every = every;
    m_live = std::make_unique<analyzer::LiveSource>(o);
    m_live->on_progress([this](const analyzer::LiveProgress& p) { m_pending.push_back(p); });
    recorder::StreamReceiverOptions ro;
    ro.endpoint = endpoint;
    ro.mode = listen ? recorder::ReceiveMode::pull_bind : recorder::ReceiveMode::sub_connect;
    ro.log_name = "drumbeat.live";
    if (listen) {
        recorder::StreamEndpoint::check_bind(endpoint, false, "endpoint");
    }
    m_rx = std::make_unique<recorder::StreamReceiver>(ro);
}

py::object LiveStream::next() {
    if (m_done) {
        return py::none();
    }
    auto last_message = std::chrono::steady_clock::now();
    while (m_pending.empty() && !m_live->finished()) {
        bool idle = false;
        {
            py::gil_scoped_release release;
            if (auto m = m_rx->receive(std::chrono::milliseconds(200))) {
                last_message = std::chrono::steady_clock::now();
                try {
                    m_live->feed(*m);
                } catch (const SchemaMismatch&) {
                    // dropped whole and counted (stats().refused): the result says incomplete
                }
            } else {
                const double quiet =
                    std::chrono::duration<double>(std::chrono::steady_clock::now() - last_message)
                        .count();
                idle = m_idle_timeout > 0.0 && quiet > m_idle_timeout;
            }
        }
        if (PyErr_CheckSignals() != 0) {
            throw py::error_already_set();
        }
        if (idle) {
            if (!m_live->started()) {
                m_done = true;
                throw IoError(fmt::format("live: no hello received on {} within {} s",
                                          m_rx->endpoint(), m_idle_timeout));
            }
            m_live->finish_incomplete();
        }
    }
    if (!m_pending.empty()) {
        const auto p = m_pending.front();
        m_pending.pop_front();
        py::dict d;
        d["time"] = p.time;
        d["total_rrte"] = or_nan(p.total_rrte);
        d["si"] = or_nan(p.si);
        d["events"] = p.events;
        d["energy"] = p.energy;
        d["lost"] = p.lost;
        return d;
    }
    m_done = true;
    m_rx->close();
    py::dict d;
    d["final"] = true;
    d["complete"] = m_live->complete();
    d["result"] = to_py(m_live->result_json());
    d["stream"] = to_py(m_live->stream_json());
    return d;
}

} // namespace drumbeat::python
