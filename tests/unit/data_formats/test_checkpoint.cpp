// HDF5 checkpoints (exact restart needs every bit back) and HDF5 + XDMF field frames.
#include <gtest/gtest.h>

#include <bit>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <random>
#include <sstream>

#include "data_formats/checkpoint.hpp"
#include "data_formats/file_write.hpp"

using namespace mpapic;
namespace fs = std::filesystem;

namespace {

fs::path scratch(const std::string& name) {
  const fs::path dir = fs::path(MPAPIC_BINARY_DIR) / "test_output" / "checkpoint";
  fs::create_directories(dir);
  const fs::path p = dir / name;
  fs::remove(p);
  return p;
}

Checkpoint sample_checkpoint() {
  Checkpoint c;
  std::mt19937_64 rng(42);
  std::vector<double> bits(1000);
  for (double& v : bits) v = std::bit_cast<double>(rng());  // every bit pattern, NaN payloads included
  c.arrays["particles/x"] = bits;
  c.arrays["particles/v"] = {0.1, -0.0, std::numeric_limits<double>::denorm_min(),
                             std::numeric_limits<double>::infinity(), -std::numeric_limits<double>::max(),
                             std::nextafter(1.0, 2.0)};
  c.arrays["grid/u0"] = {};
  c.arrays["time"] = {0.30000000000000004};
  c.integers["rng/state"] = {std::numeric_limits<std::int64_t>::min(), -1, 0, std::numeric_limits<std::int64_t>::max(),
                             static_cast<std::int64_t>(rng())};
  c.integers["step"] = {1234};
  c.attributes["case"] = "[domain]\ndim = 2\n# unicode: \xc3\xa9\xce\xb8\n";
  c.attributes["version"] = "0.1.0";
  c.attributes["empty"] = "";
  c.attributes["nul/inside"] = std::string("a\0b\0", 4);
  return c;
}

bool same_bits(const std::vector<double>& a, const std::vector<double>& b) {
  return a.size() == b.size() && (a.empty() || std::memcmp(a.data(), b.data(), a.size() * sizeof(double)) == 0);
}

std::string error_of(const fs::path& file) {
  try {
    read_checkpoint(file);
  } catch (const std::runtime_error& e) {
    return e.what();
  }
  return "";
}

// Exact restart: every double comes back with the same bits (NaN payloads, -0, denormals),
// every integer and every string byte (also '\0') unchanged, names and nesting preserved.
TEST(Checkpoint, RoundTripIsBitExact) {
  const Checkpoint c = sample_checkpoint();
  const fs::path file = scratch("roundtrip.h5");
  write_checkpoint(c, file);
  EXPECT_FALSE(fs::exists(temporary_name(file)));
  const Checkpoint r = read_checkpoint(file);
  ASSERT_EQ(r.arrays.size(), c.arrays.size());
  for (const auto& [name, v] : c.arrays) {
    ASSERT_TRUE(r.arrays.count(name)) << name;
    EXPECT_TRUE(same_bits(r.arrays.at(name), v)) << name;
  }
  EXPECT_EQ(r.integers, c.integers);
  EXPECT_EQ(r.attributes, c.attributes);
  // Overwriting an existing checkpoint replaces it entirely.
  Checkpoint small;
  small.integers["step"] = {7};
  write_checkpoint(small, file);
  const Checkpoint s = read_checkpoint(file);
  EXPECT_TRUE(s.arrays.empty());
  EXPECT_EQ(s.integers, small.integers);
}

// Bad files: the error names the file and says what is wrong; never a crash.
TEST(Checkpoint, TruncatedOrMissingFileNamesTheFile) {
  const fs::path missing = scratch("missing.h5");
  const std::string e1 = error_of(missing);
  EXPECT_NE(e1.find(missing.string()), std::string::npos) << e1;
  EXPECT_NE(e1.find("does not exist"), std::string::npos) << e1;

  const fs::path file = scratch("truncated.h5");
  write_checkpoint(sample_checkpoint(), file);
  for (double keep : {0.5, 0.9, 0.01}) {
    const fs::path cut = scratch("truncated_cut.h5");
    fs::copy_file(file, cut, fs::copy_options::overwrite_existing);
    fs::resize_file(cut, static_cast<std::uintmax_t>(fs::file_size(file) * keep));
    const std::string e = error_of(cut);
    EXPECT_NE(e.find(cut.string()), std::string::npos) << "kept " << keep << ": '" << e << "'";
  }

  const fs::path text = scratch("not_hdf5.h5");
  std::ofstream(text) << "hello";
  const std::string e3 = error_of(text);
  EXPECT_NE(e3.find(text.string()), std::string::npos) << e3;
  EXPECT_NE(e3.find("not an HDF5 file"), std::string::npos) << e3;
}

TEST(Checkpoint, RejectsBadNamesAndForeignFiles) {
  const fs::path file = scratch("badname.h5");
  Checkpoint c;
  c.arrays["a//b"] = {1.0};
  EXPECT_THROW(write_checkpoint(c, file), std::runtime_error);
  c.arrays.clear();
  EXPECT_FALSE(fs::exists(temporary_name(file)));
  c.arrays["a"] = {1.0};
  c.arrays["a/b"] = {2.0};  // "a" both a value and a group
  try {
    write_checkpoint(c, file);
    ADD_FAILURE() << "name clash accepted";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find(file.string()), std::string::npos);
  }
  EXPECT_FALSE(fs::exists(temporary_name(file)));  // a failed write leaves nothing behind
  // A frame file is HDF5 but not a checkpoint.
  GridFrame frame;
  frame.cells = {2, 2, 1};
  frame.add("p", 1);
  const fs::path h5 = scratch("frames_not_checkpoint.h5");
  write_hdf5_frame(frame, h5, scratch("frames_not_checkpoint.xmf"));
  EXPECT_NE(error_of(h5).find("not an mpapic checkpoint"), std::string::npos) << error_of(h5);
}

