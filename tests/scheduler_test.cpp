// Scheduler: ThreadPool::parallelFor runs every item exactly once, on a worker in range, and no item
// waits for a busy worker while another is idle (items are not dealt to workers in advance).
#include <catch2/catch.hpp>

#include <atomic>
#include <chrono>
#include <thread>
#include <vector>

#include "tessera/scheduler.h"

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

TEST_CASE("while one item blocks its worker, the other workers run all the rest", "[scheduler]") {
    // Item 0 waits for every other item: a scheduler that dealt items to workers in advance (stripes,
    // ranges) would leave some of them behind it and wait out the timeout.
    for (int threads : {2, 3}) {
        ThreadPool pool(threads);
        constexpr int kCount = 40;
        std::atomic<int> done{0};
        std::atomic<bool> timedOut{false};
        pool.parallelFor(kCount, [&](int item, int) {
            if (item != 0) {
                done.fetch_add(1);
                return;
            }
            const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(20);
            while (done.load() < kCount - 1 && !timedOut.load()) {
                if (std::chrono::steady_clock::now() > deadline) timedOut = true;
                std::this_thread::yield();
            }
        });
        INFO("threads " << threads);
        CHECK_FALSE(timedOut.load());
        CHECK(done.load() == kCount - 1);
    }
}
