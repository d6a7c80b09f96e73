#include "vtmotion/file_text.hpp"

#include <fcntl.h>
#include <sys/mman.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstdlib>
#include <cstring>

#include "vtmotion/error.hpp"

namespace vtmotion {

namespace {

[[noreturn]] void fail(const std::string& name, const std::string& what, int err) {
  throw ParseError({name, 0, 0}, what + (err != 0 ? std::string(": ") + std::strerror(err) : std::string()));
}

// Closes the descriptor it owns when it goes out of scope.
struct Descriptor {
  int fd = -1;
  ~Descriptor() {
    if (fd >= 0) ::close(fd);
  }
};

// Below this size a read() into fresh storage costs less than setting up and tearing down a mapping.
constexpr std::size_t kMapThreshold = std::size_t{1} << 20;

}  // namespace

void FileText::FreeDeleter::operator()(char* p) const { std::free(p); }

FileText::FileText(FileText&& other) noexcept
    : data_(other.data_), size_(other.size_), map_(other.map_), map_size_(other.map_size_), heap_(std::move(other.heap_)) {
  other.data_ = nullptr;
  other.size_ = 0;
  other.map_ = nullptr;
  other.map_size_ = 0;
}

FileText& FileText::operator=(FileText&& other) noexcept {
  if (this != &other) {
    reset();
    data_ = other.data_;
    size_ = other.size_;
    map_ = other.map_;
    map_size_ = other.map_size_;
    heap_ = std::move(other.heap_);
    other.data_ = nullptr;
    other.size_ = 0;
    other.map_ = nullptr;
    other.map_size_ = 0;
  }
  return *this;
}

FileText::~FileText() { reset(); }

void FileText::reset() noexcept {
  if (map_ != nullptr) ::munmap(map_, map_size_);
  map_ = nullptr;
  map_size_ = 0;
  heap_.reset();
  data_ = nullptr;
  size_ = 0;
}

FileText FileText::read_file(const std::filesystem::path& path) {
  const std::string name = path.string();
  Descriptor d;
  do {
    d.fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  } while (d.fd < 0 && errno == EINTR);
  if (d.fd < 0) fail(name, "cannot open file", errno);
  struct stat st{};
  if (::fstat(d.fd, &st) != 0) fail(name, "cannot read file", errno);
  if (S_ISDIR(st.st_mode)) throw ParseError({name, 0, 0}, "is a directory, not a file");
  if (S_ISREG(st.st_mode) && static_cast<std::size_t>(st.st_size) >= kMapThreshold) {
    const auto size = static_cast<std::size_t>(st.st_size);
    // MAP_POPULATE maps every page of the (cached) file at once instead of one fault per page.
    void* p = ::mmap(nullptr, size, PROT_READ, MAP_PRIVATE | MAP_POPULATE, d.fd, 0);
    if (p != MAP_FAILED) {
      FileText t;
      t.map_ = p;
      t.map_size_ = size;
      t.data_ = static_cast<const char*>(p);
      t.size_ = size;
      return t;
    }
    // A file system that cannot map falls through to reading.
  }
  return read_descriptor(d.fd, name);
}

FileText FileText::read_descriptor(int fd, const std::string& name) {
  struct stat st{};
  if (::fstat(fd, &st) != 0) fail(name, "cannot read", errno);
  if (S_ISDIR(st.st_mode)) throw ParseError({name, 0, 0}, "is a directory, not a file");
  // Regular files: the bytes from the current position to the end, in one buffer of that size (one
  // more byte to see the end without a second buffer); others: chunks into storage that doubles.
  std::size_t capacity = 1 << 16;
  if (S_ISREG(st.st_mode)) {
    const off_t at = ::lseek(fd, 0, SEEK_CUR);
    const off_t left = st.st_size - (at > 0 ? at : 0);
    capacity = static_cast<std::size_t>(left > 0 ? left : 0) + 1;
  }
  FileText t;
  t.heap_.reset(static_cast<char*>(std::malloc(capacity)));
  if (!t.heap_) fail(name, "out of memory reading", 0);
  std::size_t size = 0;
  for (;;) {
    if (size == capacity) {
      const std::size_t bigger = capacity * 2;
      char* p = static_cast<char*>(std::realloc(t.heap_.get(), bigger));
      if (p == nullptr) fail(name, "out of memory reading", 0);
      (void)t.heap_.release();
      t.heap_.reset(p);
      capacity = bigger;
    }
    const ssize_t n = ::read(fd, t.heap_.get() + size, capacity - size);
    if (n < 0) {
      if (errno == EINTR) continue;
      fail(name, "cannot read", errno);
    }
    if (n == 0) break;
    size += static_cast<std::size_t>(n);
  }
  t.data_ = t.heap_.get();
  t.size_ = size;
  return t;
}

}  // namespace vtmotion
