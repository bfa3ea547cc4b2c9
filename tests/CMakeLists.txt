# One GoogleTest binary per folder under tests/ (tests/<area>/*_test.cpp),
# registered with CTest through gtest_discover_tests.
include(GoogleTest)
file(GLOB TEST_AREAS LIST_DIRECTORIES true RELATIVE ${CMAKE_CURRENT_SOURCE_DIR} ${CMAKE_CURRENT_SOURCE_DIR}/*)
foreach(area ${TEST_AREAS})
  if(IS_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}/${area})
    file(GLOB AREA_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${area}/*_test.cpp)
    if(AREA_SOURCES)
      add_executable(${area}_tests ${AREA_SOURCES})
      target_link_libraries(${area}_tests PRIVATE beamrad_radiosity beamrad_beams GTest::gtest_main beamrad_options embree)
      target_compile_definitions(${area}_tests PRIVATE
        BEAMRAD_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
        BEAMRAD_BINARY="$<TARGET_FILE:beamrad>")
      add_dependencies(${area}_tests beamrad)
      if(BEAMRAD_SANITIZE OR BEAMRAD_TSAN)
        # UBSan's checks make optimised builds of these GoogleTest-heavy files about
        # 3x slower to compile; the library under test keeps the build type's -O.
        target_compile_options(${area}_tests PRIVATE -O0)
      endif()
      # LABELS: the area, so that a stage can pick areas (scripts/sanitizers.sh: ctest -L).
      gtest_discover_tests(${area}_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 300 LABELS ${area})
    endif()
  endif()
endforeach()

# tests/output reads the files back with the libraries that wrote them (VTK,
# OpenMesh) and stb_image; beamrad_radiosity links those PRIVATE.
if(TARGET output_tests)
  target_link_libraries(output_tests PRIVATE ${VTK_LIBRARIES} OpenMeshCore PkgConfig::STB)
endif()

# The installed tree: `cmake --install` into a temporary prefix and the
# default scene solved from another folder (tests/install/).
add_test(NAME Install.InstalledBinarySolvesTheDefaultSceneFromAnyDirectory
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/install/installed_default_scene.sh
                 ${CMAKE_BINARY_DIR} ${PROJECT_SOURCE_DIR})
set_tests_properties(Install.InstalledBinarySolvesTheDefaultSceneFromAnyDirectory
                     PROPERTIES TIMEOUT 600 LABELS install)
