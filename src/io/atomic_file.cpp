// (path, bytes) => (a file that appears whole or not at all)
#include "ddmr/io/atomic_file.hpp"

#include <cerrno>
#include <cstring>
#include <system_error>
#include <utility>

#include <fmt/format.h>
#include <unistd.h>

#include "ddmr/base/error.hpp"

namespace ddmr {
namespace fs = std::filesystem;

namespace {

InputError output_error(const fs::path& path, const std::string& problem, int err) {
  return InputError(SourcePos{path.string(), 0, 0}, "", problem,
                    "", err != 0 ? std::string(std::strerror(err)) : std::string());
}

}  // namespace

AtomicFile::AtomicFile(fs::path target) : target_(std::move(target)) {
  temp_ = target_.parent_path() /
          fmt::format(".{}.tmp-{}", target_.filename().string(), static_cast<long>(::getpid()));
  file_ = std::fopen(temp_.c_str(), "wb");
  if (file_ == nullptr) throw output_error(target_, "cannot create output file", errno);
}

AtomicFile::~AtomicFile() {
  if (file_ != nullptr) std::fclose(file_);
  if (!committed_) {
    std::error_code ec;
    fs::remove(temp_, ec);
  }
}

void AtomicFile::fail(const std::string& what) {
  const int err = errno;
  if (file_ != nullptr) std::fclose(file_);
  file_ = nullptr;
  std::error_code ec;
  fs::remove(temp_, ec);
  throw output_error(target_, what, err);
}

void AtomicFile::write(const char* data, std::size_t size) {
  if (size > 0 && std::fwrite(data, 1, size, file_) != size) fail("cannot write output file");
}

void AtomicFile::commit() {
  if (std::fflush(file_) != 0) fail("cannot write output file");
  if (::fsync(::fileno(file_)) != 0 && errno != EINVAL) fail("cannot write output file");
  const int rc = std::fclose(file_);
  file_ = nullptr;
  if (rc != 0) fail("cannot write output file");
  if (std::rename(temp_.c_str(), target_.c_str()) != 0) fail("cannot rename output file");
  committed_ = true;
}

void write_file_atomic(const fs::path& path, const std::string& content) {
  AtomicFile f(path);
  f.write(content);
  f.commit();
}

void prepare_output_dir(const fs::path& dir) {
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec || !fs::is_directory(dir)) {
    throw InputError(SourcePos{dir.string(), 0, 0}, "", "cannot create output folder", "",
                     ec ? ec.message() : "exists and is not a folder");
  }
  // A probe file: permissions alone do not say (root, read-only mounts).
  const fs::path probe = dir / fmt::format(".ddmr-write-probe-{}", static_cast<long>(::getpid()));
  std::FILE* f = std::fopen(probe.c_str(), "wb");
  if (f == nullptr) {
    throw InputError(SourcePos{dir.string(), 0, 0}, "", "output folder is not writable", "",
                     std::strerror(errno));
  }
  std::fclose(f);
  fs::remove(probe, ec);
}

}  // namespace ddmr
