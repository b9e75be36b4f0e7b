# cmake --install: the libraries and their headers, the `predyn` binary, its data under
# share/predyn (laid out as in the source tree, so relative paths inside the files keep working),
# and a CMake package: find_package(predyn CONFIG) gives the predyn:: targets and predyn_DATA_DIR.
include(CMakePackageConfigHelpers)

set(PREDYN_INSTALL_DATADIR ${CMAKE_INSTALL_DATADIR}/predyn)
set(PREDYN_INSTALL_CMAKEDIR ${CMAKE_INSTALL_LIBDIR}/cmake/predyn)

# The data, mirrored in the build tree as symbolic links (what bin/predyn finds there).
set(PREDYN_DATA_FOLDERS dynamics/models problems/walking problems/hand problems/cloth problems/examples problems/data)
foreach(folder ${PREDYN_DATA_FOLDERS})
  get_filename_component(parent ${PROJECT_BINARY_DIR}/${PREDYN_INSTALL_DATADIR}/${folder} DIRECTORY)
  file(MAKE_DIRECTORY ${parent})
  file(CREATE_LINK ${PROJECT_SOURCE_DIR}/${folder} ${PROJECT_BINARY_DIR}/${PREDYN_INSTALL_DATADIR}/${folder} SYMBOLIC)
  get_filename_component(install_parent ${PREDYN_INSTALL_DATADIR}/${folder} DIRECTORY)
  install(DIRECTORY ${folder} DESTINATION ${install_parent} FILES_MATCHING PATTERN "*.yaml" PATTERN "*.csv")
endforeach()

install(TARGETS ${PREDYN_EXPORTED_TARGETS} predyn_cholmod EXPORT predynTargets
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
        INCLUDES DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/predyn)
install(TARGETS predyn RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
foreach(layer dynamics ocp solvers problems)
  install(DIRECTORY ${layer} DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/predyn
          FILES_MATCHING PATTERN "*.hpp" PATTERN "cli" EXCLUDE)
endforeach()

install(EXPORT predynTargets NAMESPACE predyn:: DESTINATION ${PREDYN_INSTALL_CMAKEDIR})
configure_package_config_file(cmake/predynConfig.cmake.in ${PROJECT_BINARY_DIR}/predynConfig.cmake
                              INSTALL_DESTINATION ${PREDYN_INSTALL_CMAKEDIR}
                              PATH_VARS PREDYN_INSTALL_DATADIR)
write_basic_package_version_file(${PROJECT_BINARY_DIR}/predynConfigVersion.cmake COMPATIBILITY SameMinorVersion)
install(FILES ${PROJECT_BINARY_DIR}/predynConfig.cmake ${PROJECT_BINARY_DIR}/predynConfigVersion.cmake
        DESTINATION ${PREDYN_INSTALL_CMAKEDIR})
