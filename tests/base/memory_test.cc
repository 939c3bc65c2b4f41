#include "otsv/base/memory.h"

#include <gtest/gtest.h>

#include <cstdlib>
#include <cstring>

#if defined(__GLIBC__)
#include <malloc.h>
#endif

namespace otsv {
namespace {

// After RetainFreedMemory, an image-sized block (4 MiB) comes from the heap, not from a
// mapping of its own, and freeing it leaves the memory with the process for the next one.
TEST(MemoryTest, FreedImageSizedBlocksStayWithTheProcess) {
#if !defined(__GLIBC__)
  GTEST_SKIP() << "glibc only; elsewhere RetainFreedMemory does nothing";
#else
#if defined(__SANITIZE_ADDRESS__) || defined(__SANITIZE_THREAD__)
  GTEST_SKIP() << "the sanitizers' allocators replace glibc's";
#else
  ASSERT_TRUE(RetainFreedMemory());
  constexpr std::size_t kBytes = 4u << 20;
  const struct mallinfo2 before = mallinfo2();
  char* block = static_cast<char*>(std::malloc(kBytes));
  ASSERT_NE(block, nullptr);
  std::memset(block, 1, kBytes);
  const struct mallinfo2 held = mallinfo2();
  EXPECT_EQ(held.hblks, before.hblks) << "the block was mapped on its own";
  std::free(block);
  const struct mallinfo2 after = mallinfo2();
  EXPECT_GE(after.fordblks, kBytes) << "the freed block went back to the kernel";
  // The next allocation of the same size reuses it: the heap does not grow again.
  char* again = static_cast<char*>(std::malloc(kBytes));
  ASSERT_NE(again, nullptr);
  EXPECT_EQ(mallinfo2().arena, after.arena);
  std::free(again);
#endif
#endif
}

}  // namespace
}  // namespace otsv
