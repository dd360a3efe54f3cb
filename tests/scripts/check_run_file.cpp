// check_run_file FILE [options] — checks a run file written by fake_run (possibly killed) against
// the synthetic run it was generated from (tests/recorder/synthetic_run.hpp), independently of
// the sink that wrote it: RunFileReader for the contents, the HDF5 C API for the raw lengths.
//
//   --seed S --particles P --events-per-frame E [--ids]   how fake_run was started
//   --min-events N     at least N events (the count at the last reported flush)
//   --exact-events N   exactly N events, and frames/ledger rows exactly N / E
//   --events-one-of A,B  like --exact-events, for N = A or N = B (a kill during a flush)
//   --complete 0|1     the /meta complete flag expected
//   --may-not-open     a file that does not open passes (full-disk test)
//   --flag-only        check only that it opens (or not, with --may-not-open) and the flag
//   --no-generator     a file of another writer (drumbeat-sim, drumbeat-record): no comparison
//                      with the generator; every row must still read, in time order
//
// Checks: every /events, /frames and /ledger column at least as long as what the reader reads
// (the counts committed by the last flush, /meta); every event, id,
// frame and ledger row bit-identical to the generator's; times non-decreasing; ledger rows =
// frames or frames − 1 (a kill between the two). Exit 0 and one "check_run_file: OK" line, or 1
// and one line per failed check.
#include "../recorder/synthetic_run.hpp"
#include "drumbeat/schema/error.hpp"
#include "drumbeat/schema/run_file_reader.hpp"

#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <hdf5.h>
#include <string>
#include <vector>

using namespace drumbeat;

namespace {

int g_failures = 0;

void fail(const std::string& what) {
    std::printf("check_run_file: FAIL: %s\n", what.c_str());
    ++g_failures;
}

/// Rows (first dimension) of a dataset, or -1 if it is absent.
long long rows_of(hid_t file, const std::string& name) {
    if (H5Lexists(file, name.c_str(), H5P_DEFAULT) <= 0) {
        return -1;
    }
    const hid_t d = H5Dopen2(file, name.c_str(), H5P_DEFAULT);
    const hid_t s = H5Dget_space(d);
    hsize_t dims[3] = {0, 0, 0};
    H5Sget_simple_extent_dims(s, dims, nullptr);
    H5Sclose(s);
    H5Dclose(d);
    return static_cast<long long>(dims[0]);
}

// Every column holds at least the rows the reader reports (the counts /meta committed at the
// last flush): a kill may leave a column extended past them (unwritten space, 2026-12-17), which
// the reader does not read; it must never leave one shorter. A compressed file cut by a kill
// holds its event columns' last rows in /events_tail (docs/HDF5_LAYOUT.md): the column's rows
// plus the tail's. g_tail_rows: the tail's rows (0 when the file has none), for the summary.
long long g_tail_rows = 0;

void check_lengths(const std::string& path, bool ids, std::uint64_t events, std::uint64_t frames,
                   std::uint64_t ledger_rows) {
    const hid_t file = H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
    if (file < 0) {
        fail("H5Fopen failed on " + path);
        return;
    }
    std::vector<std::string> columns = {"time",           "position",      "pair",
                                        "energy",         "energy_normal", "energy_tangential",
                                        "energy_rolling", "impact_speed",  "kind"};
    if (ids) {
        columns.emplace_back("ids");
    }
    const bool tailed = H5Lexists(file, "/events_tail", H5P_DEFAULT) > 0;
    const auto at_least = [&](const std::string& name, std::uint64_t rows) {
        long long r = rows_of(file, name);
        if (tailed && r >= 0 && name.rfind("/events/", 0) == 0) {
            const long long t = rows_of(file, "/events_tail/" + name.substr(8));
            g_tail_rows = t;
            r += t < 0 ? 0 : t;
        }
        if (r < 0 && rows == 0) {
            return; // /events/ids is created with the first batch: absent before a flush of one
        }
        if (r < 0 || static_cast<std::uint64_t>(r) < rows) {
            fail(name + " has " + std::to_string(r) + " rows, fewer than the " +
                 std::to_string(rows) + " readable");
        }
    };
    for (const auto& c : columns) {
        at_least("/events/" + c, events);
    }
    for (const char* c : {"/frames/time", "/frames/position", "/frames/velocity"}) {
        at_least(c, frames);
    }
    at_least("/ledger/time", ledger_rows);
    H5Fclose(file);
}

} // namespace

