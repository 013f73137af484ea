cmake_minimum_required(VERSION 3.22)
project(lz VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

find_program(CCACHE_PROGRAM ccache)
if(CCACHE_PROGRAM)
  set(CMAKE_CXX_COMPILER_LAUNCHER ${CCACHE_PROGRAM})
endif()

option(LZ_BUILD_TESTS "Build the GoogleTest suite" ON)
option(LZ_BUILD_PERF "Build the Google Benchmark suites in perf/" ON)
option(LZ_BUILD_FUZZ "Build the libFuzzer targets in tests/fuzz (clang; see the fuzz preset)" OFF)

find_package(TBB CONFIG REQUIRED)
find_package(Eigen3 CONFIG REQUIRED)
find_package(fmt CONFIG REQUIRED)
find_package(yaml-cpp CONFIG REQUIRED)
find_package(CLI11 CONFIG REQUIRED)
find_package(nlohmann_json CONFIG REQUIRED)
find_package(OpenCV REQUIRED COMPONENTS core imgproc calib3d video ximgproc imgcodecs videoio)
find_package(Threads REQUIRED)

include(cmake/lz_module.cmake)

# Modules, lowest layer first. Each is include/lz/<m> + src/<m>; dependencies point downward only.
lz_module(core    DEPS Eigen3::Eigen fmt::fmt opencv_core TBB::tbb)
lz_module(terrain DEPS lz_core opencv_imgproc)
lz_module(sim     DEPS lz_core opencv_imgproc opencv_calib3d TBB::tbb)
# The tsan preset: the simulator (test input, not the product) is built without TSan's
# instrumentation, like the other libraries it uses; instrumented, its renderer makes every live
# graph test 30x slower than its deadlines.
option(LZ_SIM_WITHOUT_TSAN "build lz_sim without -fsanitize=thread" OFF)
if(LZ_SIM_WITHOUT_TSAN)
  target_compile_options(lz_sim PRIVATE -fno-sanitize=thread)
  # Except its oneTBB loops (lz/sim/sim_parallel.hpp): TSan must see their waits.
  set_source_files_properties(src/sim/sim_parallel.cpp PROPERTIES COMPILE_OPTIONS -fsanitize=thread)
endif()
lz_module(io      DEPS lz_core opencv_imgcodecs yaml-cpp)
lz_module(imu     DEPS lz_core)
lz_module(stereo  DEPS lz_core lz_terrain opencv_imgproc opencv_calib3d opencv_ximgproc)
lz_module(mono    DEPS lz_core opencv_imgproc opencv_video opencv_calib3d)
lz_module(fusion  DEPS lz_core lz_terrain lz_mono)
lz_module(mavlink DEPS lz_core)
find_package(PkgConfig REQUIRED)
pkg_check_modules(ARAVIS REQUIRED IMPORTED_TARGET aravis-0.8)  # needs libusb-1.0-0-dev for its .pc file
lz_module(capture DEPS lz_core lz_io lz_sim TBB::tbb PkgConfig::ARAVIS opencv_videoio opencv_imgproc)
pkg_check_modules(SYSTEMD REQUIRED IMPORTED_TARGET libsystemd)  # sd_notify: the onboard service's READY and watchdog
lz_module(pipeline DEPS lz_core lz_io lz_sim lz_capture lz_imu lz_stereo lz_terrain lz_mono lz_fusion lz_mavlink
                        TBB::tbb yaml-cpp nlohmann_json::nlohmann_json Threads::Threads opencv_imgcodecs
                        PkgConfig::SYSTEMD)
# The built-in graph (every app without --graph) is graphs/sim-descent.yaml, compiled in, so that the
# two cannot drift apart; an edit of the file re-runs CMake.
set(LZ_BUILT_IN_GRAPH ${PROJECT_SOURCE_DIR}/graphs/sim-descent.yaml)
file(READ ${LZ_BUILT_IN_GRAPH} LZ_BUILT_IN_GRAPH_TEXT)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${LZ_BUILT_IN_GRAPH})
configure_file(cmake/built_in_graph.cpp.in ${PROJECT_BINARY_DIR}/generated/built_in_graph.cpp @ONLY)
target_sources(lz_pipeline PRIVATE ${PROJECT_BINARY_DIR}/generated/built_in_graph.cpp)

add_subdirectory(src/apps)

# cmake --install: the apps, the graph files (their calibrations beside them, as the files refer to
# them) and the onboard service's systemd unit, in the usual places under the prefix.
include(GNUInstallDirs)
install(TARGETS lz-pipeline lz-sim lz-eval lz-calibrate lz-profile RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(DIRECTORY graphs/ DESTINATION ${CMAKE_INSTALL_DATADIR}/lz/graphs)
set(LZ_INSTALL_BINDIR ${CMAKE_INSTALL_FULL_BINDIR})
set(LZ_INSTALL_GRAPHS_DIR ${CMAKE_INSTALL_FULL_DATADIR}/lz/graphs)
install(FILES README.md DESTINATION ${CMAKE_INSTALL_DOCDIR})
set(LZ_INSTALL_DOCDIR ${CMAKE_INSTALL_FULL_DOCDIR})
configure_file(packaging/lz-pipeline.service.in ${PROJECT_BINARY_DIR}/packaging/lz-pipeline.service @ONLY)
install(FILES ${PROJECT_BINARY_DIR}/packaging/lz-pipeline.service DESTINATION lib/systemd/system)

if(LZ_BUILD_TESTS)
  enable_testing()
  find_package(GTest CONFIG REQUIRED)
  add_subdirectory(tests)
endif()
if(LZ_BUILD_PERF)
  find_package(benchmark CONFIG REQUIRED)
  add_subdirectory(perf)
endif()
if(LZ_BUILD_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
    message(FATAL_ERROR "LZ_BUILD_FUZZ needs clang (libFuzzer): cmake --preset fuzz")
  endif()
  add_subdirectory(tests/fuzz)
endif()
