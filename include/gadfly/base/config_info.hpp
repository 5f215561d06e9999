/// @file config_info.hpp  The compile-time configuration as name/value pairs, for
/// `gadfly --config`, the start-up banner and the /Config group of every snapshot.
#pragma once

#include <string>
#include <utility>
#include <vector>

namespace gadfly {

/// Build switches of this binary: ("GADFLY_DIM", "3"), ("GADFLY_KERNEL", "CUBIC"), ...
std::vector<std::pair<std::string, std::string>> build_configuration();
/// Multi-line text listing the configuration, one `NAME=value` per line.
std::string format_build_configuration();

}  // namespace gadfly
