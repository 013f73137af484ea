# One executable per app: <stem>_main.cpp plus any <stem>_<part>.cpp beside it (e.g. lz-eval's
# subcommands in lz_eval_stereo.cpp, lz_eval_table.cpp, ...).
foreach(app lz-pipeline lz-sim lz-eval lz-calibrate lz-profile)
  string(REPLACE "-" "_" stem ${app})
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${stem}_main.cpp)
    file(GLOB srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${stem}_*.cpp)
    add_executable(${app} ${srcs})
    target_link_libraries(${app} PRIVATE lz_pipeline CLI11::CLI11 opencv_videoio)
    lz_warnings(${app})
  endif()
endforeach()
