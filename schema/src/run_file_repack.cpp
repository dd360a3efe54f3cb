#include "drumbeat/schema/run_file_repack.hpp"

#include "drumbeat/schema/error.hpp"
#include "drumbeat/schema/run_file_reader.hpp"
#include "drumbeat/schema/run_file_writer.hpp"
#include "h5_handle.hpp"
#include "h5_io.hpp"
#include "h5_layout.hpp"

#include <algorithm>
#include <cstring>
#include <fmt/format.h>

namespace drumbeat::schema {

namespace {

/// Events per copied batch: whole chunks.
std::size_t batch_rows(const RunFileReader& reader) {
    const std::uint64_t chunk = std::max<std::uint64_t>(reader.chunk_rows(), 1);
    return static_cast<std::size_t>(chunk * std::max<std::uint64_t>(1, 262144 / chunk));
}

template <class T>
bool same_bytes(const std::vector<T>& a, const std::vector<T>& b) {
    return a.size() == b.size() &&
           (a.empty() || std::memcmp(a.data(), b.data(), a.size() * sizeof(T)) == 0);
}

void compare(const RunFileReader& a, const RunFileReader& b, const std::string& what) {
    const auto fail = [&](const std::string& detail) {
        throw InternalError(fmt::format("repack {}: the new file differs: {}", what, detail));
    };
    if (a.event_count() != b.event_count() || a.frame_count() != b.frame_count() ||
        a.has_ids() != b.has_ids() || a.complete() != b.complete()) {
        fail("counts or flags");
    }
    const std::size_t rows = batch_rows(a);
    EventBatch x;
    EventBatch y;
    for (std::uint64_t row = 0; row < a.event_count(); row += rows) {
        const auto n =
            static_cast<std::size_t>(std::min<std::uint64_t>(rows, a.event_count() - row));
        a.read_events(row, n, event_columns::all, x);
        b.read_events(row, n, event_columns::all, y);
        if (!same_bytes(x.events, y.events) || !same_bytes(x.ids, y.ids)) {
            fail(fmt::format("events in rows [{}, {})", row, row + n));
        }
    }
    for (std::uint64_t k = 0; k < a.frame_count(); ++k) {
        const Frame f = a.read_frame(k);
        const Frame g = b.read_frame(k);
        if (std::memcmp(&f.time, &g.time, sizeof f.time) != 0 ||
            !same_bytes(f.position, g.position) || !same_bytes(f.velocity, g.velocity)) {
            fail(fmt::format("frame {}", k));
        }
    }
    if (!same_bytes(a.ledger(), b.ledger())) {
        fail("ledger");
    }
}

/// /meta stop_reason of the run at `path`, empty when it has none.
std::string stop_reason_of(const std::filesystem::path& path) {
    const std::string where = fmt::format("file {}, group {}", path.string(), h5_layout::kMeta);
    const H5Handle file(H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT), H5Fclose,
                        "H5Fopen (read stop_reason)", where);
    const H5Handle meta =
        H5Handle::group(H5Gopen2(file.get(), h5_layout::kMeta, H5P_DEFAULT), where);
    return h5_has_attribute(meta.get(), h5_layout::kStopReason, where)
               ? h5_read_string_attribute(meta.get(), h5_layout::kStopReason, where)
               : std::string();
}

} // namespace

RepackResult repack_run_file(const std::filesystem::path& in, const std::filesystem::path& out,
                             Compression compression) {
    std::error_code ec;
    if (std::filesystem::equivalent(in, out, ec)) {
        throw ConfigError(
            "OUT", fmt::format("'{}' is the input file; allowed: another path", out.string()));
    }
    const RunFileReader reader = RunFileReader::open(in);
    RunFileWriterOptions options;
    options.chunk_rows = static_cast<std::size_t>(reader.chunk_rows());
    options.index_stride = static_cast<std::size_t>(reader.index_stride());
    options.compression = compression;
    RepackResult result;
    {
        auto writer = RunFileWriter::create(out, reader.meta(), options);
        const std::size_t rows = batch_rows(reader);
        EventBatch batch;
        const std::vector<double> frame_times = reader.frame_times();
        const std::vector<LedgerRecord> ledger = reader.ledger();
        // Frames and ledger rows go in with the events of their time, as a writer would.
        std::size_t frame = 0;
        std::size_t row_k = 0;
        const auto frames_until = [&](double t) {
            while (frame < frame_times.size() && frame_times[frame] <= t) {
                writer.append_frame(reader.read_frame(frame++));
            }
            while (row_k < ledger.size() && ledger[row_k].time <= t) {
                writer.append_ledger(ledger[row_k++]);
            }
        };
        for (std::uint64_t row = 0; row < reader.event_count(); row += rows) {
            const auto n =
                static_cast<std::size_t>(std::min<std::uint64_t>(rows, reader.event_count() - row));
            reader.read_events(row, n, event_columns::all, batch);
            if (!reader.has_ids()) {
                batch.ids.clear();
            }
            writer.append_events(batch);
            frames_until(batch.events.back().time);
        }
        while (frame < frame_times.size()) {
            writer.append_frame(reader.read_frame(frame++));
        }
        while (row_k < ledger.size()) {
            writer.append_ledger(ledger[row_k++]);
        }
        if (const std::string reason = stop_reason_of(in); !reason.empty()) {
            writer.set_stop_reason(reason);
        }
        if (reader.complete()) {
            writer.close(reader.end_time());
        } else {
            writer.flush(); // the destructor closes it with complete = 0
        }
        result.events = writer.event_count();
        result.frames = writer.frame_count();
        result.ledger_rows = writer.ledger_count();
    }
    try {
        compare(reader, RunFileReader::open(out), in.string() + " -> " + out.string());
    } catch (...) {
        std::filesystem::remove(out, ec);
        throw;
    }
    result.bytes_in = std::filesystem::file_size(in, ec);
    result.bytes_out = std::filesystem::file_size(out, ec);
    return result;
}

} // namespace drumbeat::schema
