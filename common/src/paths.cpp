#include "aerostab_common/paths.hpp"

namespace aerostab_common {

std::string base_name(const std::string& path) {
    const size_t slash = path.find_last_of('/');
    return slash == std::string::npos ? path : path.substr(slash + 1);
}

std::string dir_name(const std::string& path) {
    const size_t slash = path.find_last_of('/');
    return slash == std::string::npos ? std::string() : path.substr(0, slash + 1);
}

std::string extension(const std::string& path) {
    const std::string b = base_name(path);
    const size_t dot = b.find_last_of('.');
    return dot == std::string::npos || dot == 0 ? std::string() : b.substr(dot);
}

std::string strip_extension(const std::string& name) {
    const std::string ext = extension(name);
    return name.substr(0, name.size() - ext.size());
}

}  // namespace aerostab_common
