#include "h5_crash_safety.hpp"

#include <fcntl.h>
#include <sys/mman.h>
#include <sys/stat.h>
#include <unistd.h>

namespace drumbeat::schema {

H5Handle h5_no_eviction_access(const std::string& where) {
    H5Handle fapl = H5Handle::plist(H5Pcreate(H5P_FILE_ACCESS), where);
    H5AC_cache_config_t config{};
    config.version = H5AC__CURR_CACHE_CONFIG_VERSION;
    h5_check(H5Pget_mdc_config(fapl.get(), &config), "H5Pget_mdc_config", where);
    config.evictions_enabled = false;
    config.incr_mode = H5C_incr__off;
    config.flash_incr_mode = H5C_flash_incr__off;
    config.decr_mode = H5C_decr__off;
    h5_check(H5Pset_mdc_config(fapl.get(), &config), "H5Pset_mdc_config", where);
    return fapl;
}

H5Handle h5_file_creation(bool no_space_reuse, const std::string& where) {
    H5Handle fcpl = H5Handle::plist(H5Pcreate(H5P_FILE_CREATE), where);
    if (no_space_reuse) {
        h5_check(H5Pset_file_space_strategy(fcpl.get(), H5F_FSPACE_STRATEGY_NONE, 0, 1),
                 "H5Pset_file_space_strategy", where);
    }
    return fcpl;
}

std::filesystem::path h5_part_path(const std::filesystem::path& path) {
    std::filesystem::path p = path;
    p += ".part";
    return p;
}

std::size_t h5_metadata_cache_bytes(hid_t file, const std::string& where) {
    std::size_t max_size = 0;
    std::size_t min_clean = 0;
    std::size_t cur_size = 0;
    int entries = 0;
    h5_check(H5Fget_mdc_size(file, &max_size, &min_clean, &cur_size, &entries), "H5Fget_mdc_size",
             where);
    return cur_size;
}

bool h5_seal_file(hid_t file) noexcept {
    void* handle = nullptr;
    if (H5Fget_vfd_handle(file, H5P_DEFAULT, &handle) < 0 || handle == nullptr) {
        H5Eclear2(H5E_DEFAULT);
        return false;
    }
    // An anonymous memory file, where writes and the ftruncate of H5Fclose succeed (they fail on
    // /dev/null, and the close with them); /dev/null if there is none.
    int sink = ::memfd_create("drumbeat-sealed-run-file", MFD_CLOEXEC);
    if (sink < 0) {
        sink = ::open("/dev/null", O_WRONLY | O_CLOEXEC);
    }
    if (sink < 0) {
        return false;
    }
    const bool done = ::dup2(sink, *static_cast<const int*>(handle)) >= 0;
    ::close(sink);
    return done;
}

bool h5_path_names_file(hid_t file, const std::filesystem::path& path) {
    void* handle = nullptr;
    if (H5Fget_vfd_handle(file, H5P_DEFAULT, &handle) < 0 || handle == nullptr) {
        h5_error_detail(); // clears the stack
        return false;
    }
    struct stat open_file {};
    struct stat named {};
    return ::fstat(*static_cast<const int*>(handle), &open_file) == 0 &&
           ::stat(path.c_str(), &named) == 0 && open_file.st_dev == named.st_dev &&
           open_file.st_ino == named.st_ino;
}

} // namespace drumbeat::schema
