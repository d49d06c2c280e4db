// SPDX-License-Identifier: MIT
// libFuzzer target for the readers of granshock's HDF5 files: fields.h5 (read_fields, the raw sums
// of fields --merge), tracks.h5 (read_tracks) and snapshot/checkpoint.h5 (read_state).
//
// Raw bytes are a poor input here: HDF5 itself does not survive malformed metadata (a bit flip in
// an object header can crash the library, which is why checkpoints and snapshots carry a digest,
// h5::File::Mode::truncate_digest). What a reader must survive is a well-formed HDF5 file with the
// wrong content: a file from another program, an old version, or one made by hand with h5py. So
// the input is a recipe. Its first byte picks the kind of file; then, item by item, the valid file
// of that kind (every dataset and attribute the reader looks for) is written with each item kept,
// left out, given another type (string, float32, int8, a variable-length UTF-8 string), another
// shape, a huge declared size (chunked and never written, so the file stays small), or special
// values (NaN, inf, -0, 1e308, 2^62, negative counts). The readers, and what the CLI does next with
// their result (a profile, a merge, the finalised fields), must then return or throw
// granshock::Error: never crash, hang, leak or allocate without bound. Built and run for a bounded
// time by tests/fuzz/run_fuzz.sh (target h5).
#include <fuzzer/FuzzedDataProvider.h>
#include <hdf5.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstdint>
#include <limits>
#include <string>
#include <vector>

#include "core/error.hpp"
#include "core/h5.hpp"
#include "fields/analysis.hpp"
#include "fields/merge.hpp"
#include "md/state_io.hpp"
#include "track/tracking.hpp"

namespace {

using namespace granshock;

enum class Mut { keep, omit, other_type, other_shape, huge, special };

class Recipe {
 public:
  Recipe(FuzzedDataProvider& p, hid_t file) : p_(p), file_(file) {}

  Mut pick() {
    const auto b = p_.ConsumeIntegral<std::uint8_t>();
    if (b < 150) return Mut::keep;
    if (b < 175) return Mut::omit;
    if (b < 200) return Mut::other_type;
    if (b < 220) return Mut::other_shape;
    if (b < 230) return Mut::huge;
    return Mut::special;
  }

  double special() {
    static const double v[] = {std::numeric_limits<double>::quiet_NaN(),
                               std::numeric_limits<double>::infinity(),
                               -std::numeric_limits<double>::infinity(),
                               -0.0,
                               1e308,
                               -1e308,
                               4.611686018427388e18,
                               -1.0,
                               0.0,
                               1e-320,
                               2147483648.0,
                               -2147483649.0};
    return v[p_.ConsumeIntegralInRange<std::size_t>(0, sizeof v / sizeof v[0] - 1)];
  }

