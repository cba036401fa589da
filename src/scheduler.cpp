#include "tessera/scheduler.h"

#if defined(__SSE__)
#include <xmmintrin.h>
#endif

namespace tessera {

namespace {

// Before sleeping on a condition variable, a thread polls for about 0.1 ms: the jobs of a frame
// (vertex ranges, chunks, tiles) follow each other within microseconds, and a futex wake-up on this
// kind of VM costs tens of them.
constexpr int kSpins = 4096;

inline void pause() {
#if defined(__SSE__)
    _mm_pause();
#endif
}

template <class Done>
bool spinUntil(Done&& done) {
    for (int i = 0; i < kSpins; ++i) {
        if (done()) return true;
        pause();
    }
    return done();
}

}  // namespace

ThreadPool::ThreadPool(int threads) {
    if (threads <= 0) threads = int(std::max(1u, std::thread::hardware_concurrency()));
    for (int w = 1; w < threads; ++w) workers_.emplace_back([this, w] { workerLoop(w); });
}

ThreadPool::~ThreadPool() {
    {
        std::lock_guard lock(mutex_);
        stop_ = true;
    }
    wake_.notify_all();
    for (auto& t : workers_) t.join();
}

void ThreadPool::drain(int worker) {
    for (int item = next_.fetch_add(1); item < count_; item = next_.fetch_add(1)) job_(context_, item, worker);
}

void ThreadPool::run(int count, Job job, void* context) {
    if (count <= 0) return;
    if (workers_.empty() || count == 1) {
        for (int item = 0; item < count; ++item) job(context, item, 0);
        return;
    }
    {
        std::lock_guard lock(mutex_);
        job_ = job;
        context_ = context;
        count_ = count;
        next_.store(0);
        busy_ = int(workers_.size());
        ++generation_;
    }
    wake_.notify_all();
    drain(0);
    if (spinUntil([this] { return busy_.load() == 0; })) return;
    std::unique_lock lock(mutex_);
    done_.wait(lock, [this] { return busy_ == 0; });
}

void ThreadPool::workerLoop(int worker) {
    uint64_t seen = 0;
    for (;;) {
        spinUntil([&] { return generation_.load() != seen; });  // then the lock, for the job's fields
        {
            std::unique_lock lock(mutex_);
            wake_.wait(lock, [&] { return stop_ || generation_ != seen; });
            if (stop_) return;
            seen = generation_;
        }
        drain(worker);
        {
            std::lock_guard lock(mutex_);
            if (--busy_ == 0) done_.notify_one();
        }
    }
}

#if defined(__SSE__)
DenormalsAreZero::DenormalsAreZero(bool flush) : saved_(_mm_getcsr()) {
    constexpr unsigned kFlushDenormals = 0x8040;  // MXCSR FTZ | DAZ
    _mm_setcsr(flush ? saved_ | kFlushDenormals : saved_ & ~kFlushDenormals);
}
DenormalsAreZero::~DenormalsAreZero() { _mm_setcsr(saved_); }
#else
DenormalsAreZero::DenormalsAreZero(bool) : saved_(0) {}
DenormalsAreZero::~DenormalsAreZero() {}
#endif

}  // namespace tessera
