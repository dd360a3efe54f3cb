#pragma once
/// @file h5_file_open.hpp
/// Every run file drumbeat reads or changes is opened here (H5Fopen), so that one refusal reads
/// the same in every program, the Python module and the tools.
///
/// HDF5 (1.10) holds flock() on an open file: LOCK_EX while a writer has it open, LOCK_SH while
/// a reader has it. A file a live run is writing therefore cannot be opened at all, and HDF5's
/// own message ("unable to lock file, errno = 11, error message = 'Resource temporarily
/// unavailable'") says nothing of why. When H5Fopen fails and the lock it needs is held by
/// another process, h5_open_file throws IoError saying so, naming the file and what the user can
/// do. HDF5_USE_FILE_LOCKING=FALSE in the environment turns HDF5's locking off: the open then
/// succeeds, and what is read of a file being written is at the reader's own risk.
#include "h5_handle.hpp"

#include <filesystem>
#include <string>

namespace drumbeat::schema {

/// H5Fopen(path, flags, fapl) as an owned handle. Throws IoError: "the run file P is open for
/// writing in another process ..." when another process holds the file lock; "the run file P is
/// truncated: it has N bytes, HDF5's superblock records M ..." for a file cut short (HDF5's
/// "truncated file: eof = N, ..., stored_eof = M"); otherwise HDF5's failure naming `operation`
/// and `where`.
H5Handle h5_open_file(const std::filesystem::path& path, unsigned flags, hid_t fapl,
                      const char* operation, const std::string& where);

/// True when another process holds a lock on `path` that conflicts with the one an open with
/// `flags` takes (LOCK_EX held for a read-only open; any lock for a read-write open).
bool h5_file_locked_elsewhere(const std::filesystem::path& path, unsigned flags);

} // namespace drumbeat::schema
