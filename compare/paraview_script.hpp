#pragma once
// The ParaView script compare writes beside its outputs (compare/paraview_side_by_side.py,
// compiled in): the APIC run and the OpenFOAM case side by side at one time, one colour
// map and range, opened by pvpython / pvbatch or ParaView's Python shell.

#include <filesystem>
#include <string>
#include <vector>

namespace mpapic::compare {

// OUT/side_by_side.py for `reference` (an OpenFOAM case folder) and the first APIC run
// (fields.pvd) among `tests`, at time `time`. Returns the file written, or an empty path
// when there is no such pair (a foamToVTK-only reference, no APIC test run).
std::filesystem::path write_paraview_script(const std::filesystem::path& out, const std::filesystem::path& reference,
                                            const std::vector<std::filesystem::path>& tests, double time,
                                            const std::string& foam_velocity);

}  // namespace mpapic::compare
