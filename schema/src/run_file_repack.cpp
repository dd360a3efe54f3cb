#include "drumbeat/schema/run_file_repack.hpp"

#include "drumbeat/schema/checkpoint.hpp"
#include "drumbeat/schema/error.hpp"
#include "drumbeat/schema/run_file_reader.hpp"
#include "drumbeat/schema/run_file_writer.hpp"
#include "h5_file_open.hpp"
#include "h5_handle.hpp"
#include "h5_io.hpp"
#include "h5_layout.hpp"

#include <algorithm>
#include <array>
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

/// The names of the attributes of `object`.
std::vector<std::string> attribute_names(hid_t object, const std::string& where) {
    std::vector<std::string> names;
    const auto take = [](hid_t, const char* name, const H5A_info_t*, void* data) -> herr_t {
        static_cast<std::vector<std::string>*>(data)->emplace_back(name);
        return 0;
    };
    h5_check(H5Aiterate2(object, H5_INDEX_NAME, H5_ITER_INC, nullptr, take, &names), "H5Aiterate2",
             where);
    return names;
}

/// Attribute `name` of `from` onto `to`, of the same type, shape and value.
void copy_attribute(hid_t from, hid_t to, const std::string& name, const std::string& where) {
    const H5Handle attr =
        H5Handle::attribute(H5Aopen(from, name.c_str(), H5P_DEFAULT), where + " " + name);
    const H5Handle type = H5Handle::type(H5Aget_type(attr.get()), where);
    const H5Handle space = H5Handle::space(H5Aget_space(attr.get()), where);
    const hssize_t n = H5Sget_simple_extent_npoints(space.get());
    std::vector<unsigned char> buffer(H5Tget_size(type.get()) *
                                      static_cast<std::size_t>(std::max<hssize_t>(n, 1)));
    h5_check(H5Aread(attr.get(), type.get(), buffer.data()), "H5Aread", where);
    const H5Handle copy = H5Handle::attribute(
        H5Acreate2(to, name.c_str(), type.get(), space.get(), H5P_DEFAULT, H5P_DEFAULT),
        where + " " + name);
    h5_check(H5Awrite(copy.get(), type.get(), buffer.data()), "H5Awrite", where);
    if (H5Tdetect_class(type.get(), H5T_VLEN) > 0 || H5Tis_variable_str(type.get()) > 0) {
        H5Dvlen_reclaim(type.get(), space.get(), H5P_DEFAULT, buffer.data());
    }
}

/// The groups at the root that the writer does not write and a repack copies as they are:
/// /checkpoint (the slots and those kept for good, which --resume and --from need). Not the
/// others: an incomplete compressed file's event tail is read into the events and written anew.
constexpr std::array<const char*, 1> kCopiedGroups = {"checkpoint"};

/// What the writer does not write, copied from `in` as it is: kCopiedGroups and the /meta
/// attributes it lacks (a branch's parent_run_id, parent_path, branch_time).
void copy_rest(const std::filesystem::path& in, const std::filesystem::path& out) {
    const std::string where = fmt::format("repack {} -> {}", in.string(), out.string());
    const H5Handle src =
        h5_open_file(in, H5F_ACC_RDONLY, H5P_DEFAULT, "H5Fopen (repack source)", where);
    const H5Handle dst =
        h5_open_file(out, H5F_ACC_RDWR, H5P_DEFAULT, "H5Fopen (repack target)", where);
    for (const char* name : kCopiedGroups) {
        if (h5_has_link(src.get(), name, where) && !h5_has_link(dst.get(), name, where)) {
            h5_check(H5Ocopy(src.get(), name, dst.get(), name, H5P_DEFAULT, H5P_DEFAULT), "H5Ocopy",
                     where + " /" + name);
        }
    }
    const H5Handle meta_in =
        H5Handle::group(H5Gopen2(src.get(), h5_layout::kMeta, H5P_DEFAULT), where);
    const H5Handle meta_out =
        H5Handle::group(H5Gopen2(dst.get(), h5_layout::kMeta, H5P_DEFAULT), where);
    for (const std::string& name : attribute_names(meta_in.get(), where)) {
        if (!h5_has_attribute(meta_out.get(), name.c_str(), where)) {
            copy_attribute(meta_in.get(), meta_out.get(), name, where + " /meta");
        }
    }
    h5_check(H5Fflush(dst.get(), H5F_SCOPE_GLOBAL), "H5Fflush", where);
}

