#include "util/stats.h"

#include <sys/resource.h>

namespace lumina {

uint64_t peakRssBytes() {
  rusage usage{};
  getrusage(RUSAGE_SELF, &usage);
  return uint64_t(usage.ru_maxrss) * 1024u;  // Linux reports kilobytes
}

}  // namespace lumina
