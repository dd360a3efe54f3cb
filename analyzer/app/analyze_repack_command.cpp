// drumbeat-analyze repack IN OUT --compression NAME: a run file converted to another compression,
// losslessly, verified by reading every row back (schema::repack_run_file;
// docs/ANALYZER_CLI.md "repack").
#include "analyze_options.hpp"
#include "commands.hpp"
#include "drumbeat/schema/compression.hpp"
#include "drumbeat/schema/run_file_repack.hpp"

#include <fmt/format.h>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>

namespace drumbeat::analyzer::app {

namespace {

struct RepackArgs {
    std::string in;
    std::string out;
    std::string compression;
};

void run_repack(const RepackArgs& a) {
    const schema::Compression c = schema::checked_compression(a.compression, "--compression");
    const schema::RepackResult r = schema::repack_run_file(a.in, a.out, c);
    const auto per_event = [&](std::uintmax_t bytes) {
        return r.events == 0 ? 0.0 : static_cast<double>(bytes) / static_cast<double>(r.events);
    };
    nlohmann::json j;
    j["in"] = a.in;
    j["out"] = a.out;
    j["compression"] = std::string(schema::compression_name(c));
    j["events"] = r.events;
    j["frames"] = r.frames;
    j["ledger_rows"] = r.ledger_rows;
    j["bytes_in"] = r.bytes_in;
    j["bytes_out"] = r.bytes_out;
    j["bytes_per_event_in"] = per_event(r.bytes_in);
    j["bytes_per_event_out"] = per_event(r.bytes_out);
    j["verified"] = true;
    emit(j, "");
}

} // namespace

void add_repack_command(CLI::App& app) {
    auto a = std::make_shared<RepackArgs>();
    auto* sub = app.add_subcommand("repack", "copy a run file with another compression, "
                                             "losslessly, and verify every row of the copy");
    sub->add_option("in", a->in, "run file to read (HDF5)")->required();
    sub->add_option("out", a->out, "run file to write (replaced; built as OUT.part)")->required();
    sub->add_option("--compression", a->compression,
                    "none, deflate, lz4, shuffle-lz4, blosc-lz4, blosc-bitshuffle-lz4, "
                    "blosc-zstd")
        ->required();
    sub->callback([a] { run_repack(*a); });
}

} // namespace drumbeat::analyzer::app
