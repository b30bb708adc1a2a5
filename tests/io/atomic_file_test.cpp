// Atomic writes: whole or nothing, an existing file is never truncated, no temporary is left.
#include <csignal>
#include <fstream>

#include <sys/resource.h>
#include <sys/stat.h>
#include <unistd.h>

#include <gtest/gtest.h>

#include <pointanim/io.hpp>

#include "gltf_builder.hpp"

namespace pa::io {
namespace {

std::span<const char> as_bytes(const std::string& text) {
  return {text.data(), text.size()};
}

size_t entries(const std::filesystem::path& dir) {
  return static_cast<size_t>(std::distance(std::filesystem::directory_iterator(dir), {}));
}

TEST(AtomicFile, WritesAndReplacesWholeFiles) {
  const auto dir = test::scratch_dir("atomic_write");
  const auto path = dir / "out.txt";
  write_file_atomic(path, as_bytes("first version, longer"));
  EXPECT_EQ(read_file(path), "first version, longer");
  write_file_atomic(path, as_bytes("second"));
  EXPECT_EQ(read_file(path), "second");  // replaced, not overwritten in place
  write_file_atomic(path, as_bytes(""));
  EXPECT_EQ(read_file(path), "");
  EXPECT_EQ(entries(dir), 1u);  // no temporary left behind
}

TEST(AtomicFile, ReplacedFileKeepsItsPermissions) {
  const auto path = test::scratch_dir("atomic_mode") / "out.txt";
  write_file_atomic(path, as_bytes("a"));
  ASSERT_EQ(::chmod(path.c_str(), 0640), 0);
  write_file_atomic(path, as_bytes("b"));
  struct stat status {};
  ASSERT_EQ(::stat(path.c_str(), &status), 0);
  EXPECT_EQ(status.st_mode & 0777, 0640u);
}

void expect_write_fails_naming(const std::filesystem::path& path, const std::string& text) {
  try {
    write_file_atomic(path, as_bytes(text));
    ADD_FAILURE() << "write to " << path << " succeeded";
  } catch (const std::runtime_error& error) {
    EXPECT_NE(std::string(error.what()).find(path.string()), std::string::npos) << error.what();
  }
}

TEST(AtomicFile, TargetThatIsADirectoryFailsAndIsUntouched) {
  const auto dir = test::scratch_dir("atomic_dir_target");
  std::filesystem::create_directory(dir / "target");
  test::write_text(dir / "target" / "inside.txt", "keep me");
  expect_write_fails_naming(dir / "target", "data");
  EXPECT_TRUE(std::filesystem::is_directory(dir / "target"));
  EXPECT_EQ(read_file(dir / "target" / "inside.txt"), "keep me");
  EXPECT_EQ(entries(dir), 1u);
}

TEST(AtomicFile, MissingFolderFails) {
  const auto dir = test::scratch_dir("atomic_missing_folder");
  expect_write_fails_naming(dir / "no" / "such" / "out.pc2", "data");
  EXPECT_EQ(entries(dir), 0u);
}

TEST(AtomicFile, FailedWriteLeavesTheExistingFileIntactAndNoTemporary) {
  // The write fails half way: the file size limit is below the new content's size (works as
  // root too, unlike a read-only folder).
  const auto dir = test::scratch_dir("atomic_write_fails");
  const auto path = dir / "out.pc2";
  write_file_atomic(path, as_bytes("old content"));
  const std::string big(1 << 16, 'x');

  rlimit saved{};
  ASSERT_EQ(::getrlimit(RLIMIT_FSIZE, &saved), 0);
  auto* const previous = std::signal(SIGXFSZ, SIG_IGN);
  rlimit small = saved;
  small.rlim_cur = 4096;
  ASSERT_EQ(::setrlimit(RLIMIT_FSIZE, &small), 0);
  bool threw = false;
  std::string message;
  try {
    write_file_atomic(path, as_bytes(big));
  } catch (const std::runtime_error& error) {
    threw = true;
    message = error.what();
  }
  ::setrlimit(RLIMIT_FSIZE, &saved);
  std::signal(SIGXFSZ, previous);

  EXPECT_TRUE(threw);
  EXPECT_NE(message.find(path.string()), std::string::npos) << message;
  EXPECT_EQ(read_file(path), "old content");
  EXPECT_EQ(entries(dir), 1u);
}

TEST(AtomicFile, ReadOnlyFolderFailsAndKeepsTheFile) {
  if (::geteuid() == 0)
    GTEST_SKIP() << "root writes into read-only folders";
  const auto dir = test::scratch_dir("atomic_read_only");
  const auto path = dir / "out.txt";
  write_file_atomic(path, as_bytes("old"));
  ASSERT_EQ(::chmod(dir.c_str(), 0555), 0);
  expect_write_fails_naming(path, "new");
  ::chmod(dir.c_str(), 0755);
  EXPECT_EQ(read_file(path), "old");
  EXPECT_EQ(entries(dir), 1u);
}

// Planted: AtomicBatch::stage renaming at once (write_file_atomic) replaced `a` before `c`
// failed, and the destructor leaving temporaries behind failed the entry count.
TEST(AtomicBatch, AFailedStageLeavesEveryTargetAndNoTemporary) {
  const auto dir = test::scratch_dir("atomic_batch");
  write_file_atomic(dir / "a", as_bytes("old a"));
  write_file_atomic(dir / "b", as_bytes("old b"));
  {
    AtomicBatch batch;
    batch.stage(dir / "a", as_bytes("new a"));
    batch.stage(dir / "b", as_bytes("new b"));
    EXPECT_THROW(batch.stage(dir / "missing" / "c", as_bytes("c")), std::runtime_error);
    EXPECT_EQ(read_file(dir / "a"), "old a");
  }
  EXPECT_EQ(read_file(dir / "a"), "old a");
  EXPECT_EQ(read_file(dir / "b"), "old b");
  EXPECT_EQ(entries(dir), 2u);
  AtomicBatch batch;
  batch.stage(dir / "a", as_bytes("new a"));
  batch.stage(dir / "b", as_bytes("new b"));
  batch.commit();
  EXPECT_EQ(read_file(dir / "a"), "new a");
  EXPECT_EQ(read_file(dir / "b"), "new b");
  EXPECT_EQ(entries(dir), 2u);
}

TEST(AtomicFile, ReadFileErrorsNameThePath) {
  const auto dir = test::scratch_dir("read_file");
  for (const auto& path : {dir / "absent.txt", dir}) {
    try {
      read_file(path);
      ADD_FAILURE() << "read " << path;
    } catch (const InputError& error) {
      EXPECT_NE(std::string(error.what()).find(path.string()), std::string::npos) << error.what();
    }
  }
}

}  // namespace
}  // namespace pa::io