// Field frames: one per call, appended; the XDMF sidecar is XML that names every dataset and
// the grid, so reading through it gives back times, geometry and values exactly.
TEST(Hdf5Frames, XdmfNamesTheDatasetsAndReadsBack) {
  const fs::path h5 = scratch("fields.h5"), xmf = scratch("fields.xmf");
  std::vector<GridFrame> written;
  for (int k = 0; k < 3; ++k) {
    GridFrame f;
    f.dim = 2;
    f.cells = {5, 3, 1};
    f.origin = {0.05, 0.1, 0};
    f.spacing = {0.1, 0.2, 1};
    f.time = 0.1 * k;
    FieldArray& p = f.add("pressure", 1);
    for (std::size_t i = 0; i < p.values.size(); ++i) p.values[i] = std::sin(1.0 + i + k);
    FieldArray& v = f.add("velocity", 3);
    for (std::size_t i = 0; i < v.values.size(); ++i) v.values[i] = std::cos(0.5 * i - k);
    write_hdf5_frame(f, h5, xmf);
    written.push_back(f);
  }
  std::stringstream text;
  text << std::ifstream(xmf).rdbuf();
  EXPECT_NE(text.str().find("CollectionType=\"Temporal\""), std::string::npos);
  EXPECT_NE(text.str().find("fields.h5:/frames/00002/velocity"), std::string::npos) << text.str();
  EXPECT_NE(text.str().find("Dimensions=\"1 3 5 3\""), std::string::npos);

  const std::vector<GridFrame> read = read_hdf5_frames(xmf);  // parses the XML, follows its references
  ASSERT_EQ(read.size(), written.size());
  for (std::size_t k = 0; k < read.size(); ++k) {
    EXPECT_EQ(read[k].time, written[k].time);
    EXPECT_EQ(read[k].dim, 2);
    EXPECT_EQ(read[k].cells, written[k].cells);
    EXPECT_EQ(read[k].origin, written[k].origin);
    EXPECT_EQ(read[k].spacing, written[k].spacing);
    ASSERT_EQ(read[k].arrays.size(), 2u);
    for (const FieldArray& a : written[k].arrays) {
      const FieldArray* b = read[k].find(a.name);
      ASSERT_NE(b, nullptr) << a.name;
      EXPECT_EQ(b->components, a.components);
      EXPECT_TRUE(same_bits(b->values, a.values)) << a.name;
    }
  }
  // A broken sidecar is reported with its name.
  const fs::path broken = scratch("broken.xmf");
  std::ofstream(broken) << "<Xdmf><Domain>";
  try {
    read_hdf5_frames(broken);
    ADD_FAILURE() << "malformed XML accepted";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find(broken.string()), std::string::npos) << e.what();
  }
}

}  // namespace
