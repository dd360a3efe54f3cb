#include "h5_event_tail.hpp"

#include "h5_io.hpp"
#include "h5_layout.hpp"

#include <fmt/format.h>

namespace drumbeat::schema {

namespace L = h5_layout;

namespace {

hid_t f64() {
    return H5T_IEEE_F64LE;
}
hid_t f32() {
    return H5T_IEEE_F32LE;
}
hid_t u8() {
    return H5T_STD_U8LE;
}
hid_t u32() {
    return H5T_STD_U32LE;
}

std::string group_where(const std::string& path) {
    return fmt::format("file {}, group {}", path, L::kEventsTail);
}

} // namespace

const std::array<H5EventTail::Spec, H5EventTail::kColumns>& H5EventTail::specs() {
    static const std::array<Spec, kColumns> s{{{L::kTime, f64, {}},
                                               {L::kPosition, f32, {3}},
                                               {L::kPair, u8, {}},
                                               {L::kEnergy, f32, {}},
                                               {L::kEnergyNormal, f32, {}},
                                               {L::kEnergyTangential, f32, {}},
                                               {L::kEnergyRolling, f32, {}},
                                               {L::kImpactSpeed, f32, {}},
                                               {L::kKind, u8, {}},
                                               {L::kIds, u32, {2}}}};
    return s;
}

H5EventTail H5EventTail::create(hid_t file, hsize_t rows, bool ids, const std::string& path) {
    H5EventTail tail;
    tail.m_rows = rows;
    tail.m_group = H5Handle::group(
        H5Gcreate2(file, L::kEventsTail, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT), group_where(path));
    for (std::size_t k = 0; k < kIdsColumn; ++k) {
        const Spec& c = specs()[k];
        tail.m_columns[k] = H5Column::create_fixed(tail.m_group.get(), L::kEventsTail, c.name,
                                                   c.file_type(), c.shape, rows, path);
    }
    if (ids) {
        tail.add_ids(path);
    }
    return tail;
}

void H5EventTail::add_ids(const std::string& path) {
    const Spec& c = specs()[kIdsColumn];
    m_columns[kIdsColumn] = H5Column::create_fixed(m_group.get(), L::kEventsTail, c.name,
                                                   c.file_type(), c.shape, m_rows, path);
}

H5EventTail H5EventTail::open(hid_t file, const std::string& path) {
    H5EventTail tail;
    const std::string w = group_where(path);
    tail.m_group = H5Handle::group(H5Gopen2(file, L::kEventsTail, H5P_DEFAULT), w);
    for (std::size_t k = 0; k < kColumns; ++k) {
        const Spec& c = specs()[k];
        if (k < kIdsColumn || h5_has_link(tail.m_group.get(), c.name, w)) {
            tail.m_columns[k] =
                H5Column::open(tail.m_group.get(), L::kEventsTail, c.name, c.shape, path);
            tail.m_rows = tail.m_columns[k].rows();
        }
    }
    return tail;
}

bool H5EventTail::exists(hid_t file, const std::string& path) {
    return h5_has_link(file, L::kEventsTail, fmt::format("file {}", path));
}

void H5EventTail::remove(hid_t file, const std::string& path) {
    h5_check(H5Ldelete(file, L::kEventsTail, H5P_DEFAULT), "H5Ldelete", group_where(path));
}

void H5EventTail::close() {
    for (H5Column& c : m_columns) {
        c = H5Column();
    }
    m_group.reset();
}

} // namespace drumbeat::schema
