// Atomic output files: each written whole or not at all (a temporary file in the same folder,
// then a rename), and the output folder's preparation.
//
// (path, bytes) => (the file, or nothing and an InputError naming it)
#pragma once

#include <cstdio>
#include <filesystem>
#include <string>

namespace ddmr {

/// A file that appears under its name only when commit() succeeds; until then it is a hidden
/// temporary file beside it, removed if the object is destroyed uncommitted.
/// Write failures (a full disk, a vanished folder) throw InputError naming the file.
class AtomicFile {
 public:
  explicit AtomicFile(std::filesystem::path target);
  ~AtomicFile();
  AtomicFile(const AtomicFile&) = delete;
  AtomicFile& operator=(const AtomicFile&) = delete;

  /// Appends bytes.
  void write(const char* data, std::size_t size);
  void write(const std::string& s) { write(s.data(), s.size()); }
  /// Flushes, closes and renames onto the target.
  void commit();
  const std::filesystem::path& target() const { return target_; }

 private:
  [[noreturn]] void fail(const std::string& what);
  std::filesystem::path target_, temp_;
  std::FILE* file_ = nullptr;
  bool committed_ = false;
};

/// Writes `content` to `path` atomically.
void write_file_atomic(const std::filesystem::path& path, const std::string& content);

/// Creates the folder (and its parents) and checks that a file can be written in it.
/// Throws InputError ("cannot create output folder" / "output folder is not writable").
void prepare_output_dir(const std::filesystem::path& dir);

}  // namespace ddmr
