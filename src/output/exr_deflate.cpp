#include "output/exr_deflate.h"

#include <half.h>
#include <immintrin.h>
#include <libdeflate.h>
#include <openexr.h>
#include <tbb/enumerable_thread_specific.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include <algorithm>
#include <cstring>
#include <memory>
#include <thread>

#include "util/cpu.h"
#include "util/error.h"
#include "util/memory.h"

namespace lumina {

namespace {

int rowsPerChunk(ExrCompression c) {
  return c == ExrCompression::Zip ? 16 : 1;  // EXR's block heights: zip 16, zips and none 1
}

// The message of OpenEXR's last error on a context, kept for the InputError.
void keepError(exr_const_context_t ctxt, exr_result_t code, const char* msg) {
  void* user = nullptr;
  if (exr_get_user_data(ctxt, &user) == EXR_ERR_SUCCESS && user)
    *static_cast<std::string*>(user) = msg ? msg : exr_get_default_error_message(code);
}

// One write context, finished (and its file closed) however the write ends.
struct Writer {
  exr_context_t ctxt = nullptr;
  std::string error;
  ~Writer() {
    if (ctxt) exr_finish(&ctxt);
  }
  void check(exr_result_t r, const char* what) const {
    if (r != EXR_ERR_SUCCESS)
      throw std::runtime_error(std::string(what) + ": " + (error.empty() ? exr_get_default_error_message(r) : error));
  }
};

void addAttribute(Writer& w, const ExrAttribute& a) {
  struct Add {
    Writer& w;
    const char* name;
    void operator()(const std::string& v) const {
      w.check(exr_attr_set_string(w.ctxt, 0, name, v.c_str()), "attribute");
    }
    void operator()(int v) const { w.check(exr_attr_set_int(w.ctxt, 0, name, v), "attribute"); }
    void operator()(float v) const { w.check(exr_attr_set_float(w.ctxt, 0, name, v), "attribute"); }
    void operator()(const Matrix44f& v) const {
      exr_attr_m44f_t m;
      std::memcpy(m.m, v.m, sizeof m.m);
      w.check(exr_attr_set_m44f(w.ctxt, 0, name, &m), "attribute");
    }
  };
  std::visit(Add{w, a.name.c_str()}, a.value);
}

// A thread's libdeflate compressor, made on its first block of the write.
struct Compressor {
  libdeflate_compressor* c = nullptr;
  Compressor() = default;
  Compressor(const Compressor&) = delete;
  ~Compressor() { libdeflate_free_compressor(c); }
};

// F16C's conversion, 8 lanes at a time where the floats are contiguous.
[[gnu::target("f16c")]] void halvesF16c(const float* src, size_t stride, size_t n, unsigned char* out) {
  size_t x = 0;
  if (stride == 1) {
    for (; x + 8 <= n; x += 8)
      _mm_storeu_si128(reinterpret_cast<__m128i*>(out + 2 * x),
                       _mm256_cvtps_ph(_mm256_loadu_ps(src + x), _MM_FROUND_TO_NEAREST_INT));
  } else {
    for (; x + 4 <= n; x += 4) {
      const float* p = src + x * stride;
      const __m128 v = _mm_setr_ps(p[0], p[stride], p[2 * stride], p[3 * stride]);
      _mm_storel_epi64(reinterpret_cast<__m128i*>(out + 2 * x), _mm_cvtps_ph(v, _MM_FROUND_TO_NEAREST_INT));
    }
  }
  for (; x < n; ++x) {
    const uint16_t bits = half(src[x * stride]).bits();
    std::memcpy(out + 2 * x, &bits, 2);
  }
}

}  // namespace

void floatsToHalves(const float* src, size_t stride, size_t n, unsigned char* out) {
  if (cpuHasF16c()) return halvesF16c(src, stride, n, out);
  for (size_t x = 0; x < n; ++x) {
    const uint16_t bits = half(src[x * stride]).bits();
    std::memcpy(out + 2 * x, &bits, 2);
  }
}

namespace {

// Scanlines [row, row + rows) of the data window (rows counted from its top), in EXR's
// block layout: line by line, each channel's pixels in the channels' (name) order.
size_t packBlock(const std::vector<const ExrChannel*>& channels, size_t w, size_t row, int rows, unsigned char* out) {
  unsigned char* at = out;
  for (int r = 0; r < rows; ++r)
    for (const ExrChannel* c : channels) {
      const float* src = c->base + (row + size_t(r)) * w * c->stride;
      if (c->type == ExrType::Float) {
        for (size_t x = 0; x < w; ++x, at += 4) std::memcpy(at, src + x * c->stride, 4);
      } else {
        floatsToHalves(src, c->stride, w, at);
        at += 2 * w;
      }
    }
  return size_t(at - out);
}

}  // namespace

bool deflateWrites(ExrCompression c) {
  return c == ExrCompression::Zip || c == ExrCompression::Zips || c == ExrCompression::None;
}

void zipPredict(const unsigned char* raw, size_t n, unsigned char* out) {
  // The split: even bytes to the first half, odd to the second, 32 bytes at a time.
  unsigned char* even = out;
  unsigned char* odd = out + (n + 1) / 2;
  const __m128i low = _mm_set1_epi16(0x00ff);
  size_t i = 0;
  for (; i + 32 <= n; i += 32, even += 16, odd += 16) {
    const __m128i a = _mm_loadu_si128(reinterpret_cast<const __m128i*>(raw + i));
    const __m128i b = _mm_loadu_si128(reinterpret_cast<const __m128i*>(raw + i + 16));
    _mm_storeu_si128(reinterpret_cast<__m128i*>(even), _mm_packus_epi16(_mm_and_si128(a, low), _mm_and_si128(b, low)));
    _mm_storeu_si128(reinterpret_cast<__m128i*>(odd), _mm_packus_epi16(_mm_srli_epi16(a, 8), _mm_srli_epi16(b, 8)));
  }
  for (; i < n; ++i) (i % 2 ? *odd++ : *even++) = raw[i];
  // The prediction, out[j] - out[j - 1] + 128 (mod 256), from the top down so that each
  // block still reads the bytes below it unchanged.
  const __m128i bias = _mm_set1_epi8(char(0x80));
  size_t j = n;
  for (; j >= 17; j -= 16) {
    const __m128i v = _mm_loadu_si128(reinterpret_cast<const __m128i*>(out + j - 16));
    const __m128i p = _mm_loadu_si128(reinterpret_cast<const __m128i*>(out + j - 17));
    _mm_storeu_si128(reinterpret_cast<__m128i*>(out + j - 16), _mm_add_epi8(_mm_sub_epi8(v, p), bias));
  }
  for (size_t k = j; k-- > 1;) out[k] = static_cast<unsigned char>(out[k] - out[k - 1] + 128);
}

void writeExrDeflate(const std::string& path, const ExrLayout& layout, const std::vector<ExrChannel>& channels) {
  try {
    Writer w;
    exr_context_initializer_t init = EXR_DEFAULT_CONTEXT_INITIALIZER;
    init.error_handler_fn = keepError;
    init.user_data = &w.error;
    w.check(exr_start_write(&w.ctxt, path.c_str(), EXR_WRITE_FILE_DIRECTLY, &init), "create");
    int part = 0;
    w.check(exr_add_part(w.ctxt, nullptr, EXR_STORAGE_SCANLINE, &part), "part");
    const PixelBounds& dw = layout.dataWindow;
    // The core's vectors are unions (x, y or an array): set by member.
    const auto box = [](int x0, int y0, int x1, int y1) {
      exr_attr_box2i_t b;
      b.min.x = x0, b.min.y = y0, b.max.x = x1, b.max.y = y1;
      return b;
    };
    const exr_attr_box2i_t display = box(0, 0, layout.frameWidth - 1, layout.frameHeight - 1);
    const exr_attr_box2i_t data = box(dw.x0, dw.y0, dw.x1 - 1, dw.y1 - 1);
    exr_attr_v2f_t centre;
    centre.x = centre.y = 0.f;
    const exr_compression_t compression = exr_compression_t(int(layout.compression));  // the same numbering
    w.check(exr_initialize_required_attr(w.ctxt, part, &display, &data, 1.f, &centre, 1.f, EXR_LINEORDER_INCREASING_Y,
                                         compression),
            "header");
    // The file's channel list is sorted by name, and so are the blocks' channels.
    std::vector<const ExrChannel*> sorted;
    for (const ExrChannel& c : channels) sorted.push_back(&c);
    std::sort(sorted.begin(), sorted.end(), [](const ExrChannel* a, const ExrChannel* b) { return a->name < b->name; });
    size_t pixelBytes = 0;
    for (const ExrChannel* c : sorted) {
      const bool isHalf = c->type == ExrType::Half;
      w.check(exr_add_channel(w.ctxt, part, c->name.c_str(), isHalf ? EXR_PIXEL_HALF : EXR_PIXEL_FLOAT,
                              isHalf ? EXR_PERCEPTUALLY_LOGARITHMIC : EXR_PERCEPTUALLY_LINEAR, 1, 1),
              "channel");
      pixelBytes += isHalf ? 2 : 4;
    }
    // The attributes OpenEXR's core writes itself from the part (a file merged from
    // crops carries them over from its inputs).
    for (const ExrAttribute& a : layout.attributes)
      if (a.name != "type" && a.name != "name" && a.name != "chunkCount" && a.name != "version") addAttribute(w, a);
    if (layout.compression != ExrCompression::None)
      w.check(exr_set_zip_compression_level(w.ctxt, part, layout.zipLevel), "zip level");
    w.check(exr_write_header(w.ctxt), "header");

    // Blocks are packed and compressed in parallel, a band at a time, then written in
    // order (scanline files list their blocks in increasing y).
    const size_t width = size_t(dw.width());
    const int chunkRows = rowsPerChunk(layout.compression);
    const size_t chunks = (size_t(dw.height()) + size_t(chunkRows) - 1) / size_t(chunkRows);
    const size_t rawBytes = size_t(chunkRows) * width * pixelBytes;
    const int threads = layout.threads > 0 ? layout.threads : int(std::max(1u, std::thread::hardware_concurrency()));
    // Two blocks per thread and band: enough to keep every thread busy, and few fresh
    // pages. The band's buffers are new memory, which this machine's hypervisor backs only
    // on each page's first write, a fault per 4 KB page (populateForWrite cannot spare
    // them); the later bands reuse the pages. Bands of 8 blocks a thread faulted in 3.2 MB
    // for the showcase's default output, and its write took 12.0 ms against 9.5 ms now
    // (docs/benchmarks.md, round 16).
    const size_t band = std::min(chunks, size_t(2 * threads));
    const bool deflate = layout.compression != ExrCompression::None;
    tbb::enumerable_thread_specific<Compressor> compressors;
    // Each block's raw bytes, then its compressed ones in the same place; the predicted
    // bytes in between go to `predicted` (deflate only).
    std::unique_ptr<unsigned char[]> raw(new unsigned char[band * rawBytes]);
    std::unique_ptr<unsigned char[]> predicted(deflate ? new unsigned char[band * rawBytes] : nullptr);
    populateForWrite(raw.get(), band * rawBytes);  // a fault per page costs as much as deflate here
    if (deflate) populateForWrite(predicted.get(), band * rawBytes);
    std::unique_ptr<size_t[]> sizes(new size_t[band]);
    tbb::task_arena arena(threads);
    for (size_t first = 0; first < chunks; first += band) {
      const size_t count = std::min(band, chunks - first);
      arena.execute([&] {
        tbb::parallel_for(size_t(0), count, [&](size_t k) {
          const size_t row = (first + k) * size_t(chunkRows);
          const int rows = int(std::min<size_t>(size_t(chunkRows), size_t(dw.height()) - row));
          unsigned char* in = raw.get() + k * rawBytes;
          const size_t n = packBlock(sorted, width, row, rows, in);
          sizes[k] = n;
          if (!deflate) return;
          Compressor& c = compressors.local();
          if (!c.c) c.c = libdeflate_alloc_compressor(std::clamp(layout.zipLevel, 1, 12));
          if (!c.c) throw std::bad_alloc();
          unsigned char* p = predicted.get() + k * rawBytes;
          zipPredict(in, n, p);
          // Compressed over the raw bytes, at most as many: EXR keeps a block raw when
          // compression does not make it smaller.
          const size_t z = libdeflate_zlib_compress(c.c, p, n, in, n);
          if (z > 0 && z < n) {
            sizes[k] = z;
          } else {
            packBlock(sorted, width, row, rows, in);  // the raw block again: `in` was overwritten
            sizes[k] = n;
          }
        });
      });
      for (size_t k = 0; k < count; ++k)
        w.check(exr_write_scanline_chunk(w.ctxt, part, dw.y0 + int((first + k) * size_t(chunkRows)),
                                         raw.get() + k * rawBytes, sizes[k]),
                "write");
    }
    const exr_result_t done = exr_finish(&w.ctxt);
    w.ctxt = nullptr;
    w.check(done, "finish");
  } catch (const std::exception& e) {
    throw InputError(path, std::string("cannot write EXR: ") + e.what());
  }
}

}  // namespace lumina
