// stream_bench: sustained events/s through StreamSink (PUSH) -> StreamReceiver (PULL), ipc and
// tcp loopback, 4,096-event messages without ids (not a timed test; docs/RECORDER_STREAMS.md).
//   build/bin/stream_bench [events = 8000000] [batch = 4096]
// The sender runs on its own thread (encode + CRC + send), the receiver on the main thread
// (receive + CRC + decode into EventBatch); the time is the receiver's, hello to bye.
#include "drumbeat/recorder/stream_receiver.hpp"
#include "drumbeat/recorder/stream_sink.hpp"
#include "drumbeat/schema/version.hpp"

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fmt/format.h>
#include <thread>
#include <unistd.h>

using namespace drumbeat;

namespace {

schema::RunMeta bench_meta() {
    schema::RunMeta m;
    m.schema_version = schema::kSchemaVersion;
    m.run_id = "be0c0000000000000000000000000001";
    m.scene_json = "{}";
    m.software_version = schema::kSoftwareVersion;
    m.species = {{"media", "media", "steel", 0.01, 7800.0}};
    m.pairs = schema::PairTable({"media"});
    return m;
}

void run_one(const std::string& label, const std::string& bind, std::uint64_t total,
             std::size_t batch) {
    recorder::StreamReceiver rx({.endpoint = bind, .log_rejections = true});
    const std::string ep = rx.endpoint();
    std::thread sender([&] {
        recorder::StreamSink sink(ep, {.batch_events = batch});
        sink.begin_run(bench_meta());
        schema::EventBatch b;
        b.events.resize(batch);
        std::uint64_t sent = 0;
        for (std::size_t k = 0; k < batch; ++k) {
            auto& e = b.events[k];
            e = {};
            e.position[0] = 0.01f * static_cast<float>(k % 97);
            e.energy_normal = 1e-6f;
            e.impact_speed = 0.5f;
            e.pair = static_cast<std::uint8_t>(k % 2);
        }
        while (sent < total) {
            for (std::size_t k = 0; k < batch; ++k) {
                b.events[k].time = static_cast<double>(sent + k) * 1e-7;
            }
            sink.write_events(b);
            sent += batch;
        }
        sink.end_run({});
    });
    std::uint64_t events = 0;
    std::uint64_t bytes_before = 0;
    auto t0 = std::chrono::steady_clock::now();
    for (;;) {
        auto m = rx.receive(std::chrono::seconds(30));
        if (!m) {
            fmt::print(stderr, "stream_bench: timed out\n");
            std::exit(1);
        }
        if (m->type() == schema::WireType::hello) {
            t0 = std::chrono::steady_clock::now();
            bytes_before = rx.stats().bytes;
        } else if (auto* e = std::get_if<schema::EventsMessage>(&m->body)) {
            events += e->batch.size();
        } else if (m->type() == schema::WireType::bye) {
            break;
        }
    }
    const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    const double bytes = static_cast<double>(rx.stats().bytes - bytes_before);
    rx.close();
    sender.join();
    fmt::print("{:<14} {:>10} events  {:>7.3f} s  {:>6.2f} M events/s  {:>7.1f} MB/s  "
               "{:.2f} B/event on the wire\n",
               label, events, s, static_cast<double>(events) / s / 1e6, bytes / s / 1e6,
               bytes / static_cast<double>(events));
}

} // namespace

int main(int argc, char** argv) {
    const std::uint64_t total = argc > 1 ? std::strtoull(argv[1], nullptr, 10) : 8'000'000;
    const std::size_t batch = argc > 2 ? std::strtoul(argv[2], nullptr, 10) : 4096;
    const auto dir = std::filesystem::temp_directory_path() /
                     ("drumbeat-stream-bench-" + std::to_string(::getpid()));
    std::filesystem::create_directories(dir);
    fmt::print("stream_bench: {} events in {}-event messages, PUSH -> PULL, hwm 64\n", total,
               batch);
    run_one("ipc", "ipc://" + (dir / "bench.sock").string(), total, batch);
    run_one("tcp loopback", "tcp://127.0.0.1:*", total, batch);
    std::filesystem::remove_all(dir);
    return 0;
}
