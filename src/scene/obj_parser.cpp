#include "scene/obj_parser.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <tbb/enumerable_thread_specific.h>
#include <tbb/parallel_for.h>
#include <unistd.h>

#include <charconv>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <memory>
#include <type_traits>

#include "scene/obj_builder.h"
#include "util/decimal.h"
#include "util/memory.h"
#include "util/progress.h"

namespace lumina {

namespace {

// An index as written in a face: absolute (0-based) or relative to the chunk's start
// (negative OBJ indices), resolved once every chunk's vertex count is known.
constexpr uint32_t kRelative = 0x80000000u;
// A corner naming no vn or vt: the one absolute value `index` never gives (every
// relative one, -1 included, has kRelative set).
constexpr uint32_t kNone = kRelative - 1;

// Zero bytes after each chunk's text, so that numbers can be read 8 bytes at a time up to
// its last byte (util/decimal.h's digitRun8).
constexpr size_t kChunkPadding = 8;

struct ChunkError {
  size_t line = 0;  // within the chunk, 1-based
  std::string message;
};

struct Chunk {
  size_t begin = 0, end = 0;  // byte range
  size_t lines = 0;
  std::vector<float> positions, normals;  // xyz triples
  std::vector<float> uvs;                 // uv pairs
  std::vector<uint32_t> v;                // per triangle corner
  std::vector<uint32_t> vn, vt;           // each empty until a corner names a vn (vt), then parallel to v
  bool anyCornerWithNormal = false;       // vn is kept (parallel to v) from the first corner naming one
  bool anyVt = false;                                  // vt is kept (parallel to v) from the first corner naming one
  std::vector<std::pair<size_t, std::string>> usemtl;  // (first triangle in chunk, name)
  std::vector<std::pair<size_t, std::string>> groups;  // o and g lines, the same way
  MtllibLines mtllibs;                                 // line within the chunk, name
  std::vector<ChunkError> warnings;
  ChunkError error;  // first error, if any
  bool failed = false;
};

// What separates a line's tokens (a CR is trailing whitespace; see parse()).
inline bool blank(char c) {
  return c == ' ' || c == '\t' || c == '\r';
}
inline const char* skipSpace(const char* p, const char* end) {
  while (p < end && blank(*p)) ++p;
  return p;
}
inline const char* tokenEnd(const char* p, const char* end) {
  while (p < end && !blank(*p)) ++p;
  return p;
}

class ChunkParser {
 public:
  ChunkParser(Chunk& c, const Vec3d& anchor) : c_(c), anchor_(anchor) {}

  // text[size, size + kChunkPadding) must be readable and text[size] not a digit: the
  // numbers are read 8 bytes at a time (digitRun8), and a line's last number may end at
  // the chunk's end.
  void parse(const char* text, size_t size) {
    bytes_ = size;
    const char* p = text;
    const char* end = text + size;
    // A lone '\r' ends a line too, as in tinyobjloader (getObjLine); the '\r' of "\r\n"
    // is trailing whitespace. Chunks split after '\n', so "\r\n" is never cut in two.
    const bool anyCr = size > 0 && std::memchr(text, '\r', size) != nullptr;
    while (p < end && !c_.failed) {
      const char* eol = static_cast<const char*>(std::memchr(p, '\n', size_t(end - p)));
      if (!eol) eol = end;
      if (anyCr) {
        const char* cr = static_cast<const char*>(std::memchr(p, '\r', size_t(eol - p)));
        if (cr && cr + 1 < eol) eol = cr;
      }
      ++c_.lines;
      line(p, eol);
      p = eol + 1;
    }
  }

 private:
  void fail(const std::string& message) {
    if (c_.failed) return;
    c_.failed = true;
    c_.error = {c_.lines, message};
  }

  template <typename Real>
  bool number(const char*& p, const char* end, Real& out, const char* key) {
    p = skipSpace(p, end);
    if (p == end) {
      fail(std::string("'") + key + "' line has too few coordinates");
      return false;
    }
    if constexpr (std::is_same_v<Real, double>) {
      // Finite, at most 15 digits, and the whole token: what a space (or the line's end) follows.
      const char* q = paddedDecimalPrefix(p, end, out);
      if (q && (q == end || blank(*q))) {
        p = q;
        return true;
      }
    }
    const char* te = tokenEnd(p, end);
    const auto r = std::from_chars(p, te, out);
    if (r.ec == std::errc::result_out_of_range) {
      fail(std::string("'") + key + "' coordinate \"" + std::string(p, te) + "\" is not a finite number");
      return false;
    }
    if (r.ec != std::errc() || r.ptr != te || !std::isfinite(out)) {
      const std::string token(p, te);
      fail(std::string("'") + key + "' coordinate \"" + token + "\" is not a finite number");
      return false;
    }
    p = te;
    return true;
  }

