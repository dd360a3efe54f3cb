#pragma once
/// @file checkpoint.hpp
/// A checkpoint: the engine's full state at one step, kept in the run file (/checkpoint,
/// docs/HDF5_LAYOUT.md "Checkpoints") so that a run can be resumed exactly or branched.
///
/// The schema layer does not know what the arrays mean: the engine (sim::SimulationCheckpoint)
/// fills named arrays of plain numbers and reads them back. Each array has rows × cols values
/// of one type; the file stores it as a 2-D dataset of that type. Besides the arrays a
/// checkpoint carries the clock (time, step) and how many rows /events, /frames and /ledger
/// held when it was taken (filled in by RunFileWriter::write_checkpoint).
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <functional>
#include <span>
#include <string>
#include <type_traits>
#include <vector>

namespace drumbeat::schema {

enum class CheckpointType : std::uint8_t { f64, u64, i64, u32, i32, u8 };

/// Bytes per value of a type.
[[nodiscard]] std::size_t checkpoint_type_size(CheckpointType type) noexcept;

template <class T>
constexpr CheckpointType checkpoint_type_of() {
    if constexpr (std::is_same_v<T, double>) {
        return CheckpointType::f64;
    } else if constexpr (std::is_same_v<T, std::uint64_t>) {
        return CheckpointType::u64;
    } else if constexpr (std::is_same_v<T, std::int64_t>) {
        return CheckpointType::i64;
    } else if constexpr (std::is_same_v<T, std::uint32_t>) {
        return CheckpointType::u32;
    } else if constexpr (std::is_same_v<T, std::int32_t>) {
        return CheckpointType::i32;
    } else {
        static_assert(std::is_same_v<T, std::uint8_t>, "checkpoint arrays hold f8, u8, i8, u4, i4 "
                                                       "or u1 values");
        return CheckpointType::u8;
    }
}

/// Rows × cols values of one type. Sparse: of its `total_rows` rows, `bytes` holds those listed
/// in `held` (ascending) and every other row is zeros; the file holds the same dataset as for the
/// dense array (RunFileWriter writes the zeros), so sparseness is a matter of memory alone (a
/// checkpoint's wall records: a row a particle, non-zero for the few against a wall).
struct CheckpointArray {
    std::string name;
    CheckpointType type = CheckpointType::f64;
    std::uint64_t cols = 1;
    std::vector<std::uint8_t> bytes; ///< rows × cols values (sparse: the held rows'), native order
    bool sparse = false;
    std::vector<std::uint64_t> held; ///< sparse: the rows in bytes, ascending
    std::uint64_t total_rows = 0;    ///< sparse: the rows of the array

    [[nodiscard]] std::uint64_t rows() const noexcept {
        if (sparse) {
            return total_rows;
        }
        return cols == 0 ? 0 : bytes.size() / (cols * checkpoint_type_size(type));
    }
    [[nodiscard]] std::uint64_t row_bytes() const noexcept {
        return cols * checkpoint_type_size(type);
    }
    /// Every row's values (a sparse array's zero rows filled in).
    [[nodiscard]] std::vector<std::uint8_t> dense() const;
};

/// A read of a checkpoint that keeps an array sparse: of `array`, the rows where a value of the
/// array `mask` (of as many rows) is not zero (read_checkpoint).
struct SparseRows {
    std::string array;
    std::string mask;
};

/// An array a read left in the file (read_checkpoint's `deferred`): its name and shape; the
/// checkpoint's read_rows reads it, or some of its rows, later.
struct DeferredArray {
    std::string name;
    CheckpointType type = CheckpointType::f64;
    std::uint64_t cols = 1;
    std::uint64_t rows = 0;
};

struct Checkpoint {
    double time = 0;               ///< s, the run's clock
    std::uint64_t step = 0;        ///< steps since the start (settling included)
    std::uint64_t sequence = 0;    ///< 1, 2, … in the order written to the file
    std::uint64_t event_count = 0; ///< rows of /events when it was taken
    std::uint64_t frame_count = 0;
    std::uint64_t ledger_count = 0;
    /// Also kept for good under /checkpoint/kept once committed (output.checkpoint_keep_interval);
    /// set by the writer's caller, not stored.
    bool keep = false;
    std::vector<CheckpointArray> arrays;
    /// Arrays left in the file by the read (read_checkpoint's `deferred`), and how to read them
    /// from it: the rows `mask` marks (one byte a row of the array, not zero: read; the array
    /// held sparse) or, with an empty mask, every row. Empty / unset for a checkpoint read whole
    /// or made in memory. IoError or SchemaMismatch naming the file when it cannot be read.
    std::vector<DeferredArray> deferred;
    std::function<CheckpointArray(const std::string& name, std::span<const std::uint8_t> mask)>
        read_rows;
    /// Set by RunFileWriter::begin_checkpoint: writes one array into the checkpoint's slot of the
    /// file. drain() hands it the arrays added so far and releases them, so that a checkpoint
    /// being made need not be held whole; unset, drain() keeps them.
    std::function<void(CheckpointArray&&)> writer;
    /// B of the arrays drain() handed to the writer (as in the file: a sparse array's zeros too).
    std::uint64_t drained_bytes = 0;
    /// Of the arrays drain() handed over, how many.
    std::uint64_t drained_arrays = 0;

