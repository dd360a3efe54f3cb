#pragma once
/// @file h5_filters.hpp
/// The HDF5 filter pipelines behind each schema::Compression (compression.hpp).
#include "drumbeat/schema/compression.hpp"
#include "h5_handle.hpp"

#include <string>

namespace drumbeat::schema {

/// HDF5 filter ids of the plugins (registered with The HDF Group).
inline constexpr H5Z_filter_t kFilterLz4 = 32004;
inline constexpr H5Z_filter_t kFilterBlosc = 32001;

/// Adds the filters of `c` to the dataset creation list `dcpl` (nothing for none).
void h5_set_filters(hid_t dcpl, Compression c, const std::string& where);

/// Filters in a dataset's creation property list (0: stored raw).
int h5_filter_count(hid_t dataset, const std::string& where);

} // namespace drumbeat::schema
