#pragma once
// The bytes of a whole file or stream, held once and never zero-filled: a regular file is
// memory-mapped (read-only, private); a pipe, FIFO, socket or terminal (`<(cat f.bvh)`, standard
// input) is read to its end into uninitialised storage that grows as it fills. The readers parse
// `text()` in place.
#include <cstddef>
#include <filesystem>
#include <memory>
#include <string>
#include <string_view>

namespace vtmotion {

class FileText {
 public:
  FileText() = default;
  FileText(FileText&& other) noexcept;
  FileText& operator=(FileText&& other) noexcept;
  FileText(const FileText&) = delete;
  FileText& operator=(const FileText&) = delete;
  ~FileText();

  std::string_view text() const { return {data_, size_}; }
  bool mapped() const { return map_ != nullptr; }  // true when the bytes are a mapping of the file

  // Reads `path` ("-" is an ordinary name here; the CLI maps it to standard input). Throws ParseError
  // (line 0) when the file cannot be opened or read, or is a directory.
  static FileText read_file(const std::filesystem::path& path);
  // Reads an open descriptor from its current position to its end (it is not closed); `name` is used
  // in errors. Regular files are read with one read() into storage of their size, others in chunks.
  static FileText read_descriptor(int fd, const std::string& name);

 private:
  struct FreeDeleter {
    void operator()(char* p) const;
  };
  void reset() noexcept;
  const char* data_ = nullptr;
  std::size_t size_ = 0;
  void* map_ = nullptr;  // mmap'ed region (size map_size_) or nullptr
  std::size_t map_size_ = 0;
  std::unique_ptr<char, FreeDeleter> heap_;  // malloc'ed storage or nullptr
};

}  // namespace vtmotion
