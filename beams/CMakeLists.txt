# beams/: geometry of beams — convex polytopes, umbrae, shafts, voxel grid,
# view pyramids. It knows nothing of light: it must not include anything from
# radiosity/ (scripts/check_layering.py fails the build if it does), and it
# links nothing of beamrad. Includes are "beams/<file>.h" from the
# repository root.
add_library(beamrad_beams STATIC
  occluders.cpp
  polytope.cpp
  shaft.cpp
  umbra.cpp
  view_pyramid.cpp
  voxel_grid.cpp)
add_library(beamrad::beams ALIAS beamrad_beams)
set_target_properties(beamrad_beams PROPERTIES EXPORT_NAME beams)
target_include_directories(beamrad_beams PUBLIC
  $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}/beamrad>)
target_link_libraries(beamrad_beams PUBLIC glm::glm TBB::tbb PRIVATE $<BUILD_INTERFACE:beamrad_options>)
add_dependencies(beamrad_beams beamrad_layering_check)
