#include "tessera/detail/scheduler.h"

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
#elif defined(__aarch64__)
    asm volatile("yield");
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
    shares_ = std::make_unique<Share[]>(size_t(threads));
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

bool ThreadPool::claim(int share, bool fromFront, int& item) {
    std::atomic<uint64_t>& range = shares_[size_t(share)].range;
    uint64_t seen = range.load();
    for (;;) {
        const uint32_t first = uint32_t(seen), end = uint32_t(seen >> 32);
        if (first >= end) return false;
        const uint64_t claimed = fromFront ? seen + 1 : seen - (uint64_t(1) << 32);
        if (range.compare_exchange_weak(seen, claimed)) {
            item = int(fromFront ? first : end - 1);
            return true;
        }
    }
}

void ThreadPool::drain(int worker) {
    const int threads = threadCount();
    int item;
    while (claim(worker, true, item)) job_(context_, item, worker);
    for (int other = 1; other < threads; ++other)  // the others' last items (their cheapest, where ordered by cost)
        while (claim((worker + other) % threads, false, item)) job_(context_, item, worker);
}

void ThreadPool::run(int count, Job job, void* context, std::span<const int> firsts) {
    if (count <= 0) return;
    if (workers_.empty() || count == 1) {
        for (int item = 0; item < count; ++item) job(context, item, 0);
        return;
    }
    {
        std::lock_guard lock(mutex_);
        job_ = job;
        context_ = context;
        const int threads = threadCount();
        for (int w = 0; w < threads; ++w) {  // parallelFor: equal contiguous shares
            const uint32_t first = uint32_t(firsts.empty() ? int64_t(count) * w / threads : firsts[size_t(w)]);
            const uint32_t end = uint32_t(firsts.empty() ? int64_t(count) * (w + 1) / threads : firsts[size_t(w) + 1]);
            shares_[size_t(w)].range.store(uint64_t(first) | uint64_t(end) << 32);
        }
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
#elif defined(__aarch64__)
DenormalsAreZero::DenormalsAreZero(bool flush) : saved_(unsigned(__builtin_aarch64_get_fpcr())) {
    constexpr unsigned kFlushDenormals = 1u << 24;  // FPCR.FZ: denormal inputs and results are zero (FTZ + DAZ)
    __builtin_aarch64_set_fpcr(flush ? saved_ | kFlushDenormals : saved_ & ~kFlushDenormals);
}
DenormalsAreZero::~DenormalsAreZero() { __builtin_aarch64_set_fpcr(saved_); }
#else
DenormalsAreZero::DenormalsAreZero(bool) : saved_(0) {}
DenormalsAreZero::~DenormalsAreZero() {}
#endif

}  // namespace tessera
