// SPDX-License-Identifier: MIT
/// @file H5MD 1.1 trajectories (see trajectory.hpp for the layout and the references).
#include "md/trajectory.hpp"

#include <fmt/format.h>
#include <pwd.h>
#include <sys/resource.h>
#include <sys/stat.h>
#include <sys/statvfs.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <limits>
#include <tuple>

#include "core/config.hpp"
#include "core/error.hpp"
#include "core/h5.hpp"
#include "md/engine.hpp"

namespace granshock::md {

namespace {

constexpr const char* kGroup = "particles/all";
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

[[noreturn]] void fail(const std::string& path, const std::string& what) {
  throw IoError(fmt::format("trajectory '{}': {}", path, what));
}

// an HDF5 handle closed at scope exit
struct Handle {
  hid_t id;
  herr_t (*close)(hid_t);
  Handle(hid_t i, herr_t (*c)(hid_t)) : id(i), close(c) {}
  Handle(const Handle&) = delete;
  Handle& operator=(const Handle&) = delete;
  ~Handle() {
    if (id >= 0) close(id);
  }
};

hid_t need(hid_t id, const std::string& path, const std::string& what) {
  if (id < 0) fail(path, "cannot " + what);
  return id;
}
void need_ok(herr_t e, const std::string& path, const std::string& what) {
  if (e < 0) fail(path, "cannot " + what + " (disk full or a file-size limit?)");
}

// fixed-length strings, as H5MD asks for its metadata
void attr_strings(hid_t obj, const char* name, const std::vector<std::string>& v, bool scalar,
                  const std::string& path, bool ascii = false) {
  std::size_t len = 1;
  for (const auto& s : v) len = std::max(len, s.size() + 1);
  Handle t(H5Tcopy(H5T_C_S1), H5Tclose);
  H5Tset_size(t.id, len);
  H5Tset_strpad(t.id, H5T_STR_NULLTERM);
  H5Tset_cset(t.id, ascii ? H5T_CSET_ASCII : H5T_CSET_UTF8);
  const hsize_t n = v.size();
  Handle s(scalar ? H5Screate(H5S_SCALAR) : H5Screate_simple(1, &n, nullptr), H5Sclose);
  Handle a(need(H5Acreate2(obj, name, t.id, s.id, H5P_DEFAULT, H5P_DEFAULT), path,
                fmt::format("create attribute {}", name)),
           H5Aclose);
  std::vector<char> buf(len * v.size(), '\0');
  for (std::size_t k = 0; k < v.size(); ++k)
    std::copy(v[k].begin(), v[k].end(), buf.begin() + static_cast<long>(k * len));
  need_ok(H5Awrite(a.id, t.id, buf.data()), path, fmt::format("write attribute {}", name));
}

template <class T>
void attr_numbers(hid_t obj, const char* name, hid_t type, const std::vector<T>& v, bool scalar,
                  const std::string& path) {
  const hsize_t n = v.size();
  Handle s(scalar ? H5Screate(H5S_SCALAR) : H5Screate_simple(1, &n, nullptr), H5Sclose);
  Handle a(need(H5Acreate2(obj, name, type, s.id, H5P_DEFAULT, H5P_DEFAULT), path,
                fmt::format("create attribute {}", name)),
           H5Aclose);
  need_ok(H5Awrite(a.id, type, v.data()), path, fmt::format("write attribute {}", name));
}

std::string read_attr_text(hid_t obj, const char* name) {
  if (H5Aexists(obj, name) <= 0) return {};
  Handle a(H5Aopen(obj, name, H5P_DEFAULT), H5Aclose);
  Handle t(H5Aget_type(a.id), H5Tclose);
  if (a.id < 0 || t.id < 0 || H5Tget_class(t.id) != H5T_STRING || H5Tis_variable_str(t.id) > 0)
    return {};
  std::string s(H5Tget_size(t.id), '\0');
  if (H5Aread(a.id, t.id, s.data()) < 0) return {};
  return s.substr(0, s.find('\0'));
}

hid_t make_group(hid_t parent, const char* name, const std::string& path) {
  return need(H5Gcreate2(parent, name, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT), path,
              fmt::format("create group {}", name));
}

// an extendible dataset [0][width][3] (rank 3), [0][width] (rank 2) or [0] (rank 1)
hid_t make_series(hid_t group, const char* name, hid_t type, int rank, std::int64_t width,
                  const void* fill, const char* units, const std::string& path) {
  const hsize_t w = static_cast<hsize_t>(width);
  const std::array<hsize_t, 3> cur{0, w, 3}, max{H5S_UNLIMITED, H5S_UNLIMITED, 3};
  const hsize_t cw = width > 0 ? std::min<hsize_t>(w, 4096) : 1024;
  const std::array<hsize_t, 3> chunk{rank == 1 ? hsize_t{1024} : hsize_t{1}, cw, 3};
  Handle space(H5Screate_simple(rank, cur.data(), max.data()), H5Sclose);
  Handle dcpl(H5Pcreate(H5P_DATASET_CREATE), H5Pclose);
  H5Pset_chunk(dcpl.id, rank, chunk.data());
  if (fill) H5Pset_fill_value(dcpl.id, type, fill);
  if (rank > 1 && H5Zfilter_avail(H5Z_FILTER_DEFLATE) > 0) {
    H5Pset_shuffle(dcpl.id);
    H5Pset_deflate(dcpl.id, 1);
  }
  const hid_t d = need(H5Dcreate2(group, name, type, space.id, H5P_DEFAULT, dcpl.id, H5P_DEFAULT),
                       path, fmt::format("create dataset {}", name));
  // the reduced unit as a fixed-length ASCII string in the H5MD units grammar ("sigma tau-1"),
  // named granshock_unit: H5MD's own `unit` is the SI units module's, and a reader that meets a
  // `unit` it cannot translate refuses the file (MDAnalysis does, even with convert_units=False)
  if (units) attr_strings(d, "granshock_unit", {units}, true, path, true);
  return d;
}

std::vector<hsize_t> dims_of(hid_t d) {
  Handle s(H5Dget_space(d), H5Sclose);
  const int rank = H5Sget_simple_extent_ndims(s.id);
  std::vector<hsize_t> dims(static_cast<std::size_t>(std::max(rank, 0)));
  if (rank > 0) H5Sget_simple_extent_dims(s.id, dims.data(), nullptr);
  return dims;
}

// write row `frame` of a series whose other dimensions are `rest` (empty for a 1-D series)
void write_row(hid_t d, hid_t type, std::int64_t frame, const std::vector<hsize_t>& rest,
               const void* data, const std::string& path) {
  std::vector<hsize_t> start{static_cast<hsize_t>(frame)}, count{1};
  for (hsize_t r : rest) start.push_back(0), count.push_back(r);
  Handle fs(H5Dget_space(d), H5Sclose);
  need_ok(H5Sselect_hyperslab(fs.id, H5S_SELECT_SET, start.data(), nullptr, count.data(), nullptr),
          path, "select a frame");
  hsize_t n = 1;
  for (hsize_t c : count) n *= c;
  Handle ms(H5Screate_simple(1, &n, nullptr), H5Sclose);
  need_ok(H5Dwrite(d, type, ms.id, fs.id, H5P_DEFAULT, data), path, "write a frame");
}

void read_row(hid_t d, hid_t type, std::int64_t frame, const std::vector<hsize_t>& rest, void* data,
              const std::string& path) {
  std::vector<hsize_t> start{static_cast<hsize_t>(frame)}, count{1};
  for (hsize_t r : rest) start.push_back(0), count.push_back(r);
  Handle fs(H5Dget_space(d), H5Sclose);
  hsize_t n = 1;
  for (hsize_t c : count) n *= c;
  Handle ms(H5Screate_simple(1, &n, nullptr), H5Sclose);
  if (H5Sselect_hyperslab(fs.id, H5S_SELECT_SET, start.data(), nullptr, count.data(), nullptr) <
          0 ||
      H5Dread(d, type, ms.id, fs.id, H5P_DEFAULT, data) < 0)
    fail(path, fmt::format("cannot read frame {}", frame));
}

}  // namespace

TrajectoryWriter::TrajectoryWriter(const std::filesystem::path& path, const Engine& e,
                                   const TrajectoryMeta& meta, std::int64_t keep_frames)
    : TrajectoryWriter(path, TrajectoryBox{e.spec().box_lo, e.spec().box_hi, e.spec().periodic},
                       e.count(), meta, keep_frames) {}

TrajectoryWriter::TrajectoryWriter(const std::filesystem::path& path, const TrajectoryBox& sp,
                                   std::size_t count, const TrajectoryMeta& meta,
                                   std::int64_t keep_frames)
    : path_(path.string()) {
  h5::quiet_errors();  // every call below is checked and reported in one line
  try {
    if (keep_frames >= 0)  // continue the run's own file
      reopen(meta, keep_frames);
    else
      create(sp, count, meta);
  } catch (...) {
    release();
    throw;
  }
}

// a resume: the file this run was writing, cut back to the checkpoint's frames
void TrajectoryWriter::reopen(const TrajectoryMeta& meta, std::int64_t keep_frames) {
  if (H5Fis_hdf5(path_.c_str()) <= 0)
    fail(path_, fmt::format("missing or not HDF5; the checkpoint recorded {} frames in it (a "
                            "resume continues the "
                            "trajectory it was writing)",
                            keep_frames));
  file_ = need(H5Fopen(path_.c_str(), H5F_ACC_RDWR, H5P_DEFAULT), path_, "open it for appending");
  open_elements();
  Handle params(H5Gopen2(file_, "parameters", H5P_DEFAULT), H5Gclose);
  if (params.id < 0) fail(path_, "has no /parameters group (not a granshock trajectory)");
  // the run's stopping rule and intervals may have changed on resume (the driver checked the
  // rest against its checkpoint); any other difference means another run wrote the file
  for (const ConfigChange& ch : config_changes(read_attr_text(params.id, "config"), meta.config))
    if (ch.key.rfind("run.", 0) != 0 && ch.key.rfind("meta.", 0) != 0)
      fail(path_, fmt::format("written by another run: {} = {} there, {} in this run", ch.key,
                              ch.before, ch.after));
  const auto d = dims_of(pos_);
  if (d.size() != 3 || static_cast<std::int64_t>(d[0]) < keep_frames)
    fail(path_, fmt::format("holds {} frames, the checkpoint recorded {}", d.empty() ? 0 : d[0],
                            keep_frames));
  width_ = static_cast<std::int64_t>(d[1]);
  // the box's edges, from the first frame (the box does not change during a run)
  if (d[0] > 0) {
    const std::array<hsize_t, 3> start{0, 0, 0}, count{1, 3, 3};
    std::array<double, 9> box{};
    Handle fs(H5Dget_space(edges_), H5Sclose);
    H5Sselect_hyperslab(fs.id, H5S_SELECT_SET, start.data(), nullptr, count.data(), nullptr);
    Handle ms(H5Screate_simple(3, count.data(), nullptr), H5Sclose);
    need_ok(H5Dread(edges_, H5T_NATIVE_DOUBLE, ms.id, fs.id, H5P_DEFAULT, box.data()), path_,
            "read box/edges");
    box_edges_ = {box[0], box[4], box[8]};
  }
  frames_ = keep_frames;
  const hsize_t f = static_cast<hsize_t>(frames_), w = static_cast<hsize_t>(width_);
  const std::array<hsize_t, 3> e3{f, w, 3}, e2{f, w}, e1{f};
  for (hid_t v : {pos_, vel_, spin_, image_})
    if (v >= 0) need_ok(H5Dset_extent(v, e3.data()), path_, "cut it back to the checkpoint");
  need_ok(H5Dset_extent(id_, e2.data()), path_, "cut it back to the checkpoint");
  for (hid_t v : {step_, time_})
    need_ok(H5Dset_extent(v, e1.data()), path_, "cut it back to the checkpoint");
  const std::array<hsize_t, 3> eb{f, 3, 3};
  need_ok(H5Dset_extent(edges_, eb.data()), path_, "cut it back to the checkpoint");
  need_ok(H5Fflush(file_, H5F_SCOPE_LOCAL), path_, "flush it");
}

// H5MD 1.1's required groups: h5md (version, author, creator), parameters (granshock's units and
// config), particles/all with the box and the time series position, velocity, angular_velocity, id
void TrajectoryWriter::create(const TrajectoryBox& sp, std::size_t count,
                              const TrajectoryMeta& meta) {
  Handle fapl(H5Pcreate(H5P_FILE_ACCESS), H5Pclose);
  H5Pset_libver_bounds(fapl.id, H5F_LIBVER_V18,
                       H5F_LIBVER_V18);  // dense attributes: a long config
  file_ = need(H5Fcreate(path_.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, fapl.id), path_, "create it");
  write_h5md_group(meta);
  write_parameters(meta);
  Handle parts(make_group(file_, "particles", path_), H5Gclose);
  Handle all(make_group(parts.id, "all", path_), H5Gclose);
  write_box(all.id, sp);
  create_elements(all.id, count);
  open_elements();
  need_ok(H5Fflush(file_, H5F_SCOPE_LOCAL), path_, "flush it");
}

// h5md: version, author, creator
void TrajectoryWriter::write_h5md_group(const TrajectoryMeta& meta) {
  Handle h(make_group(file_, "h5md", path_), H5Gclose);
  attr_numbers<std::int32_t>(h.id, "version", H5T_NATIVE_INT32, {1, 1}, false, path_);
  Handle au(make_group(h.id, "author", path_), H5Gclose);
  const char* user = std::getenv("USER");
  if (!user || !*user) user = std::getenv("LOGNAME");
  const passwd* pw = (!user || !*user) ? getpwuid(getuid()) : nullptr;
  attr_strings(au.id, "name",
               {user && *user       ? user
                : pw && pw->pw_name ? pw->pw_name
                                    : "unknown"},
               true, path_);
  Handle cr(make_group(h.id, "creator", path_), H5Gclose);
  attr_strings(cr.id, "name", {"granshock"}, true, path_);
  attr_strings(cr.id, "version", {meta.creator_version}, true, path_);
}

// parameters: what the reduced units are, and the config
void TrajectoryWriter::write_parameters(const TrajectoryMeta& meta) {
  Handle p(make_group(file_, "parameters", path_), H5Gclose);
  attr_strings(p.id, "config", {meta.config}, true, path_);
  attr_numbers<double>(p.id, "sigma_m", H5T_NATIVE_DOUBLE, {meta.sigma_m}, true, path_);
  attr_numbers<double>(p.id, "tau_s", H5T_NATIVE_DOUBLE, {meta.tau_s}, true, path_);
  attr_numbers<double>(p.id, "mass_kg", H5T_NATIVE_DOUBLE, {meta.mass_kg}, true, path_);
  attr_numbers<double>(p.id, "frame_interval_tau", H5T_NATIVE_DOUBLE, {meta.interval}, true, path_);
  // the interval as the config gave it: in tau for box runs, in seconds for wedge runs (every time
  // of a wedge config is in seconds); the file's own times are in tau for both
  if (meta.tau_s > 0)
    attr_numbers<double>(p.id, "frame_interval_s", H5T_NATIVE_DOUBLE, {meta.interval * meta.tau_s},
                         true, path_);
  attr_strings(p.id, "units",
               {"reduced: lengths in sigma (the grain diameter), times in tau, masses in m; "
                "sigma_m, tau_s and mass_kg give them in SI (0: not set)"},
               true, path_);
}

// the box (fixed in time)
void TrajectoryWriter::write_box(hid_t all, const TrajectoryBox& sp) {
  Handle box(make_group(all, "box", path_), H5Gclose);
  attr_numbers<std::int32_t>(box.id, "dimension", H5T_NATIVE_INT32, {3}, true, path_);
  std::vector<std::string> b;
  for (int k = 0; k < 3; ++k)
    b.push_back(sp.periodic[static_cast<std::size_t>(k)] ? "periodic" : "none");
  attr_strings(box.id, "boundary", b, false, path_);
  attr_numbers<double>(box.id, "granshock_origin", H5T_NATIVE_DOUBLE, {sp.lo.x, sp.lo.y, sp.lo.z},
                       false, path_);
  // the edges are a time-dependent element (box/edges/{step,time,value}, created with the
  // others): H5MD allows a fixed dataset too, but MDAnalysis's reader needs edges/value per frame
  box_edges_ = {sp.hi.x - sp.lo.x, sp.hi.y - sp.lo.y, sp.hi.z - sp.lo.z};
}

// the time-dependent elements: position owns step and time, the others link to them
void TrajectoryWriter::create_elements(hid_t all, std::size_t count) {
  width_ = static_cast<std::int64_t>(count);
  const double nan = kNaN;
  const std::int64_t none = -1;
  Handle pos(make_group(all, "position", path_), H5Gclose);
  Handle st(make_series(pos.id, "step", H5T_NATIVE_INT64, 1, 0, nullptr, nullptr, path_), H5Dclose);
  Handle tm(make_series(pos.id, "time", H5T_NATIVE_DOUBLE, 1, 0, nullptr, "tau", path_), H5Dclose);
  Handle pv(make_series(pos.id, "value", H5T_NATIVE_DOUBLE, 3, width_, &nan, "sigma", path_),
            H5Dclose);
  auto element = [&](const char* name, hid_t type, int rank, const void* fill, const char* units) {
    Handle g(make_group(all, name, path_), H5Gclose);
    for (const char* link : {"step", "time"})
      need_ok(H5Lcreate_hard(pos.id, link, g.id, link, H5P_DEFAULT, H5P_DEFAULT), path_,
              fmt::format("link {}/{}", name, link));
    Handle v(make_series(g.id, "value", type, rank, width_, fill, units, path_), H5Dclose);
  };
  element("velocity", H5T_NATIVE_DOUBLE, 3, &nan, "sigma tau-1");
  element("angular_velocity", H5T_NATIVE_DOUBLE, 3, &nan, "tau-1");
  element("id", H5T_NATIVE_INT64, 2, &none, nullptr);
  // H5MD's image [T][N][3]: the periodic images each position is wrapped from (r + image x edges
  // unwraps it, for a mean-squared displacement); 0 for axes that are not periodic
  const std::int32_t zero = 0;
  element("image", H5T_NATIVE_INT32, 3, &zero, nullptr);
  // the box edges [T][3], on the same steps and times
  Handle box(need(H5Gopen2(all, "box", H5P_DEFAULT), path_, "open box"), H5Gclose);
  Handle eg(make_group(box.id, "edges", path_), H5Gclose);
  for (const char* link : {"step", "time"})
    need_ok(H5Lcreate_hard(pos.id, link, eg.id, link, H5P_DEFAULT, H5P_DEFAULT), path_,
            fmt::format("link box/edges/{}", link));
  // [T][3][3], the box vectors as rows (diagonal): H5MD allows a [3] vector for a rectangular box,
  // but MDAnalysis reads only the matrix
  Handle ev(make_series(eg.id, "value", H5T_NATIVE_DOUBLE, 3, 3, nullptr, "sigma", path_),
            H5Dclose);
}

void TrajectoryWriter::open_elements() {
  auto open = [&](const std::string& name) {
    return need(H5Dopen2(file_, (std::string(kGroup) + "/" + name).c_str(), H5P_DEFAULT), path_,
                "open " + std::string(kGroup) + "/" + name + " (not a granshock trajectory?)");
  };
  step_ = open("position/step");
  time_ = open("position/time");
  pos_ = open("position/value");
  vel_ = open("velocity/value");
  spin_ = open("angular_velocity/value");
  id_ = open("id/value");
  edges_ = open("box/edges/value");
  // absent from files written before it existed: such a trajectory is continued without it
  const std::string img = std::string(kGroup) + "/image/value";
  image_ = H5Lexists(file_, (std::string(kGroup) + "/image").c_str(), H5P_DEFAULT) > 0 &&
                   H5Lexists(file_, img.c_str(), H5P_DEFAULT) > 0
               ? open("image/value")
               : -1;
}

void TrajectoryWriter::widen(std::int64_t width) {
  const hsize_t f = static_cast<hsize_t>(frames_), w = static_cast<hsize_t>(width);
  const std::array<hsize_t, 3> e3{f, w, 3}, e2{f, w};
  for (hid_t v : {pos_, vel_, spin_, image_})
    if (v >= 0) need_ok(H5Dset_extent(v, e3.data()), path_, "widen it");
  need_ok(H5Dset_extent(id_, e2.data()), path_, "widen it");
  width_ = width;
}

void TrajectoryWriter::require_room_for_frame(std::size_t width) {
  // HDF5 cannot undo a write cut short by a full disk or a file-size limit: the file was left
  // unreadable ("truncated file"). So a frame is written only where there is room for twice its
  // raw size and 1 MiB of metadata; otherwise the file is closed as it stands, readable with
  // every frame so far, and the run stops (exit 2). A --resume after freeing space continues it.
  const double need =
      2.0 * static_cast<double>(width) * (9 * sizeof(double) + 8 + 3 * sizeof(std::int32_t)) +
      1048576.0;
  double room = std::numeric_limits<double>::infinity();
  struct statvfs vfs {};
  const std::string dir = std::filesystem::path(path_).parent_path().string();
  if (::statvfs(dir.empty() ? "." : dir.c_str(), &vfs) == 0)
    room = static_cast<double>(vfs.f_bavail) * static_cast<double>(vfs.f_frsize);
  struct rlimit fsize {};
  struct stat st {};
  if (::getrlimit(RLIMIT_FSIZE, &fsize) == 0 && fsize.rlim_cur != RLIM_INFINITY &&
      ::stat(path_.c_str(), &st) == 0)
    room = std::min(room, static_cast<double>(fsize.rlim_cur) - static_cast<double>(st.st_size));
  if (room >= need) return;
  const std::int64_t frames = frames_;
  close();
  fail(path_, fmt::format("no room for frame {} ({:.3g} MB needed, {:.3g} MB left on the disk or "
                          "under the file-size limit): closed with its {} frames, readable; free "
                          "space, then run again (or --resume from a checkpoint)",
                          frames, need / 1e6, std::max(room, 0.0) / 1e6, frames));
}

void TrajectoryWriter::append(const Engine& e, std::int64_t step) {
  std::vector<std::uint64_t> ids;
  std::vector<Vec3> r, v, w;
  std::vector<std::array<std::int32_t, 3>> images;
  for (std::size_t s = 0; s < e.capacity(); ++s) {
    const auto i = static_cast<std::int32_t>(s);
    if (!e.active(i)) continue;
    const ParticleState p = e.state(i);
    ids.push_back(p.id);
    r.push_back(e.position_at(i, e.time()));
    v.push_back(e.velocity_at(i, e.time()));
    w.push_back(p.w);
    images.push_back(e.image(i));
  }
  append(e.time(), step, ids, r, v, w, &images);
}

void TrajectoryWriter::append(double t, std::int64_t step, const std::vector<std::uint64_t>& ids,
                              const std::vector<Vec3>& rs, const std::vector<Vec3>& vs,
                              const std::vector<Vec3>& ws,
                              const std::vector<std::array<std::int32_t, 3>>* images) {
  if (file_ < 0) fail(path_, "written after it was closed");
  std::vector<std::tuple<std::int64_t, Vec3, Vec3, Vec3, std::array<std::int32_t, 3>>> ps;
  ps.reserve(ids.size());
  for (std::size_t k = 0; k < ids.size(); ++k)
    ps.emplace_back(static_cast<std::int64_t>(ids[k]), rs[k], vs[k], ws[k],
                    images ? (*images)[k] : std::array<std::int32_t, 3>{0, 0, 0});
  std::sort(ps.begin(), ps.end(),
            [](const auto& a, const auto& b) { return std::get<0>(a) < std::get<0>(b); });
  if (static_cast<std::int64_t>(ps.size()) > width_) widen(static_cast<std::int64_t>(ps.size()));
  const std::size_t w = static_cast<std::size_t>(width_);
  std::vector<double> r(3 * w, kNaN), v(3 * w, kNaN), sp(3 * w, kNaN);
  std::vector<std::int64_t> id(w, -1);
  std::vector<std::int32_t> im(3 * w, 0);
  for (std::size_t k = 0; k < ps.size(); ++k) {
    const auto& [pid, pr, pv, pw, pi] = ps[k];
    id[k] = pid;
    im[3 * k] = pi[0], im[3 * k + 1] = pi[1], im[3 * k + 2] = pi[2];
    r[3 * k] = pr.x, r[3 * k + 1] = pr.y, r[3 * k + 2] = pr.z;
    v[3 * k] = pv.x, v[3 * k + 1] = pv.y, v[3 * k + 2] = pv.z;
    sp[3 * k] = pw.x, sp[3 * k + 1] = pw.y, sp[3 * k + 2] = pw.z;
  }
  require_room_for_frame(w);
  const hsize_t f = static_cast<hsize_t>(frames_ + 1), hw = static_cast<hsize_t>(width_);
  const std::array<hsize_t, 3> e3{f, hw, 3}, e2{f, hw}, e1{f};
  for (hid_t d : {pos_, vel_, spin_, image_})  // image_: -1 in a file written before it
    if (d >= 0) need_ok(H5Dset_extent(d, e3.data()), path_, "extend it");
  need_ok(H5Dset_extent(id_, e2.data()), path_, "extend it");
  for (hid_t d : {step_, time_}) need_ok(H5Dset_extent(d, e1.data()), path_, "extend it");
  const std::array<hsize_t, 3> eb{f, 3, 3};
  need_ok(H5Dset_extent(edges_, eb.data()), path_, "extend it");
  const std::array<double, 9> box{box_edges_[0], 0, 0, 0, box_edges_[1], 0, 0, 0, box_edges_[2]};
  write_row(edges_, H5T_NATIVE_DOUBLE, frames_, {3, 3}, box.data(), path_);
  write_row(step_, H5T_NATIVE_INT64, frames_, {}, &step, path_);
  write_row(time_, H5T_NATIVE_DOUBLE, frames_, {}, &t, path_);
  write_row(pos_, H5T_NATIVE_DOUBLE, frames_, {hw, 3}, r.data(), path_);
  write_row(vel_, H5T_NATIVE_DOUBLE, frames_, {hw, 3}, v.data(), path_);
  write_row(spin_, H5T_NATIVE_DOUBLE, frames_, {hw, 3}, sp.data(), path_);
  write_row(id_, H5T_NATIVE_INT64, frames_, {hw}, id.data(), path_);
  if (image_ >= 0) write_row(image_, H5T_NATIVE_INT32, frames_, {hw, 3}, im.data(), path_);
  ++frames_;
  need_ok(H5Fflush(file_, H5F_SCOPE_LOCAL), path_, "flush it");
}

void TrajectoryWriter::release() noexcept {
  for (hid_t* d : {&step_, &time_, &pos_, &vel_, &spin_, &id_, &edges_, &image_})
    if (*d >= 0) H5Dclose(*d), *d = -1;
  if (file_ >= 0) H5Fclose(file_), file_ = -1;
}

void TrajectoryWriter::close() {
  if (file_ < 0) return;
  const bool flushed = H5Fflush(file_, H5F_SCOPE_LOCAL) >= 0;
  bool closed = true;
  for (hid_t* d : {&step_, &time_, &pos_, &vel_, &spin_, &id_, &edges_}) {
    if (*d >= 0) closed = H5Dclose(*d) >= 0 && closed;
    *d = -1;
  }
  closed = H5Fclose(file_) >= 0 && closed;
  file_ = -1;
  if (!flushed || !closed)
    fail(path_, "HDF5 could not write it out (disk full or a file-size limit?)");
}

TrajectoryWriter::~TrajectoryWriter() { release(); }

void check_trajectory_budget(double duration, double dt, std::size_t count,
                             const std::filesystem::path& dir, const char* key) {
  const double expected = duration / dt;
  if (expected > 1e5)
    throw ConfigError(
        fmt::format("{}: at most 1e5 frames over the run's {:.4g} tau, found an interval of {} tau "
                    "({:.3g} frames)",
                    key, duration, dt, expected));
  // disk: 3 vectors of 3 doubles and an id per particle and frame (before compression)
  const double bytes = (expected + 1) * static_cast<double>(std::max<std::size_t>(count, 1)) * 80.0;
  std::error_code ec;
  const auto space = std::filesystem::space(dir, ec);
  if (!ec && bytes > static_cast<double>(space.available))
    throw ConfigError(fmt::format(
        "{}: {:.3g} frames of {} particles need about {:.3g} GB, '{}' has {:.3g} GB free", key,
        expected, count, bytes / 1e9, dir.string(), static_cast<double>(space.available) / 1e9));
}

std::unique_ptr<TrajectoryWriter> attach_trajectory(Engine& e, const std::filesystem::path& dir,
                                                    const TrajectoryMeta& meta, double duration,
                                                    bool resume, std::int64_t& frames,
                                                    std::int64_t& next_step, const char* key) {
  check_trajectory_budget(duration, meta.interval, e.count(), dir, key);
  const double dt = meta.interval;
  if (next_step < 0) next_step = static_cast<std::int64_t>(std::ceil(e.time() / dt - 1e-9));
  auto w = std::make_unique<TrajectoryWriter>(dir / "trajectory.h5", e, meta, resume ? frames : -1);
  TrajectoryWriter* tw = w.get();
  e.add_periodic(
      0.0, dt,
      [tw, &frames, &next_step](Engine& en) {
        tw->append(en, next_step);
        ++next_step;
        frames = tw->frames();
      },
      static_cast<std::uint64_t>(next_step));
  return w;
}

std::int64_t trajectory_frames(const std::filesystem::path& path) {
  h5::quiet_errors();
  const std::string p = path.string();
  if (H5Fis_hdf5(p.c_str()) <= 0) fail(p, "missing or not an HDF5 file");
  Handle f(need(H5Fopen(p.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT), p, "open it"), H5Fclose);
  Handle d(need(H5Dopen2(f.id, "particles/all/position/value", H5P_DEFAULT), p,
                "find particles/all/position/value (not an H5MD trajectory of granshock's layout)"),
           H5Dclose);
  const auto dims = dims_of(d.id);
  if (dims.size() != 3 || dims[2] != 3)
    fail(p, "particles/all/position/value is not [frames][N][3]");
  return static_cast<std::int64_t>(dims[0]);
}

TrajectoryFrame read_trajectory_frame(const std::filesystem::path& path, std::int64_t k) {
  h5::quiet_errors();
  const std::string p = path.string();
  const std::int64_t n = trajectory_frames(path);
  if (k < 0 || k >= n) fail(p, fmt::format("has {} frames, frame {} asked for", n, k));
  Handle f(need(H5Fopen(p.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT), p, "open it"), H5Fclose);
  auto open = [&](const char* name) {
    return need(H5Dopen2(f.id, (std::string(kGroup) + "/" + name).c_str(), H5P_DEFAULT), p,
                std::string("find ") + name);
  };
  Handle pos(open("position/value"), H5Dclose), vel(open("velocity/value"), H5Dclose),
      spin(open("angular_velocity/value"), H5Dclose), ids(open("id/value"), H5Dclose),
      st(open("position/step"), H5Dclose), tm(open("position/time"), H5Dclose);
  const hsize_t w = dims_of(pos.id)[1];
  std::vector<double> r(3 * w), v(3 * w), s(3 * w);
  std::vector<std::int64_t> id(w);
  TrajectoryFrame fr;
  read_row(pos.id, H5T_NATIVE_DOUBLE, k, {w, 3}, r.data(), p);
  read_row(vel.id, H5T_NATIVE_DOUBLE, k, {w, 3}, v.data(), p);
  read_row(spin.id, H5T_NATIVE_DOUBLE, k, {w, 3}, s.data(), p);
  read_row(ids.id, H5T_NATIVE_INT64, k, {w}, id.data(), p);
  read_row(st.id, H5T_NATIVE_INT64, k, {}, &fr.step, p);
  read_row(tm.id, H5T_NATIVE_DOUBLE, k, {}, &fr.time, p);
  for (std::size_t i = 0; i < w; ++i) {
    if (id[i] < 0) continue;
    fr.id.push_back(id[i]);
    fr.r.push_back({r[3 * i], r[3 * i + 1], r[3 * i + 2]});
    fr.v.push_back({v[3 * i], v[3 * i + 1], v[3 * i + 2]});
    fr.w.push_back({s[3 * i], s[3 * i + 1], s[3 * i + 2]});
  }
  return fr;
}

}  // namespace granshock::md
