// Scheduler: the one place threads live. Work items (tiles, vertex ranges, triangle chunks) are shared
// out among the workers; each runs its own share in order, then takes the others' remaining items from
// their ends, so no item waits for a busy worker while another is idle. Each item writes only its own
// output, so results do not depend on the thread count or on which thread ran what.
#pragma once
#include <atomic>
#include <condition_variable>
#include <cstdint>
#include <memory>
#include <mutex>
#include <span>
#include <thread>
#include <type_traits>
#include <vector>

namespace tessera {

class ThreadPool {
public:
    explicit ThreadPool(int threads = 0);  // 0 = all hardware threads
    ~ThreadPool();
    ThreadPool(const ThreadPool&) = delete;
    ThreadPool& operator=(const ThreadPool&) = delete;

    int threadCount() const { return int(workers_.size()) + 1; }  // the calling thread works too

    // Calls f(item, worker) for item in [0, count); worker in [0, threadCount()). Blocks until done.
    // Shares: equal contiguous runs of items.
    template <class F>
    void parallelFor(int count, F&& f) {
        run(count, &call<std::remove_reference_t<F>>, &f);
    }

    // Like parallelFor, but worker w first runs its own items, [firsts[w], firsts[w + 1]) in order (say,
    // those that read what it wrote, which is in its cache), then takes the other workers' last items.
    // firsts: threadCount() + 1 ascending entries, from 0 to the item count.
    template <class F>
    void parallelForPreferring(std::span<const int> firsts, F&& f) {
        run(firsts.back(), &call<std::remove_reference_t<F>>, &f, firsts);
    }

private:
    using Job = void (*)(void* context, int item, int worker);
    template <class F>
    static void call(void* f, int item, int worker) {
        (*static_cast<F*>(f))(item, worker);
    }
    void run(int count, Job job, void* context, std::span<const int> firsts = {});
    void workerLoop(int worker);
    void drain(int worker);
    bool claim(int share, bool fromFront, int& item);

    // A worker's share of the items: first (low 32 bits) and end (high), claimed from the front by its
    // worker and from the back by the others. One cache line each.
    struct alignas(64) Share {
        std::atomic<uint64_t> range{0};
    };

    std::vector<std::thread> workers_;
    std::mutex mutex_;
    std::condition_variable wake_, done_;
    Job job_ = nullptr;
    void* context_ = nullptr;
    std::unique_ptr<Share[]> shares_;      // threadCount() of them
    std::atomic<int> busy_{0};             // workers still draining the current job
    std::atomic<uint64_t> generation_{0};  // counts jobs; written under mutex_, also read without it while spinning
    bool stop_ = false;
};

// Flush denormals to zero (FTZ + DAZ) on this thread, for the lifetime of the object: huge
// shininess exponents would otherwise produce slow denormal arithmetic. With flush = false it clears
// them instead (IEEE denormals, as the front end computes). The previous mode returns at the end.
class DenormalsAreZero {
public:
    explicit DenormalsAreZero(bool flush = true);
    ~DenormalsAreZero();

private:
    unsigned saved_;
};

}  // namespace tessera
