include(GoogleTest)

# Real data shipped by Debian's opencv-doc (Middlebury Aloe, stereo chessboards).
set(LZ_OPENCV_DATA_DIR "/usr/share/doc/opencv-doc/examples/data" CACHE PATH "opencv-doc example data")

# One test executable per module: tests/<module>/*_test.cpp -> lz_<module>_tests.
file(GLOB test_dirs LIST_DIRECTORIES true CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*)
foreach(dir ${test_dirs})
  if(IS_DIRECTORY ${dir})
    get_filename_component(module ${dir} NAME)
    file(GLOB srcs CONFIGURE_DEPENDS ${dir}/*_test.cpp)
    if(srcs AND module STREQUAL "sanitizers" AND NOT CMAKE_CXX_FLAGS MATCHES "-fsanitize=thread")
      set(srcs "")  # the race checker's canary checks TSan itself: only the tsan preset has it
    endif()
    if(srcs)
      set(exe lz_${module}_tests)
      if(module STREQUAL "pipeline" OR module STREQUAL "runtime" OR module STREQUAL "capture")
        list(APPEND srcs ${CMAKE_CURRENT_SOURCE_DIR}/pipeline/product_parallel_backend.cpp)
      endif()
      add_executable(${exe} ${srcs})
      # Module tests link their module plus the simulator and io (test data); pipeline tests link all.
      if(module STREQUAL "pipeline" OR module STREQUAL "runtime" OR module STREQUAL "capture")
        set(deps lz_pipeline opencv_videoio)
      elseif(module STREQUAL "sanitizers")
        set(deps TBB::tbb)
      else()
        set(deps lz_${module} lz_sim lz_io)
      endif()
      target_link_libraries(${exe} PRIVATE ${deps} GTest::gtest GTest::gtest_main)
      target_include_directories(${exe} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
      target_compile_definitions(${exe} PRIVATE
        LZ_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
        LZ_OPENCV_DATA_DIR="${LZ_OPENCV_DATA_DIR}"
        LZ_BINARY_DIR="${PROJECT_BINARY_DIR}")
      lz_warnings(${exe})
      if(module STREQUAL "pipeline")
        add_dependencies(${exe} lz-pipeline lz-sim lz-eval lz-calibrate)  # tests run the real binaries too
      endif()
      if(module STREQUAL "capture")
        # Camera tests run lz-pipeline too, and start real fake GigE Vision cameras: run them alone.
        add_dependencies(${exe} lz-pipeline)
        gtest_discover_tests(${exe} DISCOVERY_TIMEOUT 60 PROPERTIES LABELS camera RUN_SERIAL TRUE TIMEOUT 90)
      elseif(module STREQUAL "runtime")
        # Deadline, heartbeat and memory checks measure wall-clock behaviour: run them alone.
        add_dependencies(${exe} lz-eval)  # the live campaign test runs the real binary
        gtest_discover_tests(${exe} DISCOVERY_TIMEOUT 60 PROPERTIES LABELS ${module} RUN_SERIAL TRUE)
      else()
        gtest_discover_tests(${exe} DISCOVERY_TIMEOUT 60 PROPERTIES LABELS ${module})
      endif()
    endif()
  endif()
endforeach()
