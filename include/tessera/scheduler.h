// Scheduler: the one place threads live. Work items (tiles, vertex ranges, triangle chunks) are
// handed out through an atomic counter; each item writes only its own output, so results do not
// depend on the thread count or on which thread ran what.
#pragma once
#include <atomic>
#include <condition_variable>
#include <cstdint>
#include <mutex>
#include <thread>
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
    template <class F>
    void parallelFor(int count, F&& f) {
        auto thunk = [](void* context, int item, int worker) { (*static_cast<F*>(context))(item, worker); };
        run(count, thunk, &f);
    }

private:
    using Job = void (*)(void* context, int item, int worker);
    void run(int count, Job job, void* context);
    void workerLoop(int worker);
    void drain(int worker);

    std::vector<std::thread> workers_;
    std::mutex mutex_;
    std::condition_variable wake_, done_;
    Job job_ = nullptr;
    void* context_ = nullptr;
    int count_ = 0;
    std::atomic<int> next_{0};
    std::atomic<int> busy_{0};            // workers still draining the current job
    std::atomic<uint64_t> generation_{0}; // counts jobs; written under mutex_, also read without it while spinning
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
