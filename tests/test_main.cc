// Test main: seeds the C library RNG so that any test using rand() is repeatable.
// Tests that need their own random numbers use std::mt19937 with a fixed seed.
#include <gtest/gtest.h>

#include <cstdlib>

int main(int argc, char** argv) {
  std::srand(20261213);
  ::testing::InitGoogleTest(&argc, argv);
  return RUN_ALL_TESTS();
}
