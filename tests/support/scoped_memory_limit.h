#pragma once
// Sets depthsim's memory limit (sim/memory_limit.h) for one scope of a test and puts the
// previous limit back when the scope ends, also when an assertion ends the test early.

#include "sim/memory_limit.h"

#include <cstdint>

namespace depthsim::testing {

class ScopedMemoryLimit {
  public:
    explicit ScopedMemoryLimit(std::uint64_t bytes) : m_saved(sim::memory_limit()) {
        sim::set_memory_limit(bytes);
    }
    ~ScopedMemoryLimit() { sim::set_memory_limit(m_saved); }
    ScopedMemoryLimit(const ScopedMemoryLimit&) = delete;
    ScopedMemoryLimit& operator=(const ScopedMemoryLimit&) = delete;

  private:
    std::uint64_t m_saved;
};

}  // namespace depthsim::testing
