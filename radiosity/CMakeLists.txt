# radiosity/: everything about light, one static library per concern. Each
# library lists its sources and states the libraries it may use; the
# direction is one way (docs/ARCHITECTURE.md draws it):
#
#   util ← photometry ← scene ← io ← mesh ← visibility ← formfactor ← culling ← transport ← measure
#   ← display ← pipeline
#                 (io/mgf is part of io)         generators: util, scene
#
# beamrad_library() records each library's allowed dependencies for the
# layering check (scripts/check_layering.py), which every build runs first:
# an #include of a library that is not below the including one fails the
# build. Includes name the library: #include "transport/solver.h".

function(beamrad_library name)
  cmake_parse_arguments(L "" "" "SOURCES;USES;PUBLIC_LINK;PRIVATE_LINK" ${ARGN})
  add_library(beamrad_${name} STATIC ${L_SOURCES})
  add_library(beamrad::${name} ALIAS beamrad_${name})
  target_include_directories(beamrad_${name} PUBLIC
    $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}>
    $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}/beamrad>)
  set(deps)
  foreach(use ${L_USES})
    list(APPEND deps beamrad_${use})
  endforeach()
  target_link_libraries(beamrad_${name} PUBLIC ${deps} ${L_PUBLIC_LINK}
                        PRIVATE $<BUILD_INTERFACE:beamrad_options> ${L_PRIVATE_LINK})
  set_target_properties(beamrad_${name} PROPERTIES EXPORT_NAME ${name})
  add_dependencies(beamrad_${name} beamrad_layering_check)
  set_property(GLOBAL APPEND_STRING PROPERTY BEAMRAD_LAYERS "${name}:${L_USES}\n")
  set_property(GLOBAL APPEND PROPERTY BEAMRAD_LIBRARIES beamrad_${name})
endfunction()

beamrad_library(util
  SOURCES util/atomic_file.cpp util/data_paths.cpp util/parse.cpp util/progress.cpp util/version.cpp
  PUBLIC_LINK beamrad_beams)
target_compile_definitions(beamrad_util PUBLIC BEAMRAD_VERSION="${PROJECT_VERSION}")

beamrad_library(scene
  SOURCES scene/polygon.cpp scene/polygon_finish.cpp scene/two_sided.cpp scene/coplanar_covers.cpp
  USES util
  PRIVATE_LINK CGAL::CGAL)

# Luminaire photometry: IES LM-63 and EULUMDAT files, I(C, γ), flux.
beamrad_library(photometry
  SOURCES photometry/photometry.cpp photometry/ies_reader.cpp photometry/eulumdat_reader.cpp
  USES util)

beamrad_library(io
  SOURCES io/scene_io.cpp io/obj_reader.cpp io/ply_reader.cpp io/ply_check.cpp io/off_reader.cpp
          io/mgf/mgf_reader.cpp io/mgf/mgf_contexts.cpp io/mgf/mgf_transform.cpp
          io/mgf/mgf_faces.cpp io/mgf/mgf_primitives.cpp
          io/image_io.cpp io/tonemap.cpp io/vtp_writer.cpp io/ply_writer.cpp
  USES scene util
  PRIVATE_LINK tinyobjloader::tinyobjloader_double OpenMeshCore ${VTK_LIBRARIES} PkgConfig::STB)

beamrad_library(mesh
  SOURCES mesh/mesh.cpp mesh/surface_cuts.cpp
  USES scene util
  PRIVATE_LINK TBB::tbb)

beamrad_library(visibility
  SOURCES visibility/embree_visibility.cpp visibility/brute_force_visibility.cpp
  USES mesh scene util
  PUBLIC_LINK TBB::tbb
  PRIVATE_LINK embree)

# Form factors (§1.1): Lambert's formula, adaptive source samples, the
# estimator over a Visibility. Below culling, whose shafts are built on the
# region the samples lie in (SampledRegion).
beamrad_library(formfactor
  SOURCES formfactor/form_factor.cpp
  USES visibility mesh scene util)

beamrad_library(culling
  SOURCES culling/culling.cpp culling/beam_culler.cpp culling/pyramid_culler.cpp
          culling/pyramid_receivers.cpp culling/candidate_list.cpp
  USES formfactor visibility mesh scene util
  PUBLIC_LINK nlohmann_json::nlohmann_json TBB::tbb)

beamrad_library(transport
  SOURCES transport/solver.cpp transport/unshot_estimate.cpp transport/luminaires.cpp
          transport/checkpoint.cpp
  USES culling formfactor photometry visibility mesh scene util
  PUBLIC_LINK TBB::tbb)

beamrad_library(measure
  SOURCES measure/sensors.cpp measure/sensor_culling.cpp measure/visible_source.cpp
          measure/workplane.cpp
          measure/falsecolor.cpp
          measure/export_builder.cpp measure/orientation.cpp measure/plan_geometry.cpp
          measure/rooms.cpp measure/room_workplanes.cpp measure/en12464.cpp
          measure/room_report.cpp measure/room_report_html.cpp
          measure/shell_orientation.cpp
  USES transport culling formfactor visibility mesh io scene util
  PUBLIC_LINK nlohmann_json::nlohmann_json
  PRIVATE_LINK PkgConfig::STB CGAL::CGAL)
# CGAL's arrangements in this file, under the CI's ASan+UBSan build: GCC 12 at -O1 reports a
# maybe-uninitialized std::pair inside CGAL/Epic_converter.h (a false positive in a header we do
# not own; -Werror would stop the build), and UBSan's vptr check rejects the DCEL's static
# downcasts of its faces (CGAL/Arrangement_2/Arrangement_2_iterators.h), which CGAL does by
# design. Both are turned off for this one file only.
set_source_files_properties(measure/visible_source.cpp PROPERTIES COMPILE_OPTIONS
                            "-Wno-maybe-uninitialized;-fno-sanitize=vptr")

beamrad_library(display
  SOURCES display/render.cpp display/render_beams.cpp display/render_shading.cpp
          display/element_locator.cpp display/auto_camera.cpp display/vtk_view.cpp
  USES measure transport culling formfactor visibility mesh io scene util
  PRIVATE_LINK ${VTK_LIBRARIES})

beamrad_library(pipeline
  SOURCES pipeline/solve_pipeline.cpp pipeline/solve_job.cpp pipeline/solve_job_checks.cpp
          pipeline/solve_job_inputs.cpp pipeline/solve_job_statistics.cpp pipeline/bench_job.cpp
          pipeline/memory_budget.cpp
  USES display measure transport culling formfactor visibility mesh io scene util
  PUBLIC_LINK nlohmann_json::nlohmann_json)

beamrad_library(generators
  SOURCES generators/scene_generators.cpp generators/office_floor.cpp generators/cubes.cpp
          generators/city.cpp generators/box_faces.cpp generators/obj_text.cpp
  USES scene util)

vtk_module_autoinit(TARGETS beamrad_io beamrad_display MODULES ${VTK_LIBRARIES})

# Everything, for the tests and for find_package(beamrad) users who want it all.
add_library(beamrad_radiosity INTERFACE)
add_library(beamrad::radiosity ALIAS beamrad_radiosity)
set_target_properties(beamrad_radiosity PROPERTIES EXPORT_NAME radiosity)
target_link_libraries(beamrad_radiosity INTERFACE beamrad_pipeline beamrad_generators)
set_property(GLOBAL APPEND PROPERTY BEAMRAD_LIBRARIES beamrad_radiosity)
