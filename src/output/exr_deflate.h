#pragma once
// The zip, zips and uncompressed EXR writes, through OpenEXR's C core (header, chunk
// table, chunk writes) with the scanline blocks compressed by libdeflate on TBB's
// threads. OpenEXR 3.1's own ZIP goes through zlib, which on a render's pixels costs
// 2 to 3 times libdeflate's time for a larger file (docs/benchmarks.md); the file is
// the same format (a zlib stream of OpenEXR's byte-split, delta-predicted block), which
// every OpenEXR reader takes.
#include <cstddef>
#include <string>
#include <vector>

#include "output/exr_file.h"

namespace lumina {

// Whether writeExrDeflate writes this compression.
bool deflateWrites(ExrCompression c);

// writeExrFile for the compressions deflateWrites takes; same contract.
void writeExrDeflate(const std::string& path, const ExrLayout& layout, const std::vector<ExrChannel>& channels);

// OpenEXR's ZIP preprocessing of one block (bytes split into even and odd halves, then
// each byte replaced by its difference to the one before, plus 128), into `out`.
void zipPredict(const unsigned char* raw, size_t n, unsigned char* out);

// n floats (every `stride`-th from src) as half bit patterns, little-endian, rounded to
// nearest even: with F16C where the CPU has it, else through Imath's half. Both give
// Imath's bits for every float but NaN, whose payload may differ (it stays a NaN).
void floatsToHalves(const float* src, size_t stride, size_t n, unsigned char* out);

}  // namespace lumina
