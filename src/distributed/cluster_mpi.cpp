// The cluster over MPI. Rank 0 hands out tile numbers on demand; every other rank keeps
// a few tiles in hand (one per render thread plus two), so a slow rank simply asks less
// often. Finished tiles travel back as one message each: the tile number, then every
// plane of the tile (colour, alpha, each AOV) as floats, exactly as rendered, which is
// why the merged frame is bit-identical to a single-process render.
//
// Only one thread per rank talks MPI during the render (MPI_THREAD_SERIALIZED): rank 0's
// hand-out loop and each worker's mailbox loop run on a thread of their own while TBB
// renders.
#include <mpi.h>
#include <tbb/combinable.h>
#include <tbb/concurrent_queue.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <list>
#include <mutex>
#include <thread>

#include "distributed/cluster.h"
#include "util/error.h"
#include "util/interrupt.h"
#include "util/progress.h"
#include "util/stats.h"

namespace lumina {

namespace {

enum Tag : int { kRequest = 1, kAssign = 2, kResult = 3 };
constexpr int64_t kNoMoreTiles = -1;
// Tiles a worker asks for beyond one per render thread, so a thread finishing a tile
// finds the next one waiting instead of a round trip to rank 0.
constexpr int kSpareTiles = 2;

bool startedByMpirun() {
  for (const char* v : {"OMPI_COMM_WORLD_SIZE", "PMIX_RANK", "PMI_RANK"})
    if (std::getenv(v)) return true;
  return false;
}

// A mailbox with nothing to do sleeps, longer the longer it stays idle (50 us doubling to
// 1 ms), so that it answers within microseconds when messages flow but does not take
// cycles from the render threads, which on a full machine share its cores. A worker
// holds a couple of spare tiles, so a 1 ms wait never leaves a thread without work.
class Backoff {
 public:
  void idle() {
    std::this_thread::sleep_for(std::chrono::microseconds(wait_));
    wait_ = std::min(wait_ * 2, 1000);
  }
  void busy() { wait_ = 50; }

 private:
  int wait_ = 50;
};

std::vector<unsigned char> packTile(int64_t tile, const Film& film) {
  std::vector<unsigned char> bytes(sizeof tile + film.planeBytes());
  std::memcpy(bytes.data(), &tile, sizeof tile);
  size_t at = sizeof tile;
  film.forEachPlane([&](const float* p, size_t k) {
    const size_t n = film.window().area() * k * sizeof(float);
    std::memcpy(bytes.data() + at, p, n);
    at += n;
  });
  return bytes;
}

// The tile's number, unpacked into `film` (whose window is that tile).
int64_t unpackTile(const std::vector<unsigned char>& bytes, const TileGrid& grid, Film& frame) {
  int64_t tile;
  std::memcpy(&tile, bytes.data(), sizeof tile);
  if (tile < 0 || size_t(tile) >= grid.count()) throw std::runtime_error("mpi: tile number out of range");
  Film part(frame.frameWidth(), frame.frameHeight(), grid.tile(size_t(tile)), frame.aovs());
  if (bytes.size() != sizeof tile + part.planeBytes()) throw std::runtime_error("mpi: tile message of the wrong size");
  size_t at = sizeof tile;
  part.forEachPlane([&](float* p, size_t k) {
    const size_t n = part.window().area() * k * sizeof(float);
    std::memcpy(p, bytes.data() + at, n);
    at += n;
  });
  frame.paste(part);
  return tile;
}

void sendAssignment(int to, int64_t tile) {
  MPI_Send(&tile, 1, MPI_INT64_T, to, kAssign, MPI_COMM_WORLD);
}

// Every rank's RankStats to rank 0, as doubles (counts stay exact below 2^53).
std::vector<RankStats> gatherStats(const RankStats& mine, int size) {
  constexpr int kRays = 3 + int(RayKind::Count), kFields = kRays + 3;
  double out[kFields] = {double(mine.tiles), mine.busySeconds, double(mine.bytesSent)};
  for (int k = 0; k < int(RayKind::Count); ++k) out[3 + k] = double(mine.rays.byKind[k]);
  out[kRays] = double(mine.rays.pixels);
  out[kRays + 1] = double(mine.rays.pixelSamples);
  out[kRays + 2] = double(mine.rays.maxPixelSamples);
  std::vector<double> all(size_t(size) * kFields);
  MPI_Gather(out, kFields, MPI_DOUBLE, all.data(), kFields, MPI_DOUBLE, 0, MPI_COMM_WORLD);
  std::vector<RankStats> stats(static_cast<size_t>(size));
  for (int r = 0; r < size; ++r) {
    const double* f = &all[size_t(r) * kFields];
    stats[size_t(r)] = {r, uint64_t(f[0]), f[1], uint64_t(f[2]), {}};
    RayCounts& rays = stats[size_t(r)].rays;
    for (int k = 0; k < int(RayKind::Count); ++k) rays.byKind[k] = uint64_t(f[3 + k]);
    rays.pixels = uint64_t(f[kRays]);
    rays.pixelSamples = uint64_t(f[kRays + 1]);
    rays.maxPixelSamples = uint32_t(f[kRays + 2]);
  }
  return stats;
}

class Run {
 public:
  Run(const Cluster& cluster, const RenderOptions& options, std::vector<RankStats>& stats)
      : cluster_(cluster), options_(options), stats_(stats) {}

