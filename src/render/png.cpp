// PNG through Debian's libstb (the library holds stb_image/stb_image_write's implementations,
// so no STB_*_IMPLEMENTATION here): encoded into memory, then written atomically.
#include <cstdlib>
#include <limits>
#include <memory>
#include <stdexcept>
#include <string>

#include <stb_image.h>
#include <stb_image_write.h>

#include <pointanim/io.hpp>
#include <pointanim/render.hpp>

namespace pa::render {

namespace {

void append_bytes(void* context, void* data, int size) {
  auto* out = static_cast<std::vector<char>*>(context);
  const auto* bytes = static_cast<const char*>(data);
  out->insert(out->end(), bytes, bytes + size);
}

}  // namespace

std::vector<char> encode_png(const Image& image) {
  if (image.empty())
    throw std::invalid_argument("PNG: the image is empty");
  if (uint64_t{image.width()} * 3 > static_cast<uint64_t>(std::numeric_limits<int>::max())) {
    throw std::invalid_argument("PNG: the image is too wide");
  }
  std::vector<char> out;
  const int stride = static_cast<int>(image.width() * 3);
  if (stbi_write_png_to_func(append_bytes, &out, static_cast<int>(image.width()),
                             static_cast<int>(image.height()), 3, image.bytes().data(),
                             stride) == 0) {
    throw std::runtime_error("PNG: stb_image_write could not encode the image");
  }
  return out;
}

Image decode_png(std::span<const char> bytes, const std::string& source) {
  if (bytes.size() > static_cast<size_t>(std::numeric_limits<int>::max()))
    throw std::runtime_error(source + ": too large for a PNG");
  int width = 0, height = 0, channels = 0;
  const std::unique_ptr<stbi_uc, void (*)(void*)> pixels(
      stbi_load_from_memory(reinterpret_cast<const stbi_uc*>(bytes.data()),
                            static_cast<int>(bytes.size()), &width, &height, &channels, 3),
      stbi_image_free);
  if (!pixels) {
    const char* reason = stbi_failure_reason();
    throw std::runtime_error(source + ": not a readable PNG (" +
                             (reason != nullptr ? reason : "unknown reason") + ")");
  }
  Image image(static_cast<uint32_t>(width), static_cast<uint32_t>(height));
  for (uint32_t y = 0; y < image.height(); ++y) {
    for (uint32_t x = 0; x < image.width(); ++x) {
      const stbi_uc* p = pixels.get() + 3 * (size_t{y} * image.width() + x);
      image.set(x, y, {p[0], p[1], p[2]});
    }
  }
  return image;
}

void write_png(const std::filesystem::path& path, const Image& image) {
  const std::vector<char> bytes = encode_png(image);
  io::write_file_atomic(path, bytes);
}

}  // namespace pa::render
