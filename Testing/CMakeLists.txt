# Tests find the shared real data beside the source tree; those that need it
# skip with a message when it is absent.
set(SLITLIGHT_DATA_DIR "${CMAKE_SOURCE_DIR}/../shared/data" CACHE PATH "The shared real data")
set(SLITLIGHT_PYTHONPATH "${CMAKE_BINARY_DIR}/${SLITLIGHT_PYTHON_DESTINATION}")
set(SLITLIGHT_BASELINE_DIR "${CMAKE_CURRENT_SOURCE_DIR}/Data/Baseline")
set(SLITLIGHT_REFERENCE_DIR "${CMAKE_CURRENT_SOURCE_DIR}/Data/Reference")
# With SLITLIGHT_SANITIZE every test runs under AddressSanitizer and
# UndefinedBehaviorSanitizer: the first report stops its process with exit
# status 1, which fails the test (the tests check their subprocesses' exit
# status and stderr too). ASan's reports, the tests' children's included,
# are also written below sanitizer-reports/, which tools/test.sh requires to
# stay empty (GCC 12's UBSan inside ASan writes to stderr only).
# Debian's Python is not instrumented, so the ASan runtime is preloaded into
# it (and its children); leaks are not checked (Python and Mesa keep theirs).
set(SLITLIGHT_SANITIZER_ENV "")
if (SLITLIGHT_SANITIZE)
  execute_process(COMMAND "${CMAKE_CXX_COMPILER}" -print-file-name=libasan.so
    OUTPUT_VARIABLE slitlight_libasan OUTPUT_STRIP_TRAILING_WHITESPACE)
  set(slitlight_reports "${CMAKE_BINARY_DIR}/sanitizer-reports")
  set(SLITLIGHT_SANITIZER_ENV
    "ASAN_OPTIONS=halt_on_error=1:detect_leaks=0:log_path=${slitlight_reports}/asan"
    "UBSAN_OPTIONS=halt_on_error=1:print_stacktrace=1"
    # the tests' subprocess time limits, for code several times slower
    "SLITLIGHT_TIMEOUT_SCALE=5")
  set(SLITLIGHT_PRELOAD_ENV "LD_PRELOAD=${slitlight_libasan}")
endif ()
add_subdirectory(Cxx)
if (SLITLIGHT_WRAP_PYTHON)
  add_subdirectory(Python)
endif ()
