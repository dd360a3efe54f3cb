#pragma once
/// @file h5_crash_safety.hpp
/// The HDF5 settings and file-system steps that keep a run file readable after a kill at any
/// moment (docs/HDF5_LAYOUT.md "Crash safety"): a file access property list with metadata
/// evictions off, the temporary name a file is built under, and the checks the writer needs to
/// empty the metadata cache by reopening the file.
#include "h5_handle.hpp"

#include <cstddef>
#include <filesystem>
#include <string>

namespace drumbeat::schema {

/// File access with the metadata cache's evictions switched off (and with them its automatic
/// resizing, which HDF5 requires off too): between two flushes no metadata reaches the file, so
/// what is on disk is always the metadata of the last H5Fflush plus raw chunks written into
/// space that metadata does not use.
H5Handle h5_no_eviction_access(const std::string& where);

/// File creation: HDF5's defaults, or with `no_space_reuse` the file-space strategy NONE (no
/// free-space manager, no aggregators: every allocation at the end of the file). A compressed
/// chunk that is rewritten (the partial chunk of a flush, completed later) moves, and frees its
/// old space, which the metadata on disk still points at until the next flush: under the default
/// strategy that space could be handed to the next chunk and overwritten before the flush.
H5Handle h5_file_creation(bool no_space_reuse, const std::string& where);

/// The name a run file is built under: `RUN.h5` is created as `RUN.h5.part` (layout and meta),
/// closed, renamed and reopened, so that `RUN.h5` never exists without a file that opens.
std::filesystem::path h5_part_path(const std::filesystem::path& path);

/// Bytes of metadata (their size on disk) in the open file's metadata cache.
std::size_t h5_metadata_cache_bytes(hid_t file, const std::string& where);

/// After a failed write (a full disk): points HDF5's file descriptor of `file` at an anonymous
/// memory file, so that nothing more reaches the file, which keeps what its last flush wrote
/// (with evictions off nothing else was written since), and so that closing it can succeed (a
/// failed H5Fclose leaves HDF5 1.10.8 a file that its atexit handler crashes on; under
/// RLIMIT_FSIZE the memory file is limited too and the close still fails). False if it could not
/// be done.
bool h5_seal_file(hid_t file) noexcept;

/// Whether `path` still names the open file `file` (same device and inode): false once the file
/// was moved or deleted, or if HDF5 cannot give its descriptor.
bool h5_path_names_file(hid_t file, const std::filesystem::path& path);

} // namespace drumbeat::schema
