# lz_module(<name> DEPS <targets...>)
# Builds lz_<name> from src/<name>/*.cpp with include/ as its public include root.
set(LZ_WARNINGS -Wall -Wextra -Wpedantic -Werror -Wno-deprecated-enum-enum-conversion
    # clang (the fuzz preset): the cloud builder's branch-free masks use & on bools on purpose.
    $<$<CXX_COMPILER_ID:Clang>:-Wno-bitwise-instead-of-logical>)

function(lz_module name)
  cmake_parse_arguments(M "" "" "DEPS" ${ARGN})
  file(GLOB srcs CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/src/${name}/*.cpp)
  if(NOT srcs)
    # A module with headers only (or not yet written) is an interface target.
    add_library(lz_${name} INTERFACE)
    target_include_directories(lz_${name} INTERFACE ${PROJECT_SOURCE_DIR}/include)
    target_link_libraries(lz_${name} INTERFACE ${M_DEPS})
  else()
    add_library(lz_${name} STATIC ${srcs})
    target_include_directories(lz_${name} PUBLIC ${PROJECT_SOURCE_DIR}/include)
    target_link_libraries(lz_${name} PUBLIC ${M_DEPS})
    target_compile_options(lz_${name} PRIVATE ${LZ_WARNINGS})
  endif()
  add_library(lz::${name} ALIAS lz_${name})
endfunction()

# lz_warnings(<target>): our own warnings-as-errors on apps, tests and benchmarks.
function(lz_warnings target)
  target_compile_options(${target} PRIVATE ${LZ_WARNINGS})
endfunction()
