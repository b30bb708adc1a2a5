// PNG encoding and atomic writing (src/render/png.cpp), checked with stb_image's decoder.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include <pointanim/io.hpp>
#include <pointanim/render.hpp>

namespace pa::render {
namespace {

namespace fs = std::filesystem;

Image gradient(uint32_t w, uint32_t h) {
  Image image(w, h);
  for (uint32_t y = 0; y < h; ++y) {
    for (uint32_t x = 0; x < w; ++x)
      image.set(x, y,
                {static_cast<uint8_t>(x * 7), static_cast<uint8_t>(y * 13),
                 static_cast<uint8_t>((x ^ y) & 255)});
  }
  return image;
}

TEST(RenderPng, EncodesAValidSignatureAndRoundTrips) {
  const Image image = gradient(37, 23);
  const std::vector<char> bytes = encode_png(image);
  ASSERT_GT(bytes.size(), 8u);
  EXPECT_EQ(std::string(bytes.data(), 8), std::string("\x89PNG\r\n\x1a\n", 8));
  const Image back = decode_png(bytes, "memory");
  EXPECT_EQ(back.width(), 37u);
  EXPECT_EQ(back.height(), 23u);
  EXPECT_EQ(back.at(5, 3), (Rgb{35, 39, 6}));
  EXPECT_EQ(back, image);
}

TEST(RenderPng, EncodingIsDeterministic) {
  EXPECT_EQ(encode_png(gradient(64, 48)), encode_png(gradient(64, 48)));
}

TEST(RenderPng, GarbageIsRefusedNamingTheSource) {
  const std::string junk = "not a png at all";
  try {
    decode_png(std::span(junk.data(), junk.size()), "junk.png");
    FAIL() << "decoded junk";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("junk.png"), std::string::npos) << e.what();
  }
}

TEST(RenderPng, WritesAtomicallyAndLeavesNoTemporary) {
  const fs::path dir = fs::path(PA_BINARY_DIR) / "tests" / "render" / "png_test_output";
  fs::remove_all(dir);
  fs::create_directories(dir);
  const fs::path path = dir / "picture.png";
  write_png(path, gradient(16, 9));
  const std::string bytes = io::read_file(path);
  EXPECT_EQ(decode_png(std::span(bytes.data(), bytes.size()), path.string()), gradient(16, 9));
  size_t files = 0;
  for ([[maybe_unused]] const auto& entry : fs::directory_iterator(dir))
    ++files;
  EXPECT_EQ(files, 1u);
  // A folder that does not exist: an error naming the path, nothing written.
  EXPECT_THROW(write_png(dir / "missing" / "x.png", gradient(4, 4)), std::runtime_error);
  fs::remove_all(dir);
}

}  // namespace
}  // namespace pa::render