/// The names `in` has and `out` lacks: kCopiedGroups and /meta attributes ("/NAME",
/// "/meta NAME").
std::vector<std::string> missing(const std::filesystem::path& in,
                                 const std::filesystem::path& out) {
    const std::string where = fmt::format("repack check {} -> {}", in.string(), out.string());
    const H5Handle a = h5_open_file(in, H5F_ACC_RDONLY, H5P_DEFAULT, "H5Fopen", where);
    const H5Handle b = h5_open_file(out, H5F_ACC_RDONLY, H5P_DEFAULT, "H5Fopen", where);
    std::vector<std::string> lacking;
    for (const char* name : kCopiedGroups) {
        if (h5_has_link(a.get(), name, where) && !h5_has_link(b.get(), name, where)) {
            lacking.push_back(std::string("/") + name);
        }
    }
    const H5Handle ma = H5Handle::group(H5Gopen2(a.get(), h5_layout::kMeta, H5P_DEFAULT), where);
    const H5Handle mb = H5Handle::group(H5Gopen2(b.get(), h5_layout::kMeta, H5P_DEFAULT), where);
    for (const std::string& name : attribute_names(ma.get(), where)) {
        if (!h5_has_attribute(mb.get(), name.c_str(), where)) {
            lacking.push_back("/meta " + name);
        }
    }
    return lacking;
}

/// The checkpoints of both files (times, counts, every array's bytes) must be the same.
void compare_checkpoints(const std::filesystem::path& in, const std::filesystem::path& out,
                         const std::string& what) {
    const auto a = read_checkpoints(in);
    const auto b = read_checkpoints(out);
    bool same = a.size() == b.size();
    for (std::size_t k = 0; same && k < a.size(); ++k) {
        same = a[k].time == b[k].time && a[k].step == b[k].step && a[k].sequence == b[k].sequence &&
               a[k].event_count == b[k].event_count && a[k].arrays.size() == b[k].arrays.size();
        for (std::size_t m = 0; same && m < a[k].arrays.size(); ++m) {
            same = a[k].arrays[m].name == b[k].arrays[m].name &&
                   a[k].arrays[m].bytes == b[k].arrays[m].bytes;
        }
    }
    if (!same) {
        throw InternalError(fmt::format("repack {}: the new file's checkpoints differ", what));
    }
}

/// /meta stop_reason of the run at `path`, empty when it has none.
std::string stop_reason_of(const std::filesystem::path& path) {
    const std::string where = fmt::format("file {}, group {}", path.string(), h5_layout::kMeta);
    const H5Handle file =
        h5_open_file(path, H5F_ACC_RDONLY, H5P_DEFAULT, "H5Fopen (read stop_reason)", where);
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
    const std::string what = in.string() + " -> " + out.string();
    try {
        copy_rest(in, out);
        compare(reader, RunFileReader::open(out), what);
        if (const auto lacking = missing(in, out); !lacking.empty()) {
            throw InternalError(
                fmt::format("repack {}: the new file lacks {}", what, lacking.front()));
        }
        compare_checkpoints(in, out, what);
    } catch (...) {
        std::filesystem::remove(out, ec);
        throw;
    }
    result.bytes_in = std::filesystem::file_size(in, ec);
    result.bytes_out = std::filesystem::file_size(out, ec);
    return result;
}

} // namespace drumbeat::schema
