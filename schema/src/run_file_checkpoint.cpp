#include "run_file_checkpoint.hpp"

#include "checkpoint_array_io.hpp"
#include "drumbeat/schema/error.hpp"
#include "h5_file_open.hpp"
#include "h5_io.hpp"

#include <algorithm>
#include <csignal>
#include <cstdlib>
#include <cstring>
#include <fmt/format.h>

namespace drumbeat::schema {

namespace {

constexpr const char* kGroup = "/checkpoint";
constexpr const char* kCommitted = "committed";   ///< u8, sequence of the latest checkpoint
constexpr const char* kFormat = "format_version"; ///< u4
constexpr std::uint32_t kFormatVersion = 1;
constexpr const char* kSequence = "sequence";        ///< u8 of a slot; 0 while it is written
constexpr const char* kTime = "time";                ///< f8, s
constexpr const char* kStep = "step";                ///< u8
constexpr const char* kEventCount = "event_count";   ///< u8
constexpr const char* kFrameCount = "frame_count";   ///< u8
constexpr const char* kLedgerCount = "ledger_count"; ///< u8
constexpr const char* kKept = "kept";                ///< group of the checkpoints kept for good
constexpr const char* kKeptCopy = "copying";         ///< a copy under way (invalid until renamed)

const char* slot_name(std::uint64_t sequence) {
    return (sequence - 1) % 2 == 0 ? "slot_0" : "slot_1";
}

std::string slot_where(const std::string& path, const char* slot) {
    return fmt::format("file {}, group {}/{}", path, kGroup, slot);
}

void flush(hid_t file, const std::string& path) {
    h5_check(H5Fflush(file, H5F_SCOPE_GLOBAL), "H5Fflush (checkpoint)", "file " + path);
}

herr_t collect_name(hid_t, const char* name, const H5L_info_t*, void* out) {
    static_cast<std::vector<std::string>*>(out)->emplace_back(name);
    return 0;
}

/// Copies the committed slot `name` to kept/<sequence>: first to kept/copying, flushed, then
/// renamed, so that a kill during the copy leaves no kept checkpoint that is not whole (the
/// next copy deletes the leftover).
void keep_copy(hid_t file, hid_t group, const char* name, std::uint64_t sequence,
               const std::string& path) {
    const std::string where = fmt::format("file {}, group {}/{}", path, kGroup, kKept);
    const H5Handle kept =
        h5_has_link(group, kKept, where)
            ? H5Handle::group(H5Gopen2(group, kKept, H5P_DEFAULT), where)
            : H5Handle::group(H5Gcreate2(group, kKept, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT),
                              where);
    if (h5_has_link(kept.get(), kKeptCopy, where)) {
        h5_check(H5Ldelete(kept.get(), kKeptCopy, H5P_DEFAULT), "H5Ldelete", where);
    }
    const std::string target = fmt::format("{}", sequence);
    if (h5_has_link(kept.get(), target.c_str(), where)) { // a resume re-took this checkpoint
        h5_check(H5Ldelete(kept.get(), target.c_str(), H5P_DEFAULT), "H5Ldelete", where);
    }
    h5_check(H5Ocopy(group, name, kept.get(), kKeptCopy, H5P_DEFAULT, H5P_DEFAULT), "H5Ocopy",
             where);
    flush(file, path);
    h5_check(H5Lmove(kept.get(), kKeptCopy, kept.get(), target.c_str(), H5P_DEFAULT, H5P_DEFAULT),
             "H5Lmove", where);
    flush(file, path);
}

/// The checkpoint in group `slot` (its clock, counts and the arrays `wanted`).
Checkpoint read_slot(hid_t slot, const CheckpointArraysWanted& wanted, const std::string& w) {
    Checkpoint cp;
    cp.sequence = h5_read_attribute<std::uint64_t>(slot, kSequence, w);
    cp.time = h5_read_attribute<double>(slot, kTime, w);
    cp.step = h5_read_attribute<std::uint64_t>(slot, kStep, w);
    cp.event_count = h5_read_attribute<std::uint64_t>(slot, kEventCount, w);
    cp.frame_count = h5_read_attribute<std::uint64_t>(slot, kFrameCount, w);
    cp.ledger_count = h5_read_attribute<std::uint64_t>(slot, kLedgerCount, w);
    if (wanted.arrays && (wanted.sequence == 0 || wanted.sequence == cp.sequence)) {
        std::vector<std::string> names;
        hsize_t index = 0;
        h5_check(H5Literate(slot, H5_INDEX_NAME, H5_ITER_INC, &index, collect_name, &names),
                 "H5Literate", w);
        const auto sparse_mask = [&](const std::string& n) -> const std::string* {
            if (wanted.sparse != nullptr) {
                for (const SparseRows& s : *wanted.sparse) {
                    if (s.array == n) {
                        return &s.mask;
                    }
                }
            }
            return nullptr;
        };
        std::vector<std::string> later; // the sparse ones, once their masks are read
        for (const auto& n : names) {
            if (wanted.names == nullptr || wanted.names->empty() ||
                std::find(wanted.names->begin(), wanted.names->end(), n) != wanted.names->end()) {
                if (wanted.deferred != nullptr && *wanted.deferred && (*wanted.deferred)(n)) {
                    cp.deferred.push_back(h5_checkpoint_array_shape(slot, n, w));
                } else if (wanted.row_mask != nullptr) {
                    cp.arrays.push_back(h5_read_checkpoint_array(slot, n, w, wanted.row_mask));
                } else if (sparse_mask(n) != nullptr) {
                    later.push_back(n);
                } else {
                    cp.arrays.push_back(h5_read_checkpoint_array(slot, n, w));
                }
            }
        }
        for (const auto& n : later) {
            const std::string& mask = *sparse_mask(n);
            const auto found =
                std::find_if(cp.arrays.begin(), cp.arrays.end(),
                             [&](const CheckpointArray& a) { return a.name == mask; });
            cp.arrays.push_back(
                h5_read_checkpoint_array(slot, n, w, found != cp.arrays.end() ? &*found : nullptr));
        }
    }
    return cp;
}

/// The whole kept checkpoints of sequence <= committed not in `out` already.
void read_kept(hid_t group, std::uint64_t committed, const CheckpointArraysWanted& wanted,
               const std::string& path, std::vector<Checkpoint>& out) {
    const std::string where = fmt::format("file {}, group {}/{}", path, kGroup, kKept);
    if (!h5_has_link(group, kKept, where)) {
        return;
    }
    const H5Handle kept = H5Handle::group(H5Gopen2(group, kKept, H5P_DEFAULT), where);
    std::vector<std::string> names;
    hsize_t index = 0;
    h5_check(H5Literate(kept.get(), H5_INDEX_NAME, H5_ITER_INC, &index, collect_name, &names),
             "H5Literate", where);
    for (const auto& n : names) {
        if (n.empty() || n.find_first_not_of("0123456789") != std::string::npos) {
            continue; // a copy under way when the writer was killed
        }
        const std::uint64_t sequence = std::strtoull(n.c_str(), nullptr, 10);
        const bool listed = std::any_of(
            out.begin(), out.end(), [&](const Checkpoint& c) { return c.sequence == sequence; });
        if (listed || sequence == 0 || sequence > committed) {
            continue;
        }
        const std::string w = where + "/" + n;
        const H5Handle slot = H5Handle::group(H5Gopen2(kept.get(), n.c_str(), H5P_DEFAULT), w);
        if (h5_read_attribute<std::uint64_t>(slot.get(), kSequence, w) != sequence) {
            continue;
        }
        out.push_back(read_slot(slot.get(), wanted, w));
    }
}

} // namespace

std::optional<std::uint64_t> h5_checkpoint_kill_sequence() {
    const char* v = std::getenv("DRUMBEAT_TEST_KILL_IN_CHECKPOINT");
    if (v == nullptr || *v == '\0') {
        return std::nullopt;
    }
    return std::strtoull(v, nullptr, 10);
}

namespace {

/// The /checkpoint group (created, with committed = 0, when `create`) and its committed
/// sequence.
H5Handle open_group(hid_t file, const std::string& where, bool create, std::uint64_t& committed) {
    if (h5_has_link(file, kGroup, where)) {
        H5Handle group = H5Handle::group(H5Gopen2(file, kGroup, H5P_DEFAULT), where);
        committed = h5_read_attribute<std::uint64_t>(group.get(), kCommitted, where);
        return group;
    }
    if (!create) {
        throw InternalError(fmt::format("{}: no checkpoint group for a checkpoint begun", where));
    }
    H5Handle group =
        H5Handle::group(H5Gcreate2(file, kGroup, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT), where);
    h5_write_attribute<std::uint32_t>(group.get(), kFormat, kFormatVersion, where);
    h5_write_attribute<std::uint64_t>(group.get(), kCommitted, 0, where);
    committed = 0;
    return group;
}

H5Handle open_slot(hid_t group, const char* name, const std::string& w, bool create) {
    if (h5_has_link(group, name, w)) {
        return H5Handle::group(H5Gopen2(group, name, H5P_DEFAULT), w);
    }
    if (!create) {
        throw InternalError(fmt::format("{}: the slot of a checkpoint begun is gone", w));
    }
    return H5Handle::group(H5Gcreate2(group, name, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT), w);
}

/// The group and slot of a checkpoint begun (h5_begin_checkpoint made them), opened again.
struct OpenSlot {
    std::string where;
    std::string slot_where;
    H5Handle group;
    H5Handle slot;
};

OpenSlot reopen(hid_t file, std::uint64_t sequence, const std::string& path) {
    OpenSlot s;
    s.where = fmt::format("file {}, group {}", path, kGroup);
    std::uint64_t committed = 0;
    s.group = open_group(file, s.where, false, committed);
    const char* name = slot_name(sequence);
    s.slot_where = slot_where(path, name);
    s.slot = open_slot(s.group.get(), name, s.slot_where, false);
    return s;
}

} // namespace

CheckpointSlotWrite h5_begin_checkpoint(hid_t file, Checkpoint& cp, const std::string& path) {
    const std::string where = fmt::format("file {}, group {}", path, kGroup);
    std::uint64_t committed = 0;
    const H5Handle group = open_group(file, where, true, committed);
    CheckpointSlotWrite out;
    cp.sequence = out.sequence = committed + 1;
    const char* name = slot_name(cp.sequence);
    const std::string w = slot_where(path, name);
    const H5Handle slot = open_slot(group.get(), name, w, true);
    // 1. The slot is invalid on disk before any of its data is overwritten.
    h5_write_attribute<std::uint64_t>(slot.get(), kSequence, 0, w);
    flush(file, path);
    return out;
}

void h5_write_slot_array(hid_t file, CheckpointSlotWrite& slot, const CheckpointArray& a,
                         const std::string& path) {
    // 2. Its arrays (the test hook's kill after kKillArrays of them).
    constexpr std::uint64_t kKillArrays = 16;
    const auto kill = h5_checkpoint_kill_sequence();
    if (kill && *kill == slot.sequence && slot.arrays == kKillArrays) {
        std::raise(SIGKILL);
    }
    const OpenSlot s = reopen(file, slot.sequence, path);
    h5_write_checkpoint_array(s.slot.get(), a, s.slot_where);
    ++slot.arrays;
}

void h5_commit_checkpoint(hid_t file, const CheckpointSlotWrite& slot, const Checkpoint& cp,
                          const std::string& path) {
    const OpenSlot s = reopen(file, slot.sequence, path);
    const std::string& w = s.slot_where;
    h5_write_attribute<double>(s.slot.get(), kTime, cp.time, w);
    h5_write_attribute<std::uint64_t>(s.slot.get(), kStep, cp.step, w);
    h5_write_attribute<std::uint64_t>(s.slot.get(), kEventCount, cp.event_count, w);
    h5_write_attribute<std::uint64_t>(s.slot.get(), kFrameCount, cp.frame_count, w);
    h5_write_attribute<std::uint64_t>(s.slot.get(), kLedgerCount, cp.ledger_count, w);
    flush(file, path);
    // 3. The commit: a reader takes the slot of the highest valid sequence <= committed.
    h5_write_attribute<std::uint64_t>(s.slot.get(), kSequence, slot.sequence, w);
    h5_write_attribute<std::uint64_t>(s.group.get(), kCommitted, slot.sequence, s.where);
    flush(file, path);
    if (cp.keep) {
        keep_copy(file, s.group.get(), slot_name(slot.sequence), slot.sequence, path);
    }
}

void h5_write_checkpoint(hid_t file, Checkpoint& cp, const std::string& path) {
    CheckpointSlotWrite slot = h5_begin_checkpoint(file, cp, path);
    for (const CheckpointArray& a : cp.arrays) {
        h5_write_slot_array(file, slot, a, path);
    }
    h5_commit_checkpoint(file, slot, cp, path);
}

std::vector<Checkpoint> h5_read_checkpoints(hid_t file, const std::string& path, bool with_arrays) {
    CheckpointArraysWanted wanted;
    wanted.arrays = with_arrays;
    return h5_read_checkpoints(file, path, wanted);
}

std::vector<Checkpoint> h5_read_checkpoints(hid_t file, const std::string& path,
                                            const CheckpointArraysWanted& wanted) {
    const std::string where = fmt::format("file {}, group {}", path, kGroup);
    std::vector<Checkpoint> out;
    if (!h5_has_link(file, kGroup, where)) {
        return out;
    }
    const H5Handle group = H5Handle::group(H5Gopen2(file, kGroup, H5P_DEFAULT), where);
    const auto format = h5_read_attribute<std::uint32_t>(group.get(), kFormat, where);
    if (format != kFormatVersion) {
        throw SchemaMismatch(fmt::format("{}: checkpoint format_version {}; this build reads {}",
                                         where, format, kFormatVersion));
    }
    const auto committed = h5_read_attribute<std::uint64_t>(group.get(), kCommitted, where);
    for (const char* name : {"slot_0", "slot_1"}) {
        const std::string w = slot_where(path, name);
        if (!h5_has_link(group.get(), name, w)) {
            continue;
        }
        const H5Handle slot = H5Handle::group(H5Gopen2(group.get(), name, H5P_DEFAULT), w);
        const auto sequence = h5_read_attribute<std::uint64_t>(slot.get(), kSequence, w);
        // Valid: committed, and of the last two (the slot of sequence s is (s − 1) mod 2).
        if (sequence == 0 || sequence > committed || sequence + 2 <= committed ||
            std::string(slot_name(sequence)) != name) {
            continue;
        }
        out.push_back(read_slot(slot.get(), wanted, w));
    }
    read_kept(group.get(), committed, wanted, path, out);
    std::sort(out.begin(), out.end(),
              [](const Checkpoint& a, const Checkpoint& b) { return a.sequence < b.sequence; });
    return out;
}

} // namespace drumbeat::schema

