// tests/io/image_io_test.cpp — PNG, PFM and HDR written and read back (radiosity/image_io.h).
#include "io/image_io.h"

#include <gtest/gtest.h>

#define STB_IMAGE_STATIC
#define STB_IMAGE_IMPLEMENTATION
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wunused-function"
#include <stb_image.h>
#pragma GCC diagnostic pop

#include <cstdint>
#include <cstring>
#include <sstream>

#include "io/tonemap.h"
#include "tests/io/output_test_util.h"
#include "util/error.h"

namespace beamrad {
namespace {

using testing::ReadBytes;
using testing::ScratchDir;

// 3 × 2, every pixel different, top row brighter than the bottom row.
ImageRGB TestImage() {
  ImageRGB image = ImageRGB::Black(3, 2);
  for (int y = 0; y < 2; ++y) {
    for (int x = 0; x < 3; ++x) {
      image.At(x, y) = Rgb(0.1 + 0.3 * x, 0.05 + 0.5 * (1 - y), 0.02 * (x + 1) * (y + 1));
    }
  }
  image.At(2, 0) = Rgb(40.0, 0.001, 12.5);  // above display white
  return image;
}

TEST(ImageIo, PngHoldsToneMappedSrgb) {
  ScratchDir dir;
  const ImageRGB image = TestImage();
  const double exposure = 1.5;
  WritePng(dir.File("a.png"), image, exposure);
  EXPECT_EQ(dir.Entries(), std::vector<std::string>{"a.png"});
  int w = 0, h = 0, channels = 0;
  stbi_uc* data = stbi_load(dir.File("a.png").c_str(), &w, &h, &channels, 3);
  ASSERT_NE(data, nullptr) << stbi_failure_reason();
  EXPECT_EQ(w, 3);
  EXPECT_EQ(h, 2);
  EXPECT_EQ(channels, 3);
  for (int y = 0; y < 2; ++y) {
    for (int x = 0; x < 3; ++x) {
      const auto expected = ToSrgb8(image.At(x, y), exposure);
      for (int c = 0; c < 3; ++c) {
        EXPECT_EQ(data[3 * (y * 3 + x) + c], expected[c]) << x << "," << y << "," << c;
      }
    }
  }
  stbi_image_free(data);
}

TEST(ImageIo, OnePixelPngOfHalfLinearIs188) {
  ScratchDir dir;
  const ImageRGB image{1, 1, {Rgb(0.25, 0.5, 1.0)}};
  WritePng(dir.File("one.png"), image, 2.0);
  int w = 0, h = 0, channels = 0;
  stbi_uc* data = stbi_load(dir.File("one.png").c_str(), &w, &h, &channels, 3);
  ASSERT_NE(data, nullptr) << stbi_failure_reason();
  EXPECT_EQ(data[0], 188);
  EXPECT_EQ(data[1], 255);
  EXPECT_EQ(data[2], 255);
  stbi_image_free(data);
}

// Minimal PFM reader, independent of the writer: header, then rows bottom to top.
struct Pfm {
  int width = 0, height = 0;
  double scale = 0;
  std::vector<float> rows_bottom_up;  // as stored
};

Pfm ParsePfm(const std::string& bytes) {
  Pfm pfm;
  std::istringstream in(bytes);
  std::string magic;
  in >> magic >> pfm.width >> pfm.height >> pfm.scale;
  EXPECT_EQ(magic, "PF");
  in.get();  // the single whitespace character ending the header
  const size_t offset = size_t(in.tellg());
  const size_t count = size_t(3) * pfm.width * pfm.height;
  EXPECT_EQ(bytes.size(), offset + 4 * count);
  pfm.rows_bottom_up.resize(count);
  for (size_t i = 0; i < count && offset + 4 * i + 4 <= bytes.size(); ++i) {
    uint32_t bits = 0;
    for (int b = 0; b < 4; ++b) bits |= uint32_t(uint8_t(bytes[offset + 4 * i + b])) << (8 * b);
    std::memcpy(&pfm.rows_bottom_up[i], &bits, 4);
  }
  return pfm;
}

TEST(ImageIo, PfmIsLittleEndianFloatBottomToTop) {
  ScratchDir dir;
  const ImageRGB image = TestImage();
  WritePfm(dir.File("a.pfm"), image);
  const std::string bytes = ReadBytes(dir.File("a.pfm"));
  EXPECT_EQ(bytes.rfind("PF\n3 2\n-1.0\n", 0), 0u);
  const Pfm pfm = ParsePfm(bytes);
  EXPECT_EQ(pfm.width, 3);
  EXPECT_EQ(pfm.height, 2);
  EXPECT_LT(pfm.scale, 0);  // little-endian
  for (int stored_row = 0; stored_row < 2; ++stored_row) {
    const int y = 1 - stored_row;  // first stored row = bottom of the picture
    for (int x = 0; x < 3; ++x) {
      for (int c = 0; c < 3; ++c) {
        EXPECT_EQ(pfm.rows_bottom_up[3 * (stored_row * 3 + x) + c], float(image.At(x, y)[c]))
            << x << "," << y << "," << c;
      }
    }
  }
}

TEST(ImageIo, HdrHoldsLinearRadianceToRgbePrecision) {
  ScratchDir dir;
  const ImageRGB image = TestImage();
  WriteHdr(dir.File("a.hdr"), image);
  EXPECT_EQ(ReadBytes(dir.File("a.hdr")).rfind("#?RADIANCE\n", 0), 0u);
  int w = 0, h = 0, channels = 0;
  float* data = stbi_loadf(dir.File("a.hdr").c_str(), &w, &h, &channels, 3);
  ASSERT_NE(data, nullptr) << stbi_failure_reason();
  EXPECT_EQ(w, 3);
  EXPECT_EQ(h, 2);
  for (int y = 0; y < 2; ++y) {
    for (int x = 0; x < 3; ++x) {
      const Rgb& p = image.At(x, y);
      // RGBE shares one exponent: each channel is exact to 1/256 of the largest.
      const double tolerance = std::max({p.r, p.g, p.b}) / 128.0;
      for (int c = 0; c < 3; ++c) {
        EXPECT_NEAR(data[3 * (y * 3 + x) + c], p[c], tolerance) << x << "," << y << "," << c;
      }
    }
  }
  stbi_image_free(data);
}

TEST(ImageIo, WriteImageDispatchesOnExtension) {
  ScratchDir dir;
  const ImageRGB image = TestImage();
  WriteImage(dir.File("a.PNG"), image, 1.0);
  WriteImage(dir.File("b.pfm"), image, 1.0);
  WriteImage(dir.File("c.hdr"), image, 1.0);
  EXPECT_EQ(ReadBytes(dir.File("a.PNG")).substr(1, 3), "PNG");
  EXPECT_EQ(ReadBytes(dir.File("b.pfm")).substr(0, 2), "PF");
  EXPECT_EQ(ReadBytes(dir.File("c.hdr")).substr(0, 10), "#?RADIANCE");
  try {
    WriteImage(dir.File("d.jpg"), image, 1.0);
    FAIL() << "no exception";
  } catch (const UsageError& e) {
    EXPECT_NE(std::string(e.what()).find("d.jpg"), std::string::npos) << e.what();
  }
  EXPECT_THROW(WriteImage(dir.File("noext"), image, 1.0), UsageError);
  EXPECT_EQ(dir.Entries(), (std::vector<std::string>{"a.PNG", "b.pfm", "c.hdr"}));
}

TEST(ImageIo, RejectsInconsistentImagesAndUnwritablePaths) {
  ScratchDir dir;
  ImageRGB bad = ImageRGB::Black(3, 2);
  bad.pixels.pop_back();
  EXPECT_THROW(WritePng(dir.File("a.png"), bad, 1.0), std::invalid_argument);
  EXPECT_THROW(WritePfm(dir.File("a.pfm"), ImageRGB()), std::invalid_argument);
  EXPECT_THROW(WriteHdr(dir.File("a.hdr"), bad), std::invalid_argument);
  EXPECT_TRUE(dir.Entries().empty());
  for (const char* name : {"missing/a.png", "missing/a.pfm", "missing/a.hdr"}) {
    const std::string path = dir.File(name);
    try {
      WriteImage(path, TestImage(), 1.0);
      FAIL() << "no exception for " << name;
    } catch (const std::runtime_error& e) {
      EXPECT_NE(std::string(e.what()).find(path), std::string::npos) << e.what();
    }
  }
}

}  // namespace
}  // namespace beamrad
