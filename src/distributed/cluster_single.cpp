// The cluster in a build without MPI: always this process alone.
#include <cstdlib>

#include "distributed/cluster.h"
#include "util/error.h"

namespace lumina {

Cluster::Cluster(int&, char**&) {
  const char* n = std::getenv("OMPI_COMM_WORLD_SIZE");
  if (n && std::atoi(n) > 1)
    throw InputError("mpirun", "this lumina was built without MPI (install libopenmpi-dev and rebuild)");
}

Cluster::~Cluster() = default;

Cluster::Failure Cluster::agree(const Failure& mine) const {
  return mine;
}

TileDriver Cluster::tileDriver(const RenderOptions&, std::vector<RankStats>&) const {
  return {};
}

void Cluster::abort(int exitCode) const {
  std::exit(exitCode);
}

}  // namespace lumina
