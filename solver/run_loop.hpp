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
  // Continue the run in `out` from its checkpoint.h5: the case (with its --set) must be the
  // one that wrote it; probes.csv, forces.csv, the frames, fields.pvd and run.json are cut
  // back to what they held at the checkpoint, then the run goes on as if never stopped.
  bool restart = false;
};

// Exit status of `mpapic run` when SIGTERM or SIGINT stopped it: checkpoint.h5 written
// after the step in progress, run.json "interrupted"; `--restart` continues.
inline constexpr int exit_interrupted = 4;  // ExitCode::interrupted (data_formats/exit_code.hpp)

// Exit status: 0 done, 3 blow-up (message on stderr; everything written so far kept),
// exit_interrupted on SIGTERM/SIGINT. Checkpoints: every time.checkpoint_interval and on
// those signals, OUT/checkpoint.h5 (atomically replaced; layout: data_formats/checkpoint.md).
int run_case(const Case& c, const RunOptions& options);

// The checkpoint file of a run directory.
std::filesystem::path checkpoint_file(const std::filesystem::path& out);

template <int Dim>
class Simulation;

// The cell-centred frame of a simulation's current state (velocity, pressure, vorticity,
// microrotation, solid).
template <int Dim>
GridFrame field_frame(const Simulation<Dim>& s);

}  // namespace mpapic