  void vec3(const char* p, const char* end, std::vector<float>& out, PopulateAhead& ahead, const char* key) {
    // "v 1 2 3\n" is the shortest vertex line: at most 3 floats per 8 bytes. Reserving
    // that bound costs address space only, and the vector never reallocates (each
    // reallocation of a multi-megabyte buffer faults every page in again).
    if (out.capacity() == 0) out.reserve(bytes_ * 3 / 8 + 3);
    float x, y, z;
    if (number(p, end, x, key) && number(p, end, y, key) && number(p, end, z, key)) append3(out, x, y, z);
    ahead(out);
  }

  // A position: read in double, stored as its float offset from the file's anchor.
  void position(const char* p, const char* end) {
    std::vector<float>& out = c_.positions;
    if (out.capacity() == 0) out.reserve(bytes_ * 3 / 8 + 3);
    double x, y, z;
    if (number(p, end, x, "v") && number(p, end, y, "v") && number(p, end, z, "v")) {
      const float d[3] = {float(x - anchor_.x), float(y - anchor_.y), float(z - anchor_.z)};
      if (!std::isfinite(d[0]) || !std::isfinite(d[1]) || !std::isfinite(d[2])) {
        fail("'v' coordinate out of single-precision range from the file's first vertex");
        return;
      }
      append3(out, d[0], d[1], d[2]);
    }
    aheadPositions_(out);
  }

  // "vt u [v [w]]": v defaults to 0, w is not used.
  void vt(const char* p, const char* end) {
    float u, v = 0.f, w;
    if (!number(p, end, u, "vt")) return;
    if (skipSpace(p, end) < end && !number(p, end, v, "vt")) return;
    if (skipSpace(p, end) < end && !number(p, end, w, "vt")) return;
    c_.uvs.push_back(u);
    c_.uvs.push_back(v);
  }

  // One index field of a corner; count is the number of elements seen so far in this chunk.
  bool index(const char*& p, const char* end, size_t count, uint32_t& out) {
    // Up to 9 plain digits (nearly every index) in a loop of their own: what from_chars
    // gives them, without its sign and overflow handling, which the rest go through.
    // Under 8 digits at once (digitRun8: the text is padded, see parse()), 8 or 9 in a loop.
    uint32_t digits = 0;
    const int run = digitRun8(p, digits);
    const char* q = p + run;
    if (run == 8) {
      const char* stop = end - p > 9 ? p + 9 : end;
      for (q = p, digits = 0; q < stop && unsigned(*q - '0') < 10u;) digits = digits * 10u + uint32_t(*q++ - '0');
    }
    if (q > p && (q == end || unsigned(*q - '0') >= 10u)) {
      p = q;
      if (digits == 0) {
        fail("face index 0 is not allowed (OBJ indices start at 1)");
        return false;
      }
      out = digits - 1;
      return true;
    }
    long long v = 0;
    const auto r = std::from_chars(p, end, v);
    if (r.ec != std::errc()) {
      fail("face has a malformed index");
      return false;
    }
    p = r.ptr;
    if (v == 0) {
      fail("face index 0 is not allowed (OBJ indices start at 1)");
      return false;
    }
    if (v > 0) {
      if (v > (long long)(kRelative - 1)) {  // so that v - 1 is below kNone
        fail("face index too large");
        return false;
      }
      out = uint32_t(v - 1);
    } else {
      // The offset is stored in 31 bits (two's complement, [-2^30, 2^30)); the limit is on
      // the index as written, so that it does not depend on where the chunks start.
      if (v < -(long long)(kRelative >> 1)) {
        fail("face index too large");
        return false;
      }
      const long long local = (long long)count + v;  // relative to this chunk's start
      // Stored as an offset from the chunk's start; negative locals reach into earlier chunks.
      out = kRelative | (uint32_t(int32_t(local)) & ~kRelative);
    }
    return true;
  }

