# libFuzzer targets (preset fuzz: clang++, -DGADFLY_FUZZ=ON): the parameter parser, the IC
# readers and the restart-file reader, with AddressSanitizer and UBSan. Their seed corpora are in
# corpus/<target>, the valid HDF5 files that the HDF5 inputs edit in base/; the release build's
# ctest runs them (tests/CMakeLists.txt, fuzz.*).
foreach(target fuzz_params fuzz_ic fuzz_restart)
  add_executable(${target} ${target}.cpp)
  target_link_libraries(${target} PRIVATE gadfly_lib)
  target_compile_options(${target} PRIVATE -fsanitize=fuzzer)
  target_link_options(${target} PRIVATE -fsanitize=fuzzer)
  target_compile_definitions(${target} PRIVATE
                             GADFLY_FUZZ_BASE_DIR="${CMAKE_CURRENT_SOURCE_DIR}/base")
endforeach()
