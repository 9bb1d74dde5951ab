#pragma once
// Refusing scenes that cannot fit before building them: a triangle count on the command
// line or in a file can ask for more memory than the machine has, which would otherwise
// end in a bare std::bad_alloc, or in swapping, long after the request.
#include <cstdint>
#include <string>

#include "sortboth/memory_budget.hpp"

namespace sb::detail {

/// Throws sb::Error(InvalidArgument) naming the numbers when a scene of this many
/// vertices and indices (plus its groups, and the renderer's copy on the device) would
/// need more than the available memory. what: the scene, for the message.
void checkSceneFits(uint64_t vertices, uint64_t indices, const std::string& what);

}  // namespace sb::detail
