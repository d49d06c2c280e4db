// SPDX-License-Identifier: MIT
#include "core/h5.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <hdf5_hl.h>

#include <cstdint>
#include <cstring>
#include <fstream>
#include <stdexcept>
#include <vector>

#include "core/error.hpp"
#include "core/resources.hpp"

namespace granshock::h5 {
namespace {
constexpr hsize_t kUserBlock = 512;
// The digest written now: FNV-1a over 8-byte words in four interleaved lanes (a serial byte loop
// was 6 % of a wedge run's time at its checkpoints), folded with the length. Files written with
// the earlier byte-wise FNV-1a 64 (its own tag) are still verified with it.
const std::string kDigestTag = "granshock-fnv1a64x4:";
const std::string kDigestTagBytes = "granshock-fnv1a64:";
constexpr std::uint64_t kFnvBasis = 14695981039346656037ULL, kFnvPrime = 1099511628211ULL;

// the file's bytes after the user block, in 64 KiB blocks
template <class F>
void for_each_block(const std::string& path, F&& f) {
  std::ifstream in(path, std::ios::binary);
  in.seekg(static_cast<std::streamoff>(kUserBlock));
  std::vector<char> buf(1 << 16);
  while (in) {
    in.read(buf.data(), static_cast<std::streamsize>(buf.size()));
    f(reinterpret_cast<const unsigned char*>(buf.data()), static_cast<std::size_t>(in.gcount()));
  }
}

std::uint64_t digest_of(const std::string& path) {
  std::uint64_t lane[4] = {kFnvBasis, kFnvBasis ^ 1, kFnvBasis ^ 2, kFnvBasis ^ 3}, length = 0;
  for_each_block(path, [&](const unsigned char* p, std::size_t n) {
    length += n;
    std::size_t i = 0;
    for (; i + 32 <= n; i += 32)  // every block but the last is a multiple of 32 bytes
      for (int k = 0; k < 4; ++k) {
        std::uint64_t w;
        std::memcpy(&w, p + i + 8 * k, 8);
        lane[k] = (lane[k] ^ w) * kFnvPrime;
      }
    for (; i < n; ++i) lane[0] = (lane[0] ^ p[i]) * kFnvPrime;
  });
  std::uint64_t h = kFnvBasis;
  for (const std::uint64_t v : {lane[0], lane[1], lane[2], lane[3], length})
    for (int b = 0; b < 8; ++b) h = (h ^ ((v >> (8 * b)) & 0xFF)) * kFnvPrime;
  return h;
}

std::uint64_t digest_of_bytes(const std::string& path) {  // FNV-1a 64, byte by byte
  std::uint64_t h = kFnvBasis;
  for_each_block(path, [&](const unsigned char* p, std::size_t n) {
    for (std::size_t i = 0; i < n; ++i) h = (h ^ p[i]) * kFnvPrime;
  });
  return h;
}
struct Silence {  // HDF5 prints its own error stack by default; we report our own messages.
  Silence() { H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr); }
};
}  // namespace

void quiet_errors() { static const Silence silence_once; }

namespace {

struct Handle {
  hid_t id;
  herr_t (*close)(hid_t);
  ~Handle() {
    if (id >= 0) close(id);
  }
};
}  // namespace

void own_the_exit() {
  // HDF5's exit hook closes what is still open, and crashes (1.10, SIGSEGV in H5F__close_cb) on
  // a file whose final flush failed (a full disk). The executable closes every file itself,
  // checked, so it turns the hook off; a library user (the Python module beside h5py) keeps it.
  H5dont_atexit();
}

File::File(const std::string& path, Mode mode) : path_(path) {
  quiet_errors();
  if (mode == Mode::read || mode == Mode::read_unverified) {
    if (H5Fis_hdf5(path.c_str()) <= 0)
      throw IoError(fmt::format("'{}': not an HDF5 file (or missing)", path));
    if (mode == Mode::read) verify_digest(path);
    id_ = H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  } else {
    // the HDF5 1.8 object format (what netCDF-4 writes): attributes over 64 KB (a long residual
    // history, a large effective config) go to dense storage instead of failing to write
    Handle fapl{H5Pcreate(H5P_FILE_ACCESS), H5Pclose};
    H5Pset_libver_bounds(fapl.id, H5F_LIBVER_V18, H5F_LIBVER_V18);
    Handle fcpl{H5Pcreate(H5P_FILE_CREATE), H5Pclose};
    if (mode == Mode::truncate_digest) {
      digest_ = true;
      H5Pset_userblock(fcpl.id, kUserBlock);
    }
    id_ = H5Fcreate(path.c_str(), H5F_ACC_TRUNC, fcpl.id, fapl.id);
  }
  if (id_ < 0) throw IoError(fmt::format("'{}': cannot open HDF5 file", path));
}

