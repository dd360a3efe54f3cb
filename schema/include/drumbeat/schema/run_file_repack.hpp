#pragma once
/// @file run_file_repack.hpp
/// Converts a run file to another compression (drumbeat-analyze repack), losslessly, and proves
/// it: every event column, frame and ledger row of the new file is read back and compared bit
/// for bit with the old one.
///
///   const RepackResult r = repack_run_file("run.h5", "run-lz4.h5", Compression::lz4);
///
/// The new file has the old one's meta (every /meta attribute: a branch's parent too), particle
/// table, chunking and index stride, its complete flag and end time (a file that did not
/// complete stays incomplete), and its checkpoints (/checkpoint copied as it is, the slots and
/// those kept for good: the new file resumes and branches as the old one did; they are compared
/// array by array). It is built under
/// OUT.part and renamed (RunFileWriter::create), and removed again if the comparison fails.
#include "drumbeat/schema/compression.hpp"

#include <cstdint>
#include <filesystem>

namespace drumbeat::schema {

struct RepackResult {
    std::uint64_t events = 0;
    std::uint64_t frames = 0;
    std::uint64_t ledger_rows = 0;
    std::uintmax_t bytes_in = 0; ///< file sizes
    std::uintmax_t bytes_out = 0;
};

/// ConfigError if `out` names the same file as `in`; IoError / SchemaMismatch from reading and
/// writing; InternalError if the new file does not read back equal (it is removed then).
RepackResult repack_run_file(const std::filesystem::path& in, const std::filesystem::path& out,
                             Compression compression);

} // namespace drumbeat::schema
