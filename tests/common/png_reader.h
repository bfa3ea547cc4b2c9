// tests/common/png_reader.h — a PNG read back for the tests that check images pixel by pixel
// (stb_image, static to each test file that includes it).
#pragma once

#include <array>
#include <cstdint>
#include <set>
#include <string>
#include <vector>

#define STB_IMAGE_STATIC
#define STB_IMAGE_IMPLEMENTATION
#define STBI_ONLY_PNG
#if defined(__GNUC__)
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wunused-function"
#pragma GCC diagnostic ignored "-Wsign-compare"
#pragma GCC diagnostic ignored "-Wmissing-field-initializers"
#endif
#include <stb/stb_image.h>
#if defined(__GNUC__)
#pragma GCC diagnostic pop
#endif

namespace beamrad::testing {

struct Png {
  int width = 0, height = 0;
  std::vector<std::array<uint8_t, 3>> pixels;
  std::array<uint8_t, 3> At(int x, int y) const { return pixels[size_t(y) * width + x]; }
  size_t DistinctColours() const {
    std::set<std::array<uint8_t, 3>> seen(pixels.begin(), pixels.end());
    return seen.size();
  }
};

[[maybe_unused]] static Png ReadPng(const std::string& path) {
  Png png;
  int channels = 0;
  unsigned char* data = stbi_load(path.c_str(), &png.width, &png.height, &channels, 3);
  if (!data) return png;
  png.pixels.resize(size_t(png.width) * png.height);
  for (size_t i = 0; i < png.pixels.size(); ++i)
    png.pixels[i] = {data[3 * i], data[3 * i + 1], data[3 * i + 2]};
  stbi_image_free(data);
  return png;
}

}  // namespace beamrad::testing
