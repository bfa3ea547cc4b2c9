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

# Interface target carrying warnings and sanitizer flags for every beamrad target.
add_library(beamrad_options INTERFACE)
target_compile_options(beamrad_options INTERFACE -Wall -Wextra -Wno-unused-parameter)
if(BEAMRAD_SANITIZE)
  target_compile_options(beamrad_options INTERFACE -fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  target_link_options(beamrad_options INTERFACE -fsanitize=address,undefined)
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
# IOXML: the .vtp output; IOImage, Rendering*, InteractionStyle: `beamrad view` (radiosity/vtk_view.cpp).
find_package(VTK 9.1 REQUIRED COMPONENTS CommonCore CommonDataModel CommonMisc IOCore IOXML
  IOImage RenderingCore RenderingOpenGL2 RenderingFreeType RenderingAnnotation InteractionStyle)
find_package(PkgConfig REQUIRED)
pkg_check_modules(STB REQUIRED IMPORTED_TARGET stb)

add_subdirectory(beams)
add_subdirectory(radiosity)
add_subdirectory(apps)

# The bundled scenes are found relative to the executable (radiosity/data_paths.h):
# <prefix>/bin/beamrad reads <prefix>/share/beamrad/scenes, and the build tree
# gets the same layout through a link, so build/apps/beamrad and the test
# binaries under build/ read build/share/beamrad/scenes.
file(MAKE_DIRECTORY ${CMAKE_BINARY_DIR}/share/beamrad)
file(CREATE_LINK ${PROJECT_SOURCE_DIR}/scenes ${CMAKE_BINARY_DIR}/share/beamrad/scenes SYMBOLIC)

include(GNUInstallDirs)
install(TARGETS beamrad RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(DIRECTORY scenes/ DESTINATION ${CMAKE_INSTALL_DATADIR}/beamrad/scenes
        PATTERN "*.py" EXCLUDE)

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
