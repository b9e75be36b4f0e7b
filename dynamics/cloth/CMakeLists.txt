# dynamics/cloth/: finite-element garments on rigid ellipsoid bodies. Knows nothing of optimization
# nor of body models; CHOLMOD factorizes the Newton systems.
predyn_library(predyn_cloth ALIAS cloth SOURCES mesh.cpp elements.cpp ellipsoid.cpp simulator.cpp)
target_link_libraries(predyn_cloth PUBLIC Eigen3::Eigen fmt::fmt PRIVATE predyn_cholmod)
