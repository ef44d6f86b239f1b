#include "scene/obj_parser.h"
#include "scene/sandbox.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <tbb/parallel_for.h>
#include <unistd.h>

#include <charconv>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <memory>
#include <unordered_map>

#include "util/memory.h"
#include "util/progress.h"

namespace lumina {

namespace {

// An index as written in a face: absolute (0-based) or relative to the chunk's start
// (negative OBJ indices), resolved once every chunk's vertex count is known.
constexpr uint32_t kRelative = 0x80000000u;
constexpr uint32_t kNone = 0xffffffffu;

struct ChunkError {
  size_t line = 0;  // within the chunk, 1-based
  std::string message;
};

struct Chunk {
  size_t begin = 0, end = 0;  // byte range
  size_t lines = 0;
  std::vector<float> positions, normals;  // xyz triples
  std::vector<float> uvs;                 // uv pairs
  std::vector<uint32_t> v, vn;           // per triangle corner; vn empty or parallel
  std::vector<uint32_t> vt;              // empty until a corner names a vt, then parallel
  bool anyCornerWithoutNormal = false, anyCornerWithNormal = false;
  bool anyCornerWithoutUv = false, anyCornerWithUv = false;
  bool anyVt = false;  // vt is kept (parallel to v) from the first corner naming one
  std::vector<std::pair<size_t, std::string>> usemtl;  // (first triangle in chunk, name)
  std::vector<std::pair<size_t, std::string>> groups;  // o and g lines, the same way
  std::vector<std::string> mtllibs;
  std::vector<ChunkError> warnings;
  ChunkError error;  // first error, if any
  bool failed = false;
};

inline const char* skipSpace(const char* p, const char* end) {
  while (p < end && (*p == ' ' || *p == '\t' || *p == '\r')) ++p;
  return p;
}
inline const char* tokenEnd(const char* p, const char* end) {
  while (p < end && *p != ' ' && *p != '\t' && *p != '\r') ++p;
  return p;
}

class ChunkParser {
 public:
  ChunkParser(Chunk& c, const Vec3d& anchor) : c_(c), anchor_(anchor) {}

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
    const char* te = tokenEnd(p, end);
    if (p == te) {
      fail(std::string("'") + key + "' line has too few coordinates");
      return false;
    }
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
    if (number(p, end, x, key) && number(p, end, y, key) && number(p, end, z, key)) out.insert(out.end(), {x, y, z});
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
      out.insert(out.end(), {d[0], d[1], d[2]});
    }
    aheadPositions_(out);
  }

  // "vt u [v [w]]": v defaults to 0, w is not used.
  void vt(const char* p, const char* end) {
    float u, v = 0.f, w;
    if (!number(p, end, u, "vt")) return;
    if (skipSpace(p, end) < end && !number(p, end, v, "vt")) return;
    if (skipSpace(p, end) < end && !number(p, end, w, "vt")) return;
    c_.uvs.insert(c_.uvs.end(), {u, v});
  }

