// radiosity/io/mgf/mgf_reader.h — MGF (Materials and Geometry Format) scenes; see
// mgf_reader.cpp (and the files of io/mgf/ its comment names) for what is read
// and how it maps to beamrad's units.
#pragma once

#include <cstddef>
#include <string>

#include "beams/math.h"
#include "io/scene_io.h"
#include "scene/scene.h"

namespace beamrad {

/// Curved primitives (sph, cyl, cone, ring, torus) are tessellated so that no
/// facet strays farther than this fraction of the radius from the true surface
/// (chord sagitta r·(1 − cos(π/n)) ≤ tolerance·r for n segments per circle).
/// The default gives 20 segments per circle, the standard MGF parser's 5 per
/// quarter circle (mg_nqcdivs); spheres get n/2 latitude bands.
inline constexpr double kMgfDefaultChordTolerance = 0.0125;

struct MgfOptions {
  double chord_tolerance = kMgfDefaultChordTolerance;  ///< > 0 and < 1
  /// Bounds on what a small file can expand to through transform arrays
  /// (xf -a, whose body is re-read per instance, nested arrays multiplying),
  /// includes and tessellated primitives; beyond them ReadMgf throws
  /// InputError at the statement that crosses the bound. Statements count
  /// every execution; surfaces count faces and facets of this file and its
  /// includes. The largest bundled scene (graz.mgf) needs about 14 000 faces.
  size_t max_statements = 20'000'000;
  size_t max_surfaces = 1'000'000;
};

/// Segments per full circle for a relative chord tolerance: the smallest
/// multiple of 4, at least 8 (at most 4096), that meets it.
int MgfCircleSegments(double chord_tolerance);

/// Linear RGB (the engine's channels) of a CIE 1931 xy chromaticity, scaled to
/// luminance 0.265 R + 0.670 G + 0.065 B = 1. Channels that come out negative
/// (outside the RGB gamut) are set to 0 before scaling, and *clipped says so.
/// Requires x ≥ 0, y > 0, x + y ≤ 1.
Rgb MgfChromaticityToRgb(double x, double y, bool* clipped = nullptr);

/// Appends the materials and surfaces of an MGF file (and the files it
/// includes) to *scene: one raw Surface per face or facet, in scene metres via
/// ToSceneFrame (LoadOptions::scale and ::up after the file's own transforms),
/// name = the object path ("o" names joined by '/'), source = "file:line".
/// Surfaces are not finished (LoadScene does that). Throws InputError
/// "file:line: what" for malformed input.
void ReadMgf(const std::string& path, const LoadOptions& options, Scene* scene,
             LoadWarnings* warnings, const MgfOptions& mgf = MgfOptions());

}  // namespace beamrad
