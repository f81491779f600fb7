#pragma once
// An APIC run on a finer grid than the case's, restricted onto the case grid: conservative
// cell averages over an integer refinement ratio per axis, so several APIC resolutions can
// be measured against one reference on the case grid (compare/resample.md "Finer APIC runs").

#include <array>
#include <filesystem>

#include "compare/sampled_field.hpp"
#include "data_formats/grid_frame.hpp"

namespace mpapic::compare {

// The integer ratio per axis by which the frame's grid refines the comparison grid `g`
// (all 1: the frame is on the case grid). The frame must cover the case's domain with
// ratio[a] x g.n[a] cells of spacing g.h / ratio[a]. Throws InputError naming `file`, the
// axis and what was expected otherwise (a spacing that is not h over an integer, a
// coarser grid, a shifted or differently sized domain).
std::array<int, 3> refinement_ratio(const GridFrame& frame, const SampleGrid& g, const std::filesystem::path& file);

// The mean of each block of ratio[0] x ratio[1] x ratio[2] fine points on the point of `g`
// at its centre: velocity and microrotation averaged component by component, so the
// restriction keeps their volume integrals exactly. A coarse point is valid only when every
// fine point of its block is (a block that reaches into a solid is masked, not averaged
// with the solid's velocity). `fine_n`: the fine frame's points per axis.
SampledFrame restrict_to_grid(const SampledFrame& fine, const std::array<int, 3>& fine_n, const std::array<int, 3>& ratio,
                              const SampleGrid& g);

}  // namespace mpapic::compare