  void face(const char* p, const char* end) {
    uint32_t cv[256], cn[256], ct[256];
    int n = 0;
    while (true) {
      p = skipSpace(p, end);
      if (p >= end) break;
      if (n == 255) {  // tinyobjloader's limit (obj_tinyobj.cpp), so both parsers take the same faces
        fail("face has more than 255 vertices");
        return;
      }
      uint32_t vi, ni = kNone, ti = kNone;
      if (!index(p, end, c_.positions.size() / 3, vi)) return;
      if (p < end && *p == '/') {
        ++p;
        if (p < end && *p != '/') {
          if (!index(p, end, c_.uvs.size() / 2, ti)) return;
        }
        if (p < end && *p == '/') {
          ++p;
          if (!index(p, end, c_.normals.size() / 3, ni)) return;
        }
      }
      if (p < end && !blank(*p)) {
        fail("face has a malformed index");
        return;
      }
      cv[n] = vi;
      cn[n] = ni;
      ct[n] = ti;
      ++n;
    }
    if (n < 3) {
      c_.warnings.push_back({c_.lines, "face with " + std::to_string(n) + " vertices skipped"});
      return;
    }
    bool withUv = false, withNormal = false;
    for (int k = 0; k < n; ++k) {
      withNormal = withNormal || cn[k] != kNone;
      withUv = withUv || ct[k] != kNone;
    }
    // "f 1 2 3\n" gives 3 corners in 8 bytes and each further " 4" 3 more in 2 bytes:
    // at most 1.5 corners per byte (address space only, as in vec3).
    const size_t maxCorners = bytes_ * 3 / 2 + 3;
    if (c_.v.capacity() == 0) c_.v.reserve(maxCorners);
    // Files without normals or texture coordinates keep no per-corner array for them
    // (a 10M-triangle file without normals wrote, and held, 120 MB of "none").
    if (withNormal && !c_.anyCornerWithNormal) {
      c_.vn.reserve(maxCorners);
      c_.vn.assign(c_.v.size(), kNone);
      c_.anyCornerWithNormal = true;
    }
    if (withUv && !c_.anyVt) {
      c_.vt.assign(c_.v.size(), kNone);
      c_.anyVt = true;
    }
    fanTriangles(cv, size_t(n), c_.v);
    if (c_.anyCornerWithNormal) fanTriangles(cn, size_t(n), c_.vn);
    if (c_.anyVt) fanTriangles(ct, size_t(n), c_.vt);
    aheadV_(c_.v);
    if (c_.anyCornerWithNormal) aheadVn_(c_.vn);
  }

  void line(const char* p, const char* end) {
    p = skipSpace(p, end);
    if (p >= end || *p == '#') return;
    const char* ke = tokenEnd(p, end);
    const size_t len = size_t(ke - p);
    if (len == 1 && *p == 'v') return position(ke, end);
    if (len == 1 && *p == 'f') return face(ke, end);
    if (len == 2 && p[0] == 'v' && p[1] == 'n') return vec3(ke, end, c_.normals, aheadNormals_, "vn");
    if (len == 2 && p[0] == 'v' && p[1] == 't') return vt(ke, end);
    if (len == 6 && std::memcmp(p, "usemtl", 6) == 0) {
      const char* a = skipSpace(ke, end);
      c_.usemtl.emplace_back(c_.v.size() / 3, std::string(a, tokenEnd(a, end)));
      return;
    }
    if (len == 6 && std::memcmp(p, "mtllib", 6) == 0) {
      const char* a = skipSpace(ke, end);
      while (a < end) {
        const char* e = tokenEnd(a, end);
        c_.mtllibs.emplace_back(c_.lines, std::string(a, e));
        a = skipSpace(e, end);
      }
    }
    if (len == 1 && (*p == 'o' || *p == 'g')) {
      // Every name on the line, one space apart ("g a b" is in groups a and b; "g" alone
      // ends the group), as tinyobjloader names the shape.
      std::string name;
      for (const char* a = skipSpace(ke, end); a < end; a = skipSpace(a, end)) {
        const char* e = tokenEnd(a, end);
        name += (name.empty() ? "" : " ") + std::string(a, e);
        a = e;
      }
      c_.groups.emplace_back(c_.v.size() / 3, std::move(name));
      return;
    }
    // s, l, p and anything else: not needed for rendering.
  }

  Chunk& c_;
  Vec3d anchor_;
  size_t bytes_ = 0;  // the chunk's size, which bounds what its lines can add
  PopulateAhead aheadPositions_, aheadNormals_, aheadV_, aheadVn_;
};

class File {
 public:
  explicit File(const std::string& path) : fd_(::open(path.c_str(), O_RDONLY)) {}
  ~File() {
    if (fd_ >= 0) ::close(fd_);
  }
  bool ok() const { return fd_ >= 0; }
  size_t size() const {
    struct stat st {};
    return fstat(fd_, &st) == 0 ? size_t(st.st_size) : 0;
  }
  bool read(size_t offset, size_t n, char* out) const {
    size_t done = 0;
    while (done < n) {
      const ssize_t r = ::pread(fd_, out + done, n - done, off_t(offset + done));
      if (r <= 0) return false;
      done += size_t(r);
    }
    return true;
  }

