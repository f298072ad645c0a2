// Comm over MPI's world communicator, for mpirun -np N ppo-train: the collectives in rank order.
#include "mpi/mpi_comm.hpp"

#include <mpi.h>

#include <cstdlib>
#include <limits>

#include "core/error.hpp"

namespace wh::mpi {

namespace {

void check(int code, const char* what) {
  if (code != MPI_SUCCESS) throw Error(std::string("MPI: ") + what + " failed (code " + std::to_string(code) + ")");
}

class MpiComm : public Comm {
 public:
  MpiComm(int* argc, char*** argv) {
    check(MPI_Init(argc, argv), "MPI_Init");
    MPI_Comm_rank(MPI_COMM_WORLD, &rank_);
    MPI_Comm_size(MPI_COMM_WORLD, &size_);
  }
  ~MpiComm() override { MPI_Finalize(); }
  int rank() const override { return rank_; }
  int size() const override { return size_; }

  double seconds() const override { return seconds_; }
  void abort(int code) override { MPI_Abort(MPI_COMM_WORLD, code); }

  void all_gather_raw(const void* in, size_t bytes, void* out) override {
    const double t0 = MPI_Wtime();
    if (bytes > static_cast<size_t>(std::numeric_limits<int>::max())) throw Error("MPI: message over 2 GiB");
    check(MPI_Allgather(in, static_cast<int>(bytes), MPI_BYTE, out, static_cast<int>(bytes), MPI_BYTE, MPI_COMM_WORLD),
          "MPI_Allgather");
    seconds_ += MPI_Wtime() - t0;
  }

  std::vector<std::string> all_gather_bytes(const std::string& mine) override {
    const double t0 = MPI_Wtime();
    if (mine.size() > static_cast<size_t>(std::numeric_limits<int>::max())) throw Error("MPI: message over 2 GiB");
    const int n = static_cast<int>(mine.size());
    std::vector<int> counts(static_cast<size_t>(size_)), offsets(static_cast<size_t>(size_));
    check(MPI_Allgather(&n, 1, MPI_INT, counts.data(), 1, MPI_INT, MPI_COMM_WORLD), "MPI_Allgather");
    long long total = 0;
    for (int r = 0; r < size_; ++r) {
      offsets[static_cast<size_t>(r)] = static_cast<int>(total);
      total += counts[static_cast<size_t>(r)];
    }
    if (total > std::numeric_limits<int>::max()) throw Error("MPI: gathered state over 2 GiB");
    std::string all(static_cast<size_t>(total), '\0');
    check(MPI_Allgatherv(mine.data(), n, MPI_BYTE, all.data(), counts.data(), offsets.data(), MPI_BYTE, MPI_COMM_WORLD),
          "MPI_Allgatherv");
    std::vector<std::string> out;
    for (int r = 0; r < size_; ++r)
      out.push_back(all.substr(static_cast<size_t>(offsets[static_cast<size_t>(r)]),
                               static_cast<size_t>(counts[static_cast<size_t>(r)])));
    seconds_ += MPI_Wtime() - t0;
    return out;
  }

 private:
  int rank_ = 0, size_ = 1;
  double seconds_ = 0;
};

}  // namespace

bool launched_by_mpi() {
  return std::getenv("OMPI_COMM_WORLD_SIZE") != nullptr || std::getenv("PMI_SIZE") != nullptr ||
         std::getenv("PMIX_RANK") != nullptr;
}

std::unique_ptr<Comm> world(int* argc, char*** argv) { return std::make_unique<MpiComm>(argc, argv); }

}  // namespace wh::mpi
