# dynamics/cloth/: finite-element garments on rigid ellipsoid bodies (issue 7). Knows nothing of
# optimization; CHOLMOD factorizes the Newton systems.
add_library(predyn_cloth
  mesh.cpp
  elements.cpp
  ellipsoid.cpp
  simulator.cpp
)
target_include_directories(predyn_cloth PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(predyn_cloth PUBLIC Eigen3::Eigen fmt::fmt PRIVATE predyn_cholmod)
predyn_use_pch(predyn_cloth)
