// SPDX-License-Identifier: MIT
/// @file Frame readers and the PNG writer (see image.hpp).
#include "track/image.hpp"

#include <fmt/format.h>
#include <glob.h>
#include <png.h>
#include <tiffio.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <iterator>

#include "core/error.hpp"
#include "core/resources.hpp"
#include "core/io.hpp"

namespace granshock::track {

namespace {

// A frame cannot hold more samples than its bytes can encode: deflate (PNG, TIFF) compresses at
// most ~1032:1, so a header declaring more is corrupt (and must not make us allocate gigabytes).
void check_declared_size(const std::string& where, double w, double h, int bits,
                         std::size_t file_bytes) {
  const double bytes = w * h * (bits / 8.0);
  if (bytes > 1100.0 * static_cast<double>(file_bytes) + 65536.0)
    throw IoError(fmt::format(
        "{}: declares {} x {} pixels of {} bits, more than its {} bytes can hold (corrupt or "
        "truncated)",
        where, w, h, bits, file_bytes));
}

// What a frame of w x h pixels costs through decoding and detection: the samples as decoded and
// as stored (2 + 2 B), the float copy, the blur's two passes, the boxcar's integer sums and the
// band pass (about 10 arrays of 4 B): 48 B per pixel, checked before the decoder allocates (a
// valid 249 kB PNG of 16000 x 16000 pixels asked for 6.3 GB and aborted under a memory cap).
void require_frame_memory(const std::string& where, double w, double h) {
  require_memory(48.0 * w * h, fmt::format("{} ({} x {} pixels)", where, w, h));
}

bool is_png(const std::uint8_t* d, std::size_t n) { return n >= 8 && png_sig_cmp(d, 0, 8) == 0; }
bool is_tiff(const std::uint8_t* d, std::size_t n) {
  return n >= 4 && ((d[0] == 'I' && d[1] == 'I' && d[2] == 42 && d[3] == 0) ||
                    (d[0] == 'M' && d[1] == 'M' && d[2] == 0 && d[3] == 42));
}

// The tEXt chunks ahead of the image data (keyword NUL value; the simplified API skips them). A
// chunk length past the end stops the walk; the decoder reports the damage.
std::vector<std::pair<std::string, std::string>> png_text_chunks(const std::uint8_t* d,
                                                                 std::size_t n) {
  std::vector<std::pair<std::string, std::string>> out;
  for (std::size_t at = 8; at + 12 <= n;) {
    const std::size_t len = (std::size_t{d[at]} << 24) | (std::size_t{d[at + 1]} << 16) |
                            (std::size_t{d[at + 2]} << 8) | d[at + 3];
    const std::string type(reinterpret_cast<const char*>(d + at + 4), 4);
    if (type == "IDAT" || len > n - at - 12) break;
    if (type == "tEXt") {
      const std::string body(reinterpret_cast<const char*>(d + at + 8), len);
      const auto nul = body.find('\0');
      if (nul != std::string::npos) out.emplace_back(body.substr(0, nul), body.substr(nul + 1));
    }
    at += 12 + len;
  }
  return out;
}

// ---- PNG from memory (libpng's simplified API, which reports errors without longjmp) ----------
Image decode_png(const std::uint8_t* data, std::size_t size, const std::string& name) {
  png_image im;
  std::memset(&im, 0, sizeof im);
  im.version = PNG_IMAGE_VERSION;
  if (!png_image_begin_read_from_memory(&im, data, size))
    throw IoError(fmt::format("'{}': not a readable PNG ({})", name, im.message));
  const bool gray = (im.format & PNG_FORMAT_FLAG_COLOR) == 0;
  // The stored bit depth is not exposed by the simplified API: read it from the IHDR chunk.
  const int depth = size > 24 ? data[24] : 0;
  if (!gray) {
    png_image_free(&im);
    throw IoError(fmt::format("'{}': expected a grayscale PNG, found a colour image", name));
  }
  if (depth != 8 && depth != 16) {
    png_image_free(&im);
    throw IoError(fmt::format(
        "'{}': expected an 8- or 16-bit grayscale PNG, found {} bits per sample", name, depth));
  }
  if (im.width == 0 || im.height == 0 || im.width > 65536 || im.height > 65536 ||
      static_cast<double>(im.width) * im.height > 1.0e9) {
    png_image_free(&im);
    throw IoError(fmt::format("'{}': unsupported PNG size {} x {}", name, im.width, im.height));
  }
  try {
    check_declared_size(fmt::format("'{}'", name), im.width, im.height, depth, size);
    require_frame_memory(fmt::format("'{}'", name), im.width, im.height);
  } catch (const Error&) {
    png_image_free(&im);
    throw;
  }
  Image out;
  out.width = static_cast<int>(im.width);
  out.height = static_cast<int>(im.height);
  out.bits = depth;
  out.text = png_text_chunks(data, size);
  const std::size_t n = static_cast<std::size_t>(im.width) * im.height;
  if (depth == 16) {
    im.format = PNG_FORMAT_LINEAR_Y;  // 16-bit linear: libpng leaves the samples as stored (no
                                      // gamma for gAMA-less files)
    std::vector<std::uint16_t> buf(n);
    if (!png_image_finish_read(&im, nullptr, buf.data(), 0, nullptr))
      throw IoError(fmt::format("'{}': truncated or corrupt PNG ({})", name, im.message));
    out.pixels.assign(buf.begin(), buf.end());
  } else {
    im.format = PNG_FORMAT_GRAY;
    std::vector<std::uint8_t> buf(n);
    if (!png_image_finish_read(&im, nullptr, buf.data(), 0, nullptr))
      throw IoError(fmt::format("'{}': truncated or corrupt PNG ({})", name, im.message));
    out.pixels.assign(buf.begin(), buf.end());
  }
  return out;
}

// ---- TIFF from memory (TIFFClientOpen over a byte buffer) -------------------------------------
struct MemFile {
  const std::uint8_t* data;
  std::size_t size, pos = 0;
};
tsize_t mem_read(thandle_t h, tdata_t buf, tsize_t n) {
  auto* m = static_cast<MemFile*>(h);
  const std::size_t k =
      std::min<std::size_t>(static_cast<std::size_t>(n), m->size - std::min(m->pos, m->size));
  std::memcpy(buf, m->data + m->pos, k);
  m->pos += k;
  return static_cast<tsize_t>(k);
}
tsize_t mem_write(thandle_t, tdata_t, tsize_t) { return 0; }
toff_t mem_seek(thandle_t h, toff_t off, int whence) {
  auto* m = static_cast<MemFile*>(h);
  const std::uint64_t base = whence == SEEK_SET ? 0 : whence == SEEK_CUR ? m->pos : m->size;
  m->pos = static_cast<std::size_t>(base + off);
  return m->pos;
}
int mem_close(thandle_t) { return 0; }
toff_t mem_size(thandle_t h) { return static_cast<MemFile*>(h)->size; }
int mem_map(thandle_t, tdata_t*, toff_t*) { return 0; }
void mem_unmap(thandle_t, tdata_t, toff_t) {}

thread_local std::string tiff_error;
void tiff_error_handler(const char* module, const char* fmt_s, va_list ap) {
  char buf[512];
  std::vsnprintf(buf, sizeof buf, fmt_s, ap);
  tiff_error = std::string(module ? module : "") + ": " + buf;
}
void tiff_warning_handler(const char*, const char*, va_list) {}

std::vector<Image> decode_tiff(const std::uint8_t* data, std::size_t size,
                               const std::string& name) {
  TIFFSetErrorHandler(tiff_error_handler);
  TIFFSetWarningHandler(tiff_warning_handler);
  tiff_error.clear();
  MemFile mf{data, size};
  TIFF* tif = TIFFClientOpen(name.c_str(), "rm", &mf, mem_read, mem_write, mem_seek, mem_close,
                             mem_size, mem_map, mem_unmap);
  if (!tif) throw IoError(fmt::format("'{}': not a readable TIFF ({})", name, tiff_error));
  struct Closer {
    TIFF* t;
    ~Closer() { TIFFClose(t); }
  } closer{tif};
  std::vector<Image> pages;
  int page = 0;
  do {
    std::uint32_t w = 0, h = 0;
    std::uint16_t bps = 0, spp = 1, fmt_s = SAMPLEFORMAT_UINT, planar = PLANARCONFIG_CONTIG;
    TIFFGetField(tif, TIFFTAG_IMAGEWIDTH, &w);
    TIFFGetField(tif, TIFFTAG_IMAGELENGTH, &h);
    TIFFGetFieldDefaulted(tif, TIFFTAG_BITSPERSAMPLE, &bps);
    TIFFGetFieldDefaulted(tif, TIFFTAG_SAMPLESPERPIXEL, &spp);
    TIFFGetFieldDefaulted(tif, TIFFTAG_SAMPLEFORMAT, &fmt_s);
    TIFFGetFieldDefaulted(tif, TIFFTAG_PLANARCONFIG, &planar);
    const std::string where = fmt::format("'{}' page {}", name, page);
    if (spp != 1)
      throw IoError(
          fmt::format("{}: expected a grayscale TIFF (1 sample per pixel), found {}", where, spp));
    if (bps != 8 && bps != 16)
      throw IoError(fmt::format("{}: expected 8 or 16 bits per sample, found {}", where, bps));
    if (fmt_s != SAMPLEFORMAT_UINT)
      throw IoError(fmt::format("{}: expected unsigned integer samples", where));
    if (w == 0 || h == 0 || w > 65536 || h > 65536 || static_cast<double>(w) * h > 1.0e9)
      throw IoError(fmt::format("{}: unsupported size {} x {}", where, w, h));
    check_declared_size(where, w, h, bps, size);
    require_frame_memory(where, w, h);
    if (TIFFIsTiled(tif))
      throw IoError(fmt::format("{}: tiled TIFFs are not supported (expected strips)", where));
    Image img;
    img.width = static_cast<int>(w);
    img.height = static_cast<int>(h);
    img.bits = bps;
    img.pixels.resize(static_cast<std::size_t>(w) * h);
    const tmsize_t line = TIFFScanlineSize(tif);
    if (line < static_cast<tmsize_t>(w * (bps / 8)))
      throw IoError(fmt::format("{}: inconsistent scanline size", where));
    std::vector<std::uint8_t> buf(static_cast<std::size_t>(line));
    for (std::uint32_t y = 0; y < h; ++y) {
      if (TIFFReadScanline(tif, buf.data(), y, 0) < 0)
        throw IoError(fmt::format("{}: truncated or corrupt at row {} ({})", where, y, tiff_error));
      float* row = img.pixels.data() + static_cast<std::size_t>(y) * w;
      if (bps == 8) {
        for (std::uint32_t x = 0; x < w; ++x) row[x] = buf[x];
      } else {
        for (std::uint32_t x = 0; x < w; ++x) {
          std::uint16_t v;
          std::memcpy(&v, buf.data() + 2 * x, 2);  // libtiff swaps to host order
          row[x] = v;
        }
      }
    }
    pages.push_back(std::move(img));
    ++page;
    if (page > 100000) throw IoError(fmt::format("'{}': more than 100000 pages", name));
  } while (TIFFReadDirectory(tif));
  return pages;
}

}  // namespace

std::vector<Image> decode_image(const std::uint8_t* data, std::size_t size,
                                const std::string& name) {
  if (is_png(data, size)) {
    std::vector<Image> one;
    one.push_back(decode_png(data, size, name));  // moved: an initializer list would copy the frame
    return one;
  }
  if (is_tiff(data, size)) return decode_tiff(data, size, name);
  throw IoError(fmt::format(
      "'{}': expected a PNG or TIFF image, found neither signature ({} bytes)", name, size));
}

std::vector<Image> read_image(const std::filesystem::path& path) {
  std::ifstream f(path, std::ios::binary | std::ios::ate);
  if (!f) throw IoError(fmt::format("frame '{}': cannot be opened", path.string()));
  const auto size = static_cast<std::size_t>(f.tellg());
  if (size == 0) throw IoError(fmt::format("frame '{}': empty file", path.string()));
  std::vector<std::uint8_t> bytes(size);
  f.seekg(0);
  if (!f.read(reinterpret_cast<char*>(bytes.data()), static_cast<std::streamsize>(size)))
    throw IoError(fmt::format("frame '{}': read error", path.string()));
  return decode_image(bytes.data(), bytes.size(), path.string());
}

namespace {
// The full libpng write API, for the compression level: frames of a noisy camera barely compress,
// and zlib's default level spends most of the render time for a few per cent of size.
void png_error_fn(png_structp png, png_const_charp msg) {
  *static_cast<std::string*>(png_get_error_ptr(png)) = msg;
  png_longjmp(png, 1);
}
void png_warning_fn(png_structp, png_const_charp) {}

bool write_png_file(FILE* fp, const Image& img, std::string& err) {
  png_structp png =
      png_create_write_struct(PNG_LIBPNG_VER_STRING, &err, png_error_fn, png_warning_fn);
  if (!png) return false;
  png_infop info = png_create_info_struct(png);
  const int bytes = img.bits == 16 ? 2 : 1;
  std::vector<std::uint8_t> row(static_cast<std::size_t>(img.width) * bytes);
  if (!info || setjmp(png_jmpbuf(png))) {
    png_destroy_write_struct(&png, info ? &info : nullptr);
    return false;
  }
  png_init_io(png, fp);
  png_set_compression_level(png, 1);
  png_set_filter(png, 0, PNG_FILTER_NONE);
  png_set_IHDR(png, info, static_cast<png_uint_32>(img.width), static_cast<png_uint_32>(img.height),
               img.bits, PNG_COLOR_TYPE_GRAY, PNG_INTERLACE_NONE, PNG_COMPRESSION_TYPE_DEFAULT,
               PNG_FILTER_TYPE_DEFAULT);
  std::vector<png_text> text(img.text.size());
  for (std::size_t i = 0; i < text.size(); ++i) {
    text[i].compression = PNG_TEXT_COMPRESSION_NONE;
    text[i].key = const_cast<char*>(img.text[i].first.c_str());
    text[i].text = const_cast<char*>(img.text[i].second.c_str());
  }
  if (!text.empty()) png_set_text(png, info, text.data(), static_cast<int>(text.size()));
  png_write_info(png, info);
  const long top = img.bits == 16 ? 65535L : 255L;
  for (int y = 0; y < img.height; ++y) {
    const float* src = img.pixels.data() + static_cast<std::size_t>(y) * img.width;
    for (int x = 0; x < img.width; ++x) {
      const long v = std::clamp(std::lround(src[x]), 0L, top);
      if (bytes == 2) {  // PNG stores 16-bit samples big-endian
        row[2 * x] = static_cast<std::uint8_t>(v >> 8);
        row[2 * x + 1] = static_cast<std::uint8_t>(v & 255);
      } else {
        row[x] = static_cast<std::uint8_t>(v);
      }
    }
    png_write_row(png, row.data());
  }
  png_write_end(png, nullptr);
  png_destroy_write_struct(&png, &info);
  return true;
}
}  // namespace

void write_png(const std::filesystem::path& path, const Image& img) {
  if (img.bits != 8 && img.bits != 16)
    throw IoError(fmt::format("'{}': can only write 8- or 16-bit PNGs, asked for {} bits",
                              path.string(), img.bits));
  AtomicPath ap(path);
  FILE* fp = std::fopen(ap.str().c_str(), "wb");
  if (!fp) throw IoError(fmt::format("'{}': cannot be created", path.string()));
  std::string err;
  const bool ok = write_png_file(fp, img, err);
  const bool closed = std::fclose(fp) == 0;
  if (!ok || !closed)
    throw IoError(fmt::format("'{}': cannot write PNG ({})", path.string(),
                              err.empty() ? "write error" : err));
  ap.commit();
}

std::vector<std::filesystem::path> expand_frame_args(const std::vector<std::string>& args) {
  namespace fs = std::filesystem;
  std::vector<fs::path> out;
  auto frame_ext = [](const fs::path& p) {
    std::string e = p.extension().string();
    std::transform(e.begin(), e.end(), e.begin(),
                   [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
    return e == ".png" || e == ".tif" || e == ".tiff";
  };
  for (const auto& a : args) {
    if (fs::is_directory(a)) {
      std::vector<fs::path> d;
      for (const auto& e : fs::directory_iterator(a))
        if (e.is_regular_file() && frame_ext(e.path())) d.push_back(e.path());
      if (d.empty())
        throw IoError(fmt::format("frames: directory '{}' holds no .png, .tif or .tiff files", a));
      std::sort(d.begin(), d.end());
      out.insert(out.end(), d.begin(), d.end());
    } else if (a.find_first_of("*?[") != std::string::npos) {
      glob_t g;
      const int rc = glob(a.c_str(), 0, nullptr, &g);
      if (rc != 0) {
        globfree(&g);
        throw IoError(fmt::format("frames: pattern '{}' matches no file", a));
      }
      std::vector<fs::path> d;
      for (std::size_t k = 0; k < g.gl_pathc; ++k) d.emplace_back(g.gl_pathv[k]);
      globfree(&g);
      std::sort(d.begin(), d.end());
      out.insert(out.end(), d.begin(), d.end());
    } else {
      if (!fs::exists(a)) throw IoError(fmt::format("frame '{}': no such file", a));
      out.emplace_back(a);
    }
  }
  if (out.empty()) throw IoError("frames: no frame files given");
  return out;
}

}  // namespace granshock::track
