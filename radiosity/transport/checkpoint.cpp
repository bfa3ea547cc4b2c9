#include "transport/checkpoint.h"

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <sstream>

#include "formfactor/form_factor.h"
#include "util/atomic_file.h"
#include "util/error.h"

namespace beamrad {
namespace {

constexpr char kMagic[16] = {'B', 'E', 'A', 'M', 'R',  'A', 'D', '-',
                             'C', 'K', 'P', 'T', '\n', 0,   0,   0};
constexpr uint32_t kFormatVersion = 4;

uint64_t Fnv1a(const char* data, size_t size, uint64_t h = 0xcbf29ce484222325ull) {
  for (size_t i = 0; i < size; ++i) {
    h ^= static_cast<unsigned char>(data[i]);
    h *= 0x100000001b3ull;
  }
  return h;
}

std::string Hex(uint64_t h) {
  char buffer[17];
  std::snprintf(buffer, sizeof buffer, "%016llx", (unsigned long long)h);
  return buffer;
}

uint64_t Bits(double d) {
  uint64_t u;
  std::memcpy(&u, &d, sizeof u);
  return u;
}

class Writer {
 public:
  void U8(uint8_t v) { bytes_.push_back(char(v)); }
  void U32(uint32_t v) {
    for (int i = 0; i < 4; ++i) U8(uint8_t(v >> (8 * i)));
  }
  void U64(uint64_t v) {
    for (int i = 0; i < 8; ++i) U8(uint8_t(v >> (8 * i)));
  }
  void F64(double v) { U64(Bits(v)); }
  void Colour(const Rgb& c) {
    F64(c.r);
    F64(c.g);
    F64(c.b);
  }
  void Str(const std::string& s) {
    U32(uint32_t(s.size()));
    bytes_ += s;
  }
  void Raw(const char* data, size_t size) { bytes_.append(data, size); }
  std::string& Bytes() { return bytes_; }

 private:
  std::string bytes_;
};

// Bounds-checked: any read past the end is a truncated file.
class Reader {
 public:
  Reader(const std::string& path, const std::string& bytes, size_t end)
      : path_(path), bytes_(bytes), end_(end) {}
  uint8_t U8() {
    Need(1);
    return uint8_t(bytes_[pos_++]);
  }
  uint32_t U32() {
    uint32_t v = 0;
    for (int i = 0; i < 4; ++i) v |= uint32_t(U8()) << (8 * i);
    return v;
  }
  uint64_t U64() {
    uint64_t v = 0;
    for (int i = 0; i < 8; ++i) v |= uint64_t(U8()) << (8 * i);
    return v;
  }
  double F64() {
    const uint64_t u = U64();
    double d;
    std::memcpy(&d, &u, sizeof d);
    return d;
  }
  Rgb Colour() {
    Rgb c;
    c.r = F64();
    c.g = F64();
    c.b = F64();
    return c;
  }
  std::string Str() {
    const uint32_t size = U32();
    Need(size);
    std::string s = bytes_.substr(pos_, size);
    pos_ += size;
    return s;
  }
  /// A count of `item_bytes`-sized items that must fit in the rest of the file.
  uint64_t Count(uint64_t item_bytes) {
    const uint64_t n = U64();
    if (n > (end_ - pos_) / item_bytes) Corrupt();
    return n;
  }
  bool AtEnd() const { return pos_ == end_; }
  [[noreturn]] void Corrupt() const {
    throw InputError(path_, 0, "checkpoint is truncated or corrupt");
  }

 private:
  void Need(size_t n) const {
    if (end_ - pos_ < n) Corrupt();
  }
  const std::string& path_;
  const std::string& bytes_;
  size_t end_, pos_ = 0;
};

// Order-dependent hash of a sequence of 64-bit words (the project's HashCombine).
class Hasher {
 public:
  void Add(uint64_t v) { h_ = HashCombine(h_, v); }
  void Add(double v) { Add(Bits(v)); }
  void Add(const Vec3& v) {
    Add(v.x);
    Add(v.y);
    Add(v.z);
  }
  void Add(const Rgb& c) {
    Add(c.r);
    Add(c.g);
    Add(c.b);
  }
  std::string HexValue() const { return Hex(h_); }

