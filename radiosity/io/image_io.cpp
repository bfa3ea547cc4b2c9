// radiosity/io/image_io.cpp — see image_io.h for the formats.
#include "io/image_io.h"

// stb_image_write's functions are made static to this file so that another
// translation unit may include its own copy of stb without clashing.
#define STB_IMAGE_WRITE_STATIC
#define STB_IMAGE_WRITE_IMPLEMENTATION
#include <stb_image_write.h>

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <stdexcept>

#include "io/tonemap.h"
#include "util/atomic_file.h"
#include "util/error.h"

namespace beamrad {
namespace {

void CheckImage(const ImageRGB& image, const char* who) {
  if (image.width <= 0 || image.height <= 0 ||
      image.pixels.size() != size_t(image.width) * size_t(image.height)) {
    throw std::invalid_argument(std::string(who) + ": image is " + std::to_string(image.width) +
                                "×" + std::to_string(image.height) + " with " +
                                std::to_string(image.pixels.size()) + " pixels");
  }
}

std::vector<float> ToFloats(const ImageRGB& image) {
  std::vector<float> out(3 * image.pixels.size());
  for (size_t i = 0; i < image.pixels.size(); ++i) {
    for (int c = 0; c < 3; ++c) out[3 * i + c] = static_cast<float>(image.pixels[i][c]);
  }
  return out;
}

void AppendFloatLE(float value, std::string* out) {
  uint32_t bits;
  std::memcpy(&bits, &value, sizeof bits);
  for (int b = 0; b < 4; ++b) out->push_back(static_cast<char>((bits >> (8 * b)) & 0xFF));
}

std::vector<uint8_t> SrgbBytes(const ImageRGB& image, double exposure) {
  std::vector<uint8_t> bytes(3 * image.pixels.size());
  for (size_t i = 0; i < image.pixels.size(); ++i) {
    const std::array<uint8_t, 3> srgb = ToSrgb8(image.pixels[i], exposure);
    std::copy(srgb.begin(), srgb.end(), bytes.begin() + 3 * i);
  }
  return bytes;
}

void AppendBytes(void* context, void* data, int size) {
  static_cast<std::string*>(context)->append(static_cast<const char*>(data), size_t(size));
}

}  // namespace

std::string EncodePng(const ImageRGB& image, double exposure) {
  CheckImage(image, "EncodePng");
  const std::vector<uint8_t> bytes = SrgbBytes(image, exposure);
  std::string png;
  if (!stbi_write_png_to_func(AppendBytes, &png, image.width, image.height, 3, bytes.data(),
                              3 * image.width))
    throw std::runtime_error("EncodePng: stb_image_write failed");
  return png;
}

void WritePng(const std::string& path, const ImageRGB& image, double exposure) {
  CheckImage(image, "WritePng");
  const std::vector<uint8_t> bytes = SrgbBytes(image, exposure);
  WriteFileAtomically(path, [&](const std::string& temp) {
    if (!stbi_write_png(temp.c_str(), image.width, image.height, 3, bytes.data(),
                        3 * image.width)) {
      throw std::runtime_error("cannot write '" + path + "': stb_image_write failed (PNG)");
    }
  });
}

void WritePfm(const std::string& path, const ImageRGB& image) {
  CheckImage(image, "WritePfm");
  // Header "PF\n<w> <h>\n-1.0\n": a negative scale means little-endian floats.
  std::string data =
      "PF\n" + std::to_string(image.width) + " " + std::to_string(image.height) + "\n-1.0\n";
  data.reserve(data.size() + 12 * image.pixels.size());
  for (int y = image.height - 1; y >= 0; --y) {  // PFM rows run bottom to top
    for (int x = 0; x < image.width; ++x) {
      const Rgb& p = image.At(x, y);
      for (int c = 0; c < 3; ++c) AppendFloatLE(static_cast<float>(p[c]), &data);
    }
  }
  WriteStringAtomically(path, data);
}

void WriteHdr(const std::string& path, const ImageRGB& image) {
  CheckImage(image, "WriteHdr");
  const std::vector<float> floats = ToFloats(image);
  WriteFileAtomically(path, [&](const std::string& temp) {
    if (!stbi_write_hdr(temp.c_str(), image.width, image.height, 3, floats.data())) {
      throw std::runtime_error("cannot write '" + path + "': stb_image_write failed (HDR)");
    }
  });
}

void WriteImage(const std::string& path, const ImageRGB& image, double exposure) {
  std::string ext = std::filesystem::path(path).extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  if (ext == ".png") return WritePng(path, image, exposure);
  if (ext == ".pfm") return WritePfm(path, image);
  if (ext == ".hdr") return WriteHdr(path, image);
  throw UsageError("cannot write image '" + path + "': unknown format '" + ext +
                   "' (use .png, .pfm or .hdr)");
}

}  // namespace beamrad