int main(int argc, char** argv) {
    if (argc < 2) {
        std::fprintf(stderr, "usage: check_run_file FILE [options]\n");
        return 2;
    }
    const std::string path = argv[1];
    std::uint64_t seed = 1;
    std::size_t particles = 64;
    std::uint64_t per_frame = 20000;
    bool ids = false;
    long long min_events = -1;
    long long exact_events = -1;
    std::vector<long long> one_of;
    int complete = -1;
    bool may_not_open = false;
    bool flag_only = false;
    bool generator = true;
    for (int k = 2; k < argc; ++k) {
        const std::string a = argv[k];
        const auto value = [&] { return k + 1 < argc ? argv[++k] : (std::exit(2), nullptr); };
        if (a == "--seed") {
            seed = std::strtoull(value(), nullptr, 10);
        } else if (a == "--particles") {
            particles = std::strtoull(value(), nullptr, 10);
        } else if (a == "--events-per-frame") {
            per_frame = std::strtoull(value(), nullptr, 10);
        } else if (a == "--ids") {
            ids = true;
        } else if (a == "--min-events") {
            min_events = std::strtoll(value(), nullptr, 10);
        } else if (a == "--exact-events") {
            exact_events = std::strtoll(value(), nullptr, 10);
        } else if (a == "--events-one-of") {
            for (char* p = value(); *p != '\0';) {
                char* end = nullptr;
                one_of.push_back(std::strtoll(p, &end, 10));
                p = *end == ',' ? end + 1 : end;
                if (end == p && *p != '\0') {
                    return 2;
                }
            }
        } else if (a == "--complete") {
            complete = std::atoi(value());
        } else if (a == "--may-not-open") {
            may_not_open = true;
        } else if (a == "--flag-only") {
            flag_only = true;
        } else if (a == "--no-generator") {
            generator = false;
        } else {
            std::fprintf(stderr, "check_run_file: unknown argument '%s'\n", a.c_str());
            return 2;
        }
    }
    H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
    try {
        const auto reader = schema::RunFileReader::open(path);
        if (complete >= 0 && reader.complete() != (complete == 1)) {
            fail("complete = " + std::to_string(reader.complete()) + ", expected " +
                 std::to_string(complete));
        }
        if (flag_only) {
            std::printf("check_run_file: %s: complete = %d, %llu events readable\n",
                        g_failures == 0 ? "OK" : "FAIL", reader.complete() ? 1 : 0,
                        static_cast<unsigned long long>(reader.event_count()));
            return g_failures == 0 ? 0 : 1;
        }
        const std::uint64_t n = reader.event_count();
        if (!one_of.empty()) {
            std::string list;
            for (const long long e : one_of) {
                list += (list.empty() ? "" : " or ") + std::to_string(e);
                if (static_cast<std::uint64_t>(e) == n) {
                    exact_events = e;
                }
            }
            if (exact_events < 0) {
                fail(std::to_string(n) + " events, expected " + list + " (flushes)");
            }
        }
        check_lengths(path, generator ? ids : reader.has_ids(), n, reader.frame_count(),
                      reader.ledger().size());
        if (min_events >= 0 && n < static_cast<std::uint64_t>(min_events)) {
            fail(std::to_string(n) + " events, fewer than the " + std::to_string(min_events) +
                 " reported flushed");
        }
        if (exact_events >= 0 && n != static_cast<std::uint64_t>(exact_events)) {
            fail(std::to_string(n) + " events, expected exactly " + std::to_string(exact_events));
        }
        if (generator && reader.has_ids() != ids && n > 0) {
            fail("has_ids() disagrees with --ids");
        }
        // Every event, bit for bit, and time order.
        schema::EventBatch b;
        std::uint64_t bad = 0;
        double last = -1;
        for (std::uint64_t row = 0; row < n; row += 65536) {
            const auto count = static_cast<std::size_t>(std::min<std::uint64_t>(65536, n - row));
            reader.read_events(row, count, schema::event_columns::all, b);
            for (std::size_t k = 0; k < count; ++k) {
                const std::uint64_t i = row + k;
                if (generator) {
                    bad += test::same_bits(b.events[k], test::synthetic_event(seed, i)) ? 0 : 1;
                }
                if (generator && ids) {
                    const auto want = test::synthetic_ids(i, static_cast<std::uint32_t>(particles));
                    bad += test::same_bits(b.ids[k], want) ? 0 : 1;
                }
                if (b.events[k].time < last) {
                    fail("time decreases at row " + std::to_string(i));
                }
                last = b.events[k].time;
            }
        }
        if (bad > 0) {
            fail(std::to_string(bad) + " events or ids differ from the generator");
        }
        // Frames and ledger.
        const std::uint64_t frames = reader.frame_count();
        const auto ledger = reader.ledger();
        for (std::uint64_t k = 0; k < frames && !generator; ++k) {
            (void)reader.read_frame(k); // every frame reads
        }
        for (std::uint64_t k = 0; k < frames && generator; ++k) {
            const double t = test::synthetic_event(seed, (k + 1) * per_frame - 1).time;
            const schema::Frame got = reader.read_frame(k);
            const schema::Frame want = test::synthetic_frame(seed, k, t, particles);
            if (!test::same_bits(got.time, want.time) || got.position != want.position ||
                got.velocity != want.velocity) {
                fail("frame " + std::to_string(k) + " differs from the generator");
            }
            if (k < ledger.size() &&
                !test::same_bits(ledger[k], test::synthetic_ledger(seed, k, t))) {
                fail("ledger row " + std::to_string(k) + " differs from the generator");
            }
        }
        if (ledger.size() != frames && ledger.size() + 1 != frames &&
            (generator || ledger.size() != frames + 1)) {
            fail(std::to_string(ledger.size()) + " ledger rows for " + std::to_string(frames) +
                 " frames");
        }
        if (exact_events >= 0 && (frames != n / per_frame || ledger.size() != frames)) {
            fail(std::to_string(frames) + " frames and " + std::to_string(ledger.size()) +
                 " ledger rows, expected " + std::to_string(n / per_frame) + " each");
        }
        if (g_failures == 0) {
            std::printf("check_run_file: OK: %llu events, %llu frames, %zu ledger rows, "
                        "complete = %d%s\n",
                        static_cast<unsigned long long>(n), static_cast<unsigned long long>(frames),
                        ledger.size(), reader.complete() ? 1 : 0,
                        g_tail_rows > 0 ? ", with an event tail" : "");
        }
    } catch (const Error& e) {
        if (may_not_open) {
            std::printf("check_run_file: OK: the file does not open (%s)\n", e.what());
            return 0;
        }
        fail(std::string("cannot read the file: ") + e.what());
    }
    return g_failures == 0 ? 0 : 1;
}
