cmake_minimum_required(VERSION 3.20)
project(beamrad VERSION 0.1.0 LANGUAGES C CXX)

# beamrad: progressive radiosity with occluder-beam visibility culling.
# Layout: beams/ (pure geometry, knows no radiosity), radiosity/ (scene, meshing,
# form factors, solver, I/O), apps/ (thin command-line tools), tests/.

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(BEAMRAD_SANITIZE "Build with AddressSanitizer + UndefinedBehaviorSanitizer" OFF)
option(BEAMRAD_TSAN "Build with ThreadSanitizer" OFF)
option(BEAMRAD_BUILD_TESTS "Build the GoogleTest suite" ON)
option(BEAMRAD_BUILD_BENCHMARKS "Build the Google Benchmark micro-benchmarks" ON)
option(BEAMRAD_WERROR "Treat compiler warnings as errors (CI sets it)" OFF)

# Interface target carrying warnings and sanitizer flags for every beamrad target.
add_library(beamrad_options INTERFACE)
target_compile_options(beamrad_options INTERFACE -Wall -Wextra -Wno-unused-parameter)
if(BEAMRAD_WERROR)
  target_compile_options(beamrad_options INTERFACE -Werror)
endif()
if(BEAMRAD_SANITIZE)
  target_compile_options(beamrad_options INTERFACE -fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  target_link_options(beamrad_options INTERFACE -fsanitize=address,undefined)
  target_compile_definitions(beamrad_options INTERFACE BEAMRAD_DCHECKS)
endif()
if(BEAMRAD_TSAN)
  target_compile_options(beamrad_options INTERFACE -fsanitize=thread -fno-omit-frame-pointer)
  target_link_options(beamrad_options INTERFACE -fsanitize=thread)
  # Debian's libtbb is not instrumented: TSan cannot see its scheduler's
  # synchronisation and reports every task body as racy. tests/tsan/tbb shadows
  # the TBB headers beamrad uses with std::thread stand-ins TSan understands
  # (tests/tsan/README.md).
  target_include_directories(beamrad_options BEFORE INTERFACE ${PROJECT_SOURCE_DIR}/tests/tsan)
endif()
# libFuzzer targets for the input readers (fuzz/, docs/FUZZING.md; scripts/fuzz.sh
# configures build-fuzz with clang). Instruments every beamrad target for
# coverage plus ASan/UBSan; the fuzzers themselves link -fsanitize=fuzzer.
option(BEAMRAD_FUZZ "Build the libFuzzer targets in fuzz/ (clang only)" OFF)
if(BEAMRAD_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "BEAMRAD_FUZZ needs clang (CC=clang CXX=clang++); scripts/fuzz.sh sets it up")
  endif()
  target_compile_options(beamrad_options INTERFACE -fsanitize=fuzzer-no-link,address,undefined
    -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  target_link_options(beamrad_options INTERFACE -fsanitize=address,undefined)
endif()

# --- dependencies (Debian 12 packages; scripts/install-deps.sh installs them) ---
find_package(embree 3 CONFIG REQUIRED)
find_package(TBB CONFIG REQUIRED)
find_package(glm CONFIG REQUIRED)
# OpenMesh before CGAL: CGAL prepends its own Find modules to CMAKE_MODULE_PATH.
find_package(OpenMesh CONFIG REQUIRED)
find_package(CGAL CONFIG REQUIRED)
find_package(tinyobjloader CONFIG REQUIRED)
find_package(CLI11 CONFIG REQUIRED)
find_package(nlohmann_json CONFIG REQUIRED)
# IOXML: the .vtp output; IOImage, Rendering*, InteractionStyle: `beamrad view` (radiosity/display/vtk_view.cpp).
find_package(VTK 9.1 REQUIRED COMPONENTS CommonCore CommonDataModel CommonMisc IOCore IOXML
  IOImage RenderingCore RenderingOpenGL2 RenderingFreeType RenderingAnnotation InteractionStyle)
find_package(PkgConfig REQUIRED)
pkg_check_modules(STB REQUIRED IMPORTED_TARGET stb)

include(GNUInstallDirs)

# The layering check runs before any library compiles (radiosity/CMakeLists.txt):
# an #include against the libraries' direction fails the build.
find_package(Python3 REQUIRED COMPONENTS Interpreter)
add_custom_target(beamrad_layering_check ALL
  COMMAND Python3::Interpreter ${PROJECT_SOURCE_DIR}/scripts/check_layering.py
          ${CMAKE_BINARY_DIR}/beamrad_layers.txt ${PROJECT_SOURCE_DIR}
  COMMENT "Checking that #includes follow the libraries' direction"
  VERBATIM)

add_subdirectory(beams)
add_subdirectory(radiosity)
add_subdirectory(apps)
get_property(beamrad_layers GLOBAL PROPERTY BEAMRAD_LAYERS)
file(WRITE ${CMAKE_BINARY_DIR}/beamrad_layers.txt "${beamrad_layers}")

# The bundled scenes are found relative to the executable (radiosity/util/data_paths.h):
# <prefix>/bin/beamrad reads <prefix>/share/beamrad/scenes, and the build tree
# gets the same layout through a link, so build/apps/beamrad and the test
# binaries under build/ read build/share/beamrad/scenes.
file(MAKE_DIRECTORY ${CMAKE_BINARY_DIR}/share/beamrad)
file(CREATE_LINK ${PROJECT_SOURCE_DIR}/scenes ${CMAKE_BINARY_DIR}/share/beamrad/scenes SYMBOLIC)

install(TARGETS beamrad RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(DIRECTORY scenes/ DESTINATION ${CMAKE_INSTALL_DATADIR}/beamrad/scenes
        PATTERN "*.py" EXCLUDE)

# The libraries, their headers and beamradConfig.cmake, so that another CMake
# project can find_package(beamrad) and link beamrad::transport etc.
get_property(beamrad_libraries GLOBAL PROPERTY BEAMRAD_LIBRARIES)
install(TARGETS beamrad_beams ${beamrad_libraries} EXPORT beamradTargets
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
        INCLUDES DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/beamrad)
# *_internal.h are private to their library's .cpp files: not installed.
install(DIRECTORY radiosity/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/beamrad
        FILES_MATCHING PATTERN "*.h" PATTERN "*_internal.h" EXCLUDE)
install(DIRECTORY beams DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/beamrad
        FILES_MATCHING PATTERN "*.h" PATTERN "*_internal.h" EXCLUDE)
install(EXPORT beamradTargets NAMESPACE beamrad::
        DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/beamrad)
include(CMakePackageConfigHelpers)
configure_package_config_file(cmake/beamradConfig.cmake.in
  ${CMAKE_BINARY_DIR}/beamradConfig.cmake
  INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/beamrad)
write_basic_package_version_file(${CMAKE_BINARY_DIR}/beamradConfigVersion.cmake
  COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_BINARY_DIR}/beamradConfig.cmake ${CMAKE_BINARY_DIR}/beamradConfigVersion.cmake
        DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/beamrad)

if(BEAMRAD_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  add_subdirectory(tests)
endif()
if(BEAMRAD_FUZZ)
  add_subdirectory(fuzz)
endif()
if(BEAMRAD_BUILD_BENCHMARKS)
  find_package(benchmark CONFIG QUIET)
  if(benchmark_FOUND)
    add_subdirectory(bench)
  endif()
endif()
