// What the soak report says about the process itself: resident memory, threads, descriptors.
#pragma once

#include <cstdint>

namespace hdrcast {

int64_t resident_bytes();       // now (/proc/self/statm)
int64_t peak_resident_bytes();  // VmHWM
int thread_count();
int open_descriptors();

}  // namespace hdrcast
