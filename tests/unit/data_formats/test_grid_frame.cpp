// GridFrame and its VTK files: what the solver writes and the comparison reads.
#include <gtest/gtest.h>

#include <vector>

#include "data_formats/grid_frame.hpp"

namespace mpapic {
namespace {

// The solver fills a frame through the references add() returns, all five taken before the
// first value is written (solver/run_loop.cpp). Each must still be the frame's own array
// after later adds: with a reallocating container the early references pointed at freed
// memory (a heap-use-after-free under AddressSanitizer, a segfault on 4 x 4 grids).
TEST(GridFrame, ReferencesFromAddSurviveLaterAdds) {
  GridFrame f;
  f.cells = {4, 4, 1};
  std::vector<FieldArray*> held;
  for (int k = 0; k < 40; ++k) held.push_back(&f.add("a" + std::to_string(k), 1 + 2 * (k % 2)));
  ASSERT_EQ(f.arrays.size(), held.size());
  for (std::size_t k = 0; k < held.size(); ++k) {
    ASSERT_EQ(held[k], &f.arrays[k]) << "array " << k << " moved after a later add()";
    held[k]->values.back() = double(k);  // writes through the early reference
  }
  for (std::size_t k = 0; k < held.size(); ++k) {
    const FieldArray* a = f.find("a" + std::to_string(k));
    ASSERT_TRUE(a);
    EXPECT_EQ(a->values.size(), 16u * a->components);
    EXPECT_EQ(a->values.back(), double(k));
  }
}

}  // namespace
}  // namespace mpapic
