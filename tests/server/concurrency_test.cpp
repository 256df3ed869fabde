// Coalescing of identical work and the bounded work queue, without sockets.
#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <stdexcept>
#include <thread>
#include <vector>

#include "service/compute_gate.h"
#include "service/inflight.h"

using namespace probe::server;

TEST(InFlight, ConcurrentIdenticalCallsComputeOnce) {
    InFlight<int> inflight;
    std::atomic<int> computations{0}, leaders{0};
    std::vector<std::thread> threads;
    std::vector<int> got(16, 0);
    for (int i = 0; i < 16; ++i)
        threads.emplace_back([&, i] {
            auto outcome = inflight.run("key", [&] {
                ++computations;
                std::this_thread::sleep_for(std::chrono::milliseconds(200));
                return 42;
            });
            got[i] = outcome.value;
            if (outcome.leader) ++leaders;
        });
    for (auto& t : threads) t.join();
    EXPECT_EQ(computations.load(), 1);
    EXPECT_EQ(leaders.load(), 1);
    for (int v : got) EXPECT_EQ(v, 42);
    EXPECT_EQ(inflight.running(), 0u);
}

TEST(InFlight, DifferentKeysDoNotWait) {
    InFlight<int> inflight;
    std::atomic<int> computations{0};
    std::thread a([&] { inflight.run("a", [&] { return ++computations; }); });
    std::thread b([&] { inflight.run("b", [&] { return ++computations; }); });
    a.join();
    b.join();
    EXPECT_EQ(computations.load(), 2);
}

TEST(InFlight, FailureReachesEveryWaiterAndIsNotKept) {
    InFlight<int> inflight;
    std::atomic<int> failures{0};
    std::vector<std::thread> threads;
    for (int i = 0; i < 8; ++i)
        threads.emplace_back([&] {
            try {
                inflight.run("key", [&]() -> int {
                    std::this_thread::sleep_for(std::chrono::milliseconds(100));
                    throw std::runtime_error("bad probe");
                });
            } catch (const std::runtime_error& e) {
                if (std::string(e.what()) == "bad probe") ++failures;
            }
        });
    for (auto& t : threads) t.join();
    EXPECT_EQ(failures.load(), 8);
    // The next call computes again (nothing failed is remembered).
    EXPECT_EQ(inflight.run("key", [] { return 7; }).value, 7);
}

TEST(ComputeGate, RefusesBeyondTheQueueAndFreesSlots) {
    ComputeGate gate(2, 1);
    auto first = gate.enter();
    ASSERT_TRUE(first);
    EXPECT_EQ(gate.running(), 1u);
    std::atomic<bool> secondRan{false};
    std::thread waiter([&] {
        auto second = gate.enter();  // waits: one may run at a time
        secondRan = second.has_value();
    });
    while (gate.pending() < 2) std::this_thread::sleep_for(std::chrono::milliseconds(1));
    EXPECT_FALSE(gate.enter().has_value());  // 2 pending: full
    EXPECT_FALSE(secondRan.load());
    first.reset();
    waiter.join();
    EXPECT_TRUE(secondRan.load());
    EXPECT_EQ(gate.pending(), 0u);
    EXPECT_EQ(gate.running(), 0u);
    EXPECT_TRUE(gate.enter().has_value());
}
