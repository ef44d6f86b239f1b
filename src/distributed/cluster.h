#pragma once
// One frame across machines through MPI (image-parallel, replicated scene): every rank
// loads the scene and builds its own BVH, rank 0 hands out tiles on demand and gathers
// the finished ones, and only rank 0 writes. Without mpirun (or in a build without MPI)
// the cluster is this process alone and everything runs as before.
#include <cstdint>
#include <string>
#include <vector>

#include "render/renderer.h"

namespace lumina {

// What one rank did, for --stats-json.
struct RankStats {
  int rank = 0;
  uint64_t tiles = 0;
  double busySeconds = 0;  // thread-seconds spent rendering tiles
  uint64_t bytesSent = 0;  // tile data sent to rank 0 (0 for rank 0 itself)
  RayCounts rays;
};

class Cluster {
 public:
  // Joins the MPI job when this process was started by mpirun; a cluster of one otherwise.
  // Throws InputError when started by mpirun with several ranks in a build without MPI.
  Cluster(int& argc, char**& argv);
  ~Cluster();
  Cluster(const Cluster&) = delete;
  Cluster& operator=(const Cluster&) = delete;

  int rank() const { return rank_; }
  int size() const { return size_; }
  bool distributed() const { return size_ > 1; }
  bool isRoot() const { return rank_ == 0; }

  struct Failure {
    std::string message;  // empty: every rank succeeded
    int exitCode = 0;
  };
  // Collective: every rank passes its own outcome (empty message when it succeeded) and
  // gets back the lowest failing rank's, so the job stops together with one message.
  Failure agree(const Failure& mine) const;

  // A driver rendering this rank's share of the tiles; on rank 0 the finished frame is
  // in result.film and `stats` holds every rank's figures once render() returns.
  TileDriver tileDriver(const RenderOptions& options, std::vector<RankStats>& stats) const;

  // Ends the whole job now (a rank's render failed, or the job was interrupted).
  [[noreturn]] void abort(int exitCode) const;

 private:
  int rank_ = 0, size_ = 1;
  bool initialized_ = false;
};

}  // namespace lumina
