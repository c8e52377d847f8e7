# The fbs program: tools/fbs.c dispatches to tools/cmd_*.c (commands.def).
file(GLOB FBS_TOOL_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/cmd_*.c)
# Plotting (cairo) used by the program and its tests: tools/plot*.c.
file(GLOB FBS_PLOT_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/plot*.c)
add_library(fbs_plot STATIC ${FBS_PLOT_SOURCES})
target_include_directories(fbs_plot PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(fbs_plot PUBLIC PkgConfig::CAIRO fbs::frf ${MATH_LIBRARY})
# fbs run: project files, step graph, hashing, results and report.
set(FBS_RUN_SOURCES ydoc.c project.c run_util.c report.c)
add_executable(fbs fbs.c cli.c ${FBS_TOOL_SOURCES} ${FBS_RUN_SOURCES})
target_include_directories(fbs PRIVATE ${CMAKE_CURRENT_SOURCE_DIR} ${CSV_INCLUDE_DIR})
target_link_libraries(fbs PRIVATE fbs_plot fbs::frf fbs_internal PkgConfig::YAML ${CSV_LIBRARY} OpenSSL::Crypto
                      ${FBS_HDF5_TARGET} ${MATH_LIBRARY})
foreach(lib acquire lmfbs)
  if(TARGET fbs::${lib})
    target_link_libraries(fbs PRIVATE fbs::${lib})
  endif()
endforeach()
install(TARGETS fbs RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/bench/CMakeLists.txt)
  add_subdirectory(bench)
endif()
