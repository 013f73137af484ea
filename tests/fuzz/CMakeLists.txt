# libFuzzer targets (clang only; the `fuzz` preset builds everything with
# -fsanitize=fuzzer-no-link,address,undefined so that our code is instrumented).
# tests/fuzz/<name>_fuzz.cpp -> lz_fuzz_<name>; seed corpora in tests/fuzz/corpus/<name>/.
# Run them with scripts/fuzz.sh [seconds per target].
file(GLOB fuzz_srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_fuzz.cpp)
foreach(src ${fuzz_srcs})
  get_filename_component(name ${src} NAME_WE)
  string(REGEX REPLACE "_fuzz$" "" name ${name})
  add_executable(lz_fuzz_${name} ${src})
  target_link_libraries(lz_fuzz_${name} PRIVATE lz_pipeline lz_mavlink)
  target_compile_options(lz_fuzz_${name} PRIVATE -fsanitize=fuzzer)
  target_link_options(lz_fuzz_${name} PRIVATE -fsanitize=fuzzer)
  lz_warnings(lz_fuzz_${name})
endforeach()
