// radiosity/io/mgf/mgf_transform.cpp — MGF transforms: parsing an xf entity's
// (or an include's or a luminaire's) arguments into an Xform, its array
// instances, and the xf entity that opens and ends a transform context.
//
// Transforms ("Transformations", "Arrays"): each argument acts on the objects
// after the preceding ones (-t -c -rz 30 -t c rotates about c), an enclosed xf
// before its enclosing ones. -a N makes N instances, the k-th with the
// following arguments (up to the next -a or -i) applied k times; -i N applies
// them N times. An xf array re-reads its body for each instance, as the MGF
// parser does, so contexts defined inside are redefined per instance. Under a
// transform with a negative determinant (mirrors) vertex order is reversed, so
// that fronts stay fronts (the MGF parser's "rev" flag). xf must balance within
// each file; "o" must not end more objects than were begun.
#include <glm/gtc/matrix_transform.hpp>

#include "io/mgf/mgf_internal.h"
#include "util/parse.h"

namespace beamrad::mgf_internal {
namespace {

/// m^k by repeated squaring: -i counts cost log k products, not k.
glm::dmat4 MatrixPower(glm::dmat4 m, long k) {
  glm::dmat4 r(1.0);
  for (; k > 0; k >>= 1, m = m * m)
    if (k & 1) r = m * r;
  return r;
}

}  // namespace

void Xform::Start() {
  index.assign(segments.size(), 0);
  power.clear();
  for (const XfSegment& seg : segments)
    power.push_back(seg.array ? glm::dmat4(1.0) : MatrixPower(seg.m, seg.count));
}

glm::dmat4 Xform::Instance() const {
  glm::dmat4 m(1.0);
  for (size_t s = 0; s < segments.size(); ++s) m = power[s] * m;
  return m;
}

bool Xform::Next() {
  for (size_t s = segments.size(); s-- > 0;) {
    if (!segments[s].array) continue;
    if (++index[s] < segments[s].count) {
      power[s] = segments[s].m * power[s];
      return true;
    }
    index[s] = 0;
    power[s] = glm::dmat4(1.0);
  }
  return false;
}

Xform Reader::ParseXform(const Statement& s, size_t first) const {
  Xform xf;
  xf.segments.emplace_back();
  for (size_t i = first; i < s.tok.size();) {
    const std::string& opt = s.tok[i++];
    auto need = [&](size_t k) {
      if (i + k > s.tok.size())
        Fail("transform option '" + opt + "' needs " + std::to_string(k) + " number" +
             (k > 1 ? "s" : ""));
    };
    glm::dmat4 a(1.0);
    if (opt == "-t") {
      need(3);
      a = glm::translate(glm::dmat4(1.0), Number3(s, i));
      i += 3;
    } else if (opt == "-rx" || opt == "-ry" || opt == "-rz") {
      need(1);
      const Vec3 axis(opt[2] == 'x', opt[2] == 'y', opt[2] == 'z');
      a = glm::rotate(glm::dmat4(1.0), Number(s, i++) * M_PI / 180.0, axis);
    } else if (opt == "-s") {
      need(1);
      const double f = Number(s, i++);
      if (f == 0) Fail("transform option '-s 0' scales everything to a point");
      a = glm::scale(glm::dmat4(1.0), Vec3(f));
    } else if (opt == "-mx" || opt == "-my" || opt == "-mz") {
      a[opt[2] - 'x'][opt[2] - 'x'] = -1;
    } else if (opt == "-i" || opt == "-a") {
      need(1);
      long long count;
      if (!ParseInteger(s.tok[i], &count) || count < (opt == "-a" ? 1 : 0))
        Fail("transform option '" + opt + "' needs a count " + (opt == "-a" ? "≥ 1" : "≥ 0") +
             ", got '" + s.tok[i] + "'");
      ++i;
      XfSegment segment;
      segment.count = count;
      segment.array = opt == "-a";
      xf.segments.push_back(segment);
      continue;
    } else {
      Fail("unknown transform option '" + opt +
           "' (expected -t, -rx, -ry, -rz, -s, -mx, -my, -mz, -i or -a)");
    }
    xf.segments.back().m = a * xf.segments.back().m;
  }
  xf.Start();
  return xf;
}

void Reader::Transform(const Statements& statements, size_t* k) {
  const Statement& s = statements[*k];
  if (s.tok.size() == 1) {  // end of the innermost xf
    if (xf_.size() <= files_.back().xf_base)
      Fail("'xf' ends a transform, but none is open in this file");
    XfFrame& top = xf_.back();
    if (top.xform.Next()) {
      top.world = xf_[xf_.size() - 2].world * top.xform.Instance();
      top.mirrored = glm::determinant(top.world) < 0;
      *k = top.restart;  // the loop's ++k re-reads the body
      return;
    }
    xf_.pop_back();
    return;
  }
  XfFrame frame;
  frame.xform = ParseXform(s, 1);
  frame.world = xf_.back().world * frame.xform.Instance();
  frame.mirrored = glm::determinant(frame.world) < 0;
  frame.restart = *k;
  frame.line = s.line;
  xf_.push_back(std::move(frame));
}

}  // namespace beamrad::mgf_internal
