# radiosity/: scene, readers, meshing, form factors, visibility, solver, display, writers.
file(GLOB RADIOSITY_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
list(FILTER RADIOSITY_SOURCES EXCLUDE REGEX "_test\\.cpp$")
add_library(beamrad_radiosity STATIC ${RADIOSITY_SOURCES})
target_include_directories(beamrad_radiosity PUBLIC ${PROJECT_SOURCE_DIR})
target_compile_definitions(beamrad_radiosity PUBLIC BEAMRAD_VERSION="${PROJECT_VERSION}")
target_link_libraries(beamrad_radiosity
  PUBLIC beamrad_beams glm::glm TBB::tbb nlohmann_json::nlohmann_json
  PRIVATE beamrad_options embree tinyobjloader::tinyobjloader_double OpenMeshCore
          CGAL::CGAL ${VTK_LIBRARIES} PkgConfig::STB)
vtk_module_autoinit(TARGETS beamrad_radiosity MODULES ${VTK_LIBRARIES})
