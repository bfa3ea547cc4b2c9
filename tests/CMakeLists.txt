# One GoogleTest binary per area (tests/<area>/, sources listed here),
# registered with CTest through gtest_discover_tests; the label is the area,
# so that a stage can pick areas (scripts/sanitizers.sh: ctest -L).
include(GoogleTest)
set(BEAMRAD_TEST_TMPDIR ${CMAKE_CURRENT_BINARY_DIR}/tmp)
file(MAKE_DIRECTORY ${BEAMRAD_TEST_TMPDIR})
# Per-test limit: the instrumented builds run the same tests 3-10x slower.
if(BEAMRAD_SANITIZE OR BEAMRAD_TSAN)
  set(BEAMRAD_TEST_TIMEOUT 900)
else()
  set(BEAMRAD_TEST_TIMEOUT 300)
endif()
function(beamrad_test_area area)
  list(TRANSFORM ARGN PREPEND ${CMAKE_CURRENT_SOURCE_DIR}/${area}/)
  add_executable(${area}_tests ${ARGN})
  target_link_libraries(${area}_tests PRIVATE beamrad_radiosity beamrad_beams GTest::gtest_main
                        beamrad_options embree)
  target_compile_definitions(${area}_tests PRIVATE
    BEAMRAD_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    BEAMRAD_BINARY="$<TARGET_FILE:beamrad>")
  add_dependencies(${area}_tests beamrad)
  if(NOT (BEAMRAD_SANITIZE OR BEAMRAD_TSAN))
    # The test files at -O1 (the library and the tool keep Release's -O3): on 2 cores the Release
    # test build took 186 s at -O3 and 122 s at -O1, and the suite ran no
    # slower (128 s and 121 s, side by side): the tests spend their time in the library.
    target_compile_options(${area}_tests PRIVATE $<$<CONFIG:Release>:-O1>)
  endif()
  if(BEAMRAD_SANITIZE OR BEAMRAD_TSAN)
    # UBSan's checks make optimised builds of these GoogleTest-heavy files about
    # 3x slower to compile; the library under test keeps the build type's -O.
    target_compile_options(${area}_tests PRIVATE -O0)
  endif()
  # TEST_TMPDIR (::testing::TempDir()): scratch folders under this build tree, so that
  # two trees' suites running at once (CI beside a developer's build) never share one.
  gtest_discover_tests(${area}_tests DISCOVERY_TIMEOUT 60
                       PROPERTIES TIMEOUT ${BEAMRAD_TEST_TIMEOUT} LABELS ${area}
                                  ENVIRONMENT "TEST_TMPDIR=${BEAMRAD_TEST_TMPDIR}")
endfunction()

# One area per library, in the libraries' order (radiosity/CMakeLists.txt):
# tests/<lib>/ tests radiosity/<lib>/ (beams/: tests/beams/; apps/: the tool
# run as a user runs it). tests/common/ holds what several areas share.
beamrad_test_area(beams
  occluder_fusion_test.cpp
  occluders_test.cpp
  polytope_test.cpp
  shaft_test.cpp
  umbra_test.cpp
  view_pyramid_test.cpp
  voxel_grid_test.cpp)
beamrad_test_area(util
  atomic_file_test.cpp
  parse_test.cpp
  progress_test.cpp
  rgb_test.cpp)
beamrad_test_area(photometry
  photometry_test.cpp)
beamrad_test_area(scene
  coplanar_covers_test.cpp
  polygon_cuts_test.cpp
  polygon_test.cpp)
beamrad_test_area(io
  badinput/bad_input_test.cpp
  fuzz_regress_test.cpp
  image_io_test.cpp
  mesh_writers_test.cpp
  mgf_reader_test.cpp
  obj_reader_test.cpp
  ply_reader_test.cpp
  scenes_test.cpp
  tonemap_test.cpp)
beamrad_test_area(formfactor
  form_factor_test.cpp)
beamrad_test_area(culling
  beams_equivalence_test.cpp
  compose_test.cpp
  contact_test.cpp
  list_ray_agreement_test.cpp
  occluder_fusion_test.cpp)
beamrad_test_area(transport
  checkpoint_test.cpp
  closed_room_test.cpp
  element_mean_test.cpp
  robustness_test.cpp
  solver_test.cpp
  two_sided_test.cpp)
beamrad_test_area(measure
  orientation_test.cpp
  progress_callbacks_test.cpp
  room_direct_test.cpp
  room_report_test.cpp
  rooms_test.cpp
  sensor_culling_test.cpp
  visible_source_test.cpp
  workplane_test.cpp)
beamrad_test_area(display
  auto_camera_test.cpp
  render_test.cpp)
beamrad_test_area(pipeline
  memory_budget_test.cpp
  sensor_placement_test.cpp)
beamrad_test_area(generators
  scene_generators_test.cpp)
beamrad_test_area(apps
  cli_test.cpp
  first_hour_test.cpp)

# tests/io reads the files back with the libraries that wrote them (VTK,
# OpenMesh) and stb_image; beamrad_radiosity links those PRIVATE.
if(TARGET io_tests)
  target_link_libraries(io_tests PRIVATE ${VTK_LIBRARIES} OpenMeshCore PkgConfig::STB)
endif()

# The installed tree: `cmake --install` into a temporary prefix, the default
# scene solved from another folder, and a find_package(beamrad) consumer
# project built against it (tests/install/).
add_test(NAME Install.InstalledBinarySolvesTheDefaultSceneFromAnyDirectory
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/install/installed_default_scene.sh
                 ${CMAKE_BINARY_DIR} ${PROJECT_SOURCE_DIR} $<IF:$<OR:$<BOOL:${BEAMRAD_SANITIZE}>,$<BOOL:${BEAMRAD_TSAN}>,$<BOOL:${BEAMRAD_FUZZ}>>,OFF,ON>)
set_tests_properties(Install.InstalledBinarySolvesTheDefaultSceneFromAnyDirectory
                     PROPERTIES TIMEOUT 600 LABELS install)

# The layering check (scripts/check_layering.py, run by every build) passes on
# the tree and rejects upward includes (tests/layering/).
add_test(NAME Layering.UpwardIncludesAreRejected
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/layering/check_layering_test.sh
                 ${PROJECT_SOURCE_DIR} ${CMAKE_BINARY_DIR}/beamrad_layers.txt)
set_tests_properties(Layering.UpwardIncludesAreRejected PROPERTIES LABELS layering)
