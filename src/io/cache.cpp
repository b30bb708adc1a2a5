// PC2 (little-endian) and MDD (big-endian) point caches, and one-frame OBJ export.
#include <bit>
#include <charconv>
#include <cmath>
#include <cstring>
#include <limits>
#include <string>

#include <pointanim/io.hpp>

namespace pa::io {
namespace {

constexpr char pc2_signature[12] = {'P', 'O', 'I', 'N', 'T', 'C', 'A', 'C', 'H', 'E', '2', '\0'};
constexpr size_t pc2_header_size = 32;

void put_u32(std::vector<char>& out, uint32_t value, std::endian order) {
  for (int i = 0; i < 4; ++i) {
    const int shift = order == std::endian::little ? 8 * i : 8 * (3 - i);
    out.push_back(static_cast<char>((value >> shift) & 0xFFu));
  }
}
void put_i32(std::vector<char>& out, int32_t value, std::endian order) {
  put_u32(out, static_cast<uint32_t>(value), order);
}
void put_f32(std::vector<char>& out, float value, std::endian order) {
  put_u32(out, std::bit_cast<uint32_t>(value), order);
}

uint32_t get_u32(const std::string& bytes, size_t offset, std::endian order) {
  uint32_t value = 0;
  for (int i = 0; i < 4; ++i) {
    const int shift = order == std::endian::little ? 8 * i : 8 * (3 - i);
    value |=
        static_cast<uint32_t>(static_cast<unsigned char>(bytes[offset + static_cast<size_t>(i)]))
        << shift;
  }
  return value;
}
float get_f32(const std::string& bytes, size_t offset, std::endian order) {
  return std::bit_cast<float>(get_u32(bytes, offset, order));
}

void read_points(const std::string& bytes, size_t offset, std::endian order, PointCache& cache) {
  cache.xyz.resize(static_cast<size_t>(cache.samples) * cache.points * 3);
  for (size_t i = 0; i < cache.xyz.size(); ++i)
    cache.xyz[i] = get_f32(bytes, offset + 4 * i, order);
}

std::string format_float(float value) {
  char buffer[32];
  const auto result = std::to_chars(buffer, buffer + sizeof buffer, value);  // shortest round-trip
  return std::string(buffer, result.ptr);
}

}  // namespace

CacheWriter::CacheWriter(uint32_t point_count, int32_t start_frame, double fps)
    : points_(point_count), start_frame_(start_frame), fps_(fps) {
  if (point_count > static_cast<uint32_t>(std::numeric_limits<int32_t>::max()))
    throw std::invalid_argument("CacheWriter: " + std::to_string(point_count) +
                                " points do not fit a cache");
  if (!std::isfinite(fps) || fps <= 0.0)
    throw std::invalid_argument("CacheWriter: fps must be positive");
}

void CacheWriter::add_frame(std::span<const Vec3> positions) {
  if (positions.size() != points_)
    throw std::invalid_argument("CacheWriter::add_frame: " + std::to_string(positions.size()) +
                                " positions for " + std::to_string(points_) + " points");
  if (frames_ == static_cast<uint32_t>(std::numeric_limits<int32_t>::max()))
    throw std::invalid_argument("CacheWriter::add_frame: too many frames");
  for (const Vec3& p : positions)
    data_.insert(data_.end(), {p.x, p.y, p.z});
  ++frames_;
}

std::vector<char> CacheWriter::pc2_bytes() const {
  std::vector<char> out;
  out.reserve(pc2_header_size + 4 * data_.size());
  for (const char c : pc2_signature)
    out.push_back(c);
  constexpr auto le = std::endian::little;
  put_i32(out, 1, le);
  put_i32(out, static_cast<int32_t>(points_), le);
  put_f32(out, static_cast<float>(start_frame_), le);
  put_f32(out, 1.0f, le);
  put_i32(out, static_cast<int32_t>(frames_), le);
  for (const float v : data_)
    put_f32(out, v, le);
  return out;
}

std::vector<char> CacheWriter::mdd_bytes() const {
  std::vector<char> out;
  out.reserve(8 + 4 * frames_ + 4 * data_.size());
  constexpr auto be = std::endian::big;
  put_i32(out, static_cast<int32_t>(frames_), be);
  put_i32(out, static_cast<int32_t>(points_), be);
  for (uint32_t f = 0; f < frames_; ++f)
    put_f32(out, static_cast<float>((static_cast<double>(start_frame_) + f) / fps_), be);
  for (const float v : data_)
    put_f32(out, v, be);
  return out;
}

PointCache read_pc2(const std::filesystem::path& path) {
  const std::string file = path.string();
  const std::string bytes = read_file(path);
  constexpr auto le = std::endian::little;
  if (bytes.size() < pc2_header_size)
    throw InputError(file + ": " + std::to_string(bytes.size()) +
                     " bytes, too short for a PC2 header (32)");
  if (std::memcmp(bytes.data(), pc2_signature, sizeof pc2_signature) != 0)
    throw InputError(file + ": not a PC2 file (byte offset 0: no 'POINTCACHE2' signature)");
  if (const auto version = static_cast<int32_t>(get_u32(bytes, 12, le)); version != 1)
    throw InputError(file + ": byte offset 12: PC2 version " + std::to_string(version) +
                     " (only 1 is known)");
  const auto points = static_cast<int32_t>(get_u32(bytes, 16, le));
  const auto samples = static_cast<int32_t>(get_u32(bytes, 28, le));
  if (points < 0)
    throw InputError(file + ": byte offset 16: negative point count " + std::to_string(points));
  if (samples < 0)
    throw InputError(file + ": byte offset 28: negative sample count " + std::to_string(samples));
  PointCache cache;
  cache.points = static_cast<uint32_t>(points);
  cache.start_frame = get_f32(bytes, 20, le);
  cache.sample_rate = get_f32(bytes, 24, le);
  cache.samples = static_cast<uint32_t>(samples);
  const uint64_t expected = pc2_header_size + uint64_t{12} * cache.points * cache.samples;
  if (bytes.size() != expected)
    throw InputError(file + ": " + std::to_string(bytes.size()) + " bytes but " +
                     std::to_string(cache.points) + " points x " + std::to_string(cache.samples) +
                     " samples need " + std::to_string(expected));
  read_points(bytes, pc2_header_size, le, cache);
  return cache;
}

PointCache read_mdd(const std::filesystem::path& path) {
  const std::string file = path.string();
  const std::string bytes = read_file(path);
  constexpr auto be = std::endian::big;
  if (bytes.size() < 8)
    throw InputError(file + ": " + std::to_string(bytes.size()) + " bytes, too short for MDD (8)");
  const auto frames = static_cast<int32_t>(get_u32(bytes, 0, be));
  const auto points = static_cast<int32_t>(get_u32(bytes, 4, be));
  if (frames < 0)
    throw InputError(file + ": byte offset 0: negative frame count " + std::to_string(frames));
  if (points < 0)
    throw InputError(file + ": byte offset 4: negative point count " + std::to_string(points));
  PointCache cache;
  cache.points = static_cast<uint32_t>(points);
  cache.samples = static_cast<uint32_t>(frames);
  const uint64_t expected =
      8 + uint64_t{4} * cache.samples + uint64_t{12} * cache.points * cache.samples;
  if (bytes.size() != expected)
    throw InputError(file + ": " + std::to_string(bytes.size()) + " bytes but " +
                     std::to_string(cache.samples) + " frames x " + std::to_string(cache.points) +
                     " points need " + std::to_string(expected) + " (not an MDD file?)");
  cache.times.resize(cache.samples);
  for (uint32_t f = 0; f < cache.samples; ++f)
    cache.times[f] = get_f32(bytes, 8 + 4 * size_t{f}, be);
  read_points(bytes, 8 + 4 * size_t{cache.samples}, be, cache);
  return cache;
}

std::vector<char> obj_bytes(std::span<const Vec3> positions, std::span<const uint32_t> polygon_sizes,
                            std::span<const uint32_t> polygon_indices) {
  uint64_t corners = 0;
  for (const uint32_t size : polygon_sizes) {
    if (size < 3)
      throw std::invalid_argument("write_obj: a polygon has fewer than 3 corners");
    corners += size;
  }
  if (corners != polygon_indices.size())
    throw std::invalid_argument("write_obj: polygon sizes add up to " + std::to_string(corners) +
                                " corners but " + std::to_string(polygon_indices.size()) +
                                " indices are given");
  for (const uint32_t index : polygon_indices)
    if (index >= positions.size())
      throw std::invalid_argument("write_obj: a polygon index is past the vertices");

  std::string text;
  text.reserve(positions.size() * 36 + polygon_indices.size() * 8);
  for (const Vec3& p : positions)
    text += "v " + format_float(p.x) + ' ' + format_float(p.y) + ' ' + format_float(p.z) + '\n';
  size_t corner = 0;
  for (const uint32_t size : polygon_sizes) {
    text += 'f';
    for (uint32_t c = 0; c < size; ++c)
      text += ' ' + std::to_string(uint64_t{polygon_indices[corner++]} + 1);
    text += '\n';
  }
  return std::vector<char>(text.begin(), text.end());
}

void write_obj(const std::filesystem::path& path, std::span<const Vec3> positions,
               std::span<const uint32_t> polygon_sizes, std::span<const uint32_t> polygon_indices) {
  write_file_atomic(path, obj_bytes(positions, polygon_sizes, polygon_indices));
}

}  // namespace pa::io
