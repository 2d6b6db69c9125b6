# Every examples/<tool>.cpp is one command-line tool named <tool>, linked against coevo::coevo,
# CLI11 and nlohmann-json, and installed into bin/.
# coevo-market-mpi needs coevo::petsc (COEVO_WITH_PETSC; cmake/FindPETSc.cmake puts libmpi
# ahead of the sequential-MUMPS MPI stubs).
file(GLOB COEVO_TOOL_SOURCES CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/*.cpp")
foreach(src IN LISTS COEVO_TOOL_SOURCES)
  get_filename_component(tool "${src}" NAME_WE)
  if(tool STREQUAL "coevo-market-mpi" AND NOT COEVO_HAS_PETSC)
    continue()
  endif()
  add_executable(${tool} "${src}")
  if(tool STREQUAL "coevo-market-mpi")
    target_link_libraries(${tool} PRIVATE coevo::petsc)
  endif()
  target_link_libraries(${tool} PRIVATE coevo::coevo CLI11::CLI11 nlohmann_json::nlohmann_json)
  coevo_set_warnings(${tool})
  if(COEVO_INSTALL)
    install(TARGETS ${tool} RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
  endif()
endforeach()
