// ConnectionCaps: the total cap, the per-address cap, and a connection moving to the address
// a proxy names.
#include "transport/connection_caps.h"

#include <gtest/gtest.h>

namespace {

using namespace probe::server;

TEST(ConnectionCaps, TotalAndPerAddress) {
    ConnectionCaps caps(5, 2);
    EXPECT_EQ(caps.admit("10.0.0.1"), ReadRefusal::None);
    EXPECT_EQ(caps.admit("10.0.0.1"), ReadRefusal::None);
    EXPECT_EQ(caps.admit("10.0.0.1"), ReadRefusal::TooManyFromAddress);
    EXPECT_EQ(caps.fromAddress("10.0.0.1"), 2u);
    EXPECT_EQ(caps.admit("10.0.0.2"), ReadRefusal::None);
    EXPECT_EQ(caps.admit("10.0.0.3"), ReadRefusal::None);
    EXPECT_EQ(caps.admit(""), ReadRefusal::None);  // counted in the total only
    EXPECT_EQ(caps.open(), 5u);
    EXPECT_EQ(caps.admit("10.0.0.4"), ReadRefusal::TooManyConnections);
    caps.release("10.0.0.1");
    EXPECT_EQ(caps.open(), 4u);
    EXPECT_EQ(caps.fromAddress("10.0.0.1"), 1u);
    EXPECT_EQ(caps.admit("10.0.0.1"), ReadRefusal::None);
}

TEST(ConnectionCaps, MovingToAForwardedAddress) {
    ConnectionCaps caps(100, 1);
    std::string a, b, c;
    ASSERT_EQ(caps.admit(a), ReadRefusal::None);
    ASSERT_EQ(caps.admit(b), ReadRefusal::None);
    ASSERT_EQ(caps.admit(c), ReadRefusal::None);
    EXPECT_EQ(caps.move(a, "192.0.2.7"), ReadRefusal::None);
    EXPECT_EQ(a, "192.0.2.7");
    EXPECT_EQ(caps.move(b, "192.0.2.7"), ReadRefusal::TooManyFromAddress);
    EXPECT_EQ(b, "");  // still counted where it was
    EXPECT_EQ(caps.move(c, "192.0.2.8"), ReadRefusal::None);
    EXPECT_EQ(caps.move(a, "192.0.2.9"), ReadRefusal::None);  // the proxy's next client
    EXPECT_EQ(caps.fromAddress("192.0.2.7"), 0u);
    EXPECT_EQ(caps.move(b, "192.0.2.7"), ReadRefusal::None);
    caps.release(a);
    caps.release(b);
    caps.release(c);
    EXPECT_EQ(caps.open(), 0u);
    EXPECT_EQ(caps.fromAddress("192.0.2.7"), 0u);
}

}  // namespace