 private:
  uint64_t h_ = 0x62656d72616463ull;
};

}  // namespace

void WriteCheckpoint(const std::string& path, const Checkpoint& checkpoint) {
  const SolverState& s = checkpoint.state;
  Writer w;
  w.Raw(kMagic, sizeof kMagic);
  w.U32(kFormatVersion);
  w.U32(uint32_t(checkpoint.fingerprint.size()));
  for (const FingerprintField& f : checkpoint.fingerprint) {
    w.Str(f.name);
    w.Str(f.value);
    w.U8(f.must_match ? 1 : 0);
  }
  const SolverStatistics& st = s.stats;
  for (uint64_t v : {st.shots, st.rays_cast, st.vertex_shots, st.vertex_shots_rejected,
                     st.vertex_shots_hidden, st.vertex_shots_visible, st.vertex_shots_blocked})
    w.U64(v);
  w.F64(st.time_visibility_s);
  w.F64(st.time_culling_s);
  w.Colour(s.absorbed);
  w.Colour(s.escaped);
  w.Colour(s.back_face);
  w.U64(s.back_face_surface.size());
  for (const Rgb& v : s.back_face_surface) w.Colour(v);
  w.U64(s.unshot_emitted.size());
  for (const Rgb& v : s.unshot_emitted) w.Colour(v);
  w.U64(s.unshot_reflected.size());
  for (const Rgb& v : s.unshot_reflected) w.Colour(v);
  w.U64(s.element_offset.size());
  for (const Rgb& v : s.element_offset) w.Colour(v);
  w.U64(s.direct.size());
  for (const Rgb& v : s.direct) w.Colour(v);
  for (const Rgb& v : s.indirect) w.Colour(v);
  for (double f : s.form_factor) w.F64(f);
  w.U64(Fnv1a(w.Bytes().data(), w.Bytes().size()));
  WriteStringAtomically(path, w.Bytes());
}

Checkpoint ReadCheckpoint(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in)
    throw InputError(path, 0, "cannot read checkpoint: " + std::string(std::strerror(errno)));
  std::stringstream buffer;
  buffer << in.rdbuf();
  const std::string bytes = buffer.str();
  if (bytes.size() < sizeof kMagic + 4 || std::memcmp(bytes.data(), kMagic, sizeof kMagic) != 0)
    throw InputError(path, 0, "not a beamrad checkpoint");
  Reader header(path, bytes, bytes.size());
  for (size_t i = 0; i < sizeof kMagic; ++i) header.U8();
  const uint32_t version = header.U32();
  if (version != kFormatVersion)
    throw InputError(path, 0,
                     "checkpoint format version " + std::to_string(version) +
                         ", this beamrad reads version " + std::to_string(kFormatVersion));
  if (bytes.size() < sizeof kMagic + 4 + 8) header.Corrupt();
  const size_t body = bytes.size() - 8;
  uint64_t stored_hash = 0;
  for (int i = 0; i < 8; ++i) stored_hash |= uint64_t(uint8_t(bytes[body + i])) << (8 * i);
  if (stored_hash != Fnv1a(bytes.data(), body)) header.Corrupt();

