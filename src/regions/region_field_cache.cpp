// Field cache files: one RegionDistanceField's texel grid with the mask and options it was built from.
//
// Layout (native byte order; a reader of another byte order sees a wrong version and rebuilds):
//   8 bytes magic "VTMFIELD", u32 kDistanceFieldBuildVersion, u32 zeta_bins, u32 omega_bins, f64 bin_deg,
//   u32 face_resolution, f64 border_spacing_deg, u64 mask bytes, the mask, u64 grid values, the grid (f64),
//   u64 checksum of every byte before it.
// The mask is stored whole and compared byte for byte, so a field is reused only for exactly the region
// it was built from (a changed model or region option changes the mask); the checksum catches a damaged
// file. Anything unexpected means "not cached": the caller builds the field again.
#include <unistd.h>

#include <cstring>
#include <fstream>
#include <functional>
#include <iterator>
#include <system_error>
#include <thread>

#include "vtmotion/region_penalty.hpp"

namespace vtmotion {

namespace {

constexpr char kMagic[8] = {'V', 'T', 'M', 'F', 'I', 'E', 'L', 'D'};

// FNV-1a over 64-bit words (then the tail bytes).
std::uint64_t checksum(const char* data, std::size_t size) {
  std::uint64_t h = 0xcbf29ce484222325ull;
  std::size_t i = 0;
  for (; i + 8 <= size; i += 8) {
    std::uint64_t w;
    std::memcpy(&w, data + i, 8);
    h = (h ^ w) * 0x100000001b3ull;
  }
  for (; i < size; ++i) h = (h ^ static_cast<unsigned char>(data[i])) * 0x100000001b3ull;
  return h;
}

template <typename T>
void put(std::string& out, const T& v) {
  out.append(reinterpret_cast<const char*>(&v), sizeof v);
}

struct Reader {
  const std::string& bytes;
  std::size_t at = 0;
  template <typename T>
  bool get(T& v) {
    if (bytes.size() - at < sizeof v) return false;
    std::memcpy(&v, bytes.data() + at, sizeof v);
    at += sizeof v;
    return true;
  }
};

std::string header(std::uint32_t zeta_bins, std::uint32_t omega_bins, double bin_deg,
                   const RegionDistanceFieldOptions& options) {
  std::string out(kMagic, sizeof kMagic);
  put(out, kDistanceFieldBuildVersion);
  put(out, zeta_bins);
  put(out, omega_bins);
  put(out, bin_deg);
  put(out, static_cast<std::uint32_t>(options.face_resolution));
  put(out, options.border_spacing_deg);
  return out;
}

}  // namespace

std::optional<RegionDistanceField> read_cached_distance_field(const std::filesystem::path& file,
                                                              const std::vector<std::uint8_t>& inside, int zeta_bins,
                                                              int omega_bins, double bin_deg,
                                                              const RegionDistanceFieldOptions& options) {
  try {
    if (zeta_bins <= 0 || omega_bins <= 0 || options.face_resolution <= 0) return std::nullopt;
    std::ifstream in(file, std::ios::binary);
    if (!in) return std::nullopt;
    const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    const std::string head = header(zeta_bins, omega_bins, bin_deg, options);
    if (bytes.size() < head.size() + 8 || bytes.compare(0, head.size(), head) != 0) return std::nullopt;
    std::uint64_t stored_sum;
    std::memcpy(&stored_sum, bytes.data() + bytes.size() - 8, 8);
    if (stored_sum != checksum(bytes.data(), bytes.size() - 8)) return std::nullopt;
    Reader r{bytes, head.size()};
    std::uint64_t mask_size = 0, grid_size = 0;
    if (!r.get(mask_size) || mask_size != inside.size() || bytes.size() - r.at < mask_size + 8) return std::nullopt;
    if (std::memcmp(bytes.data() + r.at, inside.data(), inside.size()) != 0) return std::nullopt;
    r.at += mask_size;
    const std::uint64_t m = static_cast<std::uint64_t>(options.face_resolution) + 8;
    if (!r.get(grid_size) || grid_size != 6 * m * m || bytes.size() - r.at != grid_size * sizeof(double) + 8)
      return std::nullopt;
    std::vector<double> grid(grid_size);
    std::memcpy(grid.data(), bytes.data() + r.at, grid_size * sizeof(double));
    return RegionDistanceField::from_grid(inside, zeta_bins, omega_bins, bin_deg, options, std::move(grid));
  } catch (const std::exception&) {
    return std::nullopt;  // a file from_grid rejects is as good as no file
  }
}

bool write_cached_distance_field(const std::filesystem::path& file, const RegionDistanceField& field) {
  namespace fs = std::filesystem;
  if (field.empty()) return false;
  std::error_code ec;
  fs::path tmp;
  try {
    std::string out = header(field.zeta_bins(), field.omega_bins(), field.bin_deg(), field.options());
    put(out, static_cast<std::uint64_t>(field.inside().size()));
    out.append(reinterpret_cast<const char*>(field.inside().data()), field.inside().size());
    put(out, static_cast<std::uint64_t>(field.grid().size()));
    out.append(reinterpret_cast<const char*>(field.grid().data()), field.grid().size() * sizeof(double));
    put(out, checksum(out.data(), out.size()));
    if (file.has_parent_path()) fs::create_directories(file.parent_path(), ec);
    tmp = file;
    tmp += ".tmp." + std::to_string(::getpid()) + "." + std::to_string(std::hash<std::thread::id>{}(std::this_thread::get_id()));
    {
      std::ofstream o(tmp, std::ios::binary | std::ios::trunc);
      if (!o) return false;
      o.write(out.data(), static_cast<std::streamsize>(out.size()));
      o.close();
      if (!o) {
        fs::remove(tmp, ec);
        return false;
      }
    }
    fs::rename(tmp, file, ec);
    if (ec) {
      fs::remove(tmp, ec);
      return false;
    }
    return true;
  } catch (const std::exception&) {
    if (!tmp.empty()) fs::remove(tmp, ec);
    return false;
  }
}

std::filesystem::path distance_field_cache_folder(const std::filesystem::path& model_file) {
  std::filesystem::path p = model_file;
  p += ".fields";
  return p;
}

}  // namespace vtmotion
