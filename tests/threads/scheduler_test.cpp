// Scheduler: ThreadPool::parallelFor and parallelForPreferring run every item exactly once, on a worker
// in range, and no item waits for a busy worker while another is idle (a worker done with its share
// takes the others' items); parallelForPreferring's shares are run by their workers first, in order,
// and taken by the others from their ends.
#include <catch2/catch.hpp>

#include <atomic>
#include <chrono>
#include <thread>
#include <vector>

#include "tessera/detail/scheduler.h"

using tessera::ThreadPool;

TEST_CASE("parallelFor runs each item once, on a worker from 0 to threadCount() - 1", "[scheduler]") {
    for (int threads : {1, 2, 3, 4}) {
        ThreadPool pool(threads);
        REQUIRE(pool.threadCount() == threads);
        // Counts around the thread count, and a large one between small ones (the pool is reused).
        for (int count : {0, 1, 2, 3, 5, 1000, 3, 64, 1000, 1}) {
            std::vector<std::atomic<int>> runs(size_t(count) + 1);
            std::atomic<int> badWorker{0};
            pool.parallelFor(count, [&](int item, int worker) {
                runs[size_t(item)].fetch_add(1);
                if (worker < 0 || worker >= threads) badWorker.fetch_add(1);
            });
            int once = 0;
            for (int i = 0; i < count; ++i) once += runs[size_t(i)].load() == 1;
            INFO("threads " << threads << ", count " << count);
            CHECK(once == count);
            CHECK(runs[size_t(count)].load() == 0);
            CHECK(badWorker.load() == 0);
        }
    }
}

namespace {

// Runs items 0..count-1 through runItems (parallelFor or parallelForPreferring), item 0 waiting until
// all the others have run (for at most 20 s). True if they did: no item waited behind a busy worker.
template <class RunItems>
bool othersRunWhileItemZeroWaits(int count, RunItems&& runItems) {
    std::atomic<int> done{0};
    std::atomic<bool> timedOut{false};
    runItems([&](int item, int) {
        if (item != 0) {
            done.fetch_add(1);
            return;
        }
        const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(20);
        while (done.load() < count - 1 && !timedOut.load()) {
            if (std::chrono::steady_clock::now() > deadline) timedOut = true;
            std::this_thread::yield();
        }
    });
    return !timedOut.load() && done.load() == count - 1;
}

}  // namespace

TEST_CASE("while one item blocks its worker, the other workers run all the rest", "[scheduler]") {
    // A scheduler that dealt items to workers in advance and never took them back would leave some of
    // them behind item 0 and wait out the timeout.
    for (int threads : {2, 3}) {
        ThreadPool pool(threads);
        INFO("threads " << threads);
        CHECK(othersRunWhileItemZeroWaits(40, [&](auto&& f) { pool.parallelFor(40, f); }));
    }
}

TEST_CASE("parallelForPreferring runs each item once; a worker runs its own share first, in order", "[scheduler]") {
    for (int threads : {1, 2, 3, 4}) {
        ThreadPool pool(threads);
        // Shares of different sizes, an empty one among them where there are three or more workers.
        for (int count : {0, 1, 7, 1000}) {
            std::vector<int> firsts(size_t(threads) + 1, count);
            for (int w = 0; w < threads; ++w)
                firsts[size_t(w)] = (w == 1 && threads > 2) ? firsts[size_t(w) - 1] : count * w / threads;
            std::vector<std::atomic<int>> runs(static_cast<size_t>(count));
            std::vector<int> ranBy(size_t(count), -1);
            std::vector<std::vector<int>> order(
                static_cast<size_t>(threads));  // the items each worker ran, in the order it ran them
            std::atomic<int> badWorker{0};
            pool.parallelForPreferring(firsts, [&](int item, int worker) {
                runs[size_t(item)].fetch_add(1);
                if (worker < 0 || worker >= threads) {
                    badWorker.fetch_add(1);
                    return;
                }
                ranBy[size_t(item)] = worker;
                order[size_t(worker)].push_back(item);
            });
            INFO("threads " << threads << ", count " << count);
            int once = 0;
            for (int i = 0; i < count; ++i) once += runs[size_t(i)].load() == 1;
            CHECK(once == count);
            CHECK(badWorker.load() == 0);
            for (int w = 0; w < threads; ++w) {
                // The items a worker ran of its own share are a prefix of it, in order; of the others', the
                // items each took from a share are a suffix of it, last first.
                const int first = firsts[size_t(w)], end = firsts[size_t(w) + 1];
                int own = first;
                while (own < end && ranBy[size_t(own)] == w) ++own;
                for (int i = own; i < end; ++i) CHECK(ranBy[size_t(i)] != w);
                const std::vector<int>& ran = order[size_t(w)];
                for (int i = first; i < own; ++i) CHECK(ran[size_t(i - first)] == i);
                for (int v = 0; v < threads; ++v) {  // what it took of share v came from the end, last first
                    if (v == w) continue;
                    int previous = firsts[size_t(v) + 1];
                    for (int item : ran)
                        if (item >= firsts[size_t(v)] && item < firsts[size_t(v) + 1]) {
                            CHECK(item < previous);
                            previous = item;
                        }
                }
            }
        }
    }
}

TEST_CASE("while one worker is blocked in its share, the others run the rest of it", "[scheduler]") {
    // Item 0, the first of worker 0's share, waits for every other item, all but one of them in that
    // share: a scheduler that did not take from others' shares would wait out the timeout.
    for (int threads : {2, 3}) {
        ThreadPool pool(threads);
        constexpr int kCount = 40;
        std::vector<int> firsts(size_t(threads) + 1, kCount);
        firsts[0] = 0;
        for (int w = 1; w < threads; ++w) firsts[size_t(w)] = kCount - threads + w;  // one item each
        INFO("threads " << threads);
        CHECK(othersRunWhileItemZeroWaits(kCount, [&](auto&& f) { pool.parallelForPreferring(firsts, f); }));
    }
}