  Reader r(path, bytes, body);
  for (size_t i = 0; i < sizeof kMagic; ++i) r.U8();
  r.U32();
  Checkpoint checkpoint;
  const uint32_t fields = r.U32();
  for (uint32_t i = 0; i < fields; ++i) {
    FingerprintField f;
    f.name = r.Str();
    f.value = r.Str();
    f.must_match = r.U8() != 0;
    checkpoint.fingerprint.push_back(std::move(f));
  }
  SolverState& s = checkpoint.state;
  SolverStatistics& st = s.stats;
  for (uint64_t* v : {&st.shots, &st.rays_cast, &st.vertex_shots, &st.vertex_shots_rejected,
                      &st.vertex_shots_hidden, &st.vertex_shots_visible, &st.vertex_shots_blocked})
    *v = r.U64();
  st.time_visibility_s = r.F64();
  st.time_culling_s = r.F64();
  s.absorbed = r.Colour();
  s.escaped = r.Colour();
  s.back_face = r.Colour();
  s.back_face_surface.resize(r.Count(24));
  for (Rgb& v : s.back_face_surface) v = r.Colour();
  s.unshot_emitted.resize(r.Count(24));
  for (Rgb& v : s.unshot_emitted) v = r.Colour();
  s.unshot_reflected.resize(r.Count(24));
  for (Rgb& v : s.unshot_reflected) v = r.Colour();
  s.element_offset.resize(r.Count(24));
  for (Rgb& v : s.element_offset) v = r.Colour();
  const uint64_t vertices = r.Count(2 * 24 + 8);
  s.direct.resize(vertices);
  s.indirect.resize(vertices);
  s.form_factor.resize(vertices);
  for (Rgb& v : s.direct) v = r.Colour();
  for (Rgb& v : s.indirect) v = r.Colour();
  for (double& f : s.form_factor) f = r.F64();
  if (!r.AtEnd()) r.Corrupt();
  return checkpoint;
}

void CheckFingerprint(const std::string& path, const Fingerprint& saved, const Fingerprint& now) {
  std::string differences;
  for (const FingerprintField& field : now) {
    if (!field.must_match) continue;
    const FingerprintField* old = nullptr;
    for (const FingerprintField& f : saved)
      if (f.name == field.name) old = &f;
    if (old && old->value == field.value) continue;
    differences += differences.empty() ? "" : "; ";
    differences += field.name + " is " + (old ? "'" + old->value + "'" : "missing") +
                   " in the checkpoint, '" + field.value + "' now";
  }
  if (differences.empty()) return;
  std::string origin;
  for (const FingerprintField& f : saved)
    if (f.name == "scene") origin = " (it was written for scene " + f.value + ")";
  throw InputError(path, 0,
                   "checkpoint does not match this run" + origin + ": " + differences +
                       "; resume with the scene and settings it was written with");
}

std::string HashFileHex(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path, 0, "cannot read: " + std::string(std::strerror(errno)));
  uint64_t h = 0xcbf29ce484222325ull;
  char chunk[1 << 16];
  while (in.read(chunk, sizeof chunk) || in.gcount() > 0) h = Fnv1a(chunk, size_t(in.gcount()), h);
  return Hex(h);
}

std::string HashSceneHex(const Scene& scene) {
  Hasher h;
  h.Add(uint64_t(scene.materials.size()));
  for (const Material& m : scene.materials) {
    h.Add(m.reflectance);
    h.Add(m.emission);
  }
  h.Add(uint64_t(scene.surfaces.size()));
  for (const Surface& s : scene.surfaces) {
    h.Add(uint64_t(s.material));
    h.Add(uint64_t(s.polygon.size()));
    for (const Vec3& p : s.polygon) h.Add(p);
    h.Add(s.normal);
  }
  return h.HexValue();
}

std::string HashMeshHex(const Mesh& mesh) {
  Hasher h;
  h.Add(uint64_t(mesh.vertices.size()));
  for (const MeshVertex& v : mesh.vertices) {
    h.Add(v.position);
    h.Add(v.ray_origin);
    h.Add(uint64_t(v.surface));
  }
  h.Add(uint64_t(mesh.elements.size()));
  for (const Element& e : mesh.elements) {
    for (uint32_t i : e.v) h.Add(uint64_t(i));
    h.Add(uint64_t(e.count));
    h.Add(e.area);
  }
  h.Add(uint64_t(mesh.patches.size()));
  for (const Patch& p : mesh.patches) {
    for (const Vec3& q : p.polygon) h.Add(q);
    h.Add(p.centroid);
    h.Add(p.area);
    h.Add(uint64_t(p.surface));
  }
  for (uint32_t o : mesh.patch_gather_offset) h.Add(uint64_t(o));
  for (uint32_t v : mesh.patch_gather_vertex) h.Add(uint64_t(v));
  for (double w : mesh.patch_gather_weight) h.Add(w);
  return h.HexValue();
}

}  // namespace beamrad
