#include "bench/mpi/mpi_run.h"

#include <mpi.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <iomanip>
#include <limits>
#include <nlohmann/json.hpp>
#include <ostream>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "core/error.h"
#include "core/files.h"

namespace gtrs::bench {
namespace {

namespace fs = std::filesystem;

// MPI for the length of one command (MPI allows one Init per process).
class MpiSession {
 public:
  MpiSession() {
    int ready = 0;
    MPI_Initialized(&ready);
    if (!ready) {
      MPI_Init(nullptr, nullptr);
      owned_ = true;
    }
    MPI_Comm_rank(MPI_COMM_WORLD, &rank_);
    MPI_Comm_size(MPI_COMM_WORLD, &size_);
  }
  ~MpiSession() {
    if (owned_) MPI_Finalize();
  }
  MpiSession(const MpiSession&) = delete;
  MpiSession& operator=(const MpiSession&) = delete;

  int rank() const { return rank_; }
  int size() const { return size_; }

  int AllMax(int value) const {
    int out = 0;
    MPI_Allreduce(&value, &out, 1, MPI_INT, MPI_MAX, MPI_COMM_WORLD);
    return out;
  }

  // Every rank's string, in rank order, on rank 0 (empty elsewhere).
  std::vector<std::string> GatherToRoot(const std::string& mine) const {
    core::Check(mine.size() <= static_cast<size_t>(std::numeric_limits<int>::max()),
                "a shard record over 2 GiB");
    const int length = static_cast<int>(mine.size());
    std::vector<int> lengths(rank_ == 0 ? static_cast<size_t>(size_) : 0);
    MPI_Gather(&length, 1, MPI_INT, lengths.data(), 1, MPI_INT, 0, MPI_COMM_WORLD);
    std::vector<int> offsets(lengths.size());
    long long total = 0;
    for (size_t r = 0; r < lengths.size(); ++r) {
      offsets[r] = static_cast<int>(total);
      total += lengths[r];
    }
    core::Check(total <= std::numeric_limits<int>::max(), "shard records over 2 GiB in all");
    std::string all(static_cast<size_t>(total), '\0');
    MPI_Gatherv(mine.data(), length, MPI_CHAR, all.data(), lengths.data(), offsets.data(), MPI_CHAR,
                0, MPI_COMM_WORLD);
    std::vector<std::string> out;
    for (size_t r = 0; r < lengths.size(); ++r)
      out.push_back(all.substr(static_cast<size_t>(offsets[r]), static_cast<size_t>(lengths[r])));
    return out;
  }

 private:
  int rank_ = 0, size_ = 1;
  bool owned_ = false;
};

// What became of one rank's part: nothing wrong, bad input, or a failure.
enum Status { kOk = 0, kBadInput = 1, kFailed = 2 };

// Runs `f`, turning its exception into a status and message.
template <typename F>
Status Attempt(F&& f, std::string* message, int rank) {
  try {
    f();
    return kOk;
  } catch (const core::InputError& e) {
    *message = e.what();
    return kBadInput;
  } catch (const std::exception& e) {
    *message = "rank " + std::to_string(rank) + ": " + e.what();
    return kFailed;
  }
}

// Every rank throws when any failed: its own error, or a pointer to the others'.
void ThrowIfAnyFailed(const MpiSession& mpi, Status mine, const std::string& message) {
  const int worst = mpi.AllMax(mine);
  if (worst == kOk) return;
  if (mine == kBadInput) throw core::InputError("", message);
  if (mine == kFailed) throw std::runtime_error(message);
  throw std::runtime_error("rank " + std::to_string(mpi.rank()) +
                           ": stopped because another rank failed (its message says why)");
}

}  // namespace

void RunSuiteOverMpi(const RunArgs& args, const scenarios::Suite& suite,
                     const sim::WorldFactory& factory, std::ostream& out, std::ostream& progress) {
  if (!args.shard.empty())
    throw core::InputError("--mpi", "spreads the suite over the ranks itself; leave out --shard");
  if (args.out_dir.empty())
    throw core::InputError("--mpi", "needs --out: rank 0 writes the run there");
  const MpiSession mpi;
  const int rank = mpi.rank(), ranks = mpi.size();
  // Each rank's own scratch folder (ranks may share a file system or not).
  const fs::path scratch = fs::temp_directory_path() / ("gtrs_mpi_" + std::to_string(::getpid()) +
                                                        "_rank" + std::to_string(rank));
  std::string message;
  std::ostringstream quiet;
  std::string record;
  Status status = Attempt(
      [&] {
        fs::remove_all(scratch);
        fs::create_directories(scratch);
        RunArgs mine = args;
        mine.shard = std::to_string(rank) + "/" + std::to_string(ranks);
        mine.out_dir = (scratch / "shard").string();
        mine.db.clear();  // rank 0 records the merged run
        mine.progress = args.progress && rank == 0;
        RunSuite(mine, suite, factory, quiet, progress);
        record = core::ReadFileBytes((scratch / "shard" / kShardFile).string());
      },
      &message, rank);
  ThrowIfAnyFailed(mpi, status, message);

  const std::vector<std::string> records = mpi.GatherToRoot(record);
  if (rank == 0)
    status = Attempt(
        [&] {
          std::vector<std::string> dirs;
          out << "MPI: " << ranks << " ranks; scenarios and wall seconds per rank:";
          for (int r = 0; r < ranks; ++r) {
            const nlohmann::json j = nlohmann::json::parse(records[static_cast<size_t>(r)]);
            out << " " << j["results"].size() << " in " << std::fixed << std::setprecision(1)
                << j["timing"].value("run_wall_s", 0.0) << std::defaultfloat
                << (r + 1 < ranks ? "," : "\n");
          }
          for (int r = 0; r < ranks; ++r) {
            const fs::path dir = scratch / "gathered" / ("rank-" + std::to_string(r));
            fs::create_directories(dir);
            std::ofstream file(dir / kShardFile, std::ios::binary);
            file << records[static_cast<size_t>(r)];
            if (!file.flush())
              throw std::runtime_error("cannot write " + (dir / kShardFile).string());
            dirs.push_back(dir.string());
          }
          MergeShards(dirs, args.out_dir, args.db, out);
        },
        &message, rank);
  std::error_code ignored;
  fs::remove_all(scratch, ignored);
  ThrowIfAnyFailed(mpi, status, message);
}

}  // namespace gtrs::bench
