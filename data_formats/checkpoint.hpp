#pragma once
// HDF5 files: checkpoints for exact restart (a generic store of named arrays, integers and
// strings) and field frames with an XDMF sidecar that ParaView opens. Layout: checkpoint.md.

#include <cstdint>
#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include "data_formats/grid_frame.hpp"

namespace mpapic {

struct Checkpoint {
  std::map<std::string, std::vector<double>> arrays;          // e.g. "particles/x", "grid/u0"
  std::map<std::string, std::vector<std::int64_t>> integers;  // e.g. "rng/state", "step"
  std::map<std::string, std::string> attributes;              // e.g. case TOML, version
};

// Names are '/'-separated paths of non-empty parts; a name may not be both a value and the
// prefix of another in the same map. Written to FILE.tmp, then renamed over FILE, so a
// crash while writing never destroys the previous checkpoint.
void write_checkpoint(const Checkpoint& c, const std::filesystem::path& file);
Checkpoint read_checkpoint(const std::filesystem::path& file);  // throws std::runtime_error naming the file and what is wrong

// Field output in HDF5 with an XDMF sidecar ParaView opens: one frame per call. The frame is
// appended to h5_file (created if missing) as /frames/NNNNN, and xdmf_file is rewritten as
// a temporal collection of every frame in h5_file.
void write_hdf5_frame(const GridFrame& frame, const std::filesystem::path& h5_file,
                      const std::filesystem::path& xdmf_file);
// Reads every frame an XDMF file written by write_hdf5_frame lists, through the XDMF (so it
// checks that the sidecar names the datasets and the grid correctly).
std::vector<GridFrame> read_hdf5_frames(const std::filesystem::path& xdmf_file);

}  // namespace mpapic
