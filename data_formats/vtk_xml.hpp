#pragma once
// Checks before VTK's XML parser sees a file (used by the .vti, .pvd and .vtm readers).
#include <filesystem>

namespace mpapic {

// VTK builds and destroys its XML element tree recursively: a file nesting 200,000
// elements overflows the stack. VTK files nest 4 deep; more than 32 is refused with a
// message naming the file. The scan stops at a .vti's appended binary data.
void require_shallow_xml(const std::filesystem::path& file);

}  // namespace mpapic
