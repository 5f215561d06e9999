# Writes OUT, a header with the source tree's git commit, at every build, but only when the
# commit changed: a commit recompiles the three files that report it and nothing else, and a
# binary never reports the commit of an earlier configure.
# Usage: cmake -DSOURCE_DIR=... -DOUT=... [-DGIT_EXECUTABLE=...] -P cmake/git_hash.cmake
set(hash "unknown")
if(GIT_EXECUTABLE)
  execute_process(COMMAND ${GIT_EXECUTABLE} rev-parse --short=12 HEAD
                  WORKING_DIRECTORY ${SOURCE_DIR} OUTPUT_VARIABLE out
                  OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET RESULT_VARIABLE rc)
  if(rc EQUAL 0)
    set(hash "${out}")
  endif()
endif()
set(text "/// @file git_hash.hpp  Generated at build time by cmake/git_hash.cmake: the commit built.
#pragma once

#include <string_view>

namespace gadfly::config {
inline constexpr std::string_view kGitHash = \"${hash}\";
}  // namespace gadfly::config
")
set(old "")
if(EXISTS "${OUT}")
  file(READ "${OUT}" old)
endif()
if(NOT old STREQUAL text)
  file(WRITE "${OUT}" "${text}")
endif()
