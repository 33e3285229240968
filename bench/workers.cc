#include "bench/workers.h"

#include <signal.h>
#include <sys/wait.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <fstream>
#include <map>
#include <ostream>
#include <sstream>
#include <thread>

#include "core/child_process.h"
#include "core/error.h"
#include "core/files.h"

namespace fs = std::filesystem;

namespace gtrs::bench {

int DefaultJobs() { return std::max(1, static_cast<int>(std::thread::hardware_concurrency())); }

void WriteFile(const std::filesystem::path& path, const std::string& text) {
  core::WriteFileAtomic(path.string(), text);
}

std::string ReadFile(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// Runs work(i) for every i in a pool of `jobs` worker processes (libsumo is
// one simulation per process); returns each worker's output text, or the
// empty string and `crash[i]` when it died.
std::vector<std::string> RunWorkers(size_t n, int jobs, const std::filesystem::path& work,
                                    const std::function<std::string(size_t)>& task, bool show,
                                    std::ostream& out, std::ostream& progress,
                                    std::vector<std::string>* crash, size_t* kept,
                                    const std::function<std::string(size_t)>& describe,
                                    const PlannerWatch& watch) {
  std::map<pid_t, size_t> running;
  size_t next = 0, done = 0;
  auto draw = [&] {
    if (!show) return;
    const int width = 30;
    const int filled = n == 0 ? width : static_cast<int>(width * done / n);
    progress << "\r[" << std::string(filled, '#') << std::string(width - filled, '.') << "] "
             << done << "/" << n << " scenarios" << std::flush;
  };
  draw();
  crash->assign(n, "");
  std::vector<std::string> texts(n);
  const auto result_file = [&work](size_t i) { return work / (std::to_string(i) + ".json"); };
  std::vector<bool> finished(n, false), retried(n, false), timed_out(n, false);
  if (kept) {
    *kept = 0;
    for (size_t i = 0; i < n; ++i)
      if (std::filesystem::is_regular_file(result_file(i))) {
        texts[i] = ReadFile(result_file(i));
        finished[i] = true;
        ++*kept;
        ++done;
      }
    draw();
  }
  const auto start = [&](size_t i) {
    out.flush();  // children must not inherit unwritten output
    progress.flush();
    if (watch.marker) {
      std::error_code ec;
      fs::remove(watch.marker(i), ec);  // a killed attempt's or an interrupted run's
    }
    running[core::StartChild(
        result_file(i), [&task, i] { return task(i); }, core::Durability::kSynced)] = i;
  };
  while (next < n || !running.empty()) {
    while (next < n && finished[next]) ++next;
    while (running.size() < static_cast<size_t>(jobs) && next < n) {
      start(next++);
      while (next < n && finished[next]) ++next;
    }
    int status = 0;
    pid_t pid = 0;
    if (!watch.marker) {
      pid = waitpid(-1, &status, 0);
    } else {
      // Poll: reap a finished worker, or kill one stuck in a plan call.
      while ((pid = waitpid(-1, &status, WNOHANG)) == 0) {
        const auto now = fs::file_time_type::clock::now();
        for (const auto& [p, i] : running) {
          std::error_code ec;
          const auto since = fs::last_write_time(watch.marker(i), ec);
          if (!ec && !timed_out[i] &&
              std::chrono::duration<double>(now - since).count() > watch.limit_s) {
            timed_out[i] = true;
            kill(p, SIGKILL);  // its rollout children die with it (PR_SET_PDEATHSIG)
          }
        }
        // A finished worker's successor waits at most this long.
        std::this_thread::sleep_for(std::chrono::milliseconds(5));
      }
    }
    if (pid < 0) break;
    // Not a worker: another child of this process (an external planner's
    // server, say) has ended; its owner learns of it on its own.
    if (running.find(pid) == running.end()) continue;
    const size_t i = running[pid];
    running.erase(pid);
    const core::ChildResult r = core::ChildOutcome(status, result_file(i));
    if (timed_out[i]) {
      char buf[96];
      std::snprintf(buf, sizeof buf, "the planner did not return: timed out after %g s",
                    watch.limit_s);
      (*crash)[i] = buf;
    } else if (r.ok) {
      texts[i] = r.text;
    } else if (WIFSIGNALED(status) && !retried[i]) {
      // A worker killed by a signal (from outside, or out of memory) may
      // have been unlucky rather than wrong: its task runs once more. A task
      // that throws is deterministic and is not retried.
      retried[i] = true;
      if (show) progress << "\n";
      progress << "gtrs-bench: the worker of "
               << (describe ? describe(i) : "task " + std::to_string(i)) << " was " << r.error
               << "; running it once more\n";
      start(i);
      continue;
    } else {
      (*crash)[i] = "worker: " + r.error + (retried[i] ? " (also on its one retry)" : "");
    }
    ++done;
    draw();
  }
  if (show) progress << "\n";
  return texts;
}

}  // namespace gtrs::bench
