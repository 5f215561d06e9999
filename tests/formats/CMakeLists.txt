# Format tests (label formats): gadfly snapshots read unmodified by yt, pynbody and h5py
# (docs/formats.md 1.5-1.9), multi-file snapshots and output lists. Included from
# tests/regression/CMakeLists.txt, which defines gadfly_regression(); runs write below
# ${CMAKE_CURRENT_BINARY_DIR}/<test>.
execute_process(COMMAND ${Python3_EXECUTABLE} -c "import yt, pynbody"
                RESULT_VARIABLE _gadfly_yt_pynbody OUTPUT_QUIET ERROR_QUIET)
if(NOT _gadfly_yt_pynbody EQUAL 0)
  message(WARNING "format tests: ${Python3_EXECUTABLE} cannot import yt and pynbody "
                  "(pip install -r scripts/requirements.txt); the formats tests will fail")
endif()
foreach(case plummer lattice multifile outputlist)
  set(np 2)
  if(case STREQUAL "multifile")
    set(np 3)
  endif()
  gadfly_regression(NAME formats.${case} SCRIPT check_formats.py DIR ${CMAKE_CURRENT_SOURCE_DIR}
                    NP ${np} LABELS formats WORKDIR ${CMAKE_CURRENT_BINARY_DIR}/formats.${case}
                    ARGS --case ${case})
endforeach()