    /// With a writer: each array added so far to it, in order, then released (`arrays` empty).
    void drain();

    /// Adds an array of `values.size() / cols` rows (values.size() must be a multiple of cols).
    template <class T>
    void put(const std::string& name, std::span<const T> values, std::uint64_t cols = 1) {
        CheckpointArray a{name, checkpoint_type_of<T>(), cols, {}, false, {}, 0};
        a.bytes.resize(values.size_bytes());
        if (!values.empty()) {
            std::memcpy(a.bytes.data(), values.data(), values.size_bytes());
        }
        arrays.push_back(std::move(a));
    }
    template <class T>
    void put_value(const std::string& name, T value) {
        put<T>(name, std::span<const T>(&value, 1));
    }

    /// The array `name`; SchemaMismatch naming it when it is absent, of another type, or not of
    /// `cols` columns.
    [[nodiscard]] const CheckpointArray& array(const std::string& name, CheckpointType type,
                                               std::uint64_t cols) const;
    template <class T>
    [[nodiscard]] std::vector<T> get(const std::string& name, std::uint64_t cols = 1) const {
        const CheckpointArray& a = array(name, checkpoint_type_of<T>(), cols);
        const std::vector<std::uint8_t> expanded =
            a.sparse ? a.dense() : std::vector<std::uint8_t>();
        const std::vector<std::uint8_t>& bytes = a.sparse ? expanded : a.bytes;
        std::vector<T> out(bytes.size() / sizeof(T));
        if (!out.empty()) {
            std::memcpy(out.data(), bytes.data(), bytes.size());
        }
        return out;
    }
    /// A one-value array; SchemaMismatch unless it holds exactly one value.
    template <class T>
    [[nodiscard]] T get_value(const std::string& name) const {
        const auto v = get<T>(name);
        if (v.size() != 1) {
            throw_not_scalar(name, v.size());
        }
        return v[0];
    }
    /// Whether the checkpoint holds the array `name` (read, or deferred).
    [[nodiscard]] bool has(const std::string& name) const noexcept;
    /// The deferred array `name`, or null (it was read, or is absent).
    [[nodiscard]] const DeferredArray* deferred_array(const std::string& name) const noexcept;

private:
    [[noreturn]] static void throw_not_scalar(const std::string& name, std::size_t size);
};

/// The valid checkpoints of the run file `path` (at most two: the last committed and the one
/// before it), oldest first; empty when it has none. Opens the file read-only (IoError when it
/// cannot be opened, e.g. while another process writes it). `with_arrays`: read the state too.
[[nodiscard]] std::vector<Checkpoint> read_checkpoints(const std::filesystem::path& path,
                                                       bool with_arrays = true);
/// Of the valid checkpoints of `path` (read_checkpoints), the one of `sequence` with its arrays
/// (`names`: only those, empty: all), the others' left unread: a run started from a saved state
/// holds that one alone. `sparse`: arrays read sparse, the rows their mask marks alone (a mask
/// that is absent or of other rows: the array is read whole). SchemaMismatch naming the file when
/// none has that sequence.
/// `deferred`: the arrays it names are not read but listed in Checkpoint::deferred, and
/// Checkpoint::read_rows reads them from `path` later (all of them, or the rows a caller wants:
/// a rank of a decomposed run its region's), while the file is unchanged.
[[nodiscard]] Checkpoint
read_checkpoint(const std::filesystem::path& path, std::uint64_t sequence,
                const std::vector<std::string>& names = {},
                const std::vector<SparseRows>& sparse = {},
                const std::function<bool(const std::string&)>& deferred = {});

} // namespace drumbeat::schema
