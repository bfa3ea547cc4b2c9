// radiosity/io/image_io.h — rendered images to disk (.png, .pfm, .hdr).
//
// An ImageRGB holds linear RGB radiance, W·sr⁻¹·m⁻², row-major with row 0 at
// the TOP of the picture: pixels[y * width + x]. Each format writes it as:
//   .png  8-bit sRGB, 3 channels, tone-mapped by tonemap.h with the given
//         exposure (stb_image_write).
//   .pfm  Portable Float Map "PF" (3 channels), linear float32 radiance,
//         scale −1 (little-endian); rows stored bottom-to-top as the format
//         requires. No tone mapping.
//   .hdr  Radiance RGBE (stb_image_write's run-length-encoded .hdr), linear
//         radiance. No tone mapping.
// All files are written atomically (atomic_file.h).
//
// Errors: std::invalid_argument for an inconsistent image (size ≤ 0 or
// pixels.size() ≠ width·height); std::runtime_error naming the path when the
// file cannot be written; UsageError from WriteImage for an unknown extension.
#pragma once

#include <string>
#include <vector>

#include "beams/math.h"
#include "util/rgb.h"

namespace beamrad {

/// An aggregate: ImageRGB{w, h, pixels} works, or ImageRGB::Black(w, h).
struct ImageRGB {
  int width = 0;
  int height = 0;
  std::vector<Rgb> pixels;  ///< linear radiance, row 0 = top, pixels[y * width + x]

  /// A w × h image of zero radiance (an empty one if w or h ≤ 0).
  static ImageRGB Black(int w, int h) {
    if (w <= 0 || h <= 0) return ImageRGB{};
    return ImageRGB{w, h, std::vector<Rgb>(size_t(w) * size_t(h), Rgb(0.0))};
  }
  Rgb& At(int x, int y) { return pixels[size_t(y) * width + x]; }
  const Rgb& At(int x, int y) const { return pixels[size_t(y) * width + x]; }
};

void WritePng(const std::string& path, const ImageRGB& image, double exposure);
/// The bytes of the PNG file WritePng would write (for embedding, e.g. a data: URI).
std::string EncodePng(const ImageRGB& image, double exposure);
void WritePfm(const std::string& path, const ImageRGB& image);
void WriteHdr(const std::string& path, const ImageRGB& image);

/// Dispatches on the extension, case-insensitively: .png (uses exposure),
/// .pfm, .hdr (ignore it). Anything else → UsageError naming the path.
void WriteImage(const std::string& path, const ImageRGB& image, double exposure);

}  // namespace beamrad
