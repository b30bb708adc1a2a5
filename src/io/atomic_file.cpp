// Whole-or-nothing file writes (temporary in the same folder, fsync, rename) and whole-file reads.
#include <atomic>
#include <cerrno>
#include <cstring>
#include <string>

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <pointanim/io.hpp>

namespace pa::io {
namespace {

std::string errno_text(int error) {
  return std::strerror(error);
}

// Closes a descriptor on every path out of a scope.
class FileDescriptor {
 public:
  explicit FileDescriptor(int fd) : fd_(fd) {}
  FileDescriptor(const FileDescriptor&) = delete;
  FileDescriptor& operator=(const FileDescriptor&) = delete;
  ~FileDescriptor() { close(); }
  int get() const { return fd_; }
  // Returns 0 or the errno of a failed close (a failed close can mean lost data).
  int close() {
    if (fd_ < 0)
      return 0;
    const int result = ::close(fd_);
    fd_ = -1;
    return result == 0 ? 0 : errno;
  }

 private:
  int fd_;
};

// A name beside the target that no other writer (thread or process) picks at the same time:
// the pid and a process-wide counter make it unique; O_EXCL catches a stale leftover.
std::filesystem::path temporary_name(const std::filesystem::path& target, unsigned attempt) {
  static std::atomic<unsigned long> counter{0};
  // Built by appending: GCC 12 warns falsely (-Wrestrict) on "literal" + std::string chains.
  std::string name(".");
  name += target.filename().string();
  name += ".tmp-";
  name += std::to_string(::getpid());
  name += '-';
  name += std::to_string(counter.fetch_add(1));
  name += '-';
  name += std::to_string(attempt);
  return target.parent_path() / name;
}

}  // namespace

namespace {

// Writes `bytes` to a flushed temporary beside `path` and returns its name (nothing renamed).
std::filesystem::path stage_file(const std::filesystem::path& path, std::span<const char> bytes) {
  const std::string shown = path.string();
  if (path.empty() || path.filename().empty())
    throw std::runtime_error("cannot write '" + shown + "': not a file name");

  struct stat target_status {};
  const bool target_exists = ::stat(path.c_str(), &target_status) == 0;
  if (target_exists && S_ISDIR(target_status.st_mode))
    throw std::runtime_error("cannot write '" + shown + "': it is a directory");

  std::filesystem::path temporary;
  int fd = -1;
  for (unsigned attempt = 0; attempt < 16 && fd < 0; ++attempt) {
    temporary = temporary_name(path, attempt);
    fd = ::open(temporary.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0666);
    if (fd < 0 && errno != EEXIST)
      throw std::runtime_error(
          "cannot write '" + shown +
          "': cannot create a temporary file in its folder: " + errno_text(errno));
  }
  if (fd < 0)
    throw std::runtime_error("cannot write '" + shown + "': no free temporary file name");
  FileDescriptor file(fd);

  auto fail = [&](const std::string& what, int error) {
    file.close();
    ::unlink(temporary.c_str());
    throw std::runtime_error("cannot write '" + shown + "': " + what + ": " + errno_text(error));
  };

  // A replaced file keeps its permission bits (the umask applies to new files only).
  if (target_exists && S_ISREG(target_status.st_mode) &&
      ::fchmod(file.get(), target_status.st_mode & 07777) != 0)
    fail("cannot copy the permissions", errno);

  size_t written = 0;
  while (written < bytes.size()) {
    const ssize_t n = ::write(file.get(), bytes.data() + written, bytes.size() - written);
    if (n < 0) {
      if (errno == EINTR)
        continue;
      fail("write failed", errno);
    }
    written += static_cast<size_t>(n);
  }
  if (::fsync(file.get()) != 0)
    fail("fsync failed", errno);
  if (const int error = file.close(); error != 0)
    fail("close failed", error);
  return temporary;
}

// Renames a staged temporary over its target (removing the temporary if that fails).
void commit_file(const std::filesystem::path& temporary, const std::filesystem::path& path) {
  if (::rename(temporary.c_str(), path.c_str()) != 0) {
    const int error = errno;
    ::unlink(temporary.c_str());
    throw std::runtime_error("cannot write '" + path.string() + "': rename failed: " +
                             errno_text(error));
  }

  // Make the rename itself durable; a folder that cannot be opened or synced loses nothing
  // already written, so this is best effort.
  const std::filesystem::path folder = path.parent_path().empty() ? "." : path.parent_path();
  if (const int dir = ::open(folder.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC); dir >= 0) {
    ::fsync(dir);
    ::close(dir);
  }
}

}  // namespace

void write_file_atomic(const std::filesystem::path& path, std::span<const char> bytes) {
  commit_file(stage_file(path, bytes), path);
}

AtomicBatch::~AtomicBatch() {
  for (const auto& [temporary, target] : staged_)
    ::unlink(temporary.c_str());
}

void AtomicBatch::stage(const std::filesystem::path& path, std::span<const char> bytes) {
  staged_.reserve(staged_.size() + 1);
  staged_.emplace_back(stage_file(path, bytes), path);
}

void AtomicBatch::commit() {
  // Every output is already on disk under its temporary name: the renames are what is left.
  while (!staged_.empty()) {
    const auto [temporary, target] = staged_.front();
    staged_.erase(staged_.begin());
    commit_file(temporary, target);
  }
}

std::string read_file(const std::filesystem::path& path) {
  const std::string shown = path.string();
  FileDescriptor file(::open(path.c_str(), O_RDONLY | O_CLOEXEC));
  if (file.get() < 0)
    throw InputError(shown + ": cannot open: " + errno_text(errno));
  struct stat status {};
  if (::fstat(file.get(), &status) != 0)
    throw InputError(shown + ": cannot stat: " + errno_text(errno));
  if (S_ISDIR(status.st_mode))
    throw InputError(shown + ": is a directory, not a file");

  std::string text;
  if (S_ISREG(status.st_mode))
    text.reserve(static_cast<size_t>(status.st_size));
  char chunk[1 << 16];
  for (;;) {
    const ssize_t n = ::read(file.get(), chunk, sizeof chunk);
    if (n < 0) {
      if (errno == EINTR)
        continue;
      throw InputError(shown + ": read failed: " + errno_text(errno));
    }
    if (n == 0)
      break;
    text.append(chunk, static_cast<size_t>(n));
  }
  return text;
}

}  // namespace pa::io
