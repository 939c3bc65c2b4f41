#pragma once

namespace otsv {

// Keeps memory the process frees for its next allocations instead of handing it back to
// the kernel (glibc: allocations below 32 MiB come from the heap, and up to 256 MiB of
// free heap is kept; elsewhere a no-op). The per-frame paths (door detection, BSFS, replay)
// allocate and free images and buffers of a few MiB each frame; returned to the kernel,
// every frame faults them in again, which on this project's machines cost more than the
// work itself (door detection: 25 against 12 ms an image for the line-pair method; README,
// "Door detection"). A real-time process should not page-fault in its loop. Call once, at
// the start of main, before threads start. Returns false where the allocator refused.
bool RetainFreedMemory();

}  // namespace otsv