 private:
  int fd_;
};

// Chunk boundaries just after a newline near every multiple of chunkBytes.
std::vector<Chunk> splitChunks(const File& f, size_t size, size_t chunkBytes) {
  std::vector<size_t> starts = {0};
  std::vector<char> probe(1 << 16);
  for (size_t nominal = chunkBytes; nominal < size; nominal += chunkBytes) {
    size_t at = std::max(nominal, starts.back() + 1);
    size_t found = size;
    while (at < size) {
      const size_t n = std::min(probe.size(), size - at);
      if (!f.read(at, n, probe.data())) break;
      const void* nl = std::memchr(probe.data(), '\n', n);
      if (nl) {
        found = at + size_t(static_cast<const char*>(nl) - probe.data()) + 1;
        break;
      }
      at += n;
    }
    if (found >= size) break;
    if (found > starts.back()) starts.push_back(found);
    nominal = std::max(nominal, found);
  }
  std::vector<Chunk> chunks(starts.size());
  for (size_t i = 0; i < starts.size(); ++i) {
    chunks[i].begin = starts[i];
    chunks[i].end = i + 1 < starts.size() ? starts[i + 1] : size;
  }
  return chunks;
}

// The first vertex of the file, read in double: the anchor positions are stored from.
// Zero when there is none or it is malformed (the parse then reports the line).
Vec3d firstVertex(const File& f, size_t size) {
  std::string text;
  std::vector<char> block(1 << 16);
  size_t read = 0, line = 0;
  for (;;) {
    size_t eol = text.find_first_of("\n\r", line);
    if (eol == std::string::npos) {
      if (read < size) {  // the line goes on in the next block
        text.erase(0, line);
        line = 0;
        const size_t n = std::min(block.size(), size - read);
        if (!f.read(read, n, block.data())) return {};
        read += n;
        text.append(block.data(), n);
        continue;
      }
      if (line >= text.size()) return {};
      eol = text.size();  // the last line, without an end
    }
    const char* e = text.data() + eol;
    const char* p = skipSpace(text.data() + line, e);
    const char* ke = tokenEnd(p, e);
    if (ke - p == 1 && *p == 'v') {
      double xyz[3];
      const char* q = ke;
      for (double& c : xyz) {
        q = skipSpace(q, e);
        const auto r = std::from_chars(q, tokenEnd(q, e), c);
        if (r.ec != std::errc() || !std::isfinite(c)) return {};
        q = r.ptr;
      }
      return {xyz[0], xyz[1], xyz[2]};
    }
    line = eol + 1;
  }
}

}  // namespace

ObjData parseObjParallel(const std::string& path, Warnings& warnings, const ObjParserOptions& options) {
  requireTextObj(path);
  const File file(path);
  if (!file.ok()) throw InputError(path, "cannot open file");
  const size_t size = file.size();

  const Vec3d anchor = firstVertex(file, size);
  std::vector<Chunk> chunks = splitChunks(file, size, options.chunkBytes);
  ProgressBar progress("parse ", chunks.size(), options.progress);
  std::atomic<bool> readFailed{false};
  // Each thread reads its chunks into one buffer of its own, kept from chunk to chunk: a
  // buffer per chunk was a fresh mapping every 8 MB, so the kernel zeroed the whole
  // file's size in new pages. Not a std::vector: resizing one zero-fills (and so faults
  // in) 8 MB before the read overwrites it.
  struct ReadBuffer {
    std::unique_ptr<char[]> text;
    size_t capacity = 0;
  };
  tbb::enumerable_thread_specific<ReadBuffer> buffers;
  tbb::parallel_for(tbb::blocked_range<size_t>(0, chunks.size(), 1), [&](const tbb::blocked_range<size_t>& r) {
    ReadBuffer& b = buffers.local();
    for (size_t i = r.begin(); i != r.end(); ++i) {
      Chunk& c = chunks[i];
      const size_t n = c.end - c.begin;
      if (!b.text || n > b.capacity) {  // an empty chunk still takes its padding
        b.text.reset(new char[(b.capacity = n) + kChunkPadding]);
        populateForWrite(b.text.get(), n);  // pread would fault it in a page at a time
      }
      if (!file.read(c.begin, n, b.text.get())) {
        readFailed = true;
        return;
      }
      std::memset(b.text.get() + n, 0, kChunkPadding);
      ChunkParser(c, anchor).parse(b.text.get(), n);
      progress.advance();
    }
  });
  progress.finish();
  if (readFailed) throw InputError(path, "read error");

  // Line numbers, element offsets and the first error, in file order; the chunks' lists
  // of lines become the file's.
  ObjCorners out;
  out.anchor = anchor;
  MtllibLines mtllibs;
  size_t lineBase = 0, vBase = 0, nBase = 0, uvBase = 0, triangles = 0;
  std::vector<size_t> vOffset(chunks.size()), nOffset(chunks.size()), uvOffset(chunks.size()), tOffset(chunks.size());
  bool anyNormal = false, anyUv = false;
  for (size_t i = 0; i < chunks.size(); ++i) {
    Chunk& c = chunks[i];
    for (const ChunkError& w : c.warnings) warnings.add(path + ":" + std::to_string(lineBase + w.line), w.message);
    if (c.failed) throw InputError(path + ":" + std::to_string(lineBase + c.error.line), c.error.message);
    vOffset[i] = vBase;
    nOffset[i] = nBase;
    uvOffset[i] = uvBase;
    tOffset[i] = triangles;
    for (auto& [line, name] : c.mtllibs) mtllibs.emplace_back(lineBase + line, std::move(name));
    for (auto& [first, name] : c.usemtl) out.materialRuns.emplace_back(triangles + first, std::move(name));
    for (auto& [first, name] : c.groups) out.partRuns.emplace_back(triangles + first, std::move(name));
    lineBase += c.lines;
    vBase += c.positions.size() / 3;
    nBase += c.normals.size() / 3;
    uvBase += c.uvs.size() / 2;
    triangles += c.v.size() / 3;
    anyNormal = anyNormal || c.anyCornerWithNormal;
    anyUv = anyUv || c.anyVt;
  }
  MtlLibrary materials = readObjMaterials(mtllibs, path, options.sandboxRoot, warnings);

  // The attributes, whole, a chunk per task; normals and uvs only when some corner names one.
  reservePopulated(out.positions, vBase + 1);
  out.positions.resize(vBase);
  if (anyNormal) out.normals.resize(nBase);
  if (anyUv) out.uvs.resize(uvBase);
  tbb::parallel_for(size_t(0), chunks.size(), [&](size_t i) {
    const Chunk& c = chunks[i];
    for (size_t k = 0; k < c.positions.size(); k += 3)
      out.positions[vOffset[i] + k / 3] = Vec3f(c.positions[k], c.positions[k + 1], c.positions[k + 2]);
    if (anyNormal)
      for (size_t k = 0; k < c.normals.size(); k += 3)
        out.normals[nOffset[i] + k / 3] = Vec3f(c.normals[k], c.normals[k + 1], c.normals[k + 2]);
    if (anyUv)
      for (size_t k = 0; k < c.uvs.size(); k += 2) out.uvs[uvOffset[i] + k / 2] = {c.uvs[k], c.uvs[k + 1]};
  });

  // Relative indices against their chunk's start; buildObjMesh checks the ranges.
  reservePopulated(out.v, triangles * 3);
  out.v.resize(triangles * 3);
  if (anyNormal) {
    reservePopulated(out.vn, triangles * 3);
    out.vn.resize(triangles * 3);
  }
  if (anyUv) out.vt.resize(triangles * 3);
  tbb::parallel_for(size_t(0), chunks.size(), [&](size_t i) {
    const Chunk& c = chunks[i];
    auto resolve = [](uint32_t raw, size_t base) -> uint32_t {
      if (raw == kNone) return ObjCorners::kNone;
      if (!(raw & kRelative)) return raw;
      const int64_t a = int64_t(base) + int64_t(int32_t(raw << 1) >> 1);
      return a < 0 || a >= int64_t(ObjCorners::kBefore) ? ObjCorners::kBefore : uint32_t(a);
    };
    const size_t first = 3 * tOffset[i];
    for (size_t k = 0; k < c.v.size(); ++k) out.v[first + k] = resolve(c.v[k], vOffset[i]);
    if (anyNormal)
      for (size_t k = 0; k < c.v.size(); ++k)
        out.vn[first + k] = c.vn.empty() ? ObjCorners::kNone : resolve(c.vn[k], nOffset[i]);
    if (anyUv)
      for (size_t k = 0; k < c.v.size(); ++k)
        out.vt[first + k] = c.vt.empty() ? ObjCorners::kNone : resolve(c.vt[k], uvOffset[i]);
  });
  chunks.clear();
  chunks.shrink_to_fit();
  return buildObjMesh(std::move(out), std::move(materials), path, warnings);
}

}  // namespace lumina