  void group(const std::string& name) {
    if (H5Lexists(file_, name.c_str(), H5P_DEFAULT) > 0) return;
    hid_t g = H5Gcreate2(file_, name.c_str(), H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
    if (g >= 0) H5Gclose(g);
  }

  /// A dataset of `dims` whose values are value(i), as doubles, int64 or uint64 (`type`), then
  /// mutated. `units`: a units attribute, when not empty.
  template <class F>
  void dataset(const std::string& name, std::vector<hsize_t> dims, hid_t type, F value,
               const std::string& units = "") {
    Mut m = pick();
    if (m == Mut::omit) return;
    hid_t mem = type, file_type = type;
    if (m == Mut::other_type) {
      const int k = p_.ConsumeIntegralInRange(0, 3);
      if (k == 0) return string_dataset(name);
      file_type = k == 1 ? H5T_IEEE_F32LE : k == 2 ? H5T_STD_I8LE : H5T_STD_U64LE;
      mem = H5T_NATIVE_DOUBLE;
      type = H5T_NATIVE_DOUBLE;
    }
    if (m == Mut::other_shape) {
      dims.assign(p_.ConsumeIntegralInRange(0, 3), 0);
      for (auto& d : dims) d = p_.ConsumeIntegralInRange(0, 9);
    }
    if (m == Mut::huge) {  // declared, never written: 2^36 .. 2^62 elements in a file of a few kB
      std::vector<hsize_t> big(dims.empty() ? 1 : dims.size(), 1);
      big[0] = hsize_t{1} << p_.ConsumeIntegralInRange(36, 62);
      return declared_only(name, big, file_type);
    }
    std::size_t n = 1;
    for (auto d : dims) n *= d;
    std::vector<double> d(n);
    std::vector<std::int64_t> i64(n);
    for (std::size_t k = 0; k < n; ++k) {
      d[k] = (m == Mut::special && p_.ConsumeBool()) ? special() : value(k);
      i64[k] = std::isfinite(d[k]) && std::fabs(d[k]) < 9e18
                   ? static_cast<std::int64_t>(d[k])
                   : std::numeric_limits<std::int64_t>::min();
    }
    const bool is_int = type == H5T_NATIVE_INT64 || type == H5T_NATIVE_UINT64;
    hid_t space = dims.empty()
                      ? H5Screate(H5S_SCALAR)
                      : H5Screate_simple(static_cast<int>(dims.size()), dims.data(), nullptr);
    hid_t ds = H5Dcreate2(file_, name.c_str(), is_int ? type : file_type, space, H5P_DEFAULT,
                          H5P_DEFAULT, H5P_DEFAULT);
    if (ds >= 0) {
      if (n > 0)
        H5Dwrite(ds, mem, H5S_ALL, H5S_ALL, H5P_DEFAULT,
                 is_int ? static_cast<const void*>(i64.data()) : d.data());
      if (!units.empty()) attr_string(name, "units", units);
      H5Dclose(ds);
    }
    H5Sclose(space);
  }

  void attr_string(const std::string& obj, const std::string& name, const std::string& value) {
    Mut m = pick();
    if (m == Mut::omit) return;
    if (m == Mut::other_type || m == Mut::huge) return attr_number(obj, name, special(), false);
    std::string v = value;
    if (m == Mut::other_shape || m == Mut::special) v = p_.ConsumeRandomLengthString(96);
    write_string_attr(obj, name, v, p_.ConsumeBool());
  }

  void attr_number(const std::string& obj, const std::string& name, double value, bool is_int) {
    Mut m = pick();
    if (m == Mut::omit) return;
    if (m == Mut::other_type)
      return write_string_attr(obj, name, p_.ConsumeRandomLengthString(24), p_.ConsumeBool());
    if (m == Mut::special || m == Mut::other_shape || m == Mut::huge) value = special();
    hid_t o = H5Oopen(file_, obj.c_str(), H5P_DEFAULT);
    if (o < 0) return;
    hid_t space = H5Screate(H5S_SCALAR);
    const std::int64_t iv =
        std::isfinite(value) && std::fabs(value) < 9e18 ? static_cast<std::int64_t>(value) : -1;
    if (H5Aexists(o, name.c_str()) > 0) H5Adelete(o, name.c_str());
    hid_t a = H5Acreate2(o, name.c_str(), is_int ? H5T_STD_I64LE : H5T_IEEE_F64LE, space,
                         H5P_DEFAULT, H5P_DEFAULT);
    if (a >= 0) {
      H5Awrite(a, is_int ? H5T_NATIVE_INT64 : H5T_NATIVE_DOUBLE,
               is_int ? static_cast<const void*>(&iv) : &value);
      H5Aclose(a);
    }
    H5Sclose(space);
    H5Oclose(o);
  }

  FuzzedDataProvider& p() { return p_; }

 private:
  void write_string_attr(const std::string& obj, const std::string& name, const std::string& v,
                         bool variable_utf8) {
    hid_t o = H5Oopen(file_, obj.c_str(), H5P_DEFAULT);
    if (o < 0) return;
    hid_t t = H5Tcopy(H5T_C_S1);
    if (variable_utf8) {  // what h5py writes for a Python str
      H5Tset_size(t, H5T_VARIABLE);
      H5Tset_cset(t, H5T_CSET_UTF8);
    } else {
      H5Tset_size(t, v.empty() ? 1 : v.size());
    }
    hid_t space = H5Screate(H5S_SCALAR);
    if (H5Aexists(o, name.c_str()) > 0) H5Adelete(o, name.c_str());
    hid_t a = H5Acreate2(o, name.c_str(), t, space, H5P_DEFAULT, H5P_DEFAULT);
    if (a >= 0) {
      const char* c = v.c_str();
      H5Awrite(a, t, variable_utf8 ? static_cast<const void*>(&c) : c);
      H5Aclose(a);
    }
    H5Sclose(space);
    H5Tclose(t);
    H5Oclose(o);
  }

  void string_dataset(const std::string& name) {
    hid_t t = H5Tcopy(H5T_C_S1);
    H5Tset_size(t, 8);
    hsize_t n = 2;
    hid_t space = H5Screate_simple(1, &n, nullptr);
    hid_t ds = H5Dcreate2(file_, name.c_str(), t, space, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
    if (ds >= 0) {
      const char data[16] = "granshockfields";
      H5Dwrite(ds, t, H5S_ALL, H5S_ALL, H5P_DEFAULT, data);
      H5Dclose(ds);
    }
    H5Sclose(space);
    H5Tclose(t);
  }

  void declared_only(const std::string& name, const std::vector<hsize_t>& dims, hid_t type) {
    hid_t space = H5Screate_simple(static_cast<int>(dims.size()), dims.data(), nullptr);
    hid_t dcpl = H5Pcreate(H5P_DATASET_CREATE);
    std::vector<hsize_t> chunk(dims.size(), 1);
    chunk[0] = 1024;
    H5Pset_chunk(dcpl, static_cast<int>(chunk.size()), chunk.data());
    hid_t ds = H5Dcreate2(file_, name.c_str(), type, space, H5P_DEFAULT, dcpl, H5P_DEFAULT);
    if (ds >= 0) H5Dclose(ds);
    H5Pclose(dcpl);
    H5Sclose(space);
  }

  FuzzedDataProvider& p_;
  hid_t file_;
};

const std::string kWedgeToml =
    "[cell]\nwidth = 140.0\nheight = 320.0\ngap = 1.6\n[wedge]\nheight = 77.0\nhalf_angle_deg = "
    "30.0\n"
    "apex_x = 70.0\n";

void fields_file(Recipe& r, int nx, int ny) {
  auto& p = r.p();
  const double dx = p.ConsumeBool() ? 2.0 : p.ConsumeFloatingPoint<double>();
  r.dataset(
      "x", {hsize_t(nx)}, H5T_NATIVE_DOUBLE, [&](std::size_t i) { return -20.0 + (i + 0.5) * dx; },
      "sigma");
  r.dataset(
      "y", {hsize_t(ny)}, H5T_NATIVE_DOUBLE, [&](std::size_t i) { return -40.0 + (i + 0.5) * dx; },
      "sigma");
  const hsize_t g = hsize_t(nx) * hsize_t(ny);
  r.dataset("count", {hsize_t(ny), hsize_t(nx)}, H5T_NATIVE_DOUBLE,
            [](std::size_t i) { return double(i % 7); });
  for (const char* f :
       {"volume_fraction", "ux", "uy", "T", "mach", "solid", "T_stderr", "ux_stderr"})
    r.dataset(
        f, {hsize_t(ny), hsize_t(nx)}, H5T_NATIVE_DOUBLE,
        [](std::size_t i) { return 0.01 * double(i + 1); }, f[0] == 'T' ? "m^2/s^2" : "m/s");
  r.attr_string("/", "format", "granshock-fields-1");
  r.attr_string("/", "config", kWedgeToml);
  r.attr_string("/", "source", "fuzz");
  r.attr_number("/", "averaging_window_s", 1.0, false);
  r.attr_number("/", "samples", 10.0, false);
  if (p.ConsumeBool()) return;
  // the raw sums that fields --merge adds up
  const int blocks = p.ConsumeIntegralInRange(1, 4);
  r.group("raw");
  r.attr_number("raw", "blocks", blocks, true);
  r.attr_number("raw", "grid_x0", -20.0, false);
  r.attr_number("raw", "grid_y0", -40.0, false);
  r.attr_number("raw", "grid_dx", dx, false);
  r.attr_number("raw", "grid_dy", dx, false);
  for (const char* a : {"gap", "diameter", "mass", "restitution", "velocity_unit", "pressure_unit",
                        "sigma_m", "weight"})
    r.attr_number("raw", a, 1.0, false);
  r.dataset("raw/sums", {hsize_t(blocks) * fields::Accumulator::kQuantities, g}, H5T_NATIVE_DOUBLE,
            [](std::size_t i) { return double(i % 5); });
  r.dataset("raw/samples", {hsize_t(blocks)}, H5T_NATIVE_DOUBLE, [](std::size_t) { return 10.0; });
  r.dataset("raw/times", {hsize_t(blocks)}, H5T_NATIVE_DOUBLE, [](std::size_t) { return 0.1; });
  r.dataset("raw/solid", {hsize_t(ny), hsize_t(nx)}, H5T_NATIVE_DOUBLE,
            [](std::size_t i) { return double(i % 2); });
}

void tracks_file(Recipe& r, int rows) {
  const auto n = hsize_t(rows);
  r.dataset("frame", {n}, H5T_NATIVE_INT64, [](std::size_t i) { return double(i / 3); });
  r.dataset("id", {n}, H5T_NATIVE_INT64, [](std::size_t i) { return double(i % 3); });
  for (const char* d : {"x_px", "y_px", "x", "y", "vx", "vy", "mass", "size", "signal"})
    r.dataset(d, {n}, H5T_NATIVE_DOUBLE, [](std::size_t i) { return 1.0 + double(i % 11); });
  r.attr_string("/", "format", "granshock-tracks-1");
  r.attr_number("/", "frame_interval_s", 0.001, false);
  r.attr_number("/", "sigma_m", 0.0012, false);
  r.attr_string("/", "calibration", "[calibration]\npixel_size = 0.1\nsigma = 1.2\n");
}

void state_file(Recipe& r, int n) {
  const auto N = hsize_t(n);
  r.group("particles");
  r.group("engine");
  r.dataset(
      "particles/position", {N, 3}, H5T_NATIVE_DOUBLE,
      [](std::size_t i) { return 1.5 * double(i); }, "sigma");
  r.dataset("particles/velocity", {N, 3}, H5T_NATIVE_DOUBLE,
            [](std::size_t i) { return 0.1 * double(i); });
  r.dataset("particles/angular_velocity", {N, 3}, H5T_NATIVE_DOUBLE,
            [](std::size_t) { return 0.0; });
  r.dataset("particles/id", {N}, H5T_NATIVE_INT64, [](std::size_t i) { return double(i); });
  r.dataset("particles/counter", {N}, H5T_NATIVE_UINT64, [](std::size_t) { return 0.0; });
  r.dataset("particles/last_collision_time", {N}, H5T_NATIVE_DOUBLE,
            [](std::size_t) { return 0.0; });
  r.dataset("engine/removed_face", {6}, H5T_NATIVE_UINT64, [](std::size_t) { return 0.0; });
  r.attr_string("/", "format",
                r.p().ConsumeBool() ? "granshock-checkpoint-1" : "granshock-snapshot-1");
  r.attr_number("/", "time", 3.5, false);
  for (const char* a : {"events", "pair_collisions", "wall_collisions", "cell_crossings",
                        "stale_events", "system_events", "grazing", "inserted", "removed",
                        "virial_on", "virial_collisions", "virial_after"})
    r.attr_number("engine", a, 1.0, true);
  for (const char* a : {"dissipated", "wall_work", "wrap_correction", "inserted_energy",
                        "removed_energy", "virial_sum", "virial_start_time"})
    r.attr_number("engine", a, 0.5, false);
}

const std::string& scratch() {
  static const std::string p = "/tmp/granshock-h5-fuzz-" + std::to_string(getpid()) + ".h5";
  return p;
}

}  // namespace

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  H5Eset_auto2(H5E_DEFAULT, nullptr,
               nullptr);  // HDF5's own error stack printing: the readers report errors
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  FuzzedDataProvider p(data, size);
  const int kind = p.ConsumeIntegralInRange(0, 2);
  const int a = p.ConsumeIntegralInRange(0, 6), b = p.ConsumeIntegralInRange(0, 6);
  {
    hid_t file = H5Fcreate(scratch().c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT);
    if (file < 0) __builtin_trap();  // the scratch file must be writable: not the input's fault
    Recipe r(p, file);
    if (kind == 0) fields_file(r, a, b);
    if (kind == 1) tracks_file(r, a * 7 + b);
    if (kind == 2) state_file(r, a);
    H5Fclose(file);
  }
  // with GRANSHOCK_FUZZ_TALLY set, one line per input: the kind and whether its readers accepted it
  // (run_fuzz.sh checks that every reader both accepted and refused some inputs: a recipe that
  // never yields a valid file would test nothing but the first check)
  static const bool tally = std::getenv("GRANSHOCK_FUZZ_TALLY") != nullptr;
  try {
    if (kind == 0) {
      std::string config;
      fields::FieldSet fs = fields::read_fields(scratch(), &config);
      (void)fields::profile_csv(fs, -20, -40, 0, 0, 5);
      if (!fs.fields.empty()) (void)fields::streamline(fs, -15, -30, 0.5, 50);
      std::vector<fields::RawFields> raw{fields::read_raw(scratch())};
      fields::Accumulator m = fields::merge_by_input(raw);
      (void)m.finalize(raw[0].params);
    } else if (kind == 1) {
      track::Tracks t = track::read_tracks(scratch());
      track::compute_velocities(t, 0.5);
    } else {
      h5::File f(scratch(), h5::File::Mode::read);
      (void)md::read_state(f, p.ConsumeBool());
    }
    if (tally) std::fprintf(stderr, "tally kind=%d accepted\n", kind);
  } catch (const Error& e) {
    if (tally) std::fprintf(stderr, "tally kind=%d refused: %s\n", kind, e.what());
  }
  return 0;
}
