#pragma once
// Comparing two renders of the same scene: the figures `lumina check` and the tests use.
#include <string>

#include "output/film.h"

namespace lumina {

struct ImageDifference {
  double rmse = 0;       // over R, G, B of every pixel
  double psnr = 0;       // 20 log10(1 / rmse), peak 1.0 as for display-referred data; inf if equal
  double maxAbs = 0;     // largest absolute channel difference
  double shareOver = 0;  // fraction of pixels with any channel differing by more than threshold
  double threshold = 0;
  bool nonFinite = false;  // a NaN or Inf in either image
};

// Both films must have the same size. Non-finite differences are left out of the figures
// (they set nonFinite), as OpenImageIO's ImageBufAlgo::compare leaves them out.
ImageDifference compareFilms(const Film& a, const Film& b, double threshold = 1.0 / 255.0);

// A false-colour PNG of |a - b| (largest channel), mapped through the "inferno" colour
// map so that `scale` (default: the largest difference) is the brightest colour.
void writeDifferencePng(const Film& a, const Film& b, const std::string& path, double scale = 0);

}  // namespace lumina