namespace drumbeat::schema {

std::vector<Checkpoint> read_checkpoints(const std::filesystem::path& path, bool with_arrays) {
    h5_quiet_errors();
    const std::string p = path.string();
    const H5Handle file =
        h5_open_file(path, H5F_ACC_RDONLY, H5P_DEFAULT, "H5Fopen (read checkpoints)", "file " + p);
    return h5_read_checkpoints(file.get(), p, with_arrays);
}

namespace {

Checkpoint read_wanted(const std::filesystem::path& path, const CheckpointArraysWanted& wanted) {
    h5_quiet_errors();
    const std::string p = path.string();
    const H5Handle file =
        h5_open_file(path, H5F_ACC_RDONLY, H5P_DEFAULT, "H5Fopen (read a checkpoint)", "file " + p);
    for (auto& cp : h5_read_checkpoints(file.get(), p, wanted)) {
        if (cp.sequence == wanted.sequence && wanted.sequence != 0) {
            return std::move(cp);
        }
    }
    throw SchemaMismatch(fmt::format("file {}, group {}: no valid checkpoint of sequence {}", p,
                                     kGroup, wanted.sequence));
}

} // namespace

Checkpoint read_checkpoint(const std::filesystem::path& path, std::uint64_t sequence,
                           const std::vector<std::string>& names,
                           const std::vector<SparseRows>& sparse,
                           const std::function<bool(const std::string&)>& deferred) {
    CheckpointArraysWanted wanted{true, sequence, &names, &sparse};
    wanted.deferred = &deferred;
    Checkpoint cp = read_wanted(path, wanted);
    if (!cp.deferred.empty()) {
        // The array alone, whole or at the rows the mask marks (read sparse by it).
        cp.read_rows = [path, sequence](const std::string& name,
                                        std::span<const std::uint8_t> mask) {
            const std::vector<std::string> one{name};
            CheckpointArray rows{
                "row_mask", CheckpointType::u8, 1, {mask.begin(), mask.end()}, false, {}, 0};
            CheckpointArraysWanted w{true, sequence, &one, nullptr};
            w.row_mask = mask.empty() ? nullptr : &rows;
            Checkpoint part = read_wanted(path, w);
            if (part.arrays.size() != 1) {
                throw SchemaMismatch(fmt::format("file {}: checkpoint {} lacks the array {}",
                                                 path.string(), sequence, name));
            }
            return std::move(part.arrays.front());
        };
    }
    return cp;
}

} // namespace drumbeat::schema