  // One index field of a corner; count is the number of elements seen so far in this chunk.
  bool index(const char*& p, const char* end, size_t count, uint32_t& out) {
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
      if (v > (long long)(kRelative - 1)) {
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
      if (n == 255) {  // tinyobjloader's limit (obj_mesh.cpp), so both parsers take the same faces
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
      if (p < end && *p != ' ' && *p != '\t' && *p != '\r') {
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
    for (int k = 0; k < n; ++k) (cn[k] == kNone ? c_.anyCornerWithoutNormal : c_.anyCornerWithNormal) = true;
    bool withUv = false;
    for (int k = 0; k < n; ++k) {
      (ct[k] == kNone ? c_.anyCornerWithoutUv : c_.anyCornerWithUv) = true;
      withUv = withUv || ct[k] != kNone;
    }
    // Files without texture coordinates keep no per-corner array for them.
    if (withUv && !c_.anyVt) {
      c_.vt.assign(c_.v.size(), kNone);
      c_.anyVt = true;
    }
    if (c_.v.capacity() == 0) {
      // "f 1 2 3\n" gives 3 corners in 8 bytes and each further " 4" 3 more in 2 bytes:
      // at most 1.5 corners per byte (address space only, as in vec3).
      c_.v.reserve(bytes_ * 3 / 2 + 3);
      c_.vn.reserve(bytes_ * 3 / 2 + 3);
    }
    for (int k = 1; k + 1 < n; ++k) {  // fan triangulation, as the tinyobjloader path does
      c_.v.insert(c_.v.end(), {cv[0], cv[k], cv[k + 1]});
      c_.vn.insert(c_.vn.end(), {cn[0], cn[k], cn[k + 1]});
      if (c_.anyVt) c_.vt.insert(c_.vt.end(), {ct[0], ct[k], ct[k + 1]});
    }
    aheadV_(c_.v);
    aheadVn_(c_.vn);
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
        c_.mtllibs.emplace_back(a, e);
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

bool looksBinary(const File& f, size_t size) {
  char buf[4096];
  const size_t n = std::min(sizeof buf, size);
  if (!f.read(0, n, buf)) return true;
  return std::memchr(buf, '\0', n) != nullptr;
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

namespace {
// Per-triangle ids from runs of lines (usemtl, o/g) that each hold from their first
// triangle on; `idOf` maps a run's name to its id, UINT32_MAX for none. `out` stays
// empty when no triangle gets an id.
template <class IdOf>
void fillRuns(const std::vector<Chunk>& chunks, const std::vector<size_t>& tOffset,
              std::vector<std::pair<size_t, std::string>> Chunk::*runs, size_t triangles, std::vector<uint32_t>& out,
              IdOf&& idOf) {
  bool any = false;
  for (const Chunk& c : chunks) any = any || !(c.*runs).empty();
  if (!any) return;
  out.assign(triangles, UINT32_MAX);
  uint32_t current = UINT32_MAX;
  for (size_t i = 0; i < chunks.size(); ++i) {
    const Chunk& c = chunks[i];
    size_t t = 0;
    const size_t n = c.v.size() / 3;
    for (const auto& [first, name] : c.*runs) {
      for (; t < first; ++t) out[tOffset[i] + t] = current;
      current = idOf(name);
    }
    for (; t < n; ++t) out[tOffset[i] + t] = current;
  }
  bool assigned = false;
  for (uint32_t id : out) assigned = assigned || id != UINT32_MAX;
  if (!assigned) out.clear();
}
}  // namespace

ObjData parseObjParallel(const std::string& path, Warnings& warnings, const ObjParserOptions& options) {
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec)) throw InputError(path, "is a directory, not an OBJ file");
  const File file(path);
  if (!file.ok()) throw InputError(path, "cannot open file");
  const size_t size = file.size();
  if (size > 0 && looksBinary(file, size)) throw InputError(path, "not a text OBJ file (binary data)");

  const Vec3d anchor = firstVertex(file, size);
  std::vector<Chunk> chunks = splitChunks(file, size, options.chunkBytes);
  ProgressBar progress("parse ", chunks.size(), options.progress);
  std::atomic<bool> readFailed{false};
  tbb::parallel_for(tbb::blocked_range<size_t>(0, chunks.size(), 1), [&](const tbb::blocked_range<size_t>& r) {
    // Not a std::vector: resizing one zero-fills (and so faults in) 8 MB before the read
    // overwrites it.
    std::unique_ptr<char[]> text;
    size_t capacity = 0;
    for (size_t i = r.begin(); i != r.end(); ++i) {
      Chunk& c = chunks[i];
      const size_t n = c.end - c.begin;
      if (n > capacity) {
        text.reset(new char[capacity = n]);
        populateForWrite(text.get(), n);  // pread would fault it in a page at a time
      }
      if (!file.read(c.begin, n, text.get())) {
        readFailed = true;
        return;
      }
      ChunkParser(c, anchor).parse(text.get(), n);
      progress.advance();
    }
  });
  progress.finish();
  if (readFailed) throw InputError(path, "read error");

  // Line numbers, vertex offsets and the first error, in file order.
  size_t lineBase = 0, vBase = 0, nBase = 0, uvBase = 0, triangles = 0;
  std::vector<size_t> vOffset(chunks.size()), nOffset(chunks.size()), uvOffset(chunks.size()), tOffset(chunks.size());
  bool anyWithout = false, anyWith = false, anyWithoutUv = false, anyWithUv = false;
  for (size_t i = 0; i < chunks.size(); ++i) {
    const Chunk& c = chunks[i];
    for (const ChunkError& w : c.warnings) warnings.add(path + ":" + std::to_string(lineBase + w.line), w.message);
    if (c.failed) throw InputError(path + ":" + std::to_string(lineBase + c.error.line), c.error.message);
    vOffset[i] = vBase;
    nOffset[i] = nBase;
    uvOffset[i] = uvBase;
    tOffset[i] = triangles;
    lineBase += c.lines;
    vBase += c.positions.size() / 3;
    nBase += c.normals.size() / 3;
    uvBase += c.uvs.size() / 2;
    triangles += c.v.size() / 3;
    anyWithout = anyWithout || c.anyCornerWithoutNormal;
    anyWith = anyWith || c.anyCornerWithNormal;
    anyWithoutUv = anyWithoutUv || c.anyCornerWithoutUv;
    anyWithUv = anyWithUv || c.anyCornerWithUv;
  }

  ObjData out;
  out.anchor = anchor;
  // Materials: every mtllib, relative to the OBJ's folder (scene/mtl.h).
  MtlLibrary lib;
  const std::filesystem::path dir = std::filesystem::path(path).parent_path();
  for (const Chunk& c : chunks)
    for (const std::string& name : c.mtllibs) {
      const std::string refused = sandboxViolation(name, dir, options.sandboxRoot);
      if (!refused.empty()) throw InputError(path, "mtllib " + refused);
      readMtlFile(dir / name, path, MtlOptions{options.sandboxRoot}, lib, warnings);
    }
  const std::map<std::string, uint32_t> materialIds = lib.index;
  out.materials = std::move(lib.materials);

  // Resolve indices (relative ones against their chunk's start) and check their range.
  const size_t vertexCount = vBase, normalCount = nBase, uvCount = uvBase;
  const bool smooth = anyWith && !anyWithout;  // as the tinyobjloader path: all corners or none
  const bool textured = anyWithUv && !anyWithoutUv;
  std::vector<uint32_t> v, vn, vt;
  reservePopulated(v, triangles * 3);
  v.resize(triangles * 3);
  if (smooth) {
    reservePopulated(vn, triangles * 3);
    vn.resize(triangles * 3);
  }
  if (textured) vt.resize(triangles * 3);
  std::atomic<bool> bad{false};
  tbb::parallel_for(size_t(0), chunks.size(), [&](size_t i) {
    const Chunk& c = chunks[i];
    auto resolve = [&](uint32_t raw, size_t base) -> int64_t {
      if (raw & kRelative) return int64_t(base) + int64_t(int32_t(raw << 1) >> 1);
      return int64_t(raw);
    };
    for (size_t k = 0; k < c.v.size(); ++k) {
      const int64_t a = resolve(c.v[k], vOffset[i]);
      if (a < 0 || size_t(a) >= vertexCount) bad = true;
      v[3 * tOffset[i] + k] = uint32_t(a);
      if (smooth) {
        const int64_t b = resolve(c.vn[k], nOffset[i]);
        if (b < 0 || size_t(b) >= normalCount) bad = true;
        vn[3 * tOffset[i] + k] = uint32_t(b);
      }
      if (textured) {
        const int64_t b = resolve(c.vt[k], uvOffset[i]);
        if (b < 0 || size_t(b) >= uvCount) bad = true;
        vt[3 * tOffset[i] + k] = uint32_t(b);
      }
    }
  });
  if (bad) {  // find the first offending face for the message (rare path, serial)
    std::ifstream in(path);
    std::string text;
    size_t lineNo = 0, seenV = 0, seenN = 0, seenT = 0;
    while (getObjLine(in, text)) {
      ++lineNo;
      const char* p = skipSpace(text.data(), text.data() + text.size());
      const char* e = text.data() + text.size();
      const char* ke = tokenEnd(p, e);
      const std::string key(p, ke);
      if (key == "v") ++seenV;
      if (key == "vn") ++seenN;
      if (key == "vt") ++seenT;
      if (key != "f") continue;
      for (const char* q = skipSpace(ke, e); q < e; q = skipSpace(tokenEnd(q, e), e)) {
        long long a = 0, b = 0;
        auto r = std::from_chars(q, e, a);
        const long long va = a < 0 ? (long long)seenV + a : a - 1;
        if (r.ec == std::errc() && (va < 0 || va >= (long long)vertexCount))
          throw InputError(path + ":" + std::to_string(lineNo),
                           "face refers to vertex out of range (file has " + std::to_string(vertexCount) + " vertices)");
        const char* s = std::find(q, tokenEnd(q, e), '/');
        long long t = 0;
        if (textured && s < e && s + 1 < e && std::from_chars(s + 1, e, t).ec == std::errc()) {
          const long long tb = t < 0 ? (long long)seenT + t : t - 1;
          if (tb < 0 || tb >= (long long)uvCount)
            throw InputError(path + ":" + std::to_string(lineNo),
                             "face refers to texture coordinate out of range (file has " + std::to_string(uvCount) +
                                 " texture coordinates)");
        }
        if (smooth && s < e && s + 1 < e) {
          const char* s2 = std::find(s + 1, tokenEnd(q, e), '/');
          if (s2 < tokenEnd(q, e) && std::from_chars(s2 + 1, e, b).ec == std::errc()) {
            const long long nb = b < 0 ? (long long)seenN + b : b - 1;
            if (nb < 0 || nb >= (long long)normalCount)
              throw InputError(path + ":" + std::to_string(lineNo), "face refers to normal out of range (file has " +
                                                                     std::to_string(normalCount) + " normals)");
          }
        }
      }
    }
    throw InputError(path, "face refers to a vertex out of range");
  }

  Mesh& mesh = out.mesh;
  if (!smooth && !textured) {
    // The file's vertex buffer is the mesh's: no per-corner work at all.
    reservePopulated(mesh.positions, vertexCount + 1);
    for (const Chunk& c : chunks)
      for (size_t k = 0; k < c.positions.size(); k += 3)
        mesh.positions.emplace_back(c.positions[k], c.positions[k + 1], c.positions[k + 2]);
    mesh.indices = std::move(v);
  } else {
    // One vertex per distinct (position, normal, uv) corner, in first-use order.
    std::vector<float> allPos, allNrm, allUv;
    allPos.reserve(vertexCount * 3);
    allNrm.reserve(smooth ? normalCount * 3 : 0);
    allUv.reserve(textured ? uvCount * 2 : 0);
    for (const Chunk& c : chunks) {
      allPos.insert(allPos.end(), c.positions.begin(), c.positions.end());
      if (smooth) allNrm.insert(allNrm.end(), c.normals.begin(), c.normals.end());
      if (textured) allUv.insert(allUv.end(), c.uvs.begin(), c.uvs.end());
    }
    auto addVertex = [&](size_t k) {
      mesh.positions.emplace_back(allPos[3 * v[k]], allPos[3 * v[k] + 1], allPos[3 * v[k] + 2]);
      if (smooth) mesh.normals.emplace_back(allNrm[3 * vn[k]], allNrm[3 * vn[k] + 1], allNrm[3 * vn[k] + 2]);
      if (textured) mesh.uvs.push_back({allUv[2 * vt[k]], allUv[2 * vt[k] + 1]});
    };
    mesh.indices.resize(v.size());
    if (smooth != textured) {  // a pair: one 64-bit key
      const std::vector<uint32_t>& second = smooth ? vn : vt;
      std::unordered_map<uint64_t, uint32_t> ids;
      ids.reserve(vertexCount);
      for (size_t k = 0; k < v.size(); ++k) {
        auto [it, inserted] = ids.emplace((uint64_t(v[k]) << 32) | second[k], uint32_t(mesh.positions.size()));
        if (inserted) addVertex(k);
        mesh.indices[k] = it->second;
      }
    } else {
      struct Key {
        uint32_t v, vt, vn;
        bool operator==(const Key& o) const { return v == o.v && vt == o.vt && vn == o.vn; }
      };
      struct KeyHash {
        size_t operator()(const Key& k) const {
          return std::hash<uint64_t>()((uint64_t(k.v) << 32) | k.vn) ^ (uint64_t(k.vt) * 0x9e3779b97f4a7c15ull);
        }
      };
      std::unordered_map<Key, uint32_t, KeyHash> ids;
      ids.reserve(vertexCount);
      for (size_t k = 0; k < v.size(); ++k) {
        auto [it, inserted] = ids.emplace(Key{v[k], vt[k], vn[k]}, uint32_t(mesh.positions.size()));
        if (inserted) addVertex(k);
        mesh.indices[k] = it->second;
      }
    }
  }

  // Per-triangle materials from the usemtl runs, and part names from the o/g runs (the
  // last one seen carries across chunks).
  std::map<std::string, bool> warned;
  fillRuns(chunks, tOffset, &Chunk::usemtl, triangles, mesh.triangleMaterials, [&](const std::string& name) {
    const auto it = materialIds.find(name);
    if (it != materialIds.end()) return it->second;
    if (!warned[name]) {
      warned[name] = true;
      warnings.add(path, "material [ '" + name + "' ] not found in .mtl");
    }
    return UINT32_MAX;
  });
  std::map<std::string, uint32_t> partIds;
  fillRuns(chunks, tOffset, &Chunk::groups, triangles, mesh.triangleNames, [&](const std::string& name) {
    if (name.empty()) return UINT32_MAX;
    const auto [it, inserted] = partIds.emplace(name, uint32_t(out.partNames.size()));
    if (inserted) out.partNames.push_back(name);
    return it->second;
  });
  return out;
}

}  // namespace lumina