File::~File() {
  // unchecked (an exception is already on its way, or close() was not called); a second close
  // of an id whose close failed crashes HDF5, so there is none
  if (id_ >= 0) H5Fclose(id_);
}

void File::close() {
  if (id_ < 0) return;
  const bool flushed = H5Fflush(id_, H5F_SCOPE_LOCAL) >= 0;
  const bool closed = H5Fclose(id_) >= 0;
  id_ = -1;
  // and the file as written opens: a file whose last writes failed (truncated) is refused
  bool readable = false;
  if (flushed && closed) {
    const hid_t f = H5Fopen(path_.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
    readable = f >= 0 && H5Fclose(f) >= 0;
  }
  if (!readable)
    throw IoError(
        fmt::format("'{}': HDF5 could not write the file out (disk full or a file-size limit?); "
                    "nothing was renamed over an earlier result",
                    path_));
  if (digest_) {
    const auto d = digest_of(path_);
    const std::string head = fmt::format("{}{:016x}\n", kDigestTag, d);
    std::fstream io(path_, std::ios::in | std::ios::out | std::ios::binary);
    io.write(head.data(), static_cast<std::streamsize>(head.size()));
    io.flush();
    if (!io) throw IoError(fmt::format("'{}': cannot write its digest (disk full?)", path_));
  }
}

void File::verify_digest(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::string head(kDigestTag.size() + 17, '\0');
  in.read(head.data(), static_cast<std::streamsize>(head.size()));
  if (!in) return;
  const bool words = head.compare(0, kDigestTag.size(), kDigestTag) == 0;
  const bool bytes = head.compare(0, kDigestTagBytes.size(), kDigestTagBytes) == 0;
  if (!words && !bytes) {
    // no digest tag: a plain HDF5 file starts with HDF5's signature. One that does not has a
    // user block, which granshock writes only to hold the digest: its tag was damaged, and
    // reading on would switch the integrity check off (a one-bit flip of the tag did)
    static const char kHdf5Signature[8] = {'\x89', 'H', 'D', 'F', '\r', '\n', '\x1a', '\n'};
    if (head.compare(0, 8, std::string(kHdf5Signature, 8)) == 0) return;
    throw IoError(fmt::format(
        "'{}': its digest tag is damaged (the file begins with a user block that does not hold "
        "granshock's digest: {:?}); it was changed or damaged after it was written",
        path, head.substr(0, kDigestTag.size())));
  }
  const std::string hex = head.substr(words ? kDigestTag.size() : kDigestTagBytes.size(), 16);
  std::uint64_t stored = 0;
  try {
    std::size_t used = 0;
    stored = std::stoull(hex, &used, 16);
    // exactly as written (lower case, 16 digits): a flipped case bit reads as the same number
    if (used != 16 || fmt::format("{:016x}", stored) != hex) throw std::invalid_argument("bad");
  } catch (const std::exception&) {
    throw IoError(fmt::format("'{}': its digest '{}' is damaged", path, hex));
  }
  if ((words ? digest_of(path) : digest_of_bytes(path)) != stored)
    throw IoError(fmt::format(
        "'{}': the file does not match its digest: it was changed or damaged after it was "
        "written",
        path));
}

void File::make_dimension_scale(const std::string& name, const std::string& dim) {
  Handle ds{H5Dopen2(id_, name.c_str(), H5P_DEFAULT), H5Dclose};
  if (ds.id < 0 || H5DSset_scale(ds.id, dim.c_str()) < 0)
    throw IoError(fmt::format("'{}': cannot make '{}' a dimension scale", path_, name));
}

void File::attach_dimension_scale(const std::string& to, const std::string& scale, unsigned index) {
  Handle ds{H5Dopen2(id_, to.c_str(), H5P_DEFAULT), H5Dclose};
  Handle sc{H5Dopen2(id_, scale.c_str(), H5P_DEFAULT), H5Dclose};
  if (ds.id < 0 || sc.id < 0 || H5DSattach_scale(ds.id, sc.id, index) < 0)
    throw IoError(fmt::format("'{}': cannot attach the scale '{}' to '{}'", path_, scale, to));
}

void File::create_group(const std::string& name) {
  Handle lcpl{H5Pcreate(H5P_LINK_CREATE), H5Pclose};
  H5Pset_create_intermediate_group(lcpl.id, 1);
  Handle g{H5Gcreate2(id_, name.c_str(), lcpl.id, H5P_DEFAULT, H5P_DEFAULT), H5Gclose};
  if (g.id < 0) throw IoError(fmt::format("'{}': cannot create group '{}'", path_, name));
}

template <class T>
static void write_impl(hid_t file, const std::string& path, const std::string& name,
                       const std::vector<T>& data, std::size_t cols, hid_t type, int compression) {
  if (cols == 0 || data.size() % cols != 0)
    throw IoError(fmt::format("'{}': dataset '{}' size {} is not a multiple of {}", path, name,
                              data.size(), cols));
  hsize_t dims[2] = {data.size() / cols, cols};
  Handle space{H5Screate_simple(cols == 1 ? 1 : 2, dims, nullptr), H5Sclose};
  Handle lcpl{H5Pcreate(H5P_LINK_CREATE), H5Pclose};
  H5Pset_create_intermediate_group(lcpl.id, 1);
  Handle dcpl{H5Pcreate(H5P_DATASET_CREATE), H5Pclose};
  if (compression > 0 && cols > 1 && dims[0] > 0 && H5Zfilter_avail(H5Z_FILTER_DEFLATE) > 0) {
    // 2-D arrays in chunks of whole rows (about 256 KB), byte-shuffled and deflated
    const hsize_t rows = std::max<hsize_t>(1, std::min<hsize_t>(dims[0], 32768 / cols));
    const hsize_t chunk[2] = {rows, cols};
    H5Pset_chunk(dcpl.id, 2, chunk);
    H5Pset_shuffle(dcpl.id);
    H5Pset_deflate(dcpl.id, static_cast<unsigned>(compression));
  }
  Handle ds{H5Dcreate2(file, name.c_str(), type, space.id, lcpl.id, dcpl.id, H5P_DEFAULT),
            H5Dclose};
  if (ds.id < 0) throw IoError(fmt::format("'{}': cannot create dataset '{}'", path, name));
  if (!data.empty() && H5Dwrite(ds.id, type, H5S_ALL, H5S_ALL, H5P_DEFAULT, data.data()) < 0)
    throw IoError(fmt::format("'{}': cannot write dataset '{}'", path, name));
}

void File::write(const std::string& name, const std::vector<double>& data, std::size_t cols,
                 const std::string& unit) {
  write_impl(id_, path_, name, data, cols, H5T_NATIVE_DOUBLE, compression_);
  if (!unit.empty()) attr(name, "units", unit);  // the CF / netCDF name, as on every field
}
void File::write_shaped(const std::string& name, const std::vector<double>& data,
                        const std::vector<std::size_t>& dims, const std::string& unit) {
  std::vector<hsize_t> d(dims.begin(), dims.end());
  std::size_t n = 1;
  for (std::size_t k : dims) n *= k;
  if (dims.empty() || n != data.size())
    throw IoError(fmt::format("'{}': dataset '{}' has {} values, its shape holds {}", path_, name,
                              data.size(), n));
  Handle space{H5Screate_simple(static_cast<int>(d.size()), d.data(), nullptr), H5Sclose};
  Handle ds{H5Dcreate2(id_, name.c_str(), H5T_NATIVE_DOUBLE, space.id, H5P_DEFAULT, H5P_DEFAULT,
                       H5P_DEFAULT),
            H5Dclose};
  if (ds.id < 0) throw IoError(fmt::format("'{}': cannot create dataset '{}'", path_, name));
  if (n > 0 && H5Dwrite(ds.id, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, data.data()) < 0)
    throw IoError(fmt::format("'{}': cannot write dataset '{}'", path_, name));
  if (!unit.empty()) attr(name, "units", unit);
}

void File::write(const std::string& name, const std::vector<std::int64_t>& data) {
  write_impl(id_, path_, name, data, 1, H5T_NATIVE_INT64, 0);
}
void File::write(const std::string& name, const std::vector<std::uint64_t>& data) {
  write_impl(id_, path_, name, data, 1, H5T_NATIVE_UINT64, 0);
}

static hid_t open_obj(hid_t file, const std::string& path, const std::string& obj) {
  hid_t o = H5Oopen(file, obj.c_str(), H5P_DEFAULT);
  if (o < 0) throw IoError(fmt::format("'{}': no object '{}'", path, obj));
  return o;
}

void File::attr(const std::string& obj, const std::string& name, const std::string& value) {
  Handle o{open_obj(id_, path_, obj), H5Oclose};
  Handle type{H5Tcopy(H5T_C_S1), H5Tclose};
  H5Tset_size(type.id, value.empty() ? 1 : value.size());
  H5Tset_strpad(type.id, H5T_STR_NULLPAD);
  Handle space{H5Screate(H5S_SCALAR), H5Sclose};
  if (H5Aexists(o.id, name.c_str()) > 0) H5Adelete(o.id, name.c_str());
  Handle a{H5Acreate2(o.id, name.c_str(), type.id, space.id, H5P_DEFAULT, H5P_DEFAULT), H5Aclose};
  const std::string v = value.empty() ? std::string(1, '\0') : value;
  if (a.id < 0 || H5Awrite(a.id, type.id, v.data()) < 0)
    throw IoError(fmt::format("'{}': cannot write attribute '{}' of '{}'", path_, name, obj));
}

template <class T>
static void attr_num(hid_t file, const std::string& path, const std::string& obj,
                     const std::string& name, T value, hid_t type) {
  Handle o{open_obj(file, path, obj), H5Oclose};
  Handle space{H5Screate(H5S_SCALAR), H5Sclose};
  if (H5Aexists(o.id, name.c_str()) > 0) H5Adelete(o.id, name.c_str());
  Handle a{H5Acreate2(o.id, name.c_str(), type, space.id, H5P_DEFAULT, H5P_DEFAULT), H5Aclose};
  if (a.id < 0 || H5Awrite(a.id, type, &value) < 0)
    throw IoError(fmt::format("'{}': cannot write attribute '{}' of '{}'", path, name, obj));
}
void File::attr(const std::string& obj, const std::string& name, double value) {
  attr_num(id_, path_, obj, name, value, H5T_NATIVE_DOUBLE);
}
void File::attr(const std::string& obj, const std::string& name, std::int64_t value) {
  attr_num(id_, path_, obj, name, value, H5T_NATIVE_INT64);
}

bool File::has_attr(const std::string& obj, const std::string& name) const {
  return H5Aexists_by_name(id_, obj.c_str(), name.c_str(), H5P_DEFAULT) > 0;
}

bool File::exists(const std::string& name) const {
  // Check each path component so that a missing parent is not an error.
  std::size_t pos = 0;
  while (true) {
    pos = name.find('/', pos + 1);
    const std::string part = name.substr(0, pos);
    if (H5Lexists(id_, part.c_str(), H5P_DEFAULT) <= 0) return false;
    if (pos == std::string::npos) return true;
  }
}

std::vector<std::size_t> File::shape(const std::string& name) const {
  if (!exists(name)) throw IoError(fmt::format("'{}': missing dataset '{}'", path_, name));
  Handle ds{H5Dopen2(id_, name.c_str(), H5P_DEFAULT), H5Dclose};
  if (ds.id < 0) throw IoError(fmt::format("'{}': cannot open dataset '{}'", path_, name));
  Handle space{H5Dget_space(ds.id), H5Sclose};
  const int nd = H5Sget_simple_extent_ndims(space.id);
  if (nd < 0 || nd > 32) throw IoError(fmt::format("'{}': dataset '{}' has no shape", path_, name));
  std::vector<hsize_t> dims(static_cast<std::size_t>(nd));
  if (nd > 0 && H5Sget_simple_extent_dims(space.id, dims.data(), nullptr) < 0)
    throw IoError(fmt::format("'{}': dataset '{}' has no shape", path_, name));
  return {dims.begin(), dims.end()};
}

hid_t File::open_dataset(const std::string& name, std::size_t cols, std::size_t* rows) const {
  if (!exists(name)) throw IoError(fmt::format("'{}': missing dataset '{}'", path_, name));
  hid_t ds = H5Dopen2(id_, name.c_str(), H5P_DEFAULT);
  if (ds < 0) throw IoError(fmt::format("'{}': cannot open dataset '{}'", path_, name));
  Handle space{H5Dget_space(ds), H5Sclose};
  const int nd = H5Sget_simple_extent_ndims(space.id);
  hsize_t dims[2] = {0, 1};
  if (nd < 1 || nd > 2 || H5Sget_simple_extent_dims(space.id, dims, nullptr) < 0 ||
      (nd == 1 ? 1u : dims[1]) != cols) {
    H5Dclose(ds);
    throw IoError(fmt::format("'{}': dataset '{}' has rank {} and {} columns, expected {} columns",
                              path_, name, nd, nd == 2 ? dims[1] : 1, cols));
  }
  *rows = dims[0];
  // a crafted file may declare any size: refuse what cannot fit before allocating it
  try {
    require_memory(8.0 * static_cast<double>(dims[0]) * static_cast<double>(nd == 2 ? dims[1] : 1),
                   fmt::format("dataset '{}' of '{}' ({} x {} values)", name, path_, dims[0],
                               nd == 2 ? dims[1] : 1));
  } catch (const ConfigError& e) {
    H5Dclose(ds);
    throw IoError(e.what());
  }
  return ds;
}

template <class T>
static std::vector<T> read_impl(hid_t ds, const std::string& path, const std::string& name,
                                std::size_t n, hid_t type) {
  Handle h{ds, H5Dclose};
  std::vector<T> out(n);
  if (n && H5Dread(ds, type, H5S_ALL, H5S_ALL, H5P_DEFAULT, out.data()) < 0)
    throw IoError(fmt::format("'{}': cannot read dataset '{}' as the expected type", path, name));
  return out;
}

std::vector<double> File::read_double(const std::string& name, std::size_t cols) const {
  std::size_t rows = 0;
  hid_t ds = open_dataset(name, cols, &rows);
  return read_impl<double>(ds, path_, name, rows * cols, H5T_NATIVE_DOUBLE);
}
std::vector<std::int64_t> File::read_int64(const std::string& name) const {
  std::size_t rows = 0;
  hid_t ds = open_dataset(name, 1, &rows);
  return read_impl<std::int64_t>(ds, path_, name, rows, H5T_NATIVE_INT64);
}
std::vector<std::uint64_t> File::read_uint64(const std::string& name) const {
  std::size_t rows = 0;
  hid_t ds = open_dataset(name, 1, &rows);
  return read_impl<std::uint64_t>(ds, path_, name, rows, H5T_NATIVE_UINT64);
}

static hid_t open_attr(hid_t file, const std::string& path, const std::string& obj,
                       const std::string& name, hid_t* o) {
  *o = open_obj(file, path, obj);
  if (H5Aexists(*o, name.c_str()) <= 0) {
    H5Oclose(*o);
    throw IoError(fmt::format("'{}': object '{}' has no attribute '{}'", path, obj, name));
  }
  return H5Aopen(*o, name.c_str(), H5P_DEFAULT);
}

std::string File::read_attr_string(const std::string& obj, const std::string& name) const {
  hid_t o;
  Handle a{open_attr(id_, path_, obj, name, &o), H5Aclose};
  Handle oh{o, H5Oclose};
  Handle type{H5Aget_type(a.id), H5Tclose};
  if (H5Tget_class(type.id) != H5T_STRING)
    throw IoError(fmt::format("'{}': attribute '{}' of '{}' is not a string", path_, name, obj));
  // the memory type takes the file's character set: h5py writes UTF-8 variable-length strings,
  // and an ASCII memory type makes H5Aread fail on them
  const H5T_cset_t cset = H5Tget_cset(type.id);
  if (H5Sget_simple_extent_npoints(Handle{H5Aget_space(a.id), H5Sclose}.id) != 1)
    throw IoError(
        fmt::format("'{}': attribute '{}' of '{}' is not a single string", path_, name, obj));
  if (H5Tis_variable_str(type.id) > 0) {
    char* buf = nullptr;
    Handle mt{H5Tcopy(H5T_C_S1), H5Tclose};
    H5Tset_size(mt.id, H5T_VARIABLE);
    H5Tset_cset(mt.id, cset);
    if (H5Aread(a.id, mt.id, &buf) < 0)
      throw IoError(fmt::format("'{}': attribute '{}' of '{}' could not be read as a string", path_,
                                name, obj));
    std::string s = buf ? buf : "";
    H5free_memory(buf);
    return s;
  }
  std::string s(H5Tget_size(type.id), '\0');
  if (H5Aread(a.id, type.id, s.data()) < 0)
    throw IoError(fmt::format("'{}': attribute '{}' of '{}' could not be read as a string", path_,
                              name, obj));
  while (!s.empty() && s.back() == '\0') s.pop_back();
  return s;
}

double File::read_attr_double(const std::string& obj, const std::string& name) const {
  hid_t o;
  Handle a{open_attr(id_, path_, obj, name, &o), H5Aclose};
  Handle oh{o, H5Oclose};
  double v = 0;
  if (H5Aread(a.id, H5T_NATIVE_DOUBLE, &v) < 0)
    throw IoError(fmt::format("'{}': attribute '{}' of '{}' is not a number", path_, name, obj));
  return v;
}

std::int64_t File::read_attr_int64(const std::string& obj, const std::string& name) const {
  hid_t o;
  Handle a{open_attr(id_, path_, obj, name, &o), H5Aclose};
  Handle oh{o, H5Oclose};
  std::int64_t v = 0;
  if (H5Aread(a.id, H5T_NATIVE_INT64, &v) < 0)
    throw IoError(fmt::format("'{}': attribute '{}' of '{}' is not an integer", path_, name, obj));
  return v;
}

}  // namespace granshock::h5
