// radiosity/transport/checkpoint.h — the solver state on disk, to stop a solve and resume it.
//
// A checkpoint holds a fingerprint of everything that determines the result
// (filled in by the caller, solve_job.cpp) and the SolverState after some
// shot. A solver built from the same scene, mesh and options and given that
// state continues bitwise as if it had never stopped (solver.h): the shot
// index is part of the state and seeds the next shot's samples.
//
// File layout (version 3; version 2 kept the unshot reflected radiosity per patch, version 1 had
// no back-face power), all integers little-endian, doubles as
// their IEEE bit patterns (so values come back bit-exactly):
//   "BEAMRAD-CKPT\n\0\0\0"              16 bytes of magic
//   u32 format version
//   u32 n, then n × { str name, str value, u8 must_match }   the fingerprint
//   u64 × 7 statistics counters, f64 × 2 statistics times
//   f64 × 3 absorbed, f64 × 3 escaped, f64 × 3 back_face
//   u64 S, f64 × 3S back_face per surface (SolverState::back_face_surface)
//   u64 P, f64 × 3P unshot_emitted (per patch), u64 E, f64 × 3E unshot_reflected (per element)
//   u64 V, f64 × 3V direct, f64 × 3V indirect, f64 × V form_factor
//   u64 FNV-1a hash of every byte before it
// where str = u32 length + bytes. Files are written with WriteFileAtomically,
// so a checkpoint is either the old one or the complete new one.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "mesh/mesh.h"
#include "scene/scene.h"
#include "transport/solver.h"

namespace beamrad {

struct FingerprintField {
  std::string name, value;
  bool must_match = true;  ///< false: recorded for messages only (e.g. the scene path, --cull)
};
using Fingerprint = std::vector<FingerprintField>;

struct Checkpoint {
  Fingerprint fingerprint;
  SolverState state;
};

/// Writes atomically; throws std::runtime_error when the file cannot be written.
void WriteCheckpoint(const std::string& path, const Checkpoint& checkpoint);

/// Throws InputError naming `path` when it is missing, not a checkpoint, of
/// another format version, truncated or corrupt.
Checkpoint ReadCheckpoint(const std::string& path);

/// Throws InputError naming `path` and every must-match field of `now` that
/// differs from (or is missing in) `saved`.
void CheckFingerprint(const std::string& path, const Fingerprint& saved, const Fingerprint& now);

/// Content hashes for fingerprints, as 16 hex digits.
std::string HashFileHex(const std::string& path);  ///< the file's bytes (InputError if unreadable)
std::string HashSceneHex(const Scene& scene);      ///< materials and surface polygons
std::string HashMeshHex(const Mesh& mesh);         ///< vertices, elements, patches, gather weights

}  // namespace beamrad
