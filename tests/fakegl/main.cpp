// gtest's main, without gtest_main's library: this binary runs under the
// layer, and gtest_discover_tests also runs it (without the layer) to list tests.
#include <gtest/gtest.h>

int main(int argc, char** argv) {
  ::testing::InitGoogleTest(&argc, argv);
  return RUN_ALL_TESTS();
}
