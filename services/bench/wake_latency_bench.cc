// The operating system's floor under knot latency, without DDS: one process
// stamps a steady_clock time into shared memory every period and wakes
// another (a process-shared semaphore, as Fast DDS's shared-memory
// transport does), which measures receive − send. Modes:
//
//   sem    the receiver blocks in sem_wait (one cross-process wake-up)
//   hop    as sem, then hands over to a second thread through a mutex and
//          condition variable (the Tendril Reader's path: DDS thread, then
//          the worker thread)
//   spin   the receiver busy-polls the shared counter (no wake-up at all)
//
// --pin S,R pins the sender to CPU S and the receiver to CPU R (the same
// CPU or two: on a VM a wake-up across vCPUs may cost far more).
//
//   wake_latency_bench [--mode sem|hop|spin] [--count N] [--period-us P]
//       [--pin S,R]

#include <sched.h>
#include <semaphore.h>
#include <sys/mman.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <mutex>
#include <new>
#include <string>
#include <thread>
#include <vector>

namespace {

std::int64_t SteadyNs() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(
             std::chrono::steady_clock::now().time_since_epoch())
      .count();
}

/// What the two processes share.
struct Shared {
  sem_t sem;
  std::atomic<std::int64_t> stamp{0};
  std::atomic<std::uint64_t> sequence{0};
};

/// Pins the calling thread to `cpu` (nothing when cpu < 0).
void Pin(int cpu) {
  if (cpu < 0) return;
  cpu_set_t set;
  CPU_ZERO(&set);
  CPU_SET(cpu, &set);
  sched_setaffinity(0, sizeof(set), &set);
}

void Report(const char* mode, std::vector<double> us) {
  std::sort(us.begin(), us.end());
  auto q = [&](double f) {
    return us[std::min(us.size() - 1, size_t(f * us.size()))];
  };
  std::printf(
      "wake latency (%s) over %zu samples: p50 %.1f us, p90 %.1f us, "
      "p99 %.1f us\n",
      mode, us.size(), q(0.5), q(0.9), q(0.99));
}

}  // namespace

int main(int argc, char** argv) {
  std::string mode = "sem";
  int count = 2000, period_us = 2000, sender_cpu = -1, receiver_cpu = -1;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--mode" && i + 1 < argc) {
      mode = argv[++i];
    } else if (a == "--count" && i + 1 < argc) {
      count = std::atoi(argv[++i]);
    } else if (a == "--period-us" && i + 1 < argc) {
      period_us = std::atoi(argv[++i]);
    } else if (a == "--pin" && i + 1 < argc &&
               std::sscanf(argv[++i], "%d,%d", &sender_cpu, &receiver_cpu) ==
                   2) {
    } else {
      std::fprintf(stderr,
                   "usage: wake_latency_bench [--mode sem|hop|spin] "
                   "[--count N] [--period-us P] [--pin S,R]\n");
      return 2;
    }
  }
  if (mode != "sem" && mode != "hop" && mode != "spin") {
    std::fprintf(stderr, "unknown mode %s\n", mode.c_str());
    return 2;
  }
  void* mem = mmap(nullptr, sizeof(Shared), PROT_READ | PROT_WRITE,
                   MAP_SHARED | MAP_ANONYMOUS, -1, 0);
  if (mem == MAP_FAILED) return 1;
  Shared* shared = new (mem) Shared;
  sem_init(&shared->sem, /*pshared=*/1, 0);

  const pid_t child = fork();
  if (child == 0) {
    // The receiver (its worker thread, in mode hop, inherits the pinning).
    Pin(receiver_cpu);
    std::vector<double> us;
    us.reserve(count);
    std::mutex mutex;
    std::condition_variable cv;
    std::vector<std::int64_t> handed;  // Stamps not yet taken.
    int taken = 0;
    std::thread worker;
    if (mode == "hop") {
      worker = std::thread([&] {
        while (taken < count) {
          std::unique_lock<std::mutex> lock(mutex);
          cv.wait(lock, [&] { return !handed.empty(); });
          const std::int64_t now = SteadyNs();
          for (std::int64_t stamp : handed) {
            us.push_back(1e-3 * double(now - stamp));
          }
          taken += static_cast<int>(handed.size());
          handed.clear();
        }
      });
    }
    std::uint64_t seen = 0;
    for (int k = 0; k < count; ++k) {
      if (mode == "spin") {
        while (shared->sequence.load(std::memory_order_acquire) == seen) {
        }
        ++seen;
        us.push_back(1e-3 * double(SteadyNs() - shared->stamp.load()));
        continue;
      }
      while (sem_wait(&shared->sem) != 0) {
      }
      if (mode == "sem") {
        us.push_back(1e-3 * double(SteadyNs() - shared->stamp.load()));
      } else {
        {
          std::lock_guard<std::mutex> lock(mutex);
          handed.push_back(shared->stamp.load());
        }
        cv.notify_all();
      }
    }
    if (worker.joinable()) worker.join();
    Report(mode.c_str(), us);
    std::fflush(stdout);
    _exit(0);
  }
  // The sender.
  Pin(sender_cpu);
  std::this_thread::sleep_for(std::chrono::milliseconds(200));
  for (int k = 0; k < count; ++k) {
    std::this_thread::sleep_for(std::chrono::microseconds(period_us));
    shared->stamp.store(SteadyNs());
    shared->sequence.fetch_add(1, std::memory_order_release);
    sem_post(&shared->sem);
  }
  int status = 0;
  waitpid(child, &status, 0);
  return WIFEXITED(status) ? WEXITSTATUS(status) : 1;
}
