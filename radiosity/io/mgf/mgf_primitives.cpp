// radiosity/io/mgf/mgf_primitives.cpp — the MGF primitives, tessellated into
// planar facets: sph, cyl and cone, ring, torus, prism.
//
// Primitives ("Other Details"): sph, cyl, cone (negative radii: inward normals;
// radii of opposite signs are an error), ring and torus (about their centre
// vertex's normal, which is required; 0 ≤ rmin < rmax; an inward torus has
// rmax < 0 ≤ −rmin), prism (the given end face points outward and is extruded
// by the length along its reverse normal, like the MGF parser's e_prism;
// negative length: inward). Facet vertices lie on the true surface, with
// MgfOptions::chord_tolerance (mgf_reader.h) setting the segments per circle;
// a sphere has n/2 latitude bands and its poles on its local Z axis.
#include <algorithm>
#include <cmath>

#include "io/mgf/mgf_internal.h"
#include "scene/polygon.h"

namespace beamrad::mgf_internal {

std::vector<Vec3> Reader::Circle(const Vec3& centre, const Vec3& u, const Vec3& w, double r) const {
  std::vector<Vec3> pts(segments_);
  for (int i = 0; i < segments_; ++i) {
    const double a = 2 * M_PI * i / segments_;
    pts[i] = centre + r * (std::cos(a) * u + std::sin(a) * w);
  }
  return pts;
}

void Reader::Cone(const Vec3& p1, double r1, const Vec3& p2, double r2) {
  if ((r1 < 0 && r2 > 0) || (r1 > 0 && r2 < 0))
    return Reject("cone radii " + Num(r1) + " and " + Num(r2) + " have opposite signs");
  if (r1 == 0 && r2 == 0) return Reject("cone radii are both zero");
  if (!(Length(p2 - p1) > 0)) return Reject("cone end points coincide");
  const bool inward = r1 < 0 || r2 < 0;
  const Vec3 axis = Normalize(p2 - p1);
  Vec3 u, w;
  PlaneFrame(axis, &u, &w);  // u × w = axis: counter-clockwise about the axis
  const std::vector<Vec3> c1 = Circle(p1, u, w, std::abs(r1)), c2 = Circle(p2, u, w, std::abs(r2));
  for (int i = 0; i < segments_; ++i) {
    const int j = (i + 1) % segments_;
    std::vector<Vec3> quad;  // outward: along the bottom circle, then up
    if (r1 == 0)
      quad = {p1, c2[j], c2[i]};
    else if (r2 == 0)
      quad = {c1[i], c1[j], p2};
    else
      quad = {c1[i], c1[j], c2[j], c2[i]};
    if (inward) std::reverse(quad.begin(), quad.end());
    AddPolygon(quad, false);
  }
}

void Reader::Sphere(const Vec3& c, double r) {
  if (r == 0) return Reject("sphere radius is zero");
  const bool inward = r < 0;
  r = std::abs(r);
  const int bands = segments_ / 2;
  auto at = [&](int i, int j) {  // longitude i, latitude band boundary j (0: south pole)
    if (j == 0) return c - Vec3(0, 0, r);
    if (j == bands) return c + Vec3(0, 0, r);
    const double lon = 2 * M_PI * i / segments_, lat = -M_PI / 2 + M_PI * j / bands;
    return c +
           r * Vec3(std::cos(lat) * std::cos(lon), std::cos(lat) * std::sin(lon), std::sin(lat));
  };
  for (int j = 0; j < bands; ++j) {
    for (int i = 0; i < segments_; ++i) {
      const int k = (i + 1) % segments_;
      std::vector<Vec3> facet = {at(i, j), at(k, j), at(k, j + 1), at(i, j + 1)};  // outward
      if (inward) std::reverse(facet.begin(), facet.end());
      AddPolygon(facet, false);  // the repeated pole point is removed there
    }
  }
}

void Reader::Ring(const MgfVertex& centre, const std::string& id, double rmin, double rmax) {
  if (!(Length(centre.n) > 0)) return Reject("ring centre vertex '" + id + "' has no normal (n)");
  if (!(rmin >= 0 && rmin < rmax))
    return Reject("ring radii need 0 ≤ rmin < rmax, got " + Num(rmin) + " and " + Num(rmax));
  Vec3 u, w;
  PlaneFrame(Normalize(centre.n), &u, &w);
  const std::vector<Vec3> outer = Circle(centre.p, u, w, rmax);
  if (rmin == 0) {
    AddPolygon(outer, false);  // a disc: one convex polygon, facing n
    return;
  }
  const std::vector<Vec3> inner = Circle(centre.p, u, w, rmin);
  for (int i = 0; i < segments_; ++i) {
    const int j = (i + 1) % segments_;
    AddPolygon({outer[i], outer[j], inner[j], inner[i]}, false);
  }
}

void Reader::Torus(const MgfVertex& centre, const std::string& id, double rmin, double rmax) {
  if (!(Length(centre.n) > 0)) return Reject("torus centre vertex '" + id + "' has no normal (n)");
  bool inward = false;
  if (rmax < 0 && rmin <= 0) {
    inward = true;
    rmin = -rmin, rmax = -rmax;
  }
  if (!(rmin >= 0 && rmin < rmax))
    return Reject("torus radii need 0 ≤ rmin < rmax (or rmax < 0, rmin ≤ 0 inward), got " +
                  Num(rmin) + " and " + Num(rmax));
  const double big = 0.5 * (rmin + rmax), tube = 0.5 * (rmax - rmin);
  Vec3 u, w;
  const Vec3 n = Normalize(centre.n);
  PlaneFrame(n, &u, &w);
  auto at = [&](int i, int j) {
    const double a = 2 * M_PI * i / segments_, b = 2 * M_PI * j / segments_;
    return centre.p + (big + tube * std::cos(b)) * (std::cos(a) * u + std::sin(a) * w) +
           tube * std::sin(b) * n;
  };
  for (int i = 0; i < segments_; ++i) {
    for (int j = 0; j < segments_; ++j) {
      const int i1 = (i + 1) % segments_, j1 = (j + 1) % segments_;
      std::vector<Vec3> facet = {at(i, j), at(i1, j), at(i1, j1), at(i, j1)};  // outward
      if (inward) std::reverse(facet.begin(), facet.end());
      AddPolygon(facet, false);
    }
  }
}

void Reader::Prism(const Statement& s) {
  ExpectArgs(s, 4, size_t(-1), "prism v1 v2 v3 ... length");
  const double length = Number(s, s.tok.size() - 1);
  if (length == 0) return Reject("prism length is zero");
  std::vector<Vec3> end;
  for (size_t i = 1; i + 1 < s.tok.size(); ++i) end.push_back(Vertex(s.tok[i]).p);
  const Vec3 newell = NewellNormal(end);
  if (!(Length(newell) > 0)) return Reject("prism end face has zero area");
  const Vec3 offset = -length * Normalize(newell);
  const size_t n = end.size();
  std::vector<Vec3> moved(n);
  for (size_t i = 0; i < n; ++i) moved[i] = end[i] + offset;
  for (size_t i = 0; i < n; ++i) {
    const size_t prev = (i + n - 1) % n;
    AddPolygon({moved[i], end[i], end[prev], moved[prev]}, false);
  }
  AddPolygon(std::vector<Vec3>(moved.rbegin(), moved.rend()), true);
  AddPolygon(end, true);
}

}  // namespace beamrad::mgf_internal
