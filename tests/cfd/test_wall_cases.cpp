#include <gtest/gtest.h>
TEST(WallCases, Placeholder) {}