  void operator()(const TileGrid& grid, const TileFunction& renderTile, RenderResult& result) {
    RankStats mine{cluster_.rank(), 0, 0, 0, {}};
    if (cluster_.isRoot())
      coordinate(grid, renderTile, result, mine);
    else
      work(grid, renderTile, result, mine);
    stats_ = gatherStats(mine, cluster_.size());
    result.rays = RayCounts{};
    for (const RankStats& s : stats_) result.rays += s.rays;
  }

 private:
  void checkInterrupt() const {
    if (options_.cancel && options_.cancel->load()) cluster_.abort(128 + InterruptFlag::signal());
  }

  // Rank 0: hands out tiles from the same counter its own render threads take from.
  void coordinate(const TileGrid& grid, const TileFunction& renderTile, RenderResult& result, RankStats& mine) {
    std::atomic<size_t> next{0};
    ProgressBar progress("render", grid.count(), options_.progress);
    const auto take = [&]() -> int64_t {
      const size_t t = next.fetch_add(1);
      return t < grid.count() ? int64_t(t) : kNoMoreTiles;
    };
    std::atomic<bool> failed{false};
    std::string failure;
    std::thread mailbox([&] {
      try {
        Backoff backoff;
        int workersHeard = 0;
        size_t outstanding = 0;  // tiles handed to workers and not yet back
        while (workersHeard < cluster_.size() - 1 || outstanding > 0) {
          MPI_Status st;
          int flag = 0;
          MPI_Iprobe(MPI_ANY_SOURCE, MPI_ANY_TAG, MPI_COMM_WORLD, &flag, &st);
          if (!flag) {
            checkInterrupt();
            backoff.idle();
            continue;
          }
          backoff.busy();
          int replies = 1;
          if (st.MPI_TAG == kRequest) {
            MPI_Recv(&replies, 1, MPI_INT, st.MPI_SOURCE, kRequest, MPI_COMM_WORLD, MPI_STATUS_IGNORE);
            ++workersHeard;
          } else {
            int n = 0;
            MPI_Get_count(&st, MPI_BYTE, &n);
            std::vector<unsigned char> bytes(static_cast<size_t>(n));
            MPI_Recv(bytes.data(), n, MPI_BYTE, st.MPI_SOURCE, kResult, MPI_COMM_WORLD, MPI_STATUS_IGNORE);
            result.ledger->markDone(size_t(unpackTile(bytes, grid, result.film)));
            --outstanding;
            progress.advance();
          }
          for (int i = 0; i < replies; ++i) {
            const int64_t t = take();
            if (t != kNoMoreTiles) ++outstanding;
            sendAssignment(st.MPI_SOURCE, t);
          }
        }
      } catch (const std::exception& e) {
        failure = e.what();
        failed = true;
      }
    });
    // Rank 0 renders with the threads the mailbox does not need.
    const int lanes = std::max(1, tbb::this_task_arena::max_concurrency() - 1);
    const auto timed = timedTiles(renderTile, mine);
    renderTilesHere(grid, timed, options_, result, next, progress, lanes);
    mailbox.join();
    progress.finish();
    if (failed) {
      std::fprintf(stderr, "lumina: error: %s\n", failure.c_str());
      cluster_.abort(1);
    }
    mine.rays = result.rays;
    checkInterrupt();
  }

