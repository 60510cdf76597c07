#include "csv_reader.hpp"

#include <fcntl.h>
#include <sys/mman.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>

#include "ddmr/base/text.hpp"

namespace ddmr::plot_detail {

void input_error(const fs::path& file, std::uint64_t line, std::uint64_t col, const std::string& key,
                 const std::string& problem, const std::string& expected, const std::string& got) {
  throw InputError(SourcePos{file.string(), static_cast<std::uint32_t>(line),
                             static_cast<std::uint32_t>(col)},
                   key, problem, expected, got);
}

MappedFile::MappedFile(const fs::path& path) {
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) input_error(path, 0, 0, "", "cannot open file", "", std::strerror(errno));
  struct stat st {};
  if (::fstat(fd, &st) != 0) {
    const int err = errno;
    ::close(fd);
    input_error(path, 0, 0, "", "cannot read file", "", std::strerror(err));
  }
  size_ = static_cast<std::size_t>(st.st_size);
  if (size_ > 0) {
    void* p = ::mmap(nullptr, size_, PROT_READ, MAP_PRIVATE, fd, 0);
    if (p == MAP_FAILED) {
      const int err = errno;
      ::close(fd);
      input_error(path, 0, 0, "", "cannot read file", "", std::strerror(err));
    }
    ::madvise(p, size_, MADV_SEQUENTIAL);
    data_ = static_cast<const char*>(p);
  }
  ::close(fd);
}

MappedFile::~MappedFile() {
  if (data_ != nullptr) ::munmap(const_cast<char*>(data_), size_);
}

Csv::Csv(fs::path path) : path_(std::move(path)), file_(path_) {
  const char* p = file_.begin();
  const char* e = file_.end();
  const char* nl = p == nullptr ? nullptr : static_cast<const char*>(std::memchr(p, '\n', e - p));
  if (p == nullptr || nl == nullptr) input_error(path_, 1, 1, "", "no header line", "the CSV header", "");
  std::string header(p, nl);
  if (!header.empty() && header.back() == '\r') header.pop_back();
  std::size_t start = 0;
  while (true) {
    const std::size_t comma = header.find(',', start);
    columns_.push_back(header.substr(start, comma - start));
    if (comma == std::string::npos) break;
    start = comma + 1;
  }
  data_ = nl + 1;
}

json read_json_file(const fs::path& path) {
  std::string why;
  const std::optional<std::string> read = text::read_file(path, why);
  if (!read) input_error(path, 0, 0, "", "cannot open file", "", why);
  const std::string& text = *read;
  try {
    return json::parse(text);
  } catch (const json::parse_error& e) {
    // Report the line of the byte nlohmann names.
    const std::size_t at = std::min<std::size_t>(e.byte, text.size());
    const std::uint64_t line = 1 + std::count(text.begin(), text.begin() + at, '\n');
    input_error(path, line, 0, "", "not valid JSON", "", e.what());
  }
}

/// A number at a JSON pointer, or nullopt.
std::optional<double> number_at(const json& j, const std::string& pointer) {
  const json::json_pointer ptr(pointer);
  if (!j.contains(ptr)) return std::nullopt;
  const json& v = j.at(ptr);
  if (!v.is_number()) return std::nullopt;
  return v.get<double>();
}

/// Models of a compare run: the MODEL of every power_MODEL_W column other than right and left.
std::vector<std::string> compare_models(const std::vector<std::string>& columns) {
  std::vector<std::string> models;
  for (const std::string& c : columns) {
    if (c.size() > 8 && c.rfind("power_", 0) == 0 && c.compare(c.size() - 2, 2, "_W") == 0) {
      const std::string m = c.substr(6, c.size() - 8);
      if (m != "right" && m != "left") models.push_back(m);
    }
  }
  return models;
}

}  // namespace ddmr::plot_detail
