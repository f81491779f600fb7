#pragma once
// `mpapic run`: the time loop around Simulation with everything it writes into the output
// directory: fields_NNNNN.vti + fields.pvd, probes.csv, forces.csv, run.json
// (data_formats/run_json.md), and the progress line.

#include <filesystem>

#include "data_formats/case_file.hpp"
#include "data_formats/grid_frame.hpp"

namespace mpapic {

struct RunOptions {
  std::filesystem::path out;
  bool quiet = false;
};

// Exit status: 0 done, 3 blow-up (message on stderr; everything written so far kept).
int run_case(const Case& c, const RunOptions& options);

template <int Dim>
class Simulation;

// The cell-centred frame of a simulation's current state (velocity, pressure, vorticity,
// microrotation, solid).
template <int Dim>
GridFrame field_frame(const Simulation<Dim>& s);

}  // namespace mpapic
