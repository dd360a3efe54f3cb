#pragma once
/// Helpers of the stream tests (stream_*_test.cpp, record_*_test.cpp): a streamable synthetic
/// meta, a raw ZeroMQ PUSH for hand-made (malformed) messages, bounded waits, and
/// record_through_stream(): StreamSink -> StreamReceiver -> StreamRecorder -> any EventSink.
#include "drumbeat/recorder/stream_receiver.hpp"
#include "drumbeat/recorder/stream_recorder.hpp"
#include "drumbeat/recorder/stream_sink.hpp"
#include "drumbeat/schema/version.hpp"
#include "drumbeat/schema/wire_encoder.hpp"
#include "synthetic_run.hpp"

#include <atomic>
#include <chrono>
#include <exception>
#include <filesystem>
#include <functional>
#include <string>
#include <thread>
#include <zmq.hpp>

namespace drumbeat::test {

/// synthetic_meta with what the wire codec requires: schema version and a 32-hex-digit run id.
inline schema::RunMeta stream_meta(std::uint64_t seed, std::size_t particles) {
    std::string hex = "5eed0000000000000000000000000000";
    const std::string s = std::to_string(seed % 1000000000000ull);
    hex.replace(hex.size() - s.size(), s.size(), s);
    return RunMetaBuilder().current_schema().run_id(hex).seed(seed).particles(particles).build();
}

/// An ipc:// endpoint in a fresh temp dir (no fixed ports anywhere in the tests).
inline std::string ipc_endpoint(const std::filesystem::path& dir, const std::string& name) {
    return "ipc://" + (dir / name).string();
}

/// A raw PUSH (or PUB) socket that sends whatever parts it is given.
class RawSender {
public:
    RawSender(const std::string& endpoint, zmq::socket_type type = zmq::socket_type::push)
        : m_socket(m_context, type) {
        m_socket.set(zmq::sockopt::linger, 5000);
        m_socket.set(zmq::sockopt::sndhwm, 100000);
        if (type == zmq::socket_type::pub) {
            m_socket.bind(endpoint);
        } else {
            m_socket.connect(endpoint);
        }
    }
    void send(const schema::WireMessage& parts) {
        for (std::size_t k = 0; k < parts.size(); ++k) {
            zmq::message_t m(parts[k].data(), parts[k].size());
            m_socket.send(m,
                          k + 1 < parts.size() ? zmq::send_flags::sndmore : zmq::send_flags::none);
        }
    }
    void send_text(const std::vector<std::string>& parts) {
        schema::WireMessage m;
        for (const auto& p : parts) {
            const auto* b = reinterpret_cast<const std::byte*>(p.data());
            m.emplace_back(b, b + p.size());
        }
        send(m);
    }
    zmq::socket_t& socket() { return m_socket; }

private:
    zmq::context_t m_context{1};
    zmq::socket_t m_socket;
};

using Player = std::function<void(recorder::EventSink&)>;

/// Plays a run into a StreamSink (on its own thread, as the simulator would) connected to a
/// StreamReceiver bound on ipc in `dir`, recorded by StreamRecorder into `sink`. Returns the
/// recorder's result; rethrows what the sending thread threw.
inline recorder::RecordResult record_through_stream(const Player& play, recorder::EventSink& sink,
                                                    const std::filesystem::path& dir,
                                                    recorder::StreamSinkOptions sink_options = {}) {
    recorder::StreamReceiver rx({.endpoint = ipc_endpoint(dir, "record.sock")});
    std::exception_ptr error;
    std::thread sender([&] {
        try {
            recorder::StreamSink stream(rx.endpoint(), sink_options);
            play(stream);
        } catch (...) {
            error = std::current_exception();
        }
    });
    recorder::StreamRecorderOptions ro;
    ro.silence_timeout = std::chrono::seconds(20); // bounded even if the sender hangs
    ro.hello_timeout = std::chrono::seconds(20);
    recorder::StreamRecorder recorder(rx, sink, ro);
    const std::atomic<bool> never{false};
    recorder::RecordResult result = recorder.run(never);
    sender.join();
    if (error) {
        std::rethrow_exception(error);
    }
    return result;
}

} // namespace drumbeat::test