  // Other ranks: render what rank 0 hands out, send each finished tile back.
  void work(const TileGrid& grid, const TileFunction& renderTile, RenderResult& result, RankStats& mine) {
    const int lanes = tbb::this_task_arena::max_concurrency();
    tbb::concurrent_bounded_queue<int64_t> inHand;
    tbb::concurrent_queue<std::vector<unsigned char>> finished;
    std::thread mailbox([&] {
      Backoff backoff;
      int asked = lanes + kSpareTiles, answered = 0, holding = 0;
      MPI_Send(&asked, 1, MPI_INT, 0, kRequest, MPI_COMM_WORLD);
      // Tiles go out with MPI_Isend and are polled with MPI_Test: a blocking MPI_Send of a
      // tile (above the eager limit) spins until rank 0 takes it, and that spinning took
      // half the core from this rank's render thread.
      struct Sending {
        MPI_Request request;
        std::vector<unsigned char> bytes;
      };
      std::list<Sending> sending;
      while (answered < asked || holding > 0 || !sending.empty()) {
        bool busy = false;
        std::vector<unsigned char> bytes;
        while (finished.try_pop(bytes)) {
          // Each finished tile also asks for the next one.
          sending.push_back({MPI_REQUEST_NULL, std::move(bytes)});
          Sending& out = sending.back();
          MPI_Isend(out.bytes.data(), int(out.bytes.size()), MPI_BYTE, 0, kResult, MPI_COMM_WORLD, &out.request);
          mine.bytesSent += out.bytes.size();
          ++asked;
          --holding;
          busy = true;
        }
        for (auto it = sending.begin(); it != sending.end();) {
          int done = 0;
          MPI_Test(&it->request, &done, MPI_STATUS_IGNORE);
          it = done ? sending.erase(it) : std::next(it);
        }
        int flag = 0;
        MPI_Iprobe(0, kAssign, MPI_COMM_WORLD, &flag, MPI_STATUS_IGNORE);
        if (flag) {
          int64_t t;
          MPI_Recv(&t, 1, MPI_INT64_T, 0, kAssign, MPI_COMM_WORLD, MPI_STATUS_IGNORE);
          ++answered;
          if (t != kNoMoreTiles) {
            ++holding;
            inHand.push(t);
          }
          busy = true;
        }
        if (busy) {
          backoff.busy();
        } else {
          checkInterrupt();
          backoff.idle();
        }
      }
      for (int i = 0; i < lanes; ++i) inHand.push(kNoMoreTiles);
    });
    tbb::combinable<RayCounts> counts;
    const auto timed = timedTiles(renderTile, mine);
    tbb::parallel_for(
        0, lanes,
        [&](int) {
          RayCounts& local = counts.local();
          for (;;) {
            int64_t t = kNoMoreTiles;
            inHand.pop(t);
            if (t == kNoMoreTiles) return;
            Film tile(result.film.frameWidth(), result.film.frameHeight(), grid.tile(size_t(t)), result.film.aovs());
            if (!timed(tile.window(), tile, local)) checkInterrupt();
            finished.push(packTile(t, tile));
          }
        },
        tbb::simple_partitioner());
    mailbox.join();
    mine.rays = counts.combine([](RayCounts a, const RayCounts& b) { return a += b; });
  }

  // Wraps the tile function to count this rank's tiles and the time spent in them.
  TileFunction timedTiles(const TileFunction& renderTile, RankStats& mine) {
    return [&renderTile, this, &mine](const PixelBounds& tile, Film& film, RayCounts& counts) {
      Stopwatch clock;
      const bool finished = renderTile(tile, film, counts);
      const double s = clock.seconds();
      std::lock_guard<std::mutex> lock(statsMutex_);
      mine.tiles += finished ? 1 : 0;
      mine.busySeconds += s;
      return finished;
    };
  }

  const Cluster& cluster_;
  const RenderOptions& options_;
  std::vector<RankStats>& stats_;
  std::mutex statsMutex_;
};

}  // namespace

Cluster::Cluster(int& argc, char**& argv) {
  if (!startedByMpirun()) return;
  int provided = 0;
  MPI_Init_thread(&argc, &argv, MPI_THREAD_SERIALIZED, &provided);
  initialized_ = true;
  MPI_Comm_rank(MPI_COMM_WORLD, &rank_);
  MPI_Comm_size(MPI_COMM_WORLD, &size_);
  if (provided < MPI_THREAD_SERIALIZED && size_ > 1) {
    if (rank_ == 0) std::fprintf(stderr, "lumina: error: this MPI library does not allow a render thread beside MPI\n");
    abort(1);
  }
}

Cluster::~Cluster() {
  if (initialized_) MPI_Finalize();
}

Cluster::Failure Cluster::agree(const Failure& mine) const {
  if (!distributed()) return mine;
  const int myRank = mine.message.empty() ? size_ : rank_;
  int first = size_;
  MPI_Allreduce(&myRank, &first, 1, MPI_INT, MPI_MIN, MPI_COMM_WORLD);
  if (first == size_) return {};
  int code = mine.exitCode, length = int(mine.message.size());
  MPI_Bcast(&code, 1, MPI_INT, first, MPI_COMM_WORLD);
  MPI_Bcast(&length, 1, MPI_INT, first, MPI_COMM_WORLD);
  std::string message = rank_ == first ? mine.message : std::string(size_t(length), ' ');
  MPI_Bcast(message.data(), length, MPI_CHAR, first, MPI_COMM_WORLD);
  return {message, code};
}

TileDriver Cluster::tileDriver(const RenderOptions& options, std::vector<RankStats>& stats) const {
  if (!distributed()) return {};
  auto run = std::make_shared<Run>(*this, options, stats);
  return [run](const TileGrid& g, const TileFunction& f, RenderResult& r) { (*run)(g, f, r); };
}

void Cluster::abort(int exitCode) const {
  if (initialized_) MPI_Abort(MPI_COMM_WORLD, exitCode);
  std::exit(exitCode);
}

}  // namespace lumina
