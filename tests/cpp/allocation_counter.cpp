// Interposed malloc / calloc / realloc for allocation_counter.hpp.
#include "allocation_counter.hpp"

#include <atomic>
#include <cstddef>

extern "C" {
void* __libc_malloc(std::size_t);
void* __libc_calloc(std::size_t, std::size_t);
void* __libc_realloc(void*, std::size_t);
}

namespace {
std::atomic<bool> gCounting{false};
std::atomic<long> gAllocations{0};
void countAllocation() {
    if (gCounting.load(std::memory_order_relaxed)) gAllocations.fetch_add(1);
}
}  // namespace

extern "C" void* malloc(std::size_t n) {
    countAllocation();
    return __libc_malloc(n);
}
extern "C" void* calloc(std::size_t n, std::size_t size) {
    countAllocation();
    return __libc_calloc(n, size);
}
extern "C" void* realloc(void* p, std::size_t n) {
    countAllocation();
    return __libc_realloc(p, n);
}

namespace neuromech::test {

void startAllocationCount() {
    gAllocations = 0;
    gCounting = true;
}

long stopAllocationCount() {
    gCounting = false;
    return gAllocations.load();
}

}  // namespace neuromech::test
